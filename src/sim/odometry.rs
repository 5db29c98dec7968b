//! Odometry as the TurtleBot3 firmware computes it (facts §2.5): distance from
//! the encoder ticks, heading change from the IMU yaw, midpoint integration,
//! `nav_msgs/Odometry` in `odom` with all covariances zero, as the real node.
//! Also the wheels' `sensor_msgs/JointState` from the same ticks.

use crate::msg::{
    Header, JointState, Odometry, Pose, PoseWithCovariance, Time, Twist, TwistWithCovariance,
};
use crate::pose::{Pose2, angle_diff};

/// Integer encoder ticks of one wheel from its turned angle.
pub fn ticks(angle: f64, ticks_per_rev: u32) -> i64 {
    (angle / std::f64::consts::TAU * ticks_per_rev as f64).floor() as i64
}

/// The firmware's dead-reckoning state.
pub struct FirmwareOdometry {
    wheel_radius: f64,
    ticks_per_rev: u32,
    pose: Pose2,
    last: Option<(u64, [i64; 2], f64)>,
}

impl FirmwareOdometry {
    /// Odometry at the origin of `odom`.
    pub fn new(wheel_radius: f64, ticks_per_rev: u32) -> FirmwareOdometry {
        FirmwareOdometry {
            wheel_radius,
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
            let ds = self.wheel_radius * (dphi[0] + dphi[1]) / 2.0;
            let dtheta = angle_diff(imu_yaw, yaw0);
            let mid = self.pose.yaw + dtheta / 2.0;
            self.pose.x += ds * mid.cos();
            self.pose.y += ds * mid.sin();
            self.pose.yaw = crate::pose::wrap_angle(self.pose.yaw + dtheta);
            if dt > 0.0 {
                v = ds / dt;
                w = dtheta / dt;
                wheel_speed = [dphi[0] / dt, dphi[1] / dt];
            }
        }
        self.last = Some((now_ns, ticks, imu_yaw));
        let stamp = Time::from_nanos(now_ns);
        let odom = Odometry {
            header: Header::new(stamp, "odom"),
            child_frame_id: "base_footprint".to_string(),
            pose: PoseWithCovariance {
                pose: Pose::planar(&self.pose),
                covariance: [0.0; 36],
            },
            twist: TwistWithCovariance {
                twist: Twist::planar(v, w),
                covariance: [0.0; 36],
            },
        };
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
