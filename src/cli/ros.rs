//! The rosbridge flags of the commands that speak to ROS (serve, drive):
//! the message flavor, the namespace and the `/cmd_vel` type.

use navtwin::base::error::{Error, Result};
use navtwin::rosmsg::Flavor;

/// How the robot's messages are spelled and named.
#[derive(clap::Args, Debug, Clone)]
pub struct RosArgs {
    /// ros2 (sec/nanosec, pkg/msg/Type) or ros1 (secs/nsecs, seq, pkg/Type).
    #[arg(long, default_value = "ros2")]
    pub ros_flavor: String,
    /// Prefix every topic, service and frame (e.g. tb3_0).
    #[arg(long)]
    pub namespace: Option<String>,
    /// /cmd_vel is geometry_msgs/TwistStamped (as on Jazzy and later).
    #[arg(long)]
    pub stamped_cmd_vel: bool,
}

impl RosArgs {
    /// The message flavor `--ros-flavor` names.
    pub fn flavor(&self) -> Result<Flavor> {
        Flavor::parse(&self.ros_flavor).ok_or_else(|| {
            Error::Request(format!("--ros-flavor {}: ros1 or ros2", self.ros_flavor))
        })
    }
}
