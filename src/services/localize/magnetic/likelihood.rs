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
//!
//! A real magnetometer adds what the map's error does not explain (the
//! issue's lab recording): readings far off now and then (the robot's own
//! electronics, a map's heavy-tailed error), a slowly wandering offset left
//! by calibration, and a mount a degree or so off. So each axis may be a
//! Gaussian with an outlier component, `(1−ε)·N(d; 0, S) + ε·N(d; 0, S +
//! σₒ²)` (the mixture of Hampel-type robust filtering; a burst then costs
//! at most ln ε, and teaches the map-error belief in proportion to its
//! inlier responsibility); the reading is first corrected by an offset
//! estimated online, the weighted mean innovation of the cloud in the sensor
//! frame averaged over `bias_length` of path, no larger than σ; and by the
//! mount's known misalignment, with its unknown part δ adding δ²(|B|² − B_k²)
//! to axis k's variance (a small rotation ω turns B by ω × B).

use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};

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

/// The outlier component of each axis: its weight ε and its variance
/// beyond the inlier's, µT².
#[derive(Debug, Clone, Copy, PartialEq)]
struct Outliers {
    fraction: f64,
    var: f64,
}

/// `ln p(d)` of an innovation whose square is `d2` with inlier variance
/// `s`, and the inlier's responsibility for it (1 without outliers).
fn axis_likelihood(d2: f64, s: f64, outliers: Option<Outliers>) -> (f64, f64) {
    let inlier = -0.5 * (d2 / s + s.ln());
    let Some(o) = outliers else {
        return (inlier, 1.0);
    };
    let wide = s + o.var;
    let a = (1.0 - o.fraction).ln() + inlier;
    let b = o.fraction.ln() - 0.5 * (d2 / wide + wide.ln());
    let top = a.max(b);
    let ll = top + ((a - top).exp() + (b - top).exp()).ln();
    (ll, (a - ll).exp())
}

/// The sensor model, each particle's map-error belief, and reusable buffers.
#[derive(Debug, Clone)]
pub struct FieldLikelihood {
    mount: Mount,
    sigma2: f64,
    inflation: f64,
    magnitude_only: bool,
    error_length: f64,
    travelled: f64,
    /// The path the last reading's weighing carried the beliefs over, m.
    last_travel: f64,
    outliers: Option<Outliers>,
    /// The mount's known misalignment: `mag_link` from the sensor frame.
    unmount: Matrix3<f64>,
    /// The variance of its unknown part, rad².
    misalignment_var: f64,
    /// The estimated residual offset of the calibrated reading, sensor
    /// frame, µT, and the path it is averaged over, m (0: not estimated).
    bias: Vector3<f64>,
    bias_length: f64,
    /// Each particle's inlier-weighted innovation at the last reading,
    /// sensor frame, µT.
    innovations: Vec<[f64; 3]>,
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
            last_travel: 0.0,
            outliers: None,
            unmount: Matrix3::identity(),
            misalignment_var: 0.0,
            bias: Vector3::zeros(),
            bias_length: 0.0,
            innovations: Vec::new(),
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

    /// The same model with each axis's outlier component: weight
    /// `fraction` (0: none) and standard deviation `sigma_ut` beyond the
    /// inlier's.
    pub fn with_outliers(mut self, fraction: f64, sigma_ut: f64) -> FieldLikelihood {
        self.outliers = (fraction > 0.0).then_some(Outliers {
            fraction,
            var: sigma_ut * sigma_ut,
        });
        self
    }

    /// The same model with the mount misaligned by `rpy_deg` (roll, pitch,
    /// yaw of the sensor in `mag_link`, degrees; corrected) and an unknown
    /// misalignment of `std_deg` per axis (its variance added).
    pub fn with_misalignment(mut self, rpy_deg: [f64; 3], std_deg: f64) -> FieldLikelihood {
        let [r, p, y] = rpy_deg.map(f64::to_radians);
        self.unmount = *Rotation3::from_euler_angles(r, p, y).matrix();
        self.misalignment_var = std_deg.to_radians().powi(2);
        self
    }

    /// The same model estimating the reading's residual offset online,
    /// averaged over `length` m of the sensor's path (0: not estimated).
    pub fn with_bias_length(mut self, length: f64) -> FieldLikelihood {
        self.bias_length = length;
        self
    }

