//! Which vendored definition each Rust message type of [`crate::msg`]
//! mirrors: the one table the codecs look a type's name up in.

use crate::rosmsg::convert::RosMessage;

/// Declares which vendored definition each Rust type mirrors.
macro_rules! ros_types {
    ($($ty:ty => $name:literal),* $(,)?) => {
        $(impl RosMessage for $ty { const TYPE: &'static str = $name; })*
    };
}

ros_types! {
    crate::msg::Time => "builtin_interfaces/msg/Time",
    crate::msg::Header => "std_msgs/msg/Header",
    crate::msg::Vector3 => "geometry_msgs/msg/Vector3",
    crate::msg::Quaternion => "geometry_msgs/msg/Quaternion",
    crate::msg::Twist => "geometry_msgs/msg/Twist",
    crate::msg::Pose => "geometry_msgs/msg/Pose",
    crate::msg::PoseWithCovariance => "geometry_msgs/msg/PoseWithCovariance",
    crate::msg::TwistWithCovariance => "geometry_msgs/msg/TwistWithCovariance",
    crate::msg::LaserScan => "sensor_msgs/msg/LaserScan",
    crate::msg::Odometry => "nav_msgs/msg/Odometry",
    crate::msg::Imu => "sensor_msgs/msg/Imu",
    crate::msg::MagneticField => "sensor_msgs/msg/MagneticField",
    crate::msg::JointState => "sensor_msgs/msg/JointState",
}

ros_types! {
    crate::msg::geometry::TwistStamped => "geometry_msgs/msg/TwistStamped",
    crate::msg::geometry::PoseStamped => "geometry_msgs/msg/PoseStamped",
    crate::msg::geometry::PoseWithCovarianceStamped => "geometry_msgs/msg/PoseWithCovarianceStamped",
    crate::msg::geometry::PoseArray => "geometry_msgs/msg/PoseArray",
    crate::msg::geometry::Transform => "geometry_msgs/msg/Transform",
    crate::msg::geometry::TransformStamped => "geometry_msgs/msg/TransformStamped",
    crate::msg::geometry::TfMessage => "tf2_msgs/msg/TFMessage",
}

ros_types! {
    crate::msg::nav::MapMetaData => "nav_msgs/msg/MapMetaData",
    crate::msg::nav::OccupancyGrid => "nav_msgs/msg/OccupancyGrid",
    crate::msg::nav::Path => "nav_msgs/msg/Path",
    crate::msg::nav::FieldMap => "navtwin_msgs/msg/FieldMap",
}

ros_types! {
    crate::msg::system::Clock => "rosgraph_msgs/msg/Clock",
    crate::msg::system::Log => "rcl_interfaces/msg/Log",
    crate::msg::system::Status => "navtwin_msgs/msg/Status",
}
