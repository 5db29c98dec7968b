//! navtwin: a physics-simulated digital twin of a TurtleBot3 for indoor
//! navigation and geomagnetic mapping.
//!
//! The crate map, one line a module:

pub mod bag; // reading ROS 2 bags (MCAP, rosbag2 folders, SQLite) into Rust messages
pub mod bounds; // every parameter's bounds in one registry, checked when a file is read
pub mod bridge; // the rosbridge v2 server: protocol, hub, rosapi, WebSocket side
pub mod control; // followers (rotate-then-drive, pure pursuit), obstacle stop
pub mod drive; // navtwin drive: the services against a robot over a rosbridge link
pub mod error; // one error type naming the file and field
pub mod field; // the synthetic geomagnetic field (earth + dipoles, lines, bars)
pub mod interface; // the robot's face to the services (sim or real)
pub mod interrupt; // SIGINT/SIGTERM as a flag long commands poll
pub mod live; // navtwin serve: a run paced to the wall clock, on the network
pub mod localize; // odometry, AMCL, fused and magnetic pose estimates from messages
pub mod magmap; // Gaussian-process maps of the field: exact, joint, reduced-rank, curl-free
pub mod magstudy; // the magnetic-localization studies: tracking, kidnapped, fusion, SLAM
pub mod msg; // ROS-shaped message types
pub mod noise; // seeded named random streams
pub mod panel; // the control panel: a web page served over HTTP, a rosbridge client
pub mod plan; // occupancy grid, BFS/Dijkstra/A*, path corners, planner metrics
pub mod pose; // planar poses and angles (REP-103)
pub mod record; // --mcap: runs written as ROS 2 bags (MCAP, CDR)
pub mod replay; // navtwin replay: a bag fed through the services
pub mod robot; // URDF -> RobotModel (wheels, footprint, mass, sensor mounts)
pub mod rosmsg; // the one message layer: vendored definitions, JSON and CDR codecs
pub mod scenario; // scenario files, the headless runner, reports and CSV logs
pub mod shapes; // planar solids: bounds, rectangles, polygons, discs
pub mod sim; // rapier2d world, diff-drive physics, sensors, the clock
pub mod survey; // survey drives, readings in the map frame, calibration, online maps
pub mod sweep; // parameter sweeps: product, workers, shards, CSV
#[cfg(feature = "viewer")]
pub mod viewer; // Rerun recordings: .rrd, spawned or running viewer
pub mod viz; // figures (PNG)
pub mod world; // world files, map_server import, landmarks
