//! The pose estimate every localizer publishes, and the growth of its
//! covariance with odometry motion.

use crate::base::pose::Pose2;
use crate::msg::{Pose, PoseWithCovariance, Time};
use crate::services::localize::motion::DiffMotionModel;

/// A pose in `map` with its covariance (`geometry_msgs/PoseWithCovarianceStamped`
/// reduced to the plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEstimate {
    /// The instant the pose is for.
    pub stamp: Time,
    /// `base_footprint` in `map`.
    pub pose: Pose2,
    /// Row-major covariance of (x, y, yaw), m² and rad².
    pub covariance: [[f64; 3]; 3],
    /// Stamp of the last filter update behind it (`None` for odometry alone
    /// or before the first update).
    pub last_update: Option<Time>,
}

impl PoseEstimate {
    /// The ROS message: the 6×6 covariance of (x, y, z, roll, pitch, yaw)
    /// with the planar block filled in.
    pub fn to_msg(&self) -> PoseWithCovariance {
        let mut covariance = [0.0; 36];
        let map = [0, 1, 5];
        for (i, &a) in map.iter().enumerate() {
            for (j, &b) in map.iter().enumerate() {
                covariance[a * 6 + b] = self.covariance[i][j];
            }
        }
        PoseWithCovariance {
            pose: Pose::planar(&self.pose),
            covariance,
        }
    }

    /// Standard deviation of the position along its worst axis, m.
    pub fn position_sigma(&self) -> f64 {
        position_sigma(&self.covariance)
    }
}

/// Standard deviation of the position along its worst axis of a covariance
/// of (x, y, yaw), m: the square root of the larger eigenvalue of its x–y block.
pub fn position_sigma(c: &[[f64; 3]; 3]) -> f64 {
    let (a, b, d) = (c[0][0], c[0][1], c[1][1]);
    let mean = (a + d) / 2.0;
    let r = (((a - d) / 2.0).powi(2) + b * b).sqrt();
    (mean + r).max(0.0).sqrt()
}

/// A diagonal covariance from variances of (x, y, yaw).
pub fn diagonal(var: [f64; 3]) -> [[f64; 3]; 3] {
    [[var[0], 0.0, 0.0], [0.0, var[1], 0.0], [0.0, 0.0, var[2]]]
}

/// Adds the noise of the odometry step `from → to` to `cov`, the robot
/// heading `heading` in `map` (the along/across variances rotated into it).
pub fn propagate(
    cov: &mut [[f64; 3]; 3],
    model: &DiffMotionModel,
    from: &Pose2,
    to: &Pose2,
    heading: f64,
) {
    let v = model.variances(&model.step(from, to));
    let (s, c) = heading.sin_cos();
    cov[0][0] += c * c * v[0] + s * s * v[1];
    cov[1][1] += s * s * v[0] + c * c * v[1];
    let xy = s * c * (v[0] - v[1]);
    cov[0][1] += xy;
    cov[1][0] += xy;
    cov[2][2] += v[2];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_covariance_puts_yaw_last() {
        let e = PoseEstimate {
            stamp: Time::default(),
            pose: Pose2::default(),
            covariance: [[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]],
            last_update: None,
        };
        let m = e.to_msg();
        assert_eq!(m.covariance[0], 1.0);
        assert_eq!(m.covariance[5], 3.0);
        assert_eq!(m.covariance[35], 6.0);
        assert_eq!(m.covariance[6 + 1], 4.0);
        assert!((e.position_sigma().powi(2) - (2.5 + (2.25f64 + 4.0).sqrt())).abs() < 1e-12);
    }
}
