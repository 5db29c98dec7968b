//! Choosing a planner by name and running it: request checks, dispatch,
//! path read-back and the metrics.

use std::time::Instant;

use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::astar;
use crate::services::plan::failure::{Endpoint, PlanError};
use crate::services::plan::graph::{Connectivity, GridGraph, MOVES};
use crate::services::plan::metrics::{Outcome, Plan, SearchMemory};
use crate::services::plan::workspace::PlannerWorkspace;
use crate::services::plan::{bfs, dijkstra};
use crate::world::grid::{Cell, INFLATED, OccupancyGrid, UNKNOWN};

impl GridGraph {
    /// Plans from `start` to `goal` (cells) with `algorithm`, reusing `ws`.
    pub fn plan(
        &self,
        ws: &mut PlannerWorkspace,
        algorithm: Algorithm,
        start: Cell,
        goal: Cell,
    ) -> Result<Plan, PlanError> {
        let connectivity = self.connectivity();
        if !algorithm.supports(connectivity) {
            return Err(PlanError::Unsupported {
                algorithm,
                connectivity,
            });
        }
        self.check(Endpoint::Start, start)?;
        self.check(Endpoint::Goal, goal)?;
        let began = Instant::now();
        let (s, t) = (self.padded(start), self.padded(goal));
        let eight = connectivity == Connectivity::Eight;
        let out: Outcome = match (algorithm, eight) {
            (Algorithm::Bfs, false) => bfs::search::<false>(self, ws, s, t),
            (Algorithm::Bfs, true) => bfs::search::<true>(self, ws, s, t),
            (Algorithm::Dijkstra, false) => dijkstra::search::<false>(self, ws, s, t),
            (Algorithm::Dijkstra, true) => dijkstra::search::<true>(self, ws, s, t),
            (Algorithm::AStar(h), false) => astar::search::<false>(self, ws, s, t, h),
            (Algorithm::AStar(h), true) => astar::search::<true>(self, ws, s, t, h),
        };
        if !out.found {
            return Err(PlanError::NoPath {
                start,
                goal,
                expanded: out.expanded,
            });
        }
        let (cells, diagonals) = self.read_back(ws, s, t);
        let time = began.elapsed();
        let straight = cells.len() - 1 - diagonals;
        let length_cells = straight as f64 + diagonals as f64 * std::f64::consts::SQRT_2;
        let grid = self.grid();
        Ok(Plan {
            algorithm,
            connectivity,
            points: cells.iter().map(|&c| grid.cell_center(c)).collect(),
            cells,
            length_cells,
            length_m: length_cells * grid.resolution(),
            expanded: out.expanded,
            time,
            memory: SearchMemory {
                per_cell_bytes: out.per_cell_bytes * self.padded_len(),
                frontier_peak_bytes: out.frontier_peak * out.frontier_entry_bytes,
            },
        })
    }

    /// Plans between two map-frame points (metres), each taken to the cell
    /// that contains it.
    pub fn plan_points(
        &self,
        ws: &mut PlannerWorkspace,
        algorithm: Algorithm,
        start: (f64, f64),
        goal: (f64, f64),
    ) -> Result<Plan, PlanError> {
        let s = self.point_cell(Endpoint::Start, start)?;
        let g = self.point_cell(Endpoint::Goal, goal)?;
        self.plan(ws, algorithm, s, g)
    }

    fn point_cell(&self, endpoint: Endpoint, p: (f64, f64)) -> Result<Cell, PlanError> {
        let grid = self.grid();
        grid.world_to_cell(p.0, p.1).ok_or_else(|| {
            let (ox, oy) = grid.origin();
            let r = grid.resolution();
            PlanError::PointOutside {
                endpoint,
                point: p,
                extent: (
                    ox,
                    oy,
                    ox + grid.width() as f64 * r,
                    oy + grid.height() as f64 * r,
                ),
            }
        })
    }

    fn check(&self, endpoint: Endpoint, cell: Cell) -> Result<(), PlanError> {
        let grid = self.grid();
        let Some(value) = grid.get(cell) else {
            return Err(PlanError::CellOutside {
                endpoint,
                cell,
                size: (grid.width(), grid.height()),
            });
        };
        if self.is_open(cell) {
            return Ok(());
        }
        let reason = match value {
            UNKNOWN => "unknown",
            INFLATED => "inflated (too close to an obstacle)",
            _ => "occupied",
        };
        Err(PlanError::Blocked {
            endpoint,
            cell,
            center: grid.cell_center(cell),
            reason,
            nearest: grid
                .nearest_traversable(cell)
                .map(|c| (c, grid.cell_center(c))),
        })
    }

    /// Follows the parent moves back from `goal`; returns the cells start to
    /// goal and the number of diagonal moves.
    fn read_back(&self, ws: &PlannerWorkspace, start: usize, goal: usize) -> (Vec<Cell>, usize) {
        let mut cells = vec![self.unpadded(goal)];
        let mut diagonals = 0;
        let mut v = goal;
        while v != start {
            let k = PlannerWorkspace::parent_move(ws.mark[v]);
            if MOVES[k].0 != 0 && MOVES[k].1 != 0 {
                diagonals += 1;
            }
            v = v.wrapping_add_signed(-self.offsets[k]);
            cells.push(self.unpadded(v));
        }
        cells.reverse();
        (cells, diagonals)
    }
}

/// A grid graph with its own workspace: the simple way to plan many paths
/// on one map.
#[derive(Debug, Clone)]
pub struct Planner {
    graph: GridGraph,
    workspace: PlannerWorkspace,
}

impl Planner {
    /// A planner over `grid` with the given connectivity.
    pub fn new(grid: &OccupancyGrid, connectivity: Connectivity) -> Self {
        Planner {
            graph: GridGraph::new(grid, connectivity),
            workspace: PlannerWorkspace::new(),
        }
    }

    /// The graph searched.
    pub fn graph(&self) -> &GridGraph {
        &self.graph
    }

    /// Plans between two cells.
    pub fn plan(
        &mut self,
        algorithm: Algorithm,
        start: Cell,
        goal: Cell,
    ) -> Result<Plan, PlanError> {
        self.graph.plan(&mut self.workspace, algorithm, start, goal)
    }

    /// Plans between two map-frame points, metres.
    pub fn plan_points(
        &mut self,
        algorithm: Algorithm,
        start: (f64, f64),
        goal: (f64, f64),
    ) -> Result<Plan, PlanError> {
        self.graph
            .plan_points(&mut self.workspace, algorithm, start, goal)
    }

    /// The cells the last search expanded (for figures).
    pub fn expanded_cells(&self) -> Vec<Cell> {
        self.workspace.expanded_cells(&self.graph)
    }
}
