//! What a drive's link runs on: a rosbridge client (the robot's
//! rosbridge server), or a participant on the robot's ROS 2 graph (DDS,
//! the ROBOTIS bringup alone). The robot side above it is the same.

use std::time::Duration;

use crate::edges::bridge::client::{BridgeClient, LinkEvent};
use crate::edges::dds::link::DdsLink;
use crate::msg::Twist;
use crate::msg::geometry::TwistStamped;

/// The link's transport.
pub trait Transport: Send {
    /// The next event, waiting at most `timeout`.
    fn next_event(&self, timeout: Duration) -> Option<LinkEvent>;
    /// Sends a velocity command on `topic`.
    fn send_twist(&mut self, topic: &str, cmd: &Twist);
    /// Sends a stamped velocity command on `topic`.
    fn send_twist_stamped(&mut self, topic: &str, cmd: &TwistStamped);
}

impl Transport for BridgeClient {
    fn next_event(&self, timeout: Duration) -> Option<LinkEvent> {
        BridgeClient::next_event(self, timeout)
    }

    fn send_twist(&mut self, topic: &str, cmd: &Twist) {
        self.publish(topic, cmd);
    }

    fn send_twist_stamped(&mut self, topic: &str, cmd: &TwistStamped) {
        self.publish(topic, cmd);
    }
}

impl Transport for DdsLink {
    fn next_event(&self, timeout: Duration) -> Option<LinkEvent> {
        DdsLink::next_event(self, timeout)
    }

    fn send_twist(&mut self, topic: &str, cmd: &Twist) {
        self.publish(topic, *cmd);
    }

    fn send_twist_stamped(&mut self, topic: &str, cmd: &TwistStamped) {
        self.publish(topic, cmd.clone());
    }
}
