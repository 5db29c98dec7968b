//! Builds the localizer a configuration asks for, with what it needs
//! beyond its settings (the map, the magnetometer's mount, the field map).

use std::path::Path;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::robot::Mount;
use crate::robot::calibration::Calibration;
use crate::services::localize::amcl::Amcl;
use crate::services::localize::challenge::ChallengeRule;
use crate::services::localize::config::LocalizationConfig;
use crate::services::localize::fused::AmclLocalizer;
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::localizer::Localizer;
use crate::services::localize::magnetic::field_grid::FieldGrid;
use crate::services::localize::odom::OdomLocalizer;
use crate::services::localize::params::AmclParams;
use crate::services::localize::{magnetic, motion, slam};
use crate::world::grid::OccupancyGrid;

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
            .with_error_length(mp.error_length)
            .with_outliers(mp.outlier_fraction, mp.outlier_sigma_ut)
            .with_misalignment(mp.misalignment_deg, mp.misalignment_std_deg)
            .with_bias_length(mp.bias_length);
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
                let detector = magnetic::lost::LostDetector::new(
                    mp.lost_nis,
                    mp.lost_window,
                    mp.max_inflation,
                );
                amcl = amcl.with_lost_detector(detector, challenge_rule(mp));
            }
            Box::new(AmclLocalizer::new(amcl, LocalizerKind::Magnetic, online))
        }
    })
}

/// When a challenge of the held cloud ends, by `params`.
pub fn challenge_rule(params: &magnetic::MagneticParams) -> ChallengeRule {
    ChallengeRule {
        decisive: params.challenge_log_ratio,
        min_updates: params.lost_window,
        max_updates: params.challenge_window.max(params.lost_window),
    }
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
