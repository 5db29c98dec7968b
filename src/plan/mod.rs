//! Path planning on an occupancy grid: the grid and its rasterisation from
//! world geometry, BFS, Dijkstra and A* on a 4- or 8-connected grid graph,
//! path corners, and the metrics the planners are compared on.
//!
//! ```
//! use navtwin::plan::{Algorithm, Cell, Connectivity, OccupancyGrid, Planner, FREE};
//! let grid = OccupancyGrid::new(10, 10, 0.05, 0.0, 0.0, FREE).unwrap();
//! let mut planner = Planner::new(&grid, Connectivity::Four);
//! let plan = planner.plan(Algorithm::Bfs, Cell::new(0, 0), Cell::new(9, 9)).unwrap();
//! assert_eq!(plan.cells.len(), 19);
//! ```

pub mod astar; // A* and its heuristics
mod best_first; // the heap search shared by Dijkstra and A*
pub mod bfs; // breadth-first search
mod buckets; // the bucket queue of the 4-connected best-first searches
pub mod compare; // the planner comparison table
pub mod corners; // path corners: ends and turns
pub mod dijkstra; // Dijkstra's algorithm
pub mod failure; // why a plan could not be made
mod fifo; // the ring-buffer queue of breadth-first search
pub mod goal; // destinations: landmark, point, field extremes
pub mod graph; // the searchable grid graph, connectivity, move costs
pub mod grid; // the occupancy grid (nav_msgs/OccupancyGrid)
pub mod metrics; // the plan result: path, length, expanded, time, memory
pub mod planner; // planners by name, request checks, dispatch
mod queue; // the radix heap (monotone priority queue) of the best-first searches
pub mod raster; // shapes → grid, inflation
pub mod request; // a planning request: load, resolve goals, compare
pub mod study; // random-pair planner study: CSV and figures
pub mod waypoints; // taut waypoints for followers (line of sight)
pub mod workspace; // reusable search buffers
pub mod world_grid; // a world's inflated grid and its map_server export

pub use astar::Heuristic;
pub use corners::corners;
pub use failure::{Endpoint, PlanError};
pub use graph::{Connectivity, GridGraph};
pub use grid::{Cell, FREE, INFLATED, OCCUPIED, OccupancyGrid, UNKNOWN};
pub use metrics::{Plan, SearchMemory};
pub use planner::{Algorithm, Planner};
pub use raster::{DEFAULT_RESOLUTION, inflate, rasterize};
pub use workspace::PlannerWorkspace;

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
