//! The likelihood of one magnetometer reading at each particle: the
//! calibrated reading rotated into the map frame by the particle's heading
//! (plus the mount's yaw), against the map's predictive mean and variance at
//! the particle's sensor position (pose ⊕ mount), each axis Gaussian with
//! the map's variance plus the sensor model's σ². Or, for an uncalibrated
//! sensor, |B| alone, with the variance of the norm to first order.
//!
//! The map's error is smooth: readings a few centimetres apart see nearly
//! the same error, and a filter that counted each as independent would
//! charge a particle crossing a poorly mapped stretch for its ignorance at
//! every reading, until a chance fit somewhere well mapped wins. So each
//! particle carries its belief about the map's error under its sensor (per
//! axis, in units of the map's σ there): a Gauss–Markov process along the
//! sensor's path with correlation length `error_length`, predicted at each
//! reading and updated by it, as a Kalman filter of one state per axis
//! (Rao–Blackwellised in the particle filter). With no correlation length
//! every reading is independent.

use nalgebra::{Vector2, Vector3};

use crate::base::pose::Pose2;
use crate::robot::Mount;
use crate::services::localize::magnetic::field_grid::{FieldAt, FieldLookup};

/// A particle's belief about the map's error under its sensor, per axis,
/// in units of the map's σ there: mean and variance (a fresh particle
/// knows nothing: 0 and 1).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Residual {
    mean: [f64; 3],
    var: [f64; 3],
}

const FRESH: Residual = Residual {
    mean: [0.0; 3],
    var: [1.0; 3],
};

/// The sensor model, each particle's map-error belief, and reusable buffers.
#[derive(Debug, Clone)]
pub struct FieldLikelihood {
    mount: Mount,
    sigma2: f64,
    inflation: f64,
    magnitude_only: bool,
    error_length: f64,
    travelled: f64,
    residuals: Vec<Residual>,
    nis: Vec<f64>,
    points: Vec<Vector2<f64>>,
    headings: Vec<(f64, f64)>,
    looked: Vec<FieldAt>,
}

impl FieldLikelihood {
    /// The model of a magnetometer at `mount` with the extra per-axis
    /// standard deviation `sigma_ut`, matching all three axes or |B| alone.
    pub fn new(mount: Mount, sigma_ut: f64, magnitude_only: bool) -> FieldLikelihood {
        FieldLikelihood {
            mount,
            sigma2: sigma_ut * sigma_ut,
            inflation: 1.0,
            magnitude_only,
            error_length: 0.0,
            travelled: 0.0,
            residuals: Vec::new(),
            nis: Vec::new(),
            points: Vec::new(),
            headings: Vec::new(),
            looked: Vec::new(),
        }
    }

    /// The same model with the map's error correlated over `length` m of the
    /// sensor's path (0: every reading independent).
    pub fn with_error_length(mut self, length: f64) -> FieldLikelihood {
        self.error_length = length;
        self
    }

    /// The same model with no particle's belief yet: for a fresh cloud
    /// beside the one this model weighs.
    pub fn fresh(&self) -> FieldLikelihood {
        FieldLikelihood {
            residuals: Vec::new(),
            travelled: 0.0,
            ..self.clone()
        }
    }

    /// Scales the sensor model's variance σ² by `factor` (≥ 1; the lost
    /// test's covariance matching).
    pub fn set_inflation(&mut self, factor: f64) {
        self.inflation = factor.max(1.0);
    }

    /// Where the sensor sits on the robot: forward and left of its centre, m.
    pub fn mount(&self) -> (f64, f64) {
        (self.mount.x, self.mount.y)
    }

    /// The sensor has moved `distance` m along its path since the last
    /// reading weighed (odometry).
    pub fn moved(&mut self, distance: f64) {
        self.travelled += distance;
    }

    /// After a resampling: particle `k` is a copy of particle `parents[k]`
    /// (any index past the old set: a fresh particle).
    pub fn follow(&mut self, parents: &[u32]) {
        let old = std::mem::take(&mut self.residuals);
        self.residuals.extend(
            parents
                .iter()
                .map(|&p| old.get(p as usize).copied().unwrap_or(FRESH)),
        );
    }

    /// Forgets every particle's map-error belief (a new particle set).
    pub fn reset(&mut self) {
        self.residuals.clear();
    }

