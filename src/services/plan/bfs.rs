//! Breadth-first search: the frontier is a FIFO queue, so cells are
//! expanded in order of their number of moves from the start. Optimal on the
//! 4-connected unit-cost grid (every move costs the same).

use crate::services::plan::graph::GridGraph;
use crate::services::plan::metrics::Outcome;
use crate::services::plan::workspace::PlannerWorkspace;

/// Searches from padded index `start` to `goal`. The goal test is made when a
/// cell is expanded (dequeued), as for the other planners, so expanded-node
/// counts compare like for like.
pub(crate) fn search<const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
) -> Outcome {
    let generation = ws.begin(graph);
    let degree = if EIGHT { 8 } else { 4 };
    let first = PlannerWorkspace::reached(generation, 0);
    let PlannerWorkspace { mark, queue, .. } = ws;
    let mut out = Outcome::default();
    mark[start] = first;
    queue.push(start as u32);
    out.frontier_peak = 1;
    while let Some(u) = queue.pop() {
        let u = u as usize;
        mark[u] |= PlannerWorkspace::EXPANDED;
        out.expanded += 1;
        if u == goal {
            out.found = true;
            break;
        }
        for k in 0..degree {
            let v = u.wrapping_add_signed(graph.offsets[k]);
            // Blocked cells compare as reached; diagonals also need their sides.
            if mark[v] >= first || (k >= 4 && !graph.can_move(u, k)) {
                continue;
            }
            mark[v] = PlannerWorkspace::reached(generation, k);
            queue.push(v as u32);
        }
        out.frontier_peak = out.frontier_peak.max(queue.len());
    }
    out.frontier_entry_bytes = size_of::<u32>();
    out.per_cell_bytes = size_of::<u8>();
    out
}
