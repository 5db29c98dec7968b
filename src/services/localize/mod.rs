//! Localization behind one interface, chosen by name: `odom` (firmware
//! odometry alone), `amcl` (a particle filter in the style of ROS amcl /
//! nav2_amcl, published at its updates), `fused` (odometry at full rate
//! corrected by every AMCL update) and `magnetic` (the same filter weighted
//! by the magnetometer against a GP field map, published at odometry rate).
//! AMCL with `[localization.magnetic]` multiplies the beam and field
//! likelihoods.
//!
//! Localizers are services (DESIGN §2): they see only messages (`/odom`,
//! `/scan`), never the simulator, and take their time from the stamps.
//! Each publishes a [`PoseEstimate`] in `map`.
//!
//! The parts, one concept a module: [`params`] (the ROS parameters),
//! [`likelihood`] (the likelihood field), [`motion`] (the odometry model),
//! [`bins`] (KLD histogram and clusters), [`filter`] (the particle set),
//! [`scan`] (beams and endpoints), [`history`] (odometry lookup),
//! [`amcl`] (the node logic), [`estimate`] (the published pose), the
//! localizers [`odom`] and [`fused`], and [`magnetic`] (the field map and
//! the field's sensor model).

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
pub mod slam;

pub use amcl::Amcl;
pub use estimate::PoseEstimate;
pub use fused::AmclLocalizer;
pub use odom::OdomLocalizer;
pub use params::AmclParams;

use serde::{Deserialize, Serialize};

use std::path::Path;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::msg::Message;
use crate::robot::Mount;
use crate::robot::calibration::Calibration;
use crate::world::grid::OccupancyGrid;
use magnetic::MagneticParams;
use magnetic::field_grid::FieldGrid;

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

    /// Times the filter found itself lost and started over (the magnetic
    /// localizer's lost test; 0 for the others).
    fn relocalizations(&self) -> u64 {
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

    /// Whether this localizer reads the run's online field map.
    fn wants_online_map(&self) -> bool {
        false
    }

    /// Takes a new solve of the online field map (ignored by localizers
    /// that do not read the field).
    fn set_field_map(&mut self, _map: FieldGrid) {}

    /// The field map this localizer has learned, at `points` (SLAM only).
    fn learned_map(
        &self,
        _points: &[nalgebra::Vector2<f64>],
    ) -> Option<crate::services::magmap::Prediction> {
        None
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

/// What a localizer needs beyond its settings: the map, the sensor mounts,
/// where relative files are, the calibration to fall back on.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// The raw occupancy grid (not inflated).
    pub grid: &'a OccupancyGrid,
    /// The magnetometer's mount on the robot.
    pub mag_mount: Mount,
    /// The folder a relative field-map path starts from.
    pub base: &'a Path,
    /// The calibration applied to the magnetometer when
    /// `[localization.magnetic]` gives none (the survey's).
    pub calibration: Calibration,
    /// The box a SLAM map covers (the world's).
    pub domain: crate::base::shapes::Bounds,
}

/// Builds the localizer `config` asks for (see [`create`]); a field map is
/// loaded relative to `setup.base`.
pub fn create_configured(
    config: &LocalizationConfig,
    params: &AmclParams,
    seed: u64,
    setup: &Setup,
) -> Result<Box<dyn Localizer>> {
    config
        .check()
        .map_err(|(f, m)| Error::Request(format!("localization.{f}: {m}")))?;
    if config.method == LocalizerKind::MagneticSlam {
        params
            .check()
            .map_err(|(f, m)| Error::Request(format!("localization.amcl.{f}: {m}")))?;
        let initial = Pose2::new(
            params.initial_pose_x,
            params.initial_pose_y,
            params.initial_pose_a,
        );
        // Without a prior map the start defines the map frame: exact.
        let var = [0.0; 3];
        let slam = slam::SlamLocalizer::new(
            &config.slam.clone().unwrap_or_default(),
            &setup.domain,
            setup.mag_mount,
            initial,
            var,
            setup.calibration,
        )?;
        return Ok(Box::new(slam));
    }
    let Some(mp) = &config.magnetic else {
        return create(config.method, setup.grid, params, seed);
    };
    let map = if mp.online() {
        None
    } else {
        Some(FieldGrid::load(&setup.base.join(&mp.map))?)
    };
    let likelihood =
        magnetic::likelihood::FieldLikelihood::new(setup.mag_mount, mp.sigma_ut, mp.magnitude_only)
            .with_error_length(mp.error_length);
    let calibration = mp.calibration.unwrap_or(setup.calibration);
    let sensor = magnetic::sensor::FieldSensor::new(map.clone(), likelihood, calibration);
    let online = mp.online();
    Ok(match config.method {
        LocalizerKind::Odom | LocalizerKind::MagneticSlam => {
            create(config.method, setup.grid, params, seed)?
        }
        LocalizerKind::Amcl | LocalizerKind::Fused => {
            let amcl = Amcl::new(setup.grid, params, seed)?.with_field(sensor);
            let kind = config.method;
            Box::new(AmclLocalizer::new(amcl, kind, online))
        }
        LocalizerKind::Magnetic => {
            let free = match &map {
                Some(m) => {
                    let max = m.known_cells().map(|(_, s)| s).fold(0.0, f64::max);
                    m.surveyed(mp.surveyed_std_ut.unwrap_or(0.5 * max))?
                }
                None => setup.grid.clone(),
            };
            let update_min = (mp.update_min_d, mp.update_min_a);
            let mut amcl = Amcl::magnetic(sensor, &free, params, update_min, seed)?
                .with_floor_plan(setup.grid);
            // |B| alone leaves the heading to odometry, which a fresh
            // start would lose, and one axis's NIS is too noisy to test.
            if mp.lost_nis > 0.0 && !mp.magnitude_only {
                let detector = magnetic::lost::LostDetector::new(mp.lost_nis, mp.lost_window);
                amcl = amcl.with_lost_detector(detector);
            }
            Box::new(AmclLocalizer::new(amcl, LocalizerKind::Magnetic, online))
        }
    })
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
            Box::new(OdomLocalizer::new(initial, var, motion_model(params)))
        }
        LocalizerKind::Amcl | LocalizerKind::Fused => Box::new(AmclLocalizer::new(
            Amcl::new(map, params, seed)?,
            kind,
            false,
        )),
        LocalizerKind::Magnetic | LocalizerKind::MagneticSlam => {
            return Err(Error::Request(format!(
                "localization: method = \"{}\" needs the magnetometer's setup",
                kind.name()
            )));
        }
    })
}

/// The odometry motion model of `params`'s alphas.
fn motion_model(params: &AmclParams) -> motion::DiffMotionModel {
    motion::DiffMotionModel {
        alpha1: params.odom_alpha1,
        alpha2: params.odom_alpha2,
        alpha3: params.odom_alpha3,
        alpha4: params.odom_alpha4,
    }
}
