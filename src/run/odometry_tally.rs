//! The messages a robot published, counted by kind, and the distance its
//! odometry says it drove.

use crate::base::pose::Pose2;
use crate::msg::Message;
use crate::run::report::MessageCounts;

/// Counts and the odometry's last pose and distance so far.
#[derive(Debug, Clone, Copy, Default)]
pub struct OdometryTally {
    /// The messages by kind.
    pub counts: MessageCounts,
    /// The last odometry pose (`odom` frame).
    pub last_odom: Pose2,
    /// The distance along the odometry, m.
    pub distance: f64,
}

impl OdometryTally {
    /// Counts `messages`, and the odometry's distance along them.
    pub fn take(&mut self, messages: &[Message]) {
        for m in messages {
            match m {
                Message::Scan(_) => self.counts.scan += 1,
                Message::Odom(o) => {
                    self.counts.odom += 1;
                    let p = o.pose.pose.to_pose2();
                    self.distance += p.distance(&self.last_odom);
                    self.last_odom = p;
                }
                Message::Imu(_) => self.counts.imu += 1,
                Message::Mag(_) => self.counts.magnetic_field += 1,
                Message::Joints(_) => self.counts.joint_states += 1,
            }
        }
    }
}
