//! The likelihood of one magnetometer reading at each particle: the
//! calibrated reading rotated into the map frame by the particle's heading
//! (plus the mount's yaw), against the map's predictive mean and variance at
//! the particle's sensor position (pose ⊕ mount), each axis Gaussian with
//! the map's variance plus the sensor model's σ². Or, for an uncalibrated
//! sensor, |B| alone, with the variance of the norm to first order.

use nalgebra::{Vector2, Vector3};

use super::field_grid::{FieldAt, FieldLookup};
use crate::pose::Pose2;
use crate::robot::Mount;

/// The sensor model and its reusable buffers.
#[derive(Debug, Clone)]
pub struct FieldLikelihood {
    mount: Mount,
    sigma2: f64,
    magnitude_only: bool,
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
            magnitude_only,
            points: Vec::new(),
            headings: Vec::new(),
            looked: Vec::new(),
        }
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
        if self.magnitude_only {
            let norm = reading.norm();
            out.extend(self.looked.iter().map(|f| {
                let m = Vector3::from(f.mean);
                let n2 = m.norm_squared().max(1e-12);
                let var = (0..3).map(|c| m[c] * m[c] * f.var[c]).sum::<f64>() / n2 + self.sigma2;
                let d = norm - n2.sqrt();
                -0.5 * (d * d / var + var.ln())
            }));
            return;
        }
        for (f, &(s, c)) in self.looked.iter().zip(&self.headings) {
            let b = [
                c * reading.x - s * reading.y,
                s * reading.x + c * reading.y,
                reading.z,
            ];
            let mut ll = 0.0;
            for ((&bk, &mean), &var) in b.iter().zip(&f.mean).zip(&f.var) {
                let var = var + self.sigma2;
                let d = bk - mean;
                ll -= 0.5 * (d * d / var + var.ln());
            }
            out.push(ll);
        }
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
}
