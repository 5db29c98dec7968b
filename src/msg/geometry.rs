//! `geometry_msgs` and `tf2_msgs` beyond the sensor messages' parts: stamped
//! poses and twists, particle clouds, transforms.

use serde::{Deserialize, Serialize};

use crate::base::pose::Pose2;
use crate::msg::{Header, Pose, PoseWithCovariance, Quaternion, Twist, Vector3};

/// `geometry_msgs/TwistStamped`: `/cmd_vel` when the robot wants it stamped.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The command.
    pub twist: Twist,
}

/// `geometry_msgs/PoseStamped`: a goal on `/goal_pose`, a pose of a path.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// `geometry_msgs/PoseWithCovarianceStamped`: `/amcl_pose`, `/initialpose`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovarianceStamped {
    /// Stamp and frame `map`.
    pub header: Header,
    /// The pose and its covariance.
    pub pose: PoseWithCovariance,
}

/// `geometry_msgs/PoseArray`: AMCL's particles on `/particlecloud`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseArray {
    /// Stamp and frame `map`.
    pub header: Header,
    /// The poses.
    pub poses: Vec<Pose>,
}

/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    /// Translation, m.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}

impl Transform {
    /// A transform in the plane.
    pub fn planar(p: &Pose2) -> Transform {
        Transform {
            translation: Vector3::new(p.x, p.y, 0.0),
            rotation: Quaternion::from_yaw(p.yaw),
        }
    }
}

/// `geometry_msgs/TransformStamped`: `header.frame_id` → `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// Where the child is in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/TFMessage`: `/tf` and `/tf_static`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
