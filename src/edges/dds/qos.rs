//! Each topic's QoS as the real node that publishes or takes it sets it,
//! so a ROS 2 reader made for the real robot matches the twin's writer
//! (a reliable reader never matches a best-effort writer; a
//! transient-local reader gets history only from a transient-local one).
//! Sources are cited per topic; ros-interop.md §9 has the DDS side.

use crate::edges::ros::topics::{self, TopicSpec};

/// One endpoint's QoS, in ROS 2's terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicQos {
    /// Reliable (else best effort).
    pub reliable: bool,
    /// Transient local: late readers get the last `depth` samples.
    pub transient_local: bool,
    /// History: keep the last `depth` samples.
    pub depth: u16,
}

/// `rclcpp::QoS(KeepLast(depth))`: reliable, volatile.
const fn reliable(depth: u16) -> TopicQos {
    TopicQos {
        reliable: true,
        transient_local: false,
        depth,
    }
}

/// `KeepLast(depth).transient_local()`: reliable, latched.
const fn latched(depth: u16) -> TopicQos {
    TopicQos {
        reliable: true,
        transient_local: true,
        depth,
    }
}

/// `rclcpp::SensorDataQoS()`: best effort, volatile, keep last 5.
pub const SENSOR_DATA: TopicQos = TopicQos {
    reliable: false,
    transient_local: false,
    depth: 5,
};

/// `rmw_qos_profile_services_default`: reliable, volatile, keep last 10.
pub const SERVICES: TopicQos = reliable(10);

/// `ros_discovery_info` as rmw_cyclonedds_cpp's rmw_node.cpp publishes it:
/// reliable, transient local, keep last 1.
pub const DISCOVERY_INFO: TopicQos = latched(1);

/// The QoS of one of the twin's topics (its name without the namespace).
pub fn of(spec: &TopicSpec) -> TopicQos {
    match spec.name {
        // The LDS-01 driver (hls_lfcd_lds_driver, hlds_laser_publisher.cpp):
        // `create_publisher<LaserScan>("scan", rclcpp::QoS(rclcpp::SensorDataQoS()))`;
        // SensorDataQoS is rmw/qos_profiles.h's `rmw_qos_profile_sensor_data`.
        n if n == topics::SCAN.name => SENSOR_DATA,
        // robot_state_publisher's StaticTransformBroadcaster: tf2_ros/qos.hpp
        // `StaticBroadcasterQoS` = `QoS(1).transient_local()`.
        n if n == topics::TF_STATIC.name => latched(1),
        // turtlebot3_node's odometry.cpp TransformBroadcaster: tf2_ros/qos.hpp
        // `DynamicBroadcasterQoS` = `QoS(100)`.
        n if n == topics::TF.name => reliable(100),
        // nav2_map_server/src/map_server/map_server.cpp:
        // `rclcpp::QoS(rclcpp::KeepLast(1)).transient_local().reliable()`.
        n if n == topics::MAP.name => latched(1),
        // nav2_amcl/src/amcl_node.cpp `initPubSub`:
        // `QoS(KeepLast(1)).transient_local().reliable()`.
        n if n == topics::AMCL_POSE.name => latched(1),
        // The same function's particle cloud: `rclcpp::SensorDataQoS()`.
        n if n == topics::PARTICLE_CLOUD.name => SENSOR_DATA,
        // As ros_gz_bridge publishes a simulator's clock (factory.hpp:
        // `QoS(KeepLast(queue))`, reliable): a reliable writer also serves
        // the best-effort `rclcpp::ClockQoS` (KeepLast(1)) that
        // `use_sim_time` nodes' TimeSource subscribes with.
        n if n == topics::CLOCK.name => reliable(1),
        // rcl/logging_rosout.h `rcl_qos_profile_rosout_default`: reliable,
        // transient local, keep last 1000.
        n if n == topics::ROSOUT.name => latched(1000),
        // nav2_planner/src/planner_server.cpp: `create_publisher<Path>("plan", 1)`.
        n if n == topics::PLAN.name => reliable(1),
        // The field map is a map: a late reader gets the latest.
        n if n == topics::FIELD_MAP.name => latched(1),
        // rviz2's goal tool (goal_tool.cpp) and pose estimate tool
        // (initial_pose_tool.cpp) publish with `QoS(5)`; bt_navigator and
        // amcl take them with SystemDefaultsQoS (reliable).
        n if n == topics::GOAL_POSE.name || n == topics::INITIAL_POSE.name => reliable(5),
        // turtlebot3_node: odometry.cpp's `rclcpp::QoS(rclcpp::KeepLast(10))`,
        // sensors.hpp's the same for IMU, magnetic field and joint states,
        // turtlebot3.cpp's for the cmd_vel subscription; the twin's own
        // topics alike.
        _ => reliable(10),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latched_topics_are_transient_local_and_sensors_best_effort() {
        for spec in [topics::TF_STATIC, topics::MAP] {
            assert_eq!(spec.latched, of(&spec).transient_local, "{}", spec.name);
            assert!(of(&spec).reliable);
        }
        assert!(!of(&topics::SCAN).reliable);
        assert_eq!(of(&topics::CLOCK), reliable(1));
        assert_eq!(of(&topics::ODOM), reliable(10));
        assert_eq!(of(&topics::TF).depth, 100);
    }
}
