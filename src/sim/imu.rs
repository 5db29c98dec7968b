//! The OpenCR IMU (facts §4): a gyro with white noise, a residual bias that
//! random-walks, the firmware's 3-LSB dead-band and 16-bit resolution; an
//! accelerometer; and an orientation integrated from the gyro alone, so yaw
//! drifts with the bias as on the real board (the Madgwick filter there uses
//! no magnetometer, so nothing corrects yaw).

use crate::base::noise::NoiseStream;
use crate::msg::{Header, Imu, Quaternion, Time, Vector3};
use crate::sim::config::ImuConfig;

/// Standard gravity, m/s².
const GRAVITY: f64 = 9.80665;

/// Covariances the ROS 1 firmware publishes (facts §4.1).
const ORIENTATION_VARIANCE: f64 = 0.0025;
const ANGULAR_VELOCITY_VARIANCE: f64 = 0.02;
const LINEAR_ACCELERATION_VARIANCE: f64 = 0.04;

/// What the IMU senses at an instant, in the robot's frame.
#[derive(Debug, Clone, Copy)]
pub struct Motion {
    /// True yaw rate, rad/s.
    pub yaw_rate: f64,
    /// True acceleration of the IMU point, body frame (x forward, y left), m/s².
    pub acceleration: [f64; 2],
}

/// The IMU's state.
pub struct ImuSensor {
    config: ImuConfig,
    scale: f64,
    bias: f64,
    /// The last three raw readings of each gyro axis, LSB (x, y, z).
    history: [[f64; 3]; 3],
    yaw: f64,
    last_ns: Option<u64>,
    noise: NoiseStream,
}

fn diagonal(v: f64) -> [f64; 9] {
    [v, 0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, v]
}

impl ImuSensor {
    /// An IMU at rest with yaw 0, its residual bias drawn from `noise`, its
    /// gyro reading `1 + scale_error` times the true rate.
    pub fn new(config: &ImuConfig, scale_error: f64, mut noise: NoiseStream) -> ImuSensor {
        let bias = noise.gaussian(config.gyro_bias_sigma);
        ImuSensor {
            config: config.clone(),
            scale: 1.0 + scale_error,
            bias,
            history: [[0.0; 3]; 3],
            yaw: 0.0,
            last_ns: None,
            noise,
        }
    }

    /// The gyro's current bias, rad/s (for evaluation).
    pub fn bias(&self) -> f64 {
        self.bias
    }

    /// One sample at `now_ns`.
    pub fn sample(&mut self, now_ns: u64, motion: Motion) -> Imu {
        let c = &self.config;
        let dt = self.last_ns.map_or(0.0, |t| (now_ns - t) as f64 * 1e-9);
        self.last_ns = Some(now_ns);
        self.bias += self.noise.gaussian(c.gyro_bias_walk * dt.sqrt());
        let truth = [0.0, 0.0, motion.yaw_rate * self.scale + self.bias];
        let mut rate = [0.0; 3];
        for axis in 0..3 {
            // The firmware's path: 16-bit raw, a 3-sample moving average, then
            // the dead-band (facts §4.1).
            let raw =
                ((truth[axis] + self.noise.gaussian(c.gyro_noise)) / c.gyro_resolution).round();
            let h = &mut self.history[axis];
            *h = [h[1], h[2], raw];
            let mean = (h[0] + h[1] + h[2]) / 3.0 * c.gyro_resolution;
            rate[axis] = if mean.abs() <= c.gyro_dead_band {
                0.0
            } else {
                mean
            };
        }
        let [rate_x, rate_y, rate_z] = rate;
        self.yaw = crate::base::pose::wrap_angle(self.yaw + rate_z * dt);
        let accel = Vector3::new(
            motion.acceleration[0] + self.noise.gaussian(c.accel_noise),
            motion.acceleration[1] + self.noise.gaussian(c.accel_noise),
            GRAVITY + self.noise.gaussian(c.accel_noise),
        );
        Imu {
            header: Header::new(Time::from_nanos(now_ns), "imu_link"),
            orientation: Quaternion::from_yaw(self.yaw),
            orientation_covariance: diagonal(ORIENTATION_VARIANCE),
            angular_velocity: Vector3::new(rate_x, rate_y, rate_z),
            angular_velocity_covariance: diagonal(ANGULAR_VELOCITY_VARIANCE),
            linear_acceleration: accel,
            linear_acceleration_covariance: diagonal(LINEAR_ACCELERATION_VARIANCE),
        }
    }
}
