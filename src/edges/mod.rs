//! The edges layer: the twin and its services meeting the outside world,
//! each a peer of the others over the same messages and the same `Robot`
//! seam ([`crate::run::robot::Robot`]) — the ROS graph's names and topics,
//! rosbridge, DDS (the ROS 2 graph natively), `navtwin serve`, a robot over
//! a link (`navtwin drive`), MCAP bags written and read (`--mcap`,
//! `navtwin replay`), the control panel, Rerun. It may use every layer
//! below it.

pub mod bag; // reading ROS 2 bags (MCAP, rosbag2 folders, SQLite) into Rust messages
pub mod bridge; // the rosbridge v2 protocol: hub, rosapi, server and client
pub mod dds; // a native ROS 2 participant over DDS: serve --ros2, drive --ros2
pub mod drive; // navtwin drive: the services against a robot over rosbridge or DDS
pub mod panel; // the control panel: a web page served over HTTP, a rosbridge client
pub mod record; // --mcap: runs written as ROS 2 bags (MCAP, CDR)
pub mod replay; // navtwin replay: a bag fed through the services
pub mod ros; // the run as a ROS graph: names, topics, nodes, the publisher
pub mod serve; // navtwin serve: a run paced to the wall clock, on the network
#[cfg(feature = "viewer")]
pub mod viewer; // Rerun recordings: .rrd, spawned or running viewer
