//! Dijkstra's algorithm: best-first by cost from the start alone (A* with a
//! zero estimate). Optimal for any non-negative move costs, so on both the
//! 4- and 8-connected grids.

use crate::services::plan::best_first::{self, Estimate};
use crate::services::plan::graph::GridGraph;
use crate::services::plan::metrics::Outcome;
use crate::services::plan::workspace::PlannerWorkspace;

struct Zero;

impl Estimate for Zero {
    const ZERO: bool = true;
    #[inline(always)]
    fn estimate(&self, _dx: i64, _dy: i64) -> u64 {
        0
    }
}

/// Searches from padded index `start` to `goal`.
pub(crate) fn search<const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
) -> Outcome {
    best_first::search::<Zero, EIGHT>(graph, ws, start, goal, Zero)
}
