//! The best-first search shared by Dijkstra (zero heuristic) and A*.
//!
//! The frontier is a binary max-heap of packed `u128` keys
//! `(!f, g, !index)`: the entry popped first has the smallest `f = g + h`,
//! then the largest `g` (the one closest to the goal), then the smallest
//! cell index. That is the deterministic tie-break; packing it into one
//! integer keeps heap entries at 16 bytes and comparisons to one instruction.
//! Stale entries (a cell reached again more cheaply) are skipped on pop.

use crate::plan::graph::GridGraph;
use crate::plan::metrics::Outcome;
use crate::plan::workspace::PlannerWorkspace;

const MASK48: u64 = (1 << 48) - 1;

/// An estimate of the remaining cost from a cell to the goal, in the graph's
/// fixed-point cost units, from the cell's offset `(dx, dy)` to the goal.
pub(crate) trait Estimate {
    /// The estimate; must never exceed the true remaining cost.
    fn estimate(&self, dx: i64, dy: i64) -> u64;
}

#[inline(always)]
fn pack(f: u64, g: u64, index: usize) -> u128 {
    (((MASK48 - f.min(MASK48)) as u128) << 80)
        | ((g as u128) << 32)
        | (u32::MAX - index as u32) as u128
}

#[inline(always)]
fn unpack(key: u128) -> (u64, usize) {
    (
        ((key >> 32) as u64) & MASK48,
        (u32::MAX - key as u32) as usize,
    )
}

/// Searches from padded index `start` to `goal` with the estimate `h`.
pub(crate) fn search<H: Estimate, const EIGHT: bool>(
    graph: &GridGraph,
    ws: &mut PlannerWorkspace,
    start: usize,
    goal: usize,
    h: &H,
) -> Outcome {
    let reached = ws.begin(graph.padded_len(), true);
    let expanded_mark = reached + 1;
    let degree = if EIGHT { 8 } else { 4 };
    let stride = graph.stride() as i64;
    let (gx, gy) = ((goal as i64) % stride, (goal as i64) / stride);
    let mut out = Outcome::default();
    ws.mark[start] = reached;
    ws.cost[start] = 0;
    let (sx, sy) = ((start as i64) % stride, (start as i64) / stride);
    ws.heap.push(pack(h.estimate(gx - sx, gy - sy), 0, start));
    out.frontier_peak = 1;
    while let Some(key) = ws.heap.pop() {
        let (g, u) = unpack(key);
        if g > ws.cost[u] {
            continue;
        }
        ws.mark[u] = expanded_mark;
        out.expanded += 1;
        if u == goal {
            out.found = true;
            break;
        }
        let (ux, uy) = ((u as i64) % stride, (u as i64) / stride);
        for k in 0..degree {
            if !graph.can_move(u, k) {
                continue;
            }
            let v = u.wrapping_add_signed(graph.offsets[k]);
            let ng = g + graph.costs[k];
            if ws.mark[v] >= reached {
                if ng >= ws.cost[v] {
                    continue;
                }
                // Re-opens an expanded cell if a cheaper way appears (only
                // possible with an inconsistent estimate; ours are consistent).
                ws.mark[v] = reached;
            } else {
                ws.mark[v] = reached;
            }
            ws.cost[v] = ng;
            ws.parent[v] = k as u8;
            let (dx, dy) = crate::plan::graph::MOVES[k];
            let hv = h.estimate(gx - (ux + dx), gy - (uy + dy));
            ws.heap.push(pack(ng + hv, ng, v));
        }
        out.frontier_peak = out.frontier_peak.max(ws.heap.len());
    }
    out.frontier_entry_bytes = size_of::<u128>();
    out.per_cell_bytes = size_of::<u32>() + size_of::<u8>() + size_of::<u64>();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_orders_by_f_then_deeper_g_then_index() {
        let a = pack(10, 3, 7);
        assert!(pack(9, 0, 100) > a);
        assert!(pack(10, 4, 100) > a);
        assert!(pack(10, 3, 6) > a);
        assert_eq!(unpack(pack(12, 5, 42)), (5, 42));
    }
}
