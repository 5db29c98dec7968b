//! The flags of the commands that speak to ROS (serve, drive): the message
//! flavor, the namespace and the `/cmd_vel` type; the ROS 2 graph's.

use navtwin::base::error::{Error, Result};
use navtwin::edges::dds::graph::GidLayout;
use navtwin::edges::dds::network::DdsConfig;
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

/// The ROS 2 graph flags (serve, drive): DDS beside or instead of rosbridge.
#[derive(clap::Args, Debug, Clone)]
pub struct Ros2Args {
    /// Join the ROS 2 graph natively over DDS (rt/ topics, the real nodes' QoS).
    #[arg(long)]
    pub ros2: bool,
    /// The DDS domain (default: ROS_DOMAIN_ID, else 0).
    #[arg(long, value_name = "N")]
    pub domain: Option<u16>,
    /// The ROS 2 distribution the graph runs: humble, or jazzy (and later).
    #[arg(long, value_name = "DISTRO", default_value = "humble")]
    pub ros2_distro: String,
}

impl Ros2Args {
    /// The DDS configuration, when `--ros2` is given; `bind` is where the
    /// command listens (loopback keeps DDS on this machine).
    pub fn config(&self, bind: std::net::IpAddr) -> Result<Option<DdsConfig>> {
        if !self.ros2 {
            if self.domain.is_some() {
                return Err(Error::Request("--domain: only with --ros2".into()));
            }
            return Ok(None);
        }
        let gids = GidLayout::parse(&self.ros2_distro).ok_or_else(|| {
            Error::Request(format!(
                "--ros2-distro {}: humble, jazzy, kilted or rolling",
                self.ros2_distro
            ))
        })?;
        let config = DdsConfig::resolve(self.domain, bind, gids, |name| std::env::var(name).ok())
            .map_err(Error::Request)?;
        for warning in &config.warnings {
            eprintln!("navtwin: {warning}");
        }
        Ok(Some(config))
    }
}
