//! From a magnetometer message to a survey reading: calibrate, place the
//! sensor at pose ⊕ mount, and rotate the reading into the map frame by the
//! (estimated) heading, so every heading counts. The general form of the
//! thesis's equations 3–6, which placed the sensor and read the field at
//! heading 0 only; `thesis_mode` keeps bx, by only there.

use nalgebra::{Vector2, Vector3};

use crate::base::pose::{Pose2, wrap_angle};
use crate::msg::MagneticField;
use crate::robot::Mount;
use crate::robot::calibration::Calibration;
use crate::services::magmap::readings::{SurveyReading, sensor_position};
use crate::services::survey::spec::SurveySpec;

/// The sensor-frame reading `b` (µT) of a sensor yawed `yaw` (robot heading
/// plus mount yaw) in the map, rotated into the map frame; z unchanged.
pub fn to_map_frame(b: Vector3<f64>, yaw: f64) -> Vector3<f64> {
    let (s, c) = yaw.sin_cos();
    Vector3::new(c * b.x - s * b.y, s * b.x + c * b.y, b.z)
}

/// How readings are turned into survey rows: the mount, the calibration and
/// thesis mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadingFrame {
    mount: Mount,
    calibration: Calibration,
    thesis_tolerance: Option<f64>,
}

impl ReadingFrame {
    /// The frame of a robot whose magnetometer sits at `mount`, with the
    /// survey's calibration and thesis mode (none: identity, every heading).
    pub fn new(mount: Mount, survey: Option<&SurveySpec>) -> ReadingFrame {
        ReadingFrame {
            mount,
            calibration: survey.map(|s| s.calibration).unwrap_or_default(),
            thesis_tolerance: survey
                .filter(|s| s.thesis_mode)
                .map(|s| s.heading_tolerance),
        }
    }

    /// Where the sensor is (x, y) when the robot is at `pose`.
    pub fn sensor(&self, pose: &Pose2) -> Vector2<f64> {
        sensor_position(pose, Vector2::new(self.mount.x, self.mount.y))
    }

    /// The survey row of message `m` taken at the estimated pose `estimate`
    /// (no ground truth).
    pub fn reading(&self, estimate: &Pose2, m: &MagneticField) -> SurveyReading {
        let f = &m.magnetic_field;
        let raw = Vector3::new(f.x, f.y, f.z) * 1e6;
        let b = to_map_frame(self.calibration.apply(raw), estimate.yaw + self.mount.yaw);
        let keep_xy = self
            .thesis_tolerance
            .is_none_or(|t| wrap_angle(estimate.yaw).abs() <= t);
        SurveyReading {
            time: m.header.stamp.seconds(),
            pose: *estimate,
            sensor: self.sensor(estimate),
            bx: keep_xy.then_some(b.x),
            by: keep_xy.then_some(b.y),
            bz: b.z,
            truth: None,
            odom: None,
        }
    }
}
