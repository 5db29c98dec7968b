//! Manual driving as `turtlebot3_teleop` does it: keys that set the speed,
//! in the teleop's steps (facts §2.1: 0.01 m/s and 0.1 rad/s, limits 0.26 m/s
//! and 1.82 rad/s).

use serde::{Deserialize, Serialize};

use crate::msg::Twist;

/// Linear step of a speed key, m/s.
pub const LINEAR_STEP: f64 = 0.01;
/// Angular step of a speed key, rad/s.
pub const ANGULAR_STEP: f64 = 0.1;

/// A teleop key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Key {
    /// Drive forward at the set speed.
    Forward,
    /// Drive backward at the set speed.
    Back,
    /// Turn left in place at the set turn rate.
    Left,
    /// Turn right in place at the set turn rate.
    Right,
    /// Raise the set speed and turn rate by one step.
    SpeedUp,
    /// Lower them by one step.
    SpeedDown,
    /// Stand still.
    Stop,
}

/// The teleop's state: the set speeds and the current command.
#[derive(Debug, Clone)]
pub struct Teleop {
    speed: f64,
    turn: f64,
    max_linear: f64,
    max_angular: f64,
    command: Twist,
}

impl Teleop {
    /// A teleop with the given limits, starting at 0.1 m/s and 0.5 rad/s.
    pub fn new(max_linear: f64, max_angular: f64) -> Teleop {
        Teleop {
            speed: 0.1,
            turn: 0.5,
            max_linear,
            max_angular,
            command: Twist::default(),
        }
    }

    /// Presses a key; returns the command now held.
    pub fn press(&mut self, key: Key) -> Twist {
        match key {
            Key::Forward => self.command = Twist::planar(self.speed, 0.0),
            Key::Back => self.command = Twist::planar(-self.speed, 0.0),
            Key::Left => self.command = Twist::planar(0.0, self.turn),
            Key::Right => self.command = Twist::planar(0.0, -self.turn),
            Key::Stop => self.command = Twist::default(),
            Key::SpeedUp | Key::SpeedDown => {
                let sign = if key == Key::SpeedUp { 1.0 } else { -1.0 };
                self.speed = (self.speed + sign * LINEAR_STEP).clamp(0.0, self.max_linear);
                self.turn = (self.turn + sign * ANGULAR_STEP).clamp(0.0, self.max_angular);
                let lx = self.command.linear.x.signum() * self.speed;
                let az = self.command.angular.z.signum() * self.turn;
                self.command = Twist::planar(
                    if self.command.linear.x == 0.0 {
                        0.0
                    } else {
                        lx
                    },
                    if self.command.angular.z == 0.0 {
                        0.0
                    } else {
                        az
                    },
                );
            }
        }
        self.command
    }

    /// The command held now.
    pub fn command(&self) -> Twist {
        self.command
    }
}
