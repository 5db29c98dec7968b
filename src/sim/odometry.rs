//! Odometry as the TurtleBot3 firmware computes it (facts §2.5): distance from
//! the encoder ticks, heading change from the IMU yaw, midpoint integration,
//! `nav_msgs/Odometry` in `odom` with all covariances zero, as the real node.
//! Also the wheels' `sensor_msgs/JointState` from the same ticks. A worn
//! robot's firmware assumes wheel radii and a wheel separation its wheels no
//! longer have ([`OdometryErrors`]); the heading may come from the wheels
//! instead of the IMU.

use crate::base::pose::{Pose2, angle_diff};
use crate::msg::{Header, JointState, Odometry, Time};
use crate::sim::config::{HeadingSource, OdometryErrors};

/// Integer encoder ticks of one wheel from its turned angle.
pub fn ticks(angle: f64, ticks_per_rev: u32) -> i64 {
    (angle / std::f64::consts::TAU * ticks_per_rev as f64).floor() as i64
}

/// The firmware's dead-reckoning state.
pub struct FirmwareOdometry {
    wheel_radius: [f64; 2],
    wheel_separation: f64,
    heading: HeadingSource,
    ticks_per_rev: u32,
    pose: Pose2,
    last: Option<(u64, [i64; 2], f64)>,
}

impl FirmwareOdometry {
    /// Odometry at the origin of `odom` for wheels of `wheel_radius` and
    /// `wheel_separation` (the firmware's constants, m), as a firmware with
    /// the systematic `errors` takes them, its heading from `heading`.
    pub fn new(
        wheel_radius: f64,
        wheel_separation: f64,
        ticks_per_rev: u32,
        heading: HeadingSource,
        errors: OdometryErrors,
    ) -> FirmwareOdometry {
        FirmwareOdometry {
            wheel_radius: errors.wheel_radius_scale.map(|s| s * wheel_radius),
            wheel_separation: wheel_separation * errors.wheel_separation_scale,
            heading,
            ticks_per_rev,
            pose: Pose2::default(),
            last: None,
        }
    }

    fn rad_per_tick(&self) -> f64 {
        std::f64::consts::TAU / self.ticks_per_rev as f64
    }

    /// One update at `now_ns` from the wheels' tick counts and the IMU yaw;
    /// returns the odometry and joint-state messages.
    pub fn update(&mut self, now_ns: u64, ticks: [i64; 2], imu_yaw: f64) -> (Odometry, JointState) {
        let (mut v, mut w, mut wheel_speed) = (0.0, 0.0, [0.0; 2]);
        if let Some((t0, ticks0, yaw0)) = self.last {
            let dt = (now_ns - t0) as f64 * 1e-9;
            let dphi = [
                (ticks[0] - ticks0[0]) as f64 * self.rad_per_tick(),
                (ticks[1] - ticks0[1]) as f64 * self.rad_per_tick(),
            ];
            let travel = [
                self.wheel_radius[0] * dphi[0],
                self.wheel_radius[1] * dphi[1],
            ];
            let ds = (travel[0] + travel[1]) / 2.0;
            let dtheta = match self.heading {
                HeadingSource::Imu => angle_diff(imu_yaw, yaw0),
                HeadingSource::Wheels => (travel[1] - travel[0]) / self.wheel_separation,
            };
            let mid = self.pose.yaw + dtheta / 2.0;
            self.pose.x += ds * mid.cos();
            self.pose.y += ds * mid.sin();
            self.pose.yaw = crate::base::pose::wrap_angle(self.pose.yaw + dtheta);
            if dt > 0.0 {
                v = ds / dt;
                w = dtheta / dt;
                wheel_speed = [dphi[0] / dt, dphi[1] / dt];
            }
        }
        self.last = Some((now_ns, ticks, imu_yaw));
        let stamp = Time::from_nanos(now_ns);
        let odom = Odometry::planar(stamp, &self.pose, v, w);
        let joints = JointState {
            header: Header::new(stamp, "base_link"),
            name: vec![
                "wheel_left_joint".to_string(),
                "wheel_right_joint".to_string(),
            ],
            position: vec![
                ticks[0] as f64 * self.rad_per_tick(),
                ticks[1] as f64 * self.rad_per_tick(),
            ],
            velocity: wheel_speed.to_vec(),
            effort: Vec::new(),
        };
        (odom, joints)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TICKS: u32 = 4096;
    const R: f64 = 0.033;
    const B: f64 = 0.287;

    fn ticks_for(metres: f64) -> i64 {
        ticks(metres / R, TICKS)
    }

    fn odometry(heading: HeadingSource, errors: OdometryErrors) -> FirmwareOdometry {
        FirmwareOdometry::new(R, B, TICKS, heading, errors)
    }

    #[test]
    fn worn_wheels_read_long_and_bend_a_straight_line() {
        let errors = OdometryErrors {
            wheel_radius_scale: [1.02, 1.03],
            wheel_separation_scale: 1.0,
            gyro_scale_error: 0.0,
        };
        let mut odo = odometry(HeadingSource::Wheels, errors);
        odo.update(0, [0, 0], 0.0);
        // Both wheels truly roll 1 m in 100 steps.
        let mut last = None;
        for k in 1..=100 {
            let t = ticks_for(k as f64 * 0.01);
            last = Some(odo.update(k * 10_000_000, [t, t], 0.0).0);
        }
        let p = last.unwrap().pose.pose.to_pose2();
        // The firmware's travel: 1.02 m left, 1.03 m right, so 1.025 m at a
        // heading change of 0.01 / 0.287 rad (an arc).
        let turn = 0.01 / B;
        assert!((p.yaw - turn).abs() < 1e-3, "{p:?}");
        let chord = 1.025 * (2.0 * (turn / 2.0).sin() / turn);
        assert!((p.x.hypot(p.y) - chord).abs() < 2e-3, "{p:?}");
        // With the heading from the IMU (which says straight), no bend.
        let mut odo = odometry(HeadingSource::Imu, errors);
        odo.update(0, [0, 0], 0.0);
        let t = ticks_for(1.0);
        let p = odo
            .update(1_000_000_000, [t, t], 0.0)
            .0
            .pose
            .pose
            .to_pose2();
        assert!(p.yaw.abs() < 1e-12 && (p.x - 1.025).abs() < 2e-3, "{p:?}");
    }

    #[test]
    fn a_wrong_wheel_separation_scales_the_turns_seen_by_the_wheels() {
        let errors = OdometryErrors {
            wheel_radius_scale: [1.0, 1.0],
            wheel_separation_scale: 1.05,
            gyro_scale_error: 0.0,
        };
        let mut odo = odometry(HeadingSource::Wheels, errors);
        odo.update(0, [0, 0], 0.0);
        // A quarter turn in place: each wheel rolls (π/4)·b/2... by 0.1 rad steps.
        let arc = |a: f64| ticks_for(a * B / 2.0);
        let mut yaw = 0.0;
        for k in 1..=10 {
            let a = k as f64 * 0.1;
            yaw = odo
                .update(k * 10_000_000, [-arc(a), arc(a)], 0.0)
                .0
                .pose
                .pose
                .to_pose2()
                .yaw;
        }
        assert!((yaw - 1.0 / 1.05).abs() < 2e-3, "{yaw}");
    }
}
