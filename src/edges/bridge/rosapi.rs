//! The minimal rosapi clients and tools ask a rosbridge server for: topics
//! and their types (with full definition text, as Foxglove/Lichtblick
//! want), services, nodes and what each publishes, subscribes and offers,
//! the time, the ROS version and parameter names (ros-interop.md §1.6).
//!
//! rosapi answers from a [`Graph`] (the hub is one) and knows nothing of
//! who keeps it. Its services are one table, [`SERVICES`]: each name with
//! its type and its answer, so a service is listed exactly when it is
//! answered.

use serde_json::{Value, json};

use crate::edges::bridge::error::CallError;
use crate::edges::bridge::names::{BRIDGE_NODE, canonical};
use crate::msg::Time;
use crate::rosmsg::schema::{MessageDef, ServiceDef};
use crate::rosmsg::{Flavor, definition, registry};

/// rosapi's node name.
pub const NODE: &str = "/rosapi";

/// A topic in use: its type and the nodes that publish and subscribe.
#[derive(Debug, Clone)]
pub struct TopicInfo {
    /// Canonical name.
    pub name: String,
    /// Its type.
    pub def: &'static MessageDef,
    /// Publishing nodes.
    pub publishers: Vec<String>,
    /// Subscribing nodes.
    pub subscribers: Vec<String>,
}

/// A service: its type and the node that offers it.
#[derive(Debug, Clone)]
pub struct ServiceInfo {
    /// Canonical name.
    pub name: String,
    /// Its type.
    pub def: &'static ServiceDef,
    /// The node offering it.
    pub node: String,
}

/// What rosapi answers from.
pub trait Graph {
    /// The dialect of type names and of the ROS version.
    fn flavor(&self) -> Flavor;
    /// The clock `get_time` reads.
    fn now(&self) -> Time;
    /// Every topic anyone publishes or subscribes to, sorted by name.
    fn topics(&self) -> Vec<TopicInfo>;
    /// Every service, sorted by name.
    fn services(&self) -> Vec<ServiceInfo>;

    /// Every node: those that publish, subscribe or offer something,
    /// rosapi and the bridge itself, sorted.
    fn nodes(&self) -> Vec<String> {
        let mut nodes: Vec<String> = self
            .topics()
            .into_iter()
            .flat_map(|t| t.publishers.into_iter().chain(t.subscribers))
            .chain(self.services().into_iter().map(|s| s.node))
            .chain([NODE.to_string(), BRIDGE_NODE.to_string()])
            .collect();
        nodes.sort();
        nodes.dedup();
        nodes
    }
}

/// One rosapi service: its name, its type and how it answers (from the
/// graph and the canonical request, a canonical response).
pub struct Service {
    /// Canonical name.
    pub name: &'static str,
    /// Its type.
    pub ty: &'static str,
    answer: fn(&dyn Graph, &Value) -> Value,
}

impl Service {
    const fn new(
        name: &'static str,
        ty: &'static str,
        answer: fn(&dyn Graph, &Value) -> Value,
    ) -> Service {
        Service { name, ty, answer }
    }
}

/// rosapi's services, each with its answer.
#[rustfmt::skip]
pub const SERVICES: &[Service] = &[
    Service::new("/rosapi/topics",               "rosapi_msgs/srv/Topics",            topics),
    Service::new("/rosapi/topic_type",           "rosapi_msgs/srv/TopicType",         topic_type),
    Service::new("/rosapi/topics_and_raw_types", "rosapi_msgs/srv/TopicsAndRawTypes", topics_and_raw_types),
    Service::new("/rosapi/topics_for_type",      "rosapi_msgs/srv/TopicsForType",     topics_for_type),
    Service::new("/rosapi/publishers",           "rosapi_msgs/srv/Publishers",        publishers),
    Service::new("/rosapi/subscribers",          "rosapi_msgs/srv/Subscribers",       subscribers),
    Service::new("/rosapi/services",             "rosapi_msgs/srv/Services",          services),
    Service::new("/rosapi/service_type",         "rosapi_msgs/srv/ServiceType",       service_type),
    Service::new("/rosapi/service_node",         "rosapi_msgs/srv/ServiceNode",       service_node),
    Service::new("/rosapi/nodes",                "rosapi_msgs/srv/Nodes",             nodes),
    Service::new("/rosapi/node_details",         "rosapi_msgs/srv/NodeDetails",       node_details),
    Service::new("/rosapi/get_time",             "rosapi_msgs/srv/GetTime",           get_time),
    Service::new("/rosapi/get_ros_version",      "rosapi_msgs/srv/GetROSVersion",     get_ros_version),
    Service::new("/rosapi/get_param_names",      "rosapi_msgs/srv/GetParamNames",     get_param_names),
];

