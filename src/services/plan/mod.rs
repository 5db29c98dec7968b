//! Path planning on an occupancy grid ([`crate::world::grid`]): BFS,
//! Dijkstra and A* on a 4- or 8-connected grid graph, path corners, goals,
//! and the metrics the planners are compared on.
//!
//! ```
//! use navtwin::services::plan::{Algorithm, Connectivity, Planner};
//! use navtwin::world::grid::{Cell, FREE, OccupancyGrid};
//! let grid = OccupancyGrid::new(10, 10, 0.05, 0.0, 0.0, FREE).unwrap();
//! let mut planner = Planner::new(&grid, Connectivity::Four);
//! let plan = planner.plan(Algorithm::Bfs, Cell::new(0, 0), Cell::new(9, 9)).unwrap();
//! assert_eq!(plan.cells.len(), 19);
//! ```

pub mod algorithm; // the algorithms by name, and where each is optimal
pub mod astar; // A* and its heuristics
mod best_first; // the heap search shared by Dijkstra and A*
pub mod bfs; // breadth-first search
mod buckets; // the bucket queue of the 4-connected best-first searches
pub mod corners; // path corners: ends and turns
pub mod dijkstra; // Dijkstra's algorithm
pub mod failure; // why a plan could not be made
mod fifo; // the ring-buffer queue of breadth-first search
pub mod goal; // destinations: landmark, point, field extremes
pub mod graph; // the searchable grid graph, connectivity, move costs
pub mod heuristic; // A*'s estimates of the cost to go, in fixed point
pub mod metrics; // the plan result: path, length, expanded, time, memory
pub mod planner; // planners by name, request checks, dispatch
mod queue; // the radix heap (monotone priority queue) of the best-first searches
pub mod waypoints; // taut waypoints for followers (line of sight)
pub mod workspace; // reusable search buffers

pub use algorithm::Algorithm;
pub use corners::corners;
pub use failure::{Endpoint, PlanError};
pub use graph::{Connectivity, GridGraph};
pub use heuristic::Heuristic;
pub use metrics::{Plan, SearchMemory};
pub use planner::Planner;
pub use workspace::PlannerWorkspace;

use crate::world::grid::{Cell, OccupancyGrid};

/// Plans once on `grid`: builds the graph and a workspace, then searches.
/// For many plans on one map, keep a [`Planner`] instead.
pub fn plan(
    grid: &OccupancyGrid,
    algorithm: Algorithm,
    connectivity: Connectivity,
    start: Cell,
    goal: Cell,
) -> Result<Plan, PlanError> {
    Planner::new(grid, connectivity).plan(algorithm, start, goal)
}
