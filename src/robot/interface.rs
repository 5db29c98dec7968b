//! The robot's face to the services (DESIGN §2): read the messages it
//! published, send a velocity command, read the clock. The simulator
//! implements it; a bridge to the real robot will too.

use crate::msg::{Message, Time, Twist};

/// What a service may do with a robot, simulated or real.
pub trait RobotInterface {
    /// The robot's clock.
    fn now(&self) -> Time;
    /// Sends `/cmd_vel`.
    fn send_command(&mut self, cmd: Twist);
    /// Moves every message published since the last call into `out`, oldest first.
    fn take_messages(&mut self, out: &mut Vec<Message>);
}
