//! The twin's nodes' parameters, as the ROS graph shows them (rosapi's
//! parameter services): every node's `use_sim_time` (the twin's clock is
//! the simulator's); `turtlebot3_node`'s wheels and odometry frames (the
//! names of `turtlebot3_node/param/waffle_pi.yaml`, turtlebot3-facts.md
//! §2.2); the LDS-01 driver's frame; the localizer's `[localization]`
//! (its AMCL values under amcl's own names); and the navigator's planner,
//! follower and obstacle stop under the scenario's section names.
//!
//! Only the followers' cruise speeds and the obstacle stop may change while
//! the twin runs ([`Tuning`]); every other value was read when the run was
//! built, and `set_param` on it says so.

use std::sync::Arc;

use serde_json::{Map, Value, json};

use crate::edges::bridge::names::BRIDGE_NODE;
use crate::edges::bridge::parameter::{Change, Parameter};
use crate::edges::bridge::rosapi;
use crate::edges::ros::names::Names;
use crate::edges::ros::topics::{Capabilities, LIDAR_NODE, LOCALIZER_NODE, ROBOT_NODE, TWIN_NODE};
use crate::robot::RobotModel;
use crate::run::scenario::Scenario;
use crate::services::control::follower_kind::FollowerKind;
use crate::services::control::tuning::Tuning;

/// Reads a live parameter's new value as a tuning.
type Reads = fn(&str, &Value) -> Result<Tuning, String>;

/// The parameters of the twin's node that may change while it runs.
const LIVE: [(&str, Reads); 4] = [
    ("follower.rotate_then_drive.speed", |name, v| {
        Ok(Tuning::Speed {
            follower: FollowerKind::RotateThenDrive,
            speed: number(name, v)?,
        })
    }),
    ("follower.pure_pursuit.speed", |name, v| {
        Ok(Tuning::Speed {
            follower: FollowerKind::PurePursuit,
            speed: number(name, v)?,
        })
    }),
    ("obstacle_stop.stop_distance", |name, v| {
        Ok(Tuning::StopDistance(number(name, v)?))
    }),
    ("obstacle_stop.enabled", |name, v| {
        let on = v
            .as_bool()
            .ok_or_else(|| format!("{name} takes true or false, got {v}"))?;
        Ok(Tuning::StopEnabled(on))
    }),
];

fn number(name: &str, value: &Value) -> Result<f64, String> {
    value
        .as_f64()
        .ok_or_else(|| format!("{name} takes a number, got {value}"))
}

/// The twin's parameter named `name` on its own node set to `value`, as a
/// tuning of the navigator; why not when it is no such parameter or value.
pub fn tuning(name: &str, value: &Value) -> Result<Tuning, String> {
    let (_, read) = LIVE
        .iter()
        .find(|(live, _)| *live == name)
        .ok_or_else(|| format!("{name} cannot change while the twin runs"))?;
    read(name, value)
}

