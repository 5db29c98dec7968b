//! The RM3100 magnetometer (facts §7): the field at the sensor's 3-D position,
//! rotated into the sensor frame by the robot's true attitude (planar: yaw),
//! scaled per axis, offset by the robot's own hard iron and by its wheel
//! motors' field (which grows with their current, here their speed), with
//! 15 nT noise and the 13.3 nT resolution of cycle count 200. Published in
//! tesla.

use nalgebra::Vector3 as V3;

use crate::base::noise::NoiseStream;
use crate::base::pose::Pose2;
use crate::msg::{Header, MagneticField as MagneticFieldMsg, Time, Vector3};
use crate::robot::Mount;
use crate::sim::config::MagnetometerConfig;
use crate::sim::field::MagneticField;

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

    /// The motors' field at the sensor (sensor frame, tesla) with the
    /// wheels at `load` (left, right) of full speed, signed: a motor's
    /// current, and its field, reverse with its direction.
    pub fn motor_field(&self, load: [f64; 2]) -> V3<f64> {
        let m = self.config.motor_field;
        V3::new(
            m[0] * (load[0] + load[1]),
            m[1] * (load[0] - load[1]),
            m[2] * (load[0] + load[1]),
        )
    }

    /// One reading at `now_ns`, the wheels at `load` (left, right, signed)
    /// of full speed.
    pub fn sample(
        &mut self,
        now_ns: u64,
        pose: &Pose2,
        field: &MagneticField,
        load: [f64; 2],
    ) -> MagneticFieldMsg {
        let ideal = self.ideal_reading(pose, field) + self.motor_field(load);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_motors_add_with_their_signed_speed_and_mirror_across_the_axis() {
        let config = MagnetometerConfig {
            noise: 0.0,
            resolution: 0.0,
            hard_iron: [0.0; 3],
            motor_field: [0.4e-6, 0.3e-6, 1.0e-6],
            ..MagnetometerConfig::default()
        };
        let mount = Mount {
            x: -0.18,
            y: 0.0,
            z: 0.2,
            yaw: 0.0,
        };
        let mut m = Magnetometer::new(&config, mount, NoiseStream::new(1, "t"));
        // Straight ahead at half speed: x and z add, y cancels.
        let b = m.motor_field([0.5, 0.5]);
        assert!((b - V3::new(0.4e-6, 0.0, 1.0e-6)).norm() < 1e-15, "{b:?}");
        // Turning in place: x and z cancel, y adds.
        let b = m.motor_field([-0.5, 0.5]);
        assert!((b - V3::new(0.0, -0.3e-6, 0.0)).norm() < 1e-15, "{b:?}");
        // A reading at rest carries none of it; moving, all of it.
        let field = MagneticField::earth_only(V3::new(0.0, 20e-6, -45e-6));
        let pose = Pose2::default();
        let f = |msg: MagneticFieldMsg| {
            let v = msg.magnetic_field;
            V3::new(v.x, v.y, v.z)
        };
        let still = f(m.sample(0, &pose, &field, [0.0, 0.0]));
        let moving = f(m.sample(1, &pose, &field, [0.5, 0.5]));
        assert!((moving - still - V3::new(0.4e-6, 0.0, 1.0e-6)).norm() < 1e-15);
    }
}