    /// `ln p(reading | particle)` of each pose into `out`, up to a constant
    /// shared by all. `reading` is the calibrated sensor-frame field, µT;
    /// the robot was at each pose composed with `shift` when it was taken
    /// (the odometry between the reading and the poses' instant; identity
    /// when they coincide).
    pub fn log_likelihood(
        &mut self,
        map: &dyn FieldLookup,
        poses: &[Pose2],
        shift: &Pose2,
        reading: Vector3<f64>,
        out: &mut Vec<f64>,
    ) {
        self.points.clear();
        self.headings.clear();
        let identity = *shift == Pose2::default();
        for p in poses {
            let at = if identity { *p } else { p.compose(shift) };
            let (x, y) = at.transform_point(self.mount.x, self.mount.y);
            self.points.push(Vector2::new(x, y));
            self.headings.push((at.yaw + self.mount.yaw).sin_cos());
        }
        map.lookup(&self.points, &mut self.looked);
        out.clear();
        self.nis.clear();
        let sigma2 = self.sigma2 * self.inflation;
        if self.magnitude_only {
            let norm = reading.norm();
            out.extend(self.looked.iter().map(|f| {
                let m = Vector3::from(f.mean);
                let n2 = m.norm_squared().max(1e-12);
                let var = (0..3).map(|c| m[c] * m[c] * f.var[c]).sum::<f64>() / n2 + sigma2;
                let d = norm - n2.sqrt();
                self.nis.push(d * d / var);
                -0.5 * (d * d / var + var.ln())
            }));
            return;
        }
        if self.residuals.len() != poses.len() {
            self.residuals.clear();
            self.residuals.resize(poses.len(), FRESH);
        }
        // How much of the error belief carries over to where the sensor is now.
        let rho = if self.error_length > 0.0 {
            (-self.travelled / self.error_length).exp()
        } else {
            0.0
        };
        self.travelled = 0.0;
        for ((f, &(s, c)), r) in self
            .looked
            .iter()
            .zip(&self.headings)
            .zip(&mut self.residuals)
        {
            let b = [
                c * reading.x - s * reading.y,
                s * reading.x + c * reading.y,
                reading.z,
            ];
            let mut ll = 0.0;
            let mut nis = 0.0;
            for (k, &bk) in b.iter().enumerate() {
                let sd = f.var[k].sqrt();
                let mean = rho * r.mean[k];
                let var = rho * rho * r.var[k] + 1.0 - rho * rho;
                let innovation_var = f.var[k] * var + sigma2;
                let d = bk - f.mean[k] - sd * mean;
                ll -= 0.5 * (d * d / innovation_var + innovation_var.ln());
                nis += d * d / innovation_var;
                let gain = sd * var / innovation_var;
                r.mean[k] = mean + gain * d;
                r.var[k] = var * (1.0 - gain * sd);
            }
            out.push(ll);
            self.nis.push(nis / 3.0);
        }
    }