/// The parameters rosapi lists (the twin runs on simulated time).
const PARAMETERS: &[&str] = &["/navtwin:use_sim_time", "/rosapi:use_sim_time"];

/// Answers the rosapi call `service` (canonical name) with its canonical
/// request; the response is canonical too (the hub renders it).
pub fn answer(graph: &dyn Graph, service: &str, request: &Value) -> Result<Value, CallError> {
    let found = SERVICES.iter().find(|s| s.name == service).ok_or_else(|| {
        CallError::NotImplemented(service.trim_start_matches("/rosapi/").to_string())
    })?;
    Ok((found.answer)(graph, request))
}

/// A string argument of the request (empty when missing).
fn arg<'a>(request: &'a Value, key: &str) -> &'a str {
    request.get(key).and_then(Value::as_str).unwrap_or("")
}

fn topics(graph: &dyn Graph, _: &Value) -> Value {
    let flavor = graph.flavor();
    let list = graph.topics();
    json!({
        "topics": list.iter().map(|t| t.name.clone()).collect::<Vec<_>>(),
        "types": list.iter().map(|t| flavor.type_name(&t.def.name)).collect::<Vec<_>>(),
    })
}

fn topics_and_raw_types(graph: &dyn Graph, _: &Value) -> Value {
    let flavor = graph.flavor();
    let list = graph.topics();
    json!({
        "topics": list.iter().map(|t| t.name.clone()).collect::<Vec<_>>(),
        "types": list.iter().map(|t| flavor.type_name(&t.def.name)).collect::<Vec<_>>(),
        "typedefs_full_text": list
            .iter()
            .map(|t| definition::full_text(registry(), &t.def.name, flavor))
            .collect::<Vec<_>>(),
    })
}

fn topic_type(graph: &dyn Graph, request: &Value) -> Value {
    let wanted = canonical(arg(request, "topic"));
    let ty = graph
        .topics()
        .into_iter()
        .find(|t| t.name == wanted)
        .map(|t| graph.flavor().type_name(&t.def.name))
        .unwrap_or_default();
    json!({ "type": ty })
}

fn topics_for_type(graph: &dyn Graph, request: &Value) -> Value {
    let wanted = registry()
        .message(arg(request, "type"))
        .map(|d| d.name.clone());
    let names: Vec<String> = graph
        .topics()
        .into_iter()
        .filter(|t| Some(&t.def.name) == wanted.as_ref())
        .map(|t| t.name)
        .collect();
    json!({ "topics": names })
}

/// The topic the request names, if anyone publishes or subscribes to it.
fn named_topic(graph: &dyn Graph, request: &Value) -> Option<TopicInfo> {
    let wanted = canonical(arg(request, "topic"));
    graph.topics().into_iter().find(|t| t.name == wanted)
}

fn publishers(graph: &dyn Graph, request: &Value) -> Value {
    let nodes = named_topic(graph, request)
        .map(|t| t.publishers)
        .unwrap_or_default();
    json!({ "publishers": nodes })
}

fn subscribers(graph: &dyn Graph, request: &Value) -> Value {
    let nodes = named_topic(graph, request)
        .map(|t| t.subscribers)
        .unwrap_or_default();
    json!({ "subscribers": nodes })
}

fn services(graph: &dyn Graph, _: &Value) -> Value {
    let names: Vec<String> = graph.services().into_iter().map(|s| s.name).collect();
    json!({ "services": names })
}

/// The service the request names, if anyone offers it.
fn named_service(graph: &dyn Graph, request: &Value) -> Option<ServiceInfo> {
    let wanted = canonical(arg(request, "service"));
    graph.services().into_iter().find(|s| s.name == wanted)
}

fn service_type(graph: &dyn Graph, request: &Value) -> Value {
    let ty = named_service(graph, request)
        .map(|s| graph.flavor().type_name(&s.def.name))
        .unwrap_or_default();
    json!({ "type": ty })
}

fn service_node(graph: &dyn Graph, request: &Value) -> Value {
    let node = named_service(graph, request)
        .map(|s| s.node)
        .unwrap_or_default();
    json!({ "node": node })
}

fn nodes(graph: &dyn Graph, _: &Value) -> Value {
    json!({ "nodes": graph.nodes() })
}

