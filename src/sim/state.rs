//! A robot's true state and its contacts, for evaluation only.

use crate::base::pose::Pose2;
use crate::sim::physics::Contact;

/// The true state of the robot, for evaluation only.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrueState {
    /// `base_footprint` in the map frame.
    pub pose: Pose2,
    /// Forward speed of `base_footprint`, m/s.
    pub linear: f64,
    /// Sideways speed of `base_footprint`, m/s (slip).
    pub lateral: f64,
    /// Yaw rate, rad/s.
    pub angular: f64,
    /// Distance truly travelled since the start, m.
    pub distance: f64,
}

/// Contact bookkeeping of the robot with walls and obstacles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactStats {
    /// Number of times the robot came into contact.
    pub collisions: u32,
    /// Of those, the contacts that began with another robot.
    pub robot_collisions: u32,
    /// Whether it touches something now.
    pub touching: bool,
    /// Deepest overlap seen so far, m.
    pub max_penetration: f64,
}

impl ContactStats {
    /// Counts a contact that began now, and the deepest overlap.
    pub fn record(&mut self, contact: Contact) {
        if contact.touching && !self.touching {
            self.collisions += 1;
            if contact.robot {
                self.robot_collisions += 1;
            }
        }
        self.touching = contact.touching;
        self.max_penetration = self.max_penetration.max(contact.depth);
    }
}
