//! The services layer (DESIGN §2): what would run on the robot — planners,
//! followers and the obstacle stop, localizers, field maps, survey drives
//! and the mission that ties them together. They see messages, the clock
//! and the truth-free [`crate::world::World`] only: nothing here can name
//! the simulator or the evaluation.

pub mod control; // followers (rotate-then-drive, pure pursuit), obstacle stop, teleop, the navigator
pub mod fleet; // several robots' goals at once: prioritised space-time planning, precedence while driving
pub mod localize; // odometry, AMCL, fused and magnetic pose estimates from messages
pub mod magmap; // Gaussian-process maps of the field: exact, joint, reduced-rank, curl-free
pub mod mission; // a navigation run's services: localizer, navigator, goals, survey, online map
pub mod plan; // BFS/Dijkstra/A* on the occupancy grid, path corners, goals
pub mod survey; // survey drives, readings in the map frame, the online map
