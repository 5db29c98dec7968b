//! The best-first search shared by Dijkstra (zero heuristic) and A*.
//!
//! The frontier is keyed by `f = g + h`: a bucket queue on the 4-connected
//! grid (see `buckets`), a radix heap on the 8-connected one (see `queue`),
//! both monotone priority queues, popping equal keys last in, first out. Every
//! estimate here is consistent, so the first time a cell is popped its cost
//! is final: later entries for it are stale and skipped, and an expanded
//! cell is never reopened. A cell is pushed again only when reached more
//! cheaply.

use crate::services::plan::buckets::UNITS_PER_MOVE;
use crate::services::plan::graph::{GridGraph, MOVES};
use crate::services::plan::metrics::Outcome;
use crate::services::plan::queue::Entry;
use crate::services::plan::workspace::{PlannerWorkspace, sized};

/// An estimate of the remaining cost from a cell to the goal, from the
/// cell's offset `(dx, dy)` to the goal: on the 4-connected grid in the
/// bucket queue's key units (1/[`UNITS_PER_MOVE`] of a move), on the
/// 8-connected grid in the graph's fixed-point cost units.
pub(crate) trait Estimate {
    /// Whether the estimate is zero everywhere (Dijkstra).
    const ZERO: bool = false;
    /// The estimate; must be consistent: never more than a move's cost plus
    /// the estimate after the move, and zero at the goal.
    fn estimate(&self, dx: i64, dy: i64) -> u64;
}

/// Searches from padded index `start` to `goal` with the estimate `h`.
pub(crate) fn search<H: Estimate, const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
    h: H,
) -> Outcome {
    if EIGHT {
        search8(graph, ws, start, goal, &h)
    } else {
        search4(graph, ws, start, goal, &h)
    }
}

/// The 4-connected search: every move costs one, keys are
/// `g · UNITS_PER_MOVE + h` in a bucket queue.
///
/// No per-cell cost is kept in full. A cell's `g` when it is expanded comes
/// from its key (`(f − h) / UNITS_PER_MOVE`). A cell is only ever reached
/// from expanded cells, whose `g` is final, and any two neighbours of a cell
/// are at most two moves apart, so two `g`s offered to one cell differ by at
/// most 2: comparing them modulo 256 (`steps`, one byte) is exact. With a
/// zero estimate (Dijkstra) the first `g` offered is already the least, so
/// not even that byte is needed.
#[inline(always)]
fn search4<H: Estimate>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
    h: &H,
) -> Outcome {
    let len = graph.padded_len();
    let generation = ws.begin(graph);
    let first = PlannerWorkspace::reached(generation, 0);
    let PlannerWorkspace {
        mark,
        steps,
        buckets,
        ..
    } = ws;
    let steps = if H::ZERO {
        &mut [][..]
    } else {
        sized(steps, len)
    };
    let (gx, gy) = graph.xy(goal);
    let (sx, sy) = graph.xy(start);
    let mut out = Outcome::default();
    mark[start] = first;
    if !H::ZERO {
        steps[start] = 0;
    }
    let key = h.estimate(gx - sx, gy - sy);
    buckets.clear(key);
    buckets.push(key, start as u32);
    out.frontier_peak = 1;
    while let Some((key, index)) = buckets.pop() {
        let u = index as usize;
        let m = mark[u];
        if m & PlannerWorkspace::EXPANDED != 0 {
            continue; // stale: u was pushed again more cheaply and expanded
        }
        mark[u] = m | PlannerWorkspace::EXPANDED;
        out.expanded += 1;
        if u == goal {
            out.found = true;
            break;
        }
        let (ux, uy) = graph.xy(u);
        let g = (key - h.estimate(gx - ux, gy - uy)) / UNITS_PER_MOVE + 1;
        for (k, &(dx, dy)) in MOVES.iter().enumerate().take(4) {
            let v = u.wrapping_add_signed(graph.offsets[k]);
            let mv = mark[v];
            if mv >= first {
                // Reached before (or blocked, which has the expanded bit):
                // only a not yet expanded cell offered a smaller g reopens.
                if H::ZERO
                    || mv & PlannerWorkspace::EXPANDED != 0
                    || (g as u8).wrapping_sub(steps[v]) as i8 >= 0
                {
                    continue;
                }
            }
            mark[v] = PlannerWorkspace::reached(generation, k);
            if !H::ZERO {
                steps[v] = g as u8;
            }
            let key = g * UNITS_PER_MOVE + h.estimate(gx - ux - dx, gy - uy - dy);
            buckets.push(key, v as u32);
        }
        out.frontier_peak = out.frontier_peak.max(buckets.len());
    }
    out.frontier_entry_bytes = size_of::<u32>();
    out.per_cell_bytes = size_of::<u8>() + if H::ZERO { 0 } else { size_of::<u8>() };
    out
}

/// The 8-connected search: fixed-point costs (`u64`) in a radix heap.
#[inline(always)]
fn search8<H: Estimate>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
    h: &H,
) -> Outcome {
    let len = graph.padded_len();
    let generation = ws.begin(graph);
    let PlannerWorkspace {
        mark, cost, heap, ..
    } = ws;
    let cost = sized(cost, len);
    let (gx, gy) = graph.xy(goal);
    let (sx, sy) = graph.xy(start);
    let mut out = Outcome::default();
    mark[start] = PlannerWorkspace::reached(generation, 0);
    cost[start] = 0;
    heap.push(h.estimate(gx - sx, gy - sy), start as u32);
    out.frontier_peak = 1;
    while let Some(Entry { index, .. }) = heap.pop() {
        let u = index as usize;
        if PlannerWorkspace::is_expanded(mark[u], generation) {
            continue;
        }
        mark[u] |= PlannerWorkspace::EXPANDED;
        out.expanded += 1;
        if u == goal {
            out.found = true;
            break;
        }
        let g = cost[u];
        let (ux, uy) = graph.xy(u);
        for (k, &(dx, dy)) in MOVES.iter().enumerate() {
            if !graph.can_move(u, k) {
                continue;
            }
            let v = u.wrapping_add_signed(graph.offsets[k]);
            let ng = g + graph.costs[k];
            if PlannerWorkspace::is_reached(mark[v], generation) && ng >= cost[v] {
                continue;
            }
            mark[v] = PlannerWorkspace::reached(generation, k);
            cost[v] = ng;
            heap.push(ng + h.estimate(gx - ux - dx, gy - uy - dy), v as u32);
        }
        out.frontier_peak = out.frontier_peak.max(heap.len());
    }
    out.frontier_entry_bytes = size_of::<Entry>();
    out.per_cell_bytes = size_of::<u8>() + size_of::<u64>();
    out
}
