//! The robot's true state as the evaluation sees it, from whichever robot
//! has one: the twin's physics, a served twin's truth topic, a recording's
//! poses.

use crate::base::pose::Pose2;
use crate::sim::TrueState;

/// The true state of the robot, for evaluation only.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GroundTruth {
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

impl GroundTruth {
    /// The truth at `pose` moving at `[linear, lateral, angular]`, reported
    /// after `last` (its distance carried on by the straight line between).
    pub fn after(last: Option<GroundTruth>, pose: Pose2, speeds: [f64; 3]) -> GroundTruth {
        GroundTruth {
            pose,
            linear: speeds[0],
            lateral: speeds[1],
            angular: speeds[2],
            distance: last.map_or(0.0, |l| l.distance + l.pose.distance(&pose)),
        }
    }
}

impl From<TrueState> for GroundTruth {
    fn from(t: TrueState) -> GroundTruth {
        let TrueState {
            pose,
            linear,
            lateral,
            angular,
            distance,
        } = t;
        GroundTruth {
            pose,
            linear,
            lateral,
            angular,
            distance,
        }
    }
}
