//! The RM3100 magnetometer (facts §7): the field at the sensor's 3-D position,
//! rotated into the sensor frame by the robot's true attitude (planar: yaw),
//! scaled per axis, offset by the robot's own hard iron, with 15 nT noise and
//! the 13.3 nT resolution of cycle count 200. Published in tesla.

use nalgebra::Vector3 as V3;

use super::config::MagnetometerConfig;
use crate::field::MagneticField;
use crate::msg::{Header, MagneticField as MagneticFieldMsg, Time, Vector3};
use crate::noise::NoiseStream;
use crate::pose::Pose2;
use crate::robot::Mount;

/// The magnetometer's state.
pub struct Magnetometer {
    config: MagnetometerConfig,
    mount: Mount,
    noise: NoiseStream,
}

impl Magnetometer {
    /// A magnetometer on `mount`.
    pub fn new(config: &MagnetometerConfig, mount: Mount, noise: NoiseStream) -> Magnetometer {
        Magnetometer {
            config: config.clone(),
            mount,
            noise,
        }
    }

    /// Where the sensor is in the map when the robot is at `pose` (x, y, z).
    pub fn position(&self, pose: &Pose2) -> V3<f64> {
        let (x, y) = pose.transform_point(self.mount.x, self.mount.y);
        V3::new(x, y, self.mount.z)
    }

    /// The field the sensor would read without noise or offsets: the map-frame
    /// field rotated into the sensor frame.
    pub fn ideal_reading(&self, pose: &Pose2, field: &MagneticField) -> V3<f64> {
        let b = field.at(self.position(pose));
        let (s, c) = (pose.yaw + self.mount.yaw).sin_cos();
        V3::new(c * b.x + s * b.y, -s * b.x + c * b.y, b.z)
    }

    /// One reading at `now_ns`.
    pub fn sample(&mut self, now_ns: u64, pose: &Pose2, field: &MagneticField) -> MagneticFieldMsg {
        let ideal = self.ideal_reading(pose, field);
        let c = &self.config;
        let mut out = [0.0; 3];
        for (axis, value) in out.iter_mut().enumerate() {
            let raw = ideal[axis] * c.gain[axis] + c.hard_iron[axis] + self.noise.gaussian(c.noise);
            *value = if c.resolution > 0.0 {
                (raw / c.resolution).round() * c.resolution
            } else {
                raw
            };
        }
        let var = c.noise * c.noise + c.resolution * c.resolution / 12.0;
        MagneticFieldMsg {
            header: Header::new(Time::from_nanos(now_ns), "mag_link"),
            magnetic_field: Vector3::new(out[0], out[1], out[2]),
            magnetic_field_covariance: [var, 0.0, 0.0, 0.0, var, 0.0, 0.0, 0.0, var],
        }
    }
}
