//! navtwin: a physics-simulated digital twin of a TurtleBot3 for indoor
//! navigation and geomagnetic mapping.
//!
//! The crate map, one line a module:

pub mod error; // one error type naming the file and field
pub mod plan; // occupancy grid, BFS/Dijkstra/A*, path corners, planner metrics
pub mod pose; // planar poses and angles (REP-103)
pub mod shapes; // planar solids: bounds, rectangles, polygons, discs