fn node_details(graph: &dyn Graph, request: &Value) -> Value {
    let node = arg(request, "node");
    let node = if node.starts_with('/') {
        node.to_string()
    } else {
        format!("/{node}")
    };
    let mut publishing = Vec::new();
    let mut subscribing = Vec::new();
    for t in graph.topics() {
        if t.publishers.contains(&node) {
            publishing.push(t.name.clone());
        }
        if t.subscribers.contains(&node) {
            subscribing.push(t.name);
        }
    }
    let services: Vec<String> = graph
        .services()
        .into_iter()
        .filter(|s| s.node == node)
        .map(|s| s.name)
        .collect();
    json!({"subscribing": subscribing, "publishing": publishing, "services": services})
}

fn get_time(graph: &dyn Graph, _: &Value) -> Value {
    // Both spellings: roslibpy 2.1's get_time reads secs/nsecs even from a
    // ROS 2 server (ros-interop.md §8).
    let t = graph.now();
    json!({"time": {"sec": t.sec, "nanosec": t.nanosec, "secs": t.sec, "nsecs": t.nanosec}})
}

fn get_ros_version(graph: &dyn Graph, _: &Value) -> Value {
    match graph.flavor() {
        Flavor::Ros1 => json!({"version": 1, "distro": "noetic"}),
        Flavor::Ros2 => json!({"version": 2, "distro": "humble"}),
    }
}

fn get_param_names(_: &dyn Graph, _: &Value) -> Value {
    json!({ "names": PARAMETERS })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosmsg::json as rosjson;

    /// A graph of one twin topic, one client topic and one twin service.
    struct Fixed;

    impl Graph for Fixed {
        fn flavor(&self) -> Flavor {
            Flavor::Ros2
        }

        fn now(&self) -> Time {
            Time::from_nanos(3_500_000_000)
        }

        fn topics(&self) -> Vec<TopicInfo> {
            let def = |ty: &str| registry().message(ty).expect("vendored");
            vec![
                TopicInfo {
                    name: "/chatter".into(),
                    def: def("std_msgs/msg/String"),
                    publishers: vec![BRIDGE_NODE.into()],
                    subscribers: vec![],
                },
                TopicInfo {
                    name: "/odom".into(),
                    def: def("nav_msgs/msg/Odometry"),
                    publishers: vec!["/navtwin".into()],
                    subscribers: vec![BRIDGE_NODE.into()],
                },
            ]
        }

        fn services(&self) -> Vec<ServiceInfo> {
            let def = registry()
                .service("std_srvs/srv/SetBool")
                .expect("vendored");
            vec![ServiceInfo {
                name: "/navtwin/set_auto_mode".into(),
                def,
                node: "/navtwin".into(),
            }]
        }
    }

    #[test]
    fn every_listed_service_answers_a_minimal_request_with_its_response_type() {
        let reg = registry();
        for s in SERVICES {
            let def = reg
                .service(s.ty)
                .unwrap_or_else(|| panic!("{} {} is not vendored", s.name, s.ty));
            assert_eq!(canonical(s.name), s.name, "listed by its canonical name");
            let request = rosjson::normalize(reg, &def.request, &json!({}), Time::default())
                .unwrap_or_else(|e| panic!("{}: {e}", s.name));
            let response = answer(&Fixed, s.name, &request)
                .unwrap_or_else(|e| panic!("{} does not answer: {e}", s.name));
            for field in &def.response.fields {
                assert!(
                    response.get(&field.name).is_some(),
                    "{} answers without {}: {response}",
                    s.name,
                    field.name
                );
            }
            rosjson::normalize(reg, &def.response, &response, Time::default())
                .unwrap_or_else(|e| panic!("{}: the answer does not fit: {e}", s.name));
        }
    }

    #[test]
    fn a_service_rosapi_does_not_list_is_not_answered() {
        let e = answer(&Fixed, "/rosapi/get_loggers", &json!({})).unwrap_err();
        assert_eq!(e.to_string(), "rosapi/get_loggers is not implemented");
    }

    #[test]
    fn nodes_are_everyone_who_publishes_subscribes_or_offers() {
        let r = answer(&Fixed, "/rosapi/nodes", &json!({})).unwrap();
        assert_eq!(
            r["nodes"],
            json!(["/navtwin", "/rosapi", "/rosbridge_websocket"])
        );
        let d = answer(&Fixed, "/rosapi/node_details", &json!({"node": "navtwin"})).unwrap();
        assert_eq!(
            d,
            json!({"publishing": ["/odom"], "subscribing": [], "services": ["/navtwin/set_auto_mode"]})
        );
    }
}
