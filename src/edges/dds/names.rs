//! ROS 2 names as the RMWs put them on DDS (ros-interop.md §9): topic
//! `/scan` is `rt/scan`; service `/navtwin/go_to` is the pair
//! `rq/navtwin/go_toRequest` and `rr/navtwin/go_toReply`; type
//! `sensor_msgs/msg/LaserScan` is `sensor_msgs::msg::dds_::LaserScan_`, a
//! service's parts `navtwin_msgs::srv::dds_::GoTo_Request_` and
//! `…::GoTo_Response_`.

/// The DDS topic of a ROS topic (a full name, `/scan`).
pub fn topic(full: &str) -> String {
    format!("rt/{}", full.trim_start_matches('/'))
}

/// The DDS topic a service's requests go on.
pub fn request_topic(full: &str) -> String {
    format!("rq/{}Request", full.trim_start_matches('/'))
}

/// The DDS topic a service's replies go on.
pub fn reply_topic(full: &str) -> String {
    format!("rr/{}Reply", full.trim_start_matches('/'))
}

/// The DDS type of a message (`pkg/msg/Name`).
pub fn message_type(full: &str) -> String {
    let (pkg, name) = split(full);
    format!("{pkg}::msg::dds_::{name}_")
}

/// The DDS type of a service's request (`pkg/srv/Name`).
pub fn request_type(full: &str) -> String {
    let (pkg, name) = split(full);
    format!("{pkg}::srv::dds_::{name}_Request_")
}

/// The DDS type of a service's response.
pub fn response_type(full: &str) -> String {
    let (pkg, name) = split(full);
    format!("{pkg}::srv::dds_::{name}_Response_")
}

/// A node's full name split as `ros_discovery_info` carries it:
/// `/tb3_0/amcl` → (`/tb3_0`, `amcl`), `/amcl` → (`/`, `amcl`).
pub fn node_parts(full: &str) -> (String, String) {
    match full.rsplit_once('/') {
        Some(("", name)) => ("/".into(), name.to_string()),
        Some((ns, name)) => (ns.to_string(), name.to_string()),
        None => ("/".into(), full.to_string()),
    }
}

/// `pkg/kind/Name` → (`pkg`, `Name`); a name without a kind keeps its parts.
fn split(full: &str) -> (&str, &str) {
    let mut parts = full.split('/');
    let pkg = parts.next().unwrap_or("");
    let name = parts.next_back().unwrap_or("");
    (pkg, name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_mangled_as_the_rmws_do() {
        assert_eq!(topic("/scan"), "rt/scan");
        assert_eq!(topic("/tb3_0/scan"), "rt/tb3_0/scan");
        assert_eq!(request_topic("/navtwin/go_to"), "rq/navtwin/go_toRequest");
        assert_eq!(reply_topic("/navtwin/go_to"), "rr/navtwin/go_toReply");
        assert_eq!(
            message_type("sensor_msgs/msg/LaserScan"),
            "sensor_msgs::msg::dds_::LaserScan_"
        );
        assert_eq!(
            request_type("navtwin_msgs/srv/GoTo"),
            "navtwin_msgs::srv::dds_::GoTo_Request_"
        );
        assert_eq!(
            response_type("std_srvs/srv/SetBool"),
            "std_srvs::srv::dds_::SetBool_Response_"
        );
        assert_eq!(node_parts("/amcl"), ("/".into(), "amcl".into()));
        assert_eq!(node_parts("/tb3_0/amcl"), ("/tb3_0".into(), "amcl".into()));
    }
}
