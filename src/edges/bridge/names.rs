//! Names as ROS resolves them, shared by the hub and rosapi: topic and
//! service names from the root namespace, and the node the bridge's own
//! clients are listed under.

/// The node name clients' topics and services are listed under.
pub const BRIDGE_NODE: &str = "/rosbridge_websocket";

/// Topic and service names as ROS resolves them from the root namespace:
/// `scan` and `/scan` are one topic.
pub fn canonical(name: &str) -> String {
    let trimmed = name.trim().trim_end_matches('/');
    if trimmed.starts_with('/') {
        trimmed.to_string()
    } else {
        format!("/{trimmed}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_from_the_root() {
        assert_eq!(canonical("scan"), "/scan");
        assert_eq!(canonical(" /scan/ "), "/scan");
        assert_eq!(canonical("/navtwin/go_to"), "/navtwin/go_to");
    }
}
