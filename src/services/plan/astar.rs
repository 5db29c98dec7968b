//! A*: best-first by cost so far plus an admissible, consistent estimate of
//! the cost to go, so it expands no more cells than Dijkstra and returns the
//! same optimal length.

use crate::services::plan::best_first::{self, Estimate};
use crate::services::plan::graph::GridGraph;
use crate::services::plan::heuristic::{Heuristic, fixed, units4};
use crate::services::plan::metrics::Outcome;
use crate::services::plan::workspace::PlannerWorkspace;

macro_rules! estimate_type {
    ($name:ident, $f:ident, $h:expr) => {
        struct $name;
        impl Estimate for $name {
            #[inline(always)]
            fn estimate(&self, dx: i64, dy: i64) -> u64 {
                $f($h, dx, dy)
            }
        }
    };
}

estimate_type!(Manhattan4, units4, Heuristic::Manhattan);
estimate_type!(Euclidean4, units4, Heuristic::Euclidean);
estimate_type!(Octile4, units4, Heuristic::Octile);
estimate_type!(Euclidean8, fixed, Heuristic::Euclidean);
estimate_type!(Octile8, fixed, Heuristic::Octile);
estimate_type!(Manhattan8, fixed, Heuristic::Manhattan);

/// Searches from padded index `start` to `goal` with heuristic `h`.
pub(crate) fn search<const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
    h: Heuristic,
) -> Outcome {
    use best_first::search as bf;
    match (h, EIGHT) {
        (Heuristic::Manhattan, false) => bf::<_, false>(graph, ws, start, goal, Manhattan4),
        (Heuristic::Euclidean, false) => bf::<_, false>(graph, ws, start, goal, Euclidean4),
        (Heuristic::Octile, false) => bf::<_, false>(graph, ws, start, goal, Octile4),
        (Heuristic::Manhattan, true) => bf::<_, true>(graph, ws, start, goal, Manhattan8),
        (Heuristic::Euclidean, true) => bf::<_, true>(graph, ws, start, goal, Euclidean8),
        (Heuristic::Octile, true) => bf::<_, true>(graph, ws, start, goal, Octile8),
    }
}
