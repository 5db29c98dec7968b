//! The best-first search shared by Dijkstra (zero heuristic) and A*.
//!
//! The frontier is keyed by `f = g + h`: a bucket queue on the 4-connected
//! grid (see `buckets`), a radix heap on the 8-connected one (see `queue`),
//! both monotone priority queues, popping equal keys last in, first out. Every
//! estimate here is consistent, so the first time a cell is popped its cost
//! is final: later entries for it are stale and skipped, and an expanded
//! cell is never reopened. A cell is pushed again only when reached more
//! cheaply.

use crate::plan::buckets::BucketQueue;
use crate::plan::graph::{GridGraph, MOVES};
use crate::plan::metrics::Outcome;
use crate::plan::queue::{Entry, RadixHeap};
use crate::plan::workspace::PlannerWorkspace;

/// A monotone priority queue of padded cell indices.
pub(crate) trait Frontier {
    /// Bytes one entry takes.
    const ENTRY_BYTES: usize;
    /// Adds a cell.
    fn push(&mut self, key: u64, index: u32);
    /// Removes a cell with the smallest key.
    fn pop(&mut self) -> Option<u32>;
    /// Number of entries.
    fn len(&self) -> usize;
}

impl Frontier for BucketQueue {
    const ENTRY_BYTES: usize = size_of::<u32>();
    #[inline(always)]
    fn push(&mut self, key: u64, index: u32) {
        BucketQueue::push(self, key, index)
    }
    #[inline(always)]
    fn pop(&mut self) -> Option<u32> {
        BucketQueue::pop(self)
    }
    fn len(&self) -> usize {
        BucketQueue::len(self)
    }
}

impl Frontier for RadixHeap {
    const ENTRY_BYTES: usize = size_of::<Entry>();
    #[inline(always)]
    fn push(&mut self, key: u64, index: u32) {
        RadixHeap::push(self, key, index)
    }
    #[inline(always)]
    fn pop(&mut self) -> Option<u32> {
        RadixHeap::pop(self).map(|e| e.index)
    }
    fn len(&self) -> usize {
        RadixHeap::len(self)
    }
}

/// An estimate of the remaining cost from a cell to the goal, in the graph's
/// fixed-point cost units, from the cell's offset `(dx, dy)` to the goal.
pub(crate) trait Estimate {
    /// The estimate; must be consistent: never more than a move's cost plus
    /// the estimate after the move, and zero at the goal.
    fn estimate(&self, dx: i64, dy: i64) -> u64;
}

/// Searches from padded index `start` to `goal` with the estimate `h`: on
/// the 4-connected grid with a bucket queue (so `h` must return multiples of
/// `buckets::UNIT`), on the 8-connected grid with a radix heap.
pub(crate) fn search<H: Estimate, const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
    h: H,
) -> Outcome {
    let gen_ = ws.begin(graph.padded_len(), true);
    let PlannerWorkspace {
        mark,
        cost,
        heap,
        buckets,
        ..
    } = ws;
    if EIGHT {
        run::<_, _, 8>(graph, mark, cost, heap, gen_, start, goal, &h)
    } else {
        run::<_, _, 4>(graph, mark, cost, buckets, gen_, start, goal, &h)
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn run<H: Estimate, Q: Frontier, const DEGREE: usize>(
    graph: &GridGraph,
    mark: &mut [u32],
    cost: &mut [u64],
    queue: &mut Q,
    gen_: u32,
    start: usize,
    goal: usize,
    h: &H,
) -> Outcome {
    let stride = graph.stride() as u32;
    // 32-bit division: padded indices fit, and it is much cheaper than 64-bit.
    let xy = |i: usize| (((i as u32) % stride) as i64, ((i as u32) / stride) as i64);
    let (gx, gy) = xy(goal);
    let mut out = Outcome::default();
    mark[start] = PlannerWorkspace::reached(gen_, 0);
    cost[start] = 0;
    let (sx, sy) = xy(start);
    queue.push(h.estimate(gx - sx, gy - sy), start as u32);
    out.frontier_peak = 1;
    while let Some(index) = queue.pop() {
        let u = index as usize;
        if PlannerWorkspace::is_expanded(mark[u], gen_) {
            continue;
        }
        mark[u] |= PlannerWorkspace::EXPANDED;
        out.expanded += 1;
        if u == goal {
            out.found = true;
            break;
        }
        let g = cost[u];
        let (ux, uy) = xy(u);
        for (k, &(dx, dy)) in MOVES.iter().enumerate().take(DEGREE) {
            if !graph.can_move(u, k) {
                continue;
            }
            let v = u.wrapping_add_signed(graph.offsets[k]);
            let ng = g + graph.costs[k];
            if PlannerWorkspace::is_reached(mark[v], gen_) && ng >= cost[v] {
                continue;
            }
            mark[v] = PlannerWorkspace::reached(gen_, k);
            cost[v] = ng;
            let hv = h.estimate(gx - (ux + dx), gy - (uy + dy));
            queue.push(ng + hv, v as u32);
        }
        out.frontier_peak = out.frontier_peak.max(queue.len());
    }
    out.frontier_entry_bytes = Q::ENTRY_BYTES;
    out.per_cell_bytes = size_of::<u32>() + size_of::<u64>();
    out
}