    /// The same model with no particle's belief yet: for a fresh cloud
    /// beside the one this model weighs (the offset estimate is the
    /// sensor's, and kept).
    pub fn fresh(&self) -> FieldLikelihood {
        FieldLikelihood {
            residuals: Vec::new(),
            innovations: Vec::new(),
            travelled: 0.0,
            ..self.clone()
        }
    }

    /// The estimated residual offset of the calibrated reading, sensor
    /// frame, µT (none when not estimated).
    pub fn bias(&self) -> Option<Vector3<f64>> {
        (self.bias_length > 0.0).then_some(self.bias)
    }

    /// Moves the offset estimate towards the cloud's mean innovation at the
    /// last reading, under the particles' `weights` (after it), by the path
    /// travelled over `bias_length`; each axis held within σ. No effect
    /// when not estimated or the weights are another set's.
    pub fn learn_bias(&mut self, weights: &[f64]) {
        if self.bias_length <= 0.0 || weights.len() != self.innovations.len() {
            return;
        }
        let mut mean = Vector3::zeros();
        for (w, d) in weights.iter().zip(&self.innovations) {
            mean += *w * Vector3::from(*d);
        }
        let rate = (self.last_travel / self.bias_length).min(1.0);
        let cap = self.sigma2.sqrt();
        self.bias =
            (self.bias + rate * self.unmount.transpose() * mean).map(|b| b.clamp(-cap, cap));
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
        self.innovations.clear();
        let reading = self.unmount * (reading - self.bias);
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
        let outliers = self.outliers;
        if self.magnitude_only {
            // A rotation leaves |B| alone: no misalignment term.
            let norm = reading.norm();
            out.extend(self.looked.iter().map(|f| {
                let m = Vector3::from(f.mean);
                let n2 = m.norm_squared().max(1e-12);
                let var = (0..3).map(|c| m[c] * m[c] * f.var[c]).sum::<f64>() / n2 + sigma2;
                let d = norm - n2.sqrt();
                self.nis.push(d * d / var);
                axis_likelihood(d * d, var, outliers).0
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
        self.last_travel = self.travelled;
        self.travelled = 0.0;
        let learn = self.bias_length > 0.0;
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
            let m2 = f.mean.iter().map(|m| m * m).sum::<f64>();
            let mut ll = 0.0;
            let mut nis = 0.0;
            let mut innovation = [0.0; 3];
            for (k, &bk) in b.iter().enumerate() {
                let sd = f.var[k].sqrt();
                let mean = rho * r.mean[k];
                let var = rho * rho * r.var[k] + 1.0 - rho * rho;
                let turned = self.misalignment_var * (m2 - f.mean[k] * f.mean[k]);
                let innovation_var = f.var[k] * var + sigma2 + turned;
                let d = bk - f.mean[k] - sd * mean;
                let (l, inlier) = axis_likelihood(d * d, innovation_var, outliers);
                ll += l;
                nis += d * d / innovation_var;
                let gain = inlier * sd * var / innovation_var;
                r.mean[k] = mean + gain * d;
                r.var[k] = var * (1.0 - gain * sd);
                innovation[k] = inlier * d;
            }
            if learn {
                // Back from the map frame to the sensor's.
                let [dx, dy, dz] = innovation;
                self.innovations
                    .push([c * dx + s * dy, -s * dx + c * dy, dz]);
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

    #[test]
    fn an_outlier_costs_at_most_its_share_and_teaches_the_belief_little() {
        // Well mapped (map variance 0), σ 1: the reading 20 µT off in x.
        let reading = Vector3::new(40.0, 0.0, -30.0);
        let pose = [Pose2::new(1.18, 0.0, 0.0)];
        let mut out = Vec::new();
        let mut plain = model(false);
        plain.log_likelihood(&Ramp, &pose, &Pose2::default(), reading, &mut out);
        assert!((out[0] + 200.0).abs() < 1e-9, "{out:?}");
        let mut robust = model(false).with_outliers(0.02, 10.0);
        robust.log_likelihood(&Ramp, &pose, &Pose2::default(), reading, &mut out);
        // By hand: ln(0.98·N(20; 1) + 0.02·N(20; 101)) on x (the 2π's
        // dropped), ln(0.98 + 0.02·N(0; 101)/N(0; 1)) on y and z.
        let mix = |d2: f64| {
            let inlier = 0.98 * (-0.5 * d2).exp();
            let outlier = 0.02 * (-0.5 * (d2 / 101.0 + 101f64.ln())).exp();
            (inlier + outlier).ln()
        };
        let want = mix(400.0) + 2.0 * mix(0.0);
        assert!((out[0] - want).abs() < 1e-9, "{} vs {want}", out[0]);
        assert!(out[0] > -10.0, "a burst is bounded: {}", out[0]);
    }

    #[test]
    fn an_outlier_barely_moves_the_map_error_belief() {
        let reading = Vector3::new(60.0, 0.0, -40.0);
        let run = |m: FieldLikelihood| {
            let mut m = m.with_error_length(0.3);
            let mut out = Vec::new();
            // One outlier 40 µT off, then a reading on the map's mean.
            m.log_likelihood(
                &Unmapped,
                &[Pose2::default()],
                &Pose2::default(),
                reading,
                &mut out,
            );
            m.moved(0.05);
            let on_mean = Vector3::new(20.0, 0.0, -40.0);
            m.log_likelihood(
                &Unmapped,
                &[Pose2::default()],
                &Pose2::default(),
                on_mean,
                &mut out,
            );
            out[0]
        };
        // The plain model learnt a 4 σ map error from the outlier and is
        // surprised by the mean; the robust one hardly learnt it.
        let plain = run(model(false));
        let robust = run(model(false).with_outliers(0.02, 10.0));
        assert!(robust > plain + 2.0, "{robust} vs {plain}");
    }

    #[test]
    fn a_known_misalignment_is_undone_and_an_unknown_one_adds_its_variance() {
        // The sensor pitched 2°: it reads the map's field turned by −2°.
        let truth = Vector3::new(20.0, 0.0, -30.0);
        let tilt = Rotation3::from_euler_angles(0.0, 2f64.to_radians(), 0.0);
        let reading = tilt.inverse() * truth;
        let pose = [Pose2::new(1.18, 0.0, 0.0)];
        let mut out = Vec::new();
        let mut aware = model(false).with_misalignment([0.0, 2.0, 0.0], 0.0);
        aware.log_likelihood(&Ramp, &pose, &Pose2::default(), reading, &mut out);
        assert!(out[0].abs() < 1e-9, "{out:?}");
        model(false).log_likelihood(&Ramp, &pose, &Pose2::default(), reading, &mut out);
        assert!(out[0] < -0.3, "unaware: {out:?}");
        // 1° unknown: axis k's variance 1 + δ²(|B|² − B_k²).
        let mut unsure = model(false).with_misalignment([0.0; 3], 1.0);
        unsure.log_likelihood(&Ramp, &pose, &Pose2::default(), truth, &mut out);
        let d2 = 1f64.to_radians().powi(2);
        let want: f64 = [900.0, 1300.0, 400.0]
            .iter()
            .map(|rest| -0.5 * (1.0 + d2 * rest).ln())
            .sum();
        assert!((out[0] - want).abs() < 1e-9, "{} vs {want}", out[0]);
    }

    #[test]
    fn a_constant_offset_is_learnt_within_its_bound() {
        // Readings 1.5 µT off in sensor x, then 9 µT off in y (beyond σ 3).
        let pose = [Pose2::new(1.18, 0.0, std::f64::consts::FRAC_PI_2)];
        // Heading +y: the sensor sits at (1.18, −0.18), where Bz = −28.2;
        // the map's 20 µT in x is −20 in the sensor's y.
        let truth = Vector3::new(0.0, -20.0, -40.0 + 11.8);
        let mut m = FieldLikelihood::new(
            Mount {
                x: -0.18,
                y: 0.0,
                z: 0.2,
                yaw: 0.0,
            },
            3.0,
            false,
        )
        .with_bias_length(2.0);
        assert_eq!(m.bias(), Some(Vector3::zeros()));
        let mut out = Vec::new();
        // 20 m of readings `offset` off: the estimate after them.
        let mut drive = |offset: Vector3<f64>| {
            for _ in 0..400 {
                m.moved(0.05);
                m.log_likelihood(&Ramp, &pose, &Pose2::default(), truth + offset, &mut out);
                m.learn_bias(&[1.0]);
            }
            m.bias().unwrap()
        };
        let b = drive(Vector3::new(1.5, 0.0, 0.0));
        assert!((b - Vector3::new(1.5, 0.0, 0.0)).norm() < 0.01, "{b}");
        let b = drive(Vector3::new(1.5, 9.0, 0.0));
        assert!((b - Vector3::new(1.5, 3.0, 0.0)).norm() < 0.01, "{b}");
        assert_eq!(model(false).bias(), None);
    }
}
