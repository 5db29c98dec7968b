//! The magnetometer as a particle filter's sensor: its latest reading
//! (calibrated, µT, sensor frame), the field map and the likelihood model.

use nalgebra::Vector3;

use crate::base::pose::Pose2;
use crate::msg::MagneticField;
use crate::robot::calibration::Calibration;
use crate::services::localize::magnetic::field_grid::FieldGrid;
use crate::services::localize::magnetic::likelihood::FieldLikelihood;

/// A reading older than this (s) is not fused with a scan: the sensor has
/// stopped or lags.
pub const MAX_READING_AGE: f64 = 0.5;

/// The field sensor of a filter.
#[derive(Debug, Clone)]
pub struct FieldSensor {
    map: Option<FieldGrid>,
    likelihood: FieldLikelihood,
    calibration: Calibration,
    latest: Option<(u64, Vector3<f64>)>,
    pending: bool,
}

impl FieldSensor {
    /// A sensor reading `map` (none yet: the online map before its first
    /// solve) with `likelihood`, each raw reading corrected by `calibration`.
    pub fn new(
        map: Option<FieldGrid>,
        likelihood: FieldLikelihood,
        calibration: Calibration,
    ) -> FieldSensor {
        FieldSensor {
            map,
            likelihood,
            calibration,
            latest: None,
            pending: false,
        }
    }

    /// Takes a `/magnetic_field` message (tesla): calibrated, kept as the
    /// latest reading and marked pending.
    pub fn take(&mut self, m: &MagneticField) {
        let f = &m.magnetic_field;
        let raw = Vector3::new(f.x, f.y, f.z) * 1e6;
        if raw.iter().all(|v| v.is_finite()) {
            self.latest = Some((
                crate::services::localize::scan::stamp_ns(m.header.stamp),
                self.calibration.apply(raw),
            ));
            self.pending = true;
        }
    }

    /// Whether a reading waits to be used, and its stamp.
    pub fn pending(&self) -> Option<u64> {
        self.pending.then(|| self.latest.map(|(t, _)| t)).flatten()
    }

    /// Marks the latest reading used (or dropped).
    pub fn consume(&mut self) {
        self.pending = false;
    }

    /// The stamp of the latest reading, ns.
    pub fn latest_stamp(&self) -> Option<u64> {
        self.latest.map(|(t, _)| t)
    }

    /// Replaces the map (a new solve of the online map).
    pub fn set_map(&mut self, map: FieldGrid) {
        self.map = Some(map);
    }

    /// The map in use.
    pub fn map(&self) -> Option<&FieldGrid> {
        self.map.as_ref()
    }

    /// Where the sensor sits on the robot: forward and left of its centre, m.
    pub fn mount(&self) -> (f64, f64) {
        self.likelihood.mount()
    }

    /// The sensor has moved `distance` m since the last reading weighed.
    pub fn moved(&mut self, distance: f64) {
        self.likelihood.moved(distance);
    }

    /// After a resampling: particle `k` copies particle `parents[k]`, with
    /// its belief about the map's error (see [`FieldLikelihood::follow`]).
    pub fn follow(&mut self, parents: &[u32]) {
        self.likelihood.follow(parents);
    }

    /// Each particle's normalised innovation squared per axis at the last
    /// reading weighed.
    pub fn nis(&self) -> &[f64] {
        self.likelihood.nis()
    }

    /// Forgets the particles' map-error beliefs (a new particle set).
    pub fn reset(&mut self) {
        self.likelihood.reset();
    }

    /// The latest reading's log-likelihood at each of `poses` into `out`,
    /// the robot having moved by `shift` from the poses' instant to the
    /// reading's; false (and `out` untouched) without a map or a reading.
    pub fn log_likelihood(&mut self, poses: &[Pose2], shift: &Pose2, out: &mut Vec<f64>) -> bool {
        let (Some(map), Some((_, reading))) = (self.map.as_ref(), self.latest) else {
            return false;
        };
        self.likelihood
            .log_likelihood(map, poses, shift, reading, out);
        true
    }

    /// As [`log_likelihood`](Self::log_likelihood), by `model` (a fresh
    /// cloud's own, with its own particles' beliefs) instead of this
    /// sensor's.
    pub fn log_likelihood_by(
        &self,
        model: &mut FieldLikelihood,
        poses: &[Pose2],
        shift: &Pose2,
        out: &mut Vec<f64>,
    ) -> bool {
        let (Some(map), Some((_, reading))) = (self.map.as_ref(), self.latest) else {
            return false;
        };
        model.log_likelihood(map, poses, shift, reading, out);
        true
    }

    /// This sensor's model with no particle's belief yet, for a fresh cloud.
    pub fn fresh_model(&self) -> FieldLikelihood {
        self.likelihood.fresh()
    }

    /// Takes `model` as its own (a fresh cloud replaced the held one).
    pub fn replace_model(&mut self, model: FieldLikelihood) {
        self.likelihood = model;
    }

    /// Moves the model's offset estimate by the last reading's innovations
    /// under the particles' `weights` (see [`FieldLikelihood::learn_bias`]).
    pub fn learn_bias(&mut self, weights: &[f64]) {
        self.likelihood.learn_bias(weights);
    }

    /// The estimated residual offset of the calibrated reading, sensor
    /// frame, µT (none when not estimated).
    pub fn bias(&self) -> Option<Vector3<f64>> {
        self.likelihood.bias()
    }

    /// Scales the model's variance σ² by `factor` (see
    /// [`FieldLikelihood::set_inflation`]).
    pub fn set_inflation(&mut self, factor: f64) {
        self.likelihood.set_inflation(factor);
    }
}
