//! The `[localization.magnetic]` settings: the field map, the reading's
//! noise, how often the field updates the filter, and the calibration.

use serde::{Deserialize, Serialize};

use crate::robot::calibration::Calibration;

/// Settings of the field's sensor model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MagneticParams {
    /// The field map: a `navtwin magmap --out` file (relative to the
    /// scenario file), or `online` for the run's `[mapping]` map (no field
    /// updates until its first solve).
    pub map: String,
    /// Standard deviation of what the map's variance leaves out, per axis,
    /// µT: the GP's noise, calibration residue, the robot's own field, and
    /// the map's own overconfidence. The map's variance is added to it at
    /// each particle. Default 3: a curl-free map of the strong-floor survey
    /// is off by 0.7 µT at the median cell but by 6.9 µT at the 90th
    /// percentile, 4.7 times its own σ there; at 1 µT a kidnapped filter
    /// held a wrong place in 2 of 5 seeds, at 3 µT in none of 10, while the
    /// tracking RMSE rose only from 0.026 to 0.031 m.
    pub sigma_ut: f64,
    /// Length of the sensor's path over which the map's error stays
    /// correlated, m: each particle then tracks the error under its sensor,
    /// and a stretch the map knows poorly costs it once, not at every
    /// reading (0: readings independent). Default 0.3, the shortest
    /// correlation length of a floor-level field (0.3–0.4 m); a map's error
    /// is no smoother than its field.
    pub error_length: f64,
    /// The lost test's threshold: while the filter claims a position (σ ≤
    /// 0.3 m), the mean normalised innovation squared per axis of
    /// `lost_window` field updates in a row should stay below it. Above it,
    /// the sensor's variance is inflated to bring it back (up to
    /// `max_inflation`), and a fresh cloud over the map's surveyed cells
    /// challenges the held one (0: never; never with `magnitude_only`). Default 1, the sensor model's own budget: the
    /// twin's filters track at 0.2–0.6 and held wrong places at 0.55–7
    /// (see `lost`).
    pub lost_nis: f64,
    /// Field updates the lost test averages over (0.05 m of travel each at
    /// the default `update_min_d`); also the fewest a fresh cloud runs
    /// before it may replace the held one.
    pub lost_window: usize,
    /// The largest factor the lost test inflates the sensor's variance σ²
    /// by (1: never inflated). Default
    /// 4: σ doubled, 3 → 6 µT, the map's 90th-percentile error on the
    /// strong floor (see `sigma_ut`).
    pub max_inflation: f64,
    /// The log Bayes factor a fresh cloud needs over the held one to
    /// replace it. Default 5: 2 ln B > 10, "very strong" evidence (Kass &
    /// Raftery 1995).
    pub challenge_log_ratio: f64,
    /// Field updates after which a challenge with no decisive winner ends
    /// and the held cloud stays. Default 100: 5 m of travel, the distance a
    /// kidnapped filter locks within.
    pub challenge_window: usize,
    /// The weight of each axis's outlier component (0: a Gaussian alone):
    /// readings far off now and then, from the robot's own electronics or a
    /// map's heavy-tailed error, then cost at most ln ε. Default 0.
    pub outlier_fraction: f64,
    /// The outlier component's standard deviation beyond the inlier's, µT.
    /// Default 10: a steel cabinet's field at a metre (Storms et al. 2010
    /// saw 5–20 µT indoor disturbances).
    pub outlier_sigma_ut: f64,
    /// Path over which the calibrated reading's residual offset is
    /// estimated online, m (0: not estimated). Default 10: the offset
    /// wanders over minutes (Gebre-Egziabher et al. 2001), the map's error
    /// over 0.3 m.
    pub bias_length: f64,
    /// The mount's known misalignment: roll, pitch and yaw of the sensor in
    /// `mag_link`, degrees (corrected on every reading).
    pub misalignment_deg: [f64; 3],
    /// The mount's unknown misalignment per axis, degrees: its δ²(|B|² −
    /// B_k²) is added to axis k's variance. Default 0.
    pub misalignment_std_deg: f64,
    /// Match only |B| (for an uncalibrated sensor, whose hard iron turns
    /// with the robot); the heading then comes from odometry alone.
    pub magnitude_only: bool,
    /// Odometry translation between field updates, m (readings come at
    /// 10 Hz; ones a few millimetres apart repeat the same map error).
    pub update_min_d: f64,
    /// Odometry rotation between field updates, rad.
    pub update_min_a: f64,
    /// The correction applied to every raw reading (sensor frame); unset:
    /// the survey's `[survey.calibration]`, or none.
    pub calibration: Option<Calibration>,
    /// Cells of the map whose RMS standard deviation is at most this are
    /// "surveyed": a global initialisation draws from them; unset: half
    /// the largest on the map.
    pub surveyed_std_ut: Option<f64>,
}

impl Default for MagneticParams {
    fn default() -> Self {
        MagneticParams {
            map: String::new(),
            sigma_ut: 3.0,
            error_length: 0.3,
            lost_nis: 1.0,
            lost_window: 10,
            max_inflation: 4.0,
            challenge_log_ratio: 5.0,
            challenge_window: 100,
            outlier_fraction: 0.0,
            outlier_sigma_ut: 10.0,
            bias_length: 10.0,
            misalignment_deg: [0.0; 3],
            misalignment_std_deg: 0.0,
            magnitude_only: false,
            update_min_d: 0.05,
            update_min_a: 0.1,
            calibration: None,
            surveyed_std_ut: None,
        }
    }
}

/// Where these settings sit in a scenario file.
const SECTION: &str = "localization.magnetic";

impl MagneticParams {
    /// Checks every value (the numbers against the bounds registry);
    /// returns the offending field and the problem.
    pub fn check(&self) -> Result<(), (String, String)> {
        if self.map.trim().is_empty() {
            return Err((
                "map".into(),
                "give a map: a `navtwin magmap --out` file or \"online\"".into(),
            ));
        }
        crate::base::bounds::check_section(SECTION, self).map_err(|v| {
            let field = v.field.strip_prefix(SECTION).unwrap_or(&v.field);
            (field.trim_start_matches('.').to_string(), v.message)
        })
    }

    /// Whether the map is the run's online map.
    pub fn online(&self) -> bool {
        self.map == "online"
    }
}