    /// Each particle's normalised innovation squared at the last reading,
    /// per axis matched (about 1 where the particle's model is right).
    pub fn nis(&self) -> &[f64] {
        &self.nis
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field that is a constant plus a gradient in x, known exactly.
    struct Ramp;

    impl FieldLookup for Ramp {
        fn lookup(&self, points: &[Vector2<f64>], out: &mut Vec<FieldAt>) {
            out.clear();
            out.extend(points.iter().map(|p| FieldAt {
                mean: [20.0, 0.0, -40.0 + 10.0 * p.x],
                var: [0.0; 3],
            }));
        }
    }

    fn model(magnitude_only: bool) -> FieldLikelihood {
        let mount = Mount {
            x: -0.18,
            y: 0.0,
            z: 0.2,
            yaw: 0.0,
        };
        FieldLikelihood::new(mount, 1.0, magnitude_only)
    }

    #[test]
    fn the_true_pose_is_likeliest_and_the_gaussian_is_exact() {
        // Robot at x = 1.18 heading +x: sensor at x = 1.0, Bz = −30; the
        // sensor frame equals the map frame.
        let reading = Vector3::new(20.0, 0.0, -30.0);
        let poses = [
            Pose2::new(1.18, 0.0, 0.0),
            Pose2::new(1.28, 0.0, 0.0),
            Pose2::new(1.18, 0.0, std::f64::consts::FRAC_PI_2),
        ];
        let mut out = Vec::new();
        model(false).log_likelihood(&Ramp, &poses, &Pose2::default(), reading, &mut out);
        assert!(out[0] > out[1] && out[0] > out[2], "{out:?}");
        // 0.1 m further the sensor is 1 µT off in z: ln ratio −½.
        assert!((out[0] - out[1] - 0.5).abs() < 1e-9, "{out:?}");
        // Turned a quarter: the reading's 20 µT lands on map y and its
        // sensor moves to x = 1.18, y = −0.18 (Bz −28.2): misfits 20, 20, 1.8.
        let want = -0.5 * (20.0f64.powi(2) + 20.0f64.powi(2) + 1.8f64.powi(2));
        assert!((out[2] - out[0] - want).abs() < 1e-9, "{out:?}");
    }

    #[test]
    fn magnitude_only_ignores_the_heading() {
        let reading = Vector3::new(20.0, 0.0, -30.0);
        let poses = [
            Pose2::new(1.18, 0.0, 0.0),
            Pose2::new(1.0, 0.18, std::f64::consts::FRAC_PI_2),
        ];
        let mut out = Vec::new();
        model(true).log_likelihood(&Ramp, &poses, &Pose2::default(), reading, &mut out);
        // Both put the sensor at (1, 0): the same |B|.
        assert!((out[0] - out[1]).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn a_shift_moves_every_particle_before_the_lookup() {
        let reading = Vector3::new(20.0, 0.0, -30.0);
        let mut out = Vec::new();
        let mut m = model(false);
        let shift = Pose2::new(0.1, 0.0, 0.0);
        m.log_likelihood(
            &Ramp,
            &[Pose2::new(1.08, 0.0, 0.0)],
            &shift,
            reading,
            &mut out,
        );
        let shifted = out[0];
        m.log_likelihood(
            &Ramp,
            &[Pose2::new(1.18, 0.0, 0.0)],
            &Pose2::default(),
            reading,
            &mut out,
        );
        assert!((shifted - out[0]).abs() < 1e-12);
    }

    /// Nothing mapped: the prior's mean and a 10 µT σ on every axis.
    struct Unmapped;

    impl FieldLookup for Unmapped {
        fn lookup(&self, points: &[Vector2<f64>], out: &mut Vec<FieldAt>) {
            out.clear();
            out.extend(points.iter().map(|_| FieldAt {
                mean: [20.0, 0.0, -40.0],
                var: [100.0; 3],
            }));
        }
    }

    /// Each reading's log-likelihood at one pose, `readings` times, the
    /// sensor 5 cm further each time; the field there is off the map's
    /// mean by 8 µT in x.
    fn along_a_path(m: &mut FieldLikelihood, map: &dyn FieldLookup, readings: usize) -> Vec<f64> {
        let reading = Vector3::new(28.0, 0.0, -40.0);
        let mut out = Vec::new();
        (0..readings)
            .map(|_| {
                m.log_likelihood(
                    map,
                    &[Pose2::default()],
                    &Pose2::default(),
                    reading,
                    &mut out,
                );
                m.moved(0.05);
                out[0]
            })
            .collect()
    }

    #[test]
    fn a_poorly_mapped_stretch_costs_once_not_at_every_reading() {
        let independent = along_a_path(&mut model(false), &Unmapped, 5);
        let mut m = model(false).with_error_length(0.3);
        let correlated = along_a_path(&mut m, &Unmapped, 5);
        // By hand, x axis (y and z fit the mean): v = 100, σ² = 1.
        let first = -0.5 * (64.0 / 101.0 + 101f64.ln()) - 101f64.ln();
        assert!((independent[0] - first).abs() < 1e-9, "{independent:?}");
        assert!(independent.iter().all(|l| (l - first).abs() < 1e-9));
        // The first reading costs what it costs independently; the second
        // is predicted by what the first taught: belief 0.792 ± 0.0995 σ,
        // carried 5 cm of a 0.3 m correlation (ρ = e^(−1/6)).
        assert!((correlated[0] - first).abs() < 1e-9);
        let rho = (-0.05f64 / 0.3).exp();
        let (mean, var) = (
            rho * 0.8 * 100.0 / 101.0,
            rho * rho / 101.0 + 1.0 - rho * rho,
        );
        let s = 100.0 * var + 1.0;
        let d = 8.0 - 10.0 * mean;
        // y and z: nothing to learn, the same predicted variance.
        let want = -0.5 * (d * d / s + s.ln()) - s.ln();
        assert!(
            (correlated[1] - want).abs() < 1e-9,
            "{} vs {want}",
            correlated[1]
        );
        assert!(correlated[4] > first + 1.0, "{correlated:?}");
    }

    #[test]
    fn a_well_mapped_field_leaves_no_residual_to_learn() {
        let reading = Vector3::new(21.0, 0.5, -30.0);
        let poses = [Pose2::new(1.18, 0.0, 0.0), Pose2::new(1.5, 0.2, 0.3)];
        let (mut a, mut b) = (model(false), model(false).with_error_length(0.3));
        let (mut la, mut lb) = (Vec::new(), Vec::new());
        for _ in 0..4 {
            a.log_likelihood(&Ramp, &poses, &Pose2::default(), reading, &mut la);
            b.log_likelihood(&Ramp, &poses, &Pose2::default(), reading, &mut lb);
            b.moved(0.05);
            assert_eq!(la, lb);
        }
    }

    #[test]
    fn a_resampled_particle_inherits_its_parents_belief() {
        let mut m = model(false).with_error_length(0.3);
        let reading = Vector3::new(28.0, 0.0, -40.0);
        let poses = [Pose2::default(), Pose2::new(0.0, 0.0, 0.5)];
        let mut out = Vec::new();
        m.log_likelihood(&Unmapped, &poses, &Pose2::default(), reading, &mut out);
        // Three particles now: two copies of the second, one fresh.
        m.follow(&[1, 1, u32::MAX]);
        let three = [poses[1], poses[1], poses[0]];
        m.log_likelihood(&Unmapped, &three, &Pose2::default(), reading, &mut out);
        assert_eq!(out[0], out[1]);
        let mut fresh = model(false).with_error_length(0.3);
        let mut alone = Vec::new();
        fresh.log_likelihood(
            &Unmapped,
            &[poses[0]],
            &Pose2::default(),
            reading,
            &mut alone,
        );
        assert_eq!(out[2], alone[0]);
        m.reset();
        m.log_likelihood(&Unmapped, &three[2..], &Pose2::default(), reading, &mut out);
        assert_eq!(out[0], alone[0]);
    }
}
