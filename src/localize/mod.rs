//! Localization behind one interface, chosen by name: `odom` (firmware
//! odometry alone), `amcl` (a particle filter in the style of ROS amcl /
//! nav2_amcl, published at its updates) and `fused` (odometry at full rate
//! corrected by every AMCL update).
//!
//! Localizers are services (DESIGN §2): they see only messages (`/odom`,
//! `/scan`), never the simulator, and take their time from the stamps.
//! Each publishes a [`PoseEstimate`] in `map`.
//!
//! The parts, one concept a module: [`params`] (the ROS parameters),
//! [`likelihood`] (the likelihood field), [`motion`] (the odometry model),
//! [`bins`] (KLD histogram and clusters), [`filter`] (the particle set),
//! [`scan`] (beams and endpoints), [`history`] (odometry lookup),
//! [`amcl`] (the node logic), [`estimate`] (the published pose), and the
//! localizers [`odom`] and [`fused`].

pub mod amcl;
pub mod bins;
pub mod estimate;
pub mod filter;
pub mod fused;
pub mod history;
pub mod likelihood;
pub mod magnetic;
pub mod motion;
pub mod odom;
pub mod params;
pub mod scan;

pub use amcl::Amcl;
pub use estimate::PoseEstimate;
pub use fused::AmclLocalizer;
pub use odom::OdomLocalizer;
pub use params::AmclParams;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::msg::Message;
use crate::plan::grid::OccupancyGrid;
use crate::pose::Pose2;

/// A localization service: messages in, pose estimates out.
pub trait Localizer {
    /// Which localizer this is.
    fn kind(&self) -> LocalizerKind;

    /// Takes one message; returns an estimate when this localizer publishes
    /// one (`odom`, `fused`: at every odometry message; `amcl`: at each
    /// filter update).
    fn update(&mut self, msg: &Message) -> Option<PoseEstimate>;

    /// The current estimate, carried forward to the newest odometry.
    fn estimate(&self) -> PoseEstimate;

    /// Restarts at `pose` (map frame) with variances (x, y, yaw), as
    /// `/initialpose` does.
    fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]);

    /// Filter updates so far (0 for odometry alone).
    fn filter_updates(&self) -> u64 {
        0
    }

    /// The particle set in `map`, for display (empty without a filter).
    fn particles(&self) -> &[Pose2] {
        &[]
    }

    /// Wall-clock time spent in filter updates so far (zero for odometry
    /// alone). Not deterministic: for timing figures only.
    fn filter_update_time(&self) -> std::time::Duration {
        std::time::Duration::ZERO
    }
}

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
}

impl LocalizerKind {
    /// Every localizer, in a stable order.
    pub const ALL: [LocalizerKind; 3] = [
        LocalizerKind::Odom,
        LocalizerKind::Amcl,
        LocalizerKind::Fused,
    ];

    /// The name used in files and on the command line.
    pub fn name(&self) -> &'static str {
        match self {
            LocalizerKind::Odom => "odom",
            LocalizerKind::Amcl => "amcl",
            LocalizerKind::Fused => "fused",
        }
    }

    /// The localizer called `name`.
    pub fn from_name(name: &str) -> Result<LocalizerKind> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                Error::Request(format!(
                    "unknown localization `{name}`, expected one of odom, amcl, fused"
                ))
            })
    }
}

/// The `[localization]` settings: which localizer and the AMCL parameters.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LocalizationConfig {
    /// `odom`, `amcl` or `fused`.
    pub method: LocalizerKind,
    /// AMCL parameters (also the odometry alphas and initial pose of `odom`).
    pub amcl: AmclParams,
}

/// Builds the localizer `kind` on `map` (the raw occupancy grid, not an
/// inflated one), starting at the initial pose of `params`, its randomness
/// from the run `seed`.
pub fn create(
    kind: LocalizerKind,
    map: &OccupancyGrid,
    params: &AmclParams,
    seed: u64,
) -> Result<Box<dyn Localizer>> {
    params
        .check()
        .map_err(|(f, m)| Error::Request(format!("localization.amcl.{f}: {m}")))?;
    Ok(match kind {
        LocalizerKind::Odom => {
            let initial = Pose2::new(
                params.initial_pose_x,
                params.initial_pose_y,
                params.initial_pose_a,
            );
            let var = [
                params.initial_cov_xx,
                params.initial_cov_yy,
                params.initial_cov_aa,
            ];
            let model = motion::DiffMotionModel {
                alpha1: params.odom_alpha1,
                alpha2: params.odom_alpha2,
                alpha3: params.odom_alpha3,
                alpha4: params.odom_alpha4,
            };
            Box::new(OdomLocalizer::new(initial, var, model))
        }
        LocalizerKind::Amcl => Box::new(AmclLocalizer::at_updates(Amcl::new(map, params, seed)?)),
        LocalizerKind::Fused => Box::new(AmclLocalizer::at_odometry_rate(Amcl::new(
            map, params, seed,
        )?)),
    })
}
