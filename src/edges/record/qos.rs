//! The `offered_qos_profiles` a ROS 2 bag keeps for each topic (MCAP
//! channel metadata, rosbag2's `metadata.yaml`): YAML as rosbag2 on Humble
//! writes it, with the rmw enums as numbers (which every distro since reads)
//! and rmw's "infinite" durations. `ros2 bag play` offers these again, so a
//! latched topic (`/map`, `/tf_static`) must be transient-local here or a
//! late subscriber misses it.

/// rmw's infinite duration (`RMW_DURATION_INFINITE`), sec and nsec.
const INFINITE: (i64, u32) = (9_223_372_036, 854_775_807);

/// How deep the twin's publishers keep their history (rclcpp's default).
const DEPTH: u32 = 10;

/// The profile a publisher of the twin offers: keep-last, reliable,
/// automatic liveliness; transient-local with depth 1 when `latched`, else
/// volatile.
pub fn offered_qos_profiles(latched: bool) -> String {
    // rmw enums: history KEEP_LAST 1; reliability RELIABLE 1; durability
    // TRANSIENT_LOCAL 1, VOLATILE 2; liveliness AUTOMATIC 1.
    let (depth, durability) = if latched { (1, 1) } else { (DEPTH, 2) };
    let (sec, nsec) = INFINITE;
    let time = |name: &str| format!("  {name}:\n    sec: {sec}\n    nsec: {nsec}\n");
    format!(
        "- history: 1\n  depth: {depth}\n  reliability: 1\n  durability: {durability}\n{}{}  liveliness: 1\n{}  avoid_ros_namespace_conventions: false",
        time("deadline"),
        time("lifespan"),
        time("liveliness_lease_duration"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latched_topics_are_transient_local_with_depth_one() {
        let parse = |latched| -> serde_yaml_ng::Value {
            serde_yaml_ng::from_str(&offered_qos_profiles(latched)).unwrap()
        };
        let latched = &parse(true)[0];
        assert_eq!(latched["durability"], 1);
        assert_eq!(latched["depth"], 1);
        let volatile = &parse(false)[0];
        assert_eq!(volatile["durability"], 2);
        assert_eq!(volatile["depth"], 10);
        assert_eq!(volatile["reliability"], 1);
        assert_eq!(volatile["deadline"]["sec"], 9_223_372_036_i64);
        assert_eq!(volatile["avoid_ros_namespace_conventions"], false);
    }
}
