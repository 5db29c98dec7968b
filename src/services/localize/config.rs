//! The `[localization]` section of a scenario: which localizer, and the
//! AMCL, field and SLAM settings.

use serde::{Deserialize, Serialize};

use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::magnetic::MagneticParams;
use crate::services::localize::params::AmclParams;
use crate::services::localize::slam;

/// The `[localization]` settings: which localizer, the AMCL parameters and
/// the field's.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LocalizationConfig {
    /// `odom`, `amcl`, `fused` or `magnetic`.
    pub method: LocalizerKind,
    /// AMCL parameters (also the odometry alphas and initial pose of `odom`,
    /// and the particle filter of `magnetic`).
    pub amcl: AmclParams,
    /// The field's sensor model: needed by `magnetic`; with `amcl` or
    /// `fused`, the field is fused with the LiDAR.
    pub magnetic: Option<MagneticParams>,
    /// The SLAM filter's settings (`magnetic-slam`; defaults when left out).
    pub slam: Option<slam::SlamParams>,
}

impl LocalizationConfig {
    /// Checks every value; returns the offending dotted field (under
    /// `localization.`) and the problem.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        self.amcl
            .check()
            .map_err(|(f, m)| (format!("amcl.{f}"), m))?;
        if let Some(s) = &self.slam {
            s.check().map_err(|(f, m)| (format!("slam.{f}"), m))?;
        }
        match (&self.magnetic, self.method) {
            (Some(m), _) => m.check().map_err(|(f, msg)| (format!("magnetic.{f}"), msg)),
            (None, LocalizerKind::Magnetic) => Err((
                "magnetic".into(),
                "method = \"magnetic\" needs a [localization.magnetic] section with its map".into(),
            )),
            (None, _) => Ok(()),
        }
    }
}
