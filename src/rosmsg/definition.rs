//! A message type's full definition text, as rosapi's
//! `topics_and_raw_types` and MCAP's `ros2msg` schemas carry it: the type's
//! own text, then each type it uses after a line of 80 `=` and `MSG: pkg/Name`.

use super::Flavor;
use super::schema::{FieldType, Registry};

const SEPARATOR: &str =
    "================================================================================";

/// The ROS 1 text of `std_msgs/Header` (ROS 1 headers carry a sequence number).
const ROS1_HEADER: &str = "uint32 seq\ntime stamp\nstring frame_id\n";

/// The full definition of the message `full` (`pkg/msg/Name`) in `flavor`'s
/// dialect.
pub fn full_text(reg: &Registry, full: &str, flavor: Flavor) -> String {
    let mut order = Vec::new();
    dependencies(reg, full, &mut order);
    let mut text = own_text(reg, full, flavor);
    for dep in order.iter().skip(1) {
        if flavor == Flavor::Ros1 && dep.starts_with("builtin_interfaces/") {
            continue;
        }
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text.push_str(SEPARATOR);
        text.push_str("\nMSG: ");
        text.push_str(&Flavor::Ros1.type_name(dep));
        text.push('\n');
        text.push_str(&own_text(reg, dep, flavor));
    }
    text
}

/// `full` and every message type it uses, depth first, each once.
fn dependencies(reg: &Registry, full: &str, order: &mut Vec<String>) {
    if order.iter().any(|d| d == full) {
        return;
    }
    order.push(full.to_string());
    for f in &reg.resolved(full).fields {
        if let FieldType::Message(m) = &f.ty {
            dependencies(reg, m, order);
        }
    }
}

/// One type's text in `flavor`: ROS 1 spells times `time` and `duration`
/// and gives headers a `seq`.
fn own_text(reg: &Registry, full: &str, flavor: Flavor) -> String {
    let text = &reg.resolved(full).text;
    if flavor == Flavor::Ros2 {
        return text.clone();
    }
    if full == "std_msgs/msg/Header" {
        return ROS1_HEADER.to_string();
    }
    text.lines()
        .map(|line| {
            let line = line
                .replace("builtin_interfaces/Time ", "time ")
                .replace("builtin_interfaces/Duration ", "duration ");
            line + "\n"
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosmsg::registry;

    #[test]
    fn laser_scan_lists_header_and_time_once_each() {
        let text = full_text(registry(), "sensor_msgs/msg/LaserScan", Flavor::Ros2);
        assert!(text.starts_with("# A single scan"), "{text}");
        assert_eq!(text.matches("MSG: std_msgs/Header\n").count(), 1);
        assert_eq!(text.matches("MSG: builtin_interfaces/Time\n").count(), 1);
        assert_eq!(text.matches(SEPARATOR).count(), 2);
    }

    #[test]
    fn ros1_text_has_seq_and_primitive_time() {
        let text = full_text(registry(), "nav_msgs/msg/Odometry", Flavor::Ros1);
        assert!(
            text.contains("MSG: std_msgs/Header\nuint32 seq\ntime stamp\n"),
            "{text}"
        );
        assert!(!text.contains("builtin_interfaces"), "{text}");
        let clock = full_text(registry(), "rosgraph_msgs/msg/Clock", Flavor::Ros1);
        assert!(clock.contains("time clock"), "{clock}");
    }
}
