//! The differential-drive odometry motion model (`sample_motion_model_odometry`,
//! Probabilistic Robotics table 5.6, as amcl's `diff` model and nav2_amcl's
//! `DifferentialMotionModel`): the odometry step between two poses split into
//! a rotation, a translation and a rotation, each perturbed by noise whose
//! variance grows with the motion.

use crate::base::noise::NoiseStream;
use crate::base::pose::{Pose2, angle_diff, wrap_angle};

/// One odometry step decomposed as rotate–translate–rotate, with the noise σ of each part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffStep {
    rot1: f64,
    trans: f64,
    rot2: f64,
    sigma_rot1: f64,
    sigma_trans: f64,
    sigma_rot2: f64,
}

/// The four noise coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffMotionModel {
    /// Rotation noise from rotation.
    pub alpha1: f64,
    /// Rotation noise from translation.
    pub alpha2: f64,
    /// Translation noise from translation.
    pub alpha3: f64,
    /// Translation noise from rotation.
    pub alpha4: f64,
}

impl DiffMotionModel {
    /// The step from odometry pose `from` to `to`.
    pub fn step(&self, from: &Pose2, to: &Pose2) -> DiffStep {
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let trans = dx.hypot(dy);
        // Turning in place: no meaningful heading of travel (amcl's 1 cm rule).
        let rot1 = if trans < 0.01 {
            0.0
        } else {
            angle_diff(dy.atan2(dx), from.yaw)
        };
        let rot2 = angle_diff(angle_diff(to.yaw, from.yaw), rot1);
        // Driving backwards is not a half-turn: take the smaller of the two readings.
        let fold = |a: f64| {
            angle_diff(a, 0.0)
                .abs()
                .min(angle_diff(a, std::f64::consts::PI).abs())
        };
        let (r1, r2) = (fold(rot1), fold(rot2));
        DiffStep {
            rot1,
            trans,
            rot2,
            sigma_rot1: (self.alpha1 * r1 * r1 + self.alpha2 * trans * trans).sqrt(),
            sigma_trans: (self.alpha3 * trans * trans + self.alpha4 * (r1 * r1 + r2 * r2)).sqrt(),
            sigma_rot2: (self.alpha1 * r2 * r2 + self.alpha2 * trans * trans).sqrt(),
        }
    }

    /// The variances (x, y, yaw) the step adds, in the robot's frame, for
    /// propagating a covariance without sampling.
    pub fn variances(&self, step: &DiffStep) -> [f64; 3] {
        let along = step.sigma_trans.powi(2);
        let across = (step.trans * step.sigma_rot1).powi(2);
        [
            along,
            across,
            step.sigma_rot1.powi(2) + step.sigma_rot2.powi(2),
        ]
    }
}

impl DiffStep {
    /// Moves `pose` by one noisy draw of this step.
    #[inline]
    pub fn sample(&self, pose: &mut Pose2, rng: &mut NoiseStream) {
        // Both parts are within (−π, π] and the noise is small: wrap once, at the end.
        let rot1 = self.rot1 - rng.gaussian(self.sigma_rot1);
        let trans = self.trans - rng.gaussian(self.sigma_trans);
        let rot2 = self.rot2 - rng.gaussian(self.sigma_rot2);
        let heading = pose.yaw + rot1;
        let (s, c) = heading.sin_cos();
        pose.x += trans * c;
        pose.y += trans * s;
        pose.yaw = wrap_near(heading + rot2);
    }

    /// The translation of the step, m.
    pub fn translation(&self) -> f64 {
        self.trans
    }
}

/// Wraps an angle into (−π, π], fast for angles within a turn or two of it.
#[inline]
fn wrap_near(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > PI && a <= PI + TAU {
        a - TAU
    } else if a <= -PI && a > -PI - TAU {
        a + TAU
    } else if a > PI || a <= -PI {
        wrap_angle(a)
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noiseless_step_reproduces_the_odometry() {
        let m = DiffMotionModel {
            alpha1: 0.0,
            alpha2: 0.0,
            alpha3: 0.0,
            alpha4: 0.0,
        };
        let from = Pose2::new(1.0, 2.0, 0.3);
        let to = Pose2::new(1.2, 2.1, 0.5);
        let step = m.step(&from, &to);
        // Applied to another pose, the same relative motion.
        let start = Pose2::new(-1.0, 0.5, 1.3);
        let mut p = start;
        step.sample(&mut p, &mut NoiseStream::new(1, "t"));
        let expected = start.compose(&from.inverse().compose(&to));
        assert!((p.x - expected.x).abs() < 1e-12 && (p.y - expected.y).abs() < 1e-12);
        assert!(angle_diff(p.yaw, expected.yaw).abs() < 1e-12);
    }

    #[test]
    fn wrap_near_agrees_with_wrap_angle() {
        for k in -200..=200 {
            let a = k as f64 * 0.1;
            assert!((wrap_near(a) - wrap_angle(a)).abs() < 1e-12, "{a}");
        }
    }

    #[test]
    fn backwards_driving_is_not_a_half_turn_of_noise() {
        let m = DiffMotionModel {
            alpha1: 0.1,
            alpha2: 0.0,
            alpha3: 0.0,
            alpha4: 0.0,
        };
        let step = m.step(&Pose2::new(0.0, 0.0, 0.0), &Pose2::new(-0.2, 0.0, 0.0));
        assert!(step.sigma_rot1 < 1e-9, "{step:?}");
    }
}
