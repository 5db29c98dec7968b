//! The minimal rosapi clients and tools ask a rosbridge server for: topics
//! and their types (with full definition text, as Foxglove/Lichtblick
//! want), services, nodes and what each publishes, subscribes and offers,
//! the time, the ROS version and parameter names (ros-interop.md §1.6).

use serde_json::{Value, json};

use crate::edges::bridge::hub::Hub;
use crate::rosmsg::{Flavor, definition, registry};

/// rosapi's node name.
pub const NODE: &str = "/rosapi";

/// The node name clients' topics and services are listed under.
pub const BRIDGE_NODE: &str = "/rosbridge_websocket";

/// rosapi's services and their types.
pub const SERVICES: &[(&str, &str)] = &[
    ("/rosapi/topics", "rosapi_msgs/srv/Topics"),
    ("/rosapi/topic_type", "rosapi_msgs/srv/TopicType"),
    (
        "/rosapi/topics_and_raw_types",
        "rosapi_msgs/srv/TopicsAndRawTypes",
    ),
    ("/rosapi/topics_for_type", "rosapi_msgs/srv/TopicsForType"),
    ("/rosapi/publishers", "rosapi_msgs/srv/Publishers"),
    ("/rosapi/subscribers", "rosapi_msgs/srv/Subscribers"),
    ("/rosapi/services", "rosapi_msgs/srv/Services"),
    ("/rosapi/service_type", "rosapi_msgs/srv/ServiceType"),
    ("/rosapi/service_node", "rosapi_msgs/srv/ServiceNode"),
    ("/rosapi/nodes", "rosapi_msgs/srv/Nodes"),
    ("/rosapi/node_details", "rosapi_msgs/srv/NodeDetails"),
    ("/rosapi/get_time", "rosapi_msgs/srv/GetTime"),
    ("/rosapi/get_ros_version", "rosapi_msgs/srv/GetROSVersion"),
    ("/rosapi/get_param_names", "rosapi_msgs/srv/GetParamNames"),
];

/// The parameters rosapi lists (the twin runs on simulated time).
const PARAMETERS: &[&str] = &["/navtwin:use_sim_time", "/rosapi:use_sim_time"];

/// Answers the rosapi call `service` (canonical name) with its canonical
/// request; the response is canonical too (the hub renders it).
pub fn answer(hub: &Hub, service: &str, request: &Value) -> Result<Value, String> {
    let flavor = hub.flavor();
    let arg = |key: &str| request.get(key).and_then(Value::as_str).unwrap_or("");
    let topics = || hub.topic_list();
    Ok(match service.trim_start_matches("/rosapi/") {
        "topics" => {
            let list = topics();
            json!({
                "topics": list.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
                "types": list.iter().map(|(_, d)| flavor.type_name(&d.name)).collect::<Vec<_>>(),
            })
        }
        "topics_and_raw_types" => {
            let list = topics();
            json!({
                "topics": list.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
                "types": list.iter().map(|(_, d)| flavor.type_name(&d.name)).collect::<Vec<_>>(),
                "typedefs_full_text": list
                    .iter()
                    .map(|(_, d)| definition::full_text(registry(), &d.name, flavor))
                    .collect::<Vec<_>>(),
            })
        }
        "topic_type" => {
            let wanted = crate::edges::bridge::hub::canonical(arg("topic"));
            let ty = topics()
                .into_iter()
                .find(|(n, _)| *n == wanted)
                .map(|(_, d)| flavor.type_name(&d.name))
                .unwrap_or_default();
            json!({ "type": ty })
        }
        "topics_for_type" => {
            let wanted = registry().message(arg("type")).map(|d| d.name.clone());
            let names: Vec<String> = topics()
                .into_iter()
                .filter(|(_, d)| Some(&d.name) == wanted.as_ref())
                .map(|(n, _)| n)
                .collect();
            json!({ "topics": names })
        }
        "publishers" | "subscribers" => {
            let wanted = crate::edges::bridge::hub::canonical(arg("topic"));
            let publishing = service.ends_with("publishers");
            let nodes = hub
                .graph()
                .into_iter()
                .find(|(n, _, _)| *n == wanted)
                .map(|(_, p, s)| if publishing { p } else { s })
                .unwrap_or_default();
            let key = if publishing {
                "publishers"
            } else {
                "subscribers"
            };
            json!({ key: nodes })
        }
        "services" => {
            let names: Vec<String> = hub.service_list().into_iter().map(|(n, _, _)| n).collect();
            json!({ "services": names })
        }
        "service_type" | "service_node" => {
            let wanted = crate::edges::bridge::hub::canonical(arg("service"));
            let found = hub
                .service_list()
                .into_iter()
                .find(|(n, _, _)| *n == wanted);
            if service.ends_with("type") {
                json!({ "type": found.map(|(_, d, _)| flavor.type_name(&d.name)).unwrap_or_default() })
            } else {
                json!({ "node": found.map(|(_, _, n)| n).unwrap_or_default() })
            }
        }
        "nodes" => json!({ "nodes": nodes(hub) }),
        "node_details" => {
            let node = arg("node");
            let node = if node.starts_with('/') {
                node.to_string()
            } else {
                format!("/{node}")
            };
            let mut publishing = Vec::new();
            let mut subscribing = Vec::new();
            for (topic, p, s) in hub.graph() {
                if p.contains(&node) {
                    publishing.push(topic.clone());
                }
                if s.contains(&node) {
                    subscribing.push(topic);
                }
            }
            let services: Vec<String> = hub
                .service_list()
                .into_iter()
                .filter(|(_, _, n)| *n == node)
                .map(|(s, _, _)| s)
                .collect();
            json!({"subscribing": subscribing, "publishing": publishing, "services": services})
        }
        "get_time" => {
            // Both spellings: roslibpy 2.1's get_time reads secs/nsecs even
            // from a ROS 2 server (ros-interop.md §8).
            let t = hub.now();
            json!({"time": {"sec": t.sec, "nanosec": t.nanosec, "secs": t.sec, "nsecs": t.nanosec}})
        }
        "get_ros_version" => match flavor {
            Flavor::Ros1 => json!({"version": 1, "distro": "noetic"}),
            Flavor::Ros2 => json!({"version": 2, "distro": "humble"}),
        },
        "get_param_names" => json!({ "names": PARAMETERS }),
        other => return Err(format!("rosapi/{other} is not implemented")),
    })
}

/// Every node: those that publish, subscribe or offer something, rosapi
/// and the bridge itself.
fn nodes(hub: &Hub) -> Vec<String> {
    let mut nodes: Vec<String> = hub
        .graph()
        .into_iter()
        .flat_map(|(_, p, s)| p.into_iter().chain(s))
        .chain(hub.service_list().into_iter().map(|(_, _, n)| n))
        .chain([NODE.to_string(), BRIDGE_NODE.to_string()])
        .collect();
    nodes.sort();
    nodes.dedup();
    nodes
}