/// Every parameter of the graph of a robot of `scenario` (its model
/// `robot`) under `names`.
pub fn of_robot(
    scenario: &Scenario,
    robot: &RobotModel,
    names: &Names,
    capabilities: &Capabilities,
) -> Vec<Parameter> {
    let fixed = |why: &str| Change::Fixed(format!("{why}; it cannot change while the twin runs"));
    let sim_time = "the twin's nodes run on the simulator's clock only";
    let mut list = Vec::new();
    let mut node = |node: &str, values: Vec<(String, Value)>, change: &dyn Fn(&str) -> Change| {
        let node = names.node(node);
        list.push(Parameter {
            node: node.clone(),
            name: "use_sim_time".into(),
            value: json!(true),
            change: fixed(sim_time),
        });
        for (name, value) in values {
            list.push(Parameter {
                node: node.clone(),
                change: change(&name),
                name,
                value,
            });
        }
    };
    let from_urdf = |_: &str| fixed("it comes from the robot's URDF and parameters");
    node(
        ROBOT_NODE,
        vec![
            (
                "wheels.separation".into(),
                json!(robot.params.drive.firmware_wheel_separation),
            ),
            ("wheels.radius".into(), json!(robot.wheel_radius)),
            ("odometry.frame_id".into(), json!(names.frame("odom"))),
            (
                "odometry.child_frame_id".into(),
                json!(names.frame("base_footprint")),
            ),
            ("odometry.publish_tf".into(), json!(true)),
        ],
        &from_urdf,
    );
    node(
        LIDAR_NODE,
        vec![("frame_id".into(), json!(names.frame("base_scan")))],
        &from_urdf,
    );
    let mission = &scenario.mission;
    if capabilities.services {
        let localization = flatten(&serde_json::to_value(&mission.localization).ok());
        let amcl_names = localization
            .into_iter()
            .map(|(k, v)| (k.strip_prefix("amcl.").unwrap_or(&k).to_string(), v))
            .collect();
        let from_scenario =
            |_: &str| fixed("it is the scenario's [localization], read when the run starts");
        node(LOCALIZER_NODE, amcl_names, &from_scenario);
    }
    let nav = &mission.navigation;
    let mut navigator = Vec::new();
    if capabilities.services {
        for (section, value) in [
            ("planner", serde_json::to_value(&nav.planner).ok()),
            ("follower", serde_json::to_value(&nav.follower).ok()),
            (
                "obstacle_stop",
                serde_json::to_value(&nav.obstacle_stop).ok(),
            ),
        ] {
            for (k, v) in flatten(&value) {
                navigator.push((format!("{section}.{k}"), v));
            }
        }
    }
    navigator.push(("seed".into(), json!(scenario.seed)));
    let (max_speed, max_range) = (
        robot.params.drive.max_linear,
        scenario.sensors.lidar.range_max,
    );
    let live = move |name: &str| {
        if !LIVE.iter().any(|(live, _)| *live == name) {
            return fixed("it is the scenario's, read when the run starts");
        }
        let name = name.to_string();
        Change::Live(Arc::new(move |value: &Value| {
            tuning(&name, value)?.check(max_speed, max_range)
        }))
    };
    node(TWIN_NODE, navigator, &live);
    // The bridge's own nodes, outside the robot's namespace.
    for bridge in [rosapi::NODE, BRIDGE_NODE] {
        list.push(Parameter {
            node: bridge.to_string(),
            name: "use_sim_time".into(),
            value: json!(true),
            change: fixed(sim_time),
        });
    }
    list
}

/// A section's settings as dotted names and values, nested tables
/// flattened (`rotate_then_drive.speed`); settings left out (`null`) are
/// not parameters.
fn flatten(value: &Option<Value>) -> Vec<(String, Value)> {
    fn walk(prefix: &str, map: &Map<String, Value>, out: &mut Vec<(String, Value)>) {
        for (k, v) in map {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                Value::Object(inner) => walk(&name, inner, out),
                Value::Null => {}
                other => out.push((name, other.clone())),
            }
        }
    }
    let mut out = Vec::new();
    if let Some(Value::Object(map)) = value {
        walk("", map, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_navigators_speeds_and_stop_are_tunings() {
        let t = tuning("obstacle_stop.enabled", &json!(false)).unwrap();
        assert_eq!(t, Tuning::StopEnabled(false));
        let e = tuning("obstacle_stop.enabled", &json!(0.2)).unwrap_err();
        assert!(e.contains("true or false"), "{e}");
        let e = tuning("obstacle_stop.stop_distance", &json!("far")).unwrap_err();
        assert!(e.contains("takes a number"), "{e}");
        let t = tuning("follower.pure_pursuit.speed", &json!(0.2)).unwrap();
        assert!(matches!(t, Tuning::Speed { speed, .. } if speed == 0.2));
        let e = tuning("planner.resolution", &json!(0.1)).unwrap_err();
        assert!(e.ends_with("cannot change while the twin runs"), "{e}");
    }

    #[test]
    fn nested_sections_flatten_to_dotted_names_without_nulls() {
        let v =
            json!({"kind": "pure_pursuit", "pure_pursuit": {"speed": 0.2}, "replan_after": null});
        assert_eq!(
            flatten(&Some(v)),
            vec![
                ("kind".to_string(), json!("pure_pursuit")),
                ("pure_pursuit.speed".to_string(), json!(0.2)),
            ]
        );
    }
}
