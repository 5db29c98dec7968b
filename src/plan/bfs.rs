//! Breadth-first search: the frontier is a FIFO queue, so cells are
//! expanded in order of their number of moves from the start. Optimal on the
//! 4-connected unit-cost grid (every move costs the same).

use crate::plan::graph::GridGraph;
use crate::plan::metrics::Outcome;
use crate::plan::workspace::PlannerWorkspace;

/// Searches from padded index `start` to `goal`. The goal test is made when a
/// cell is expanded (dequeued), as for the other planners, so expanded-node
/// counts compare like for like.
pub(crate) fn search<const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
) -> Outcome {
    let gen_ = ws.begin(graph.padded_len(), false);
    let degree = if EIGHT { 8 } else { 4 };
    let mut out = Outcome::default();
    ws.mark[start] = PlannerWorkspace::reached(gen_, 0);
    ws.queue.push_back(start as u32);
    out.frontier_peak = 1;
    while let Some(u) = ws.queue.pop_front() {
        let u = u as usize;
        ws.mark[u] |= PlannerWorkspace::EXPANDED;
        out.expanded += 1;
        if u == goal {
            out.found = true;
            break;
        }
        for k in 0..degree {
            if !graph.can_move(u, k) {
                continue;
            }
            let v = u.wrapping_add_signed(graph.offsets[k]);
            if PlannerWorkspace::is_reached(ws.mark[v], gen_) {
                continue;
            }
            ws.mark[v] = PlannerWorkspace::reached(gen_, k);
            ws.queue.push_back(v as u32);
        }
        out.frontier_peak = out.frontier_peak.max(ws.queue.len());
    }
    out.frontier_entry_bytes = size_of::<u32>();
    out.per_cell_bytes = size_of::<u32>();
    out
}
