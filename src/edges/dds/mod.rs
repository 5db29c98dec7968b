//! The twin as a native ROS 2 participant over DDS/RTPS (RustDDS), beside
//! rosbridge: ROS 2 names mangled as the RMWs do ([`names`]), each topic's
//! QoS as the real node sets it ([`qos`]), samples as the CDR bytes
//! [`crate::rosmsg`] encodes ([`raw`]), services with both RMWs' request
//! identities ([`request_id`]), the node table of `ros_discovery_info`
//! ([`graph`]), ROS 2's domain and localhost conventions ([`network`]), one
//! participant on its own thread ([`participant`]), the twin's side of it
//! ([`twin`]) and a drive's link to a robot on the graph ([`link`]).

pub mod graph;
pub mod link;
pub mod names;
pub mod network;
pub mod participant;
pub mod qos;
pub mod raw;
pub mod request_id;
pub mod twin;
