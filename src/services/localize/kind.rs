//! The localizers by name, as files and the command line write them.

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};

/// The localizers by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LocalizerKind {
    /// Firmware odometry alone.
    #[default]
    Odom,
    /// AMCL, published at its updates.
    Amcl,
    /// Odometry corrected by every AMCL update, published at odometry rate.
    Fused,
    /// The particle filter on the magnetometer and a field map, published
    /// at odometry rate.
    Magnetic,
    /// EKF SLAM of the pose and the field without a prior map, published at
    /// odometry rate.
    #[serde(rename = "magnetic-slam")]
    MagneticSlam,
}

impl LocalizerKind {
    /// Every localizer, in a stable order.
    pub const ALL: [LocalizerKind; 5] = [
        LocalizerKind::Odom,
        LocalizerKind::Amcl,
        LocalizerKind::Fused,
        LocalizerKind::Magnetic,
        LocalizerKind::MagneticSlam,
    ];

    /// The name used in files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            LocalizerKind::Odom => "odom",
            LocalizerKind::Amcl => "amcl",
            LocalizerKind::Fused => "fused",
            LocalizerKind::Magnetic => "magnetic",
            LocalizerKind::MagneticSlam => "magnetic-slam",
        }
    }

    /// The localizer called `name`.
    pub fn from_name(name: &str) -> Result<LocalizerKind> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                Error::Request(format!(
                    "unknown localization `{name}`, expected one of odom, amcl, fused, magnetic, magnetic-slam"
                ))
            })
    }
}
