//! Search buffers reused across plans, so a query allocates nothing once
//! the buffers have grown to the grid's size.

use std::collections::VecDeque;

use crate::plan::buckets::BucketQueue;
use crate::plan::graph::GridGraph;
use crate::plan::grid::Cell;
use crate::plan::queue::RadixHeap;

/// Per-cell and frontier buffers of the planners.
///
/// Each cell's `mark` packs the search generation (upper 28 bits), an
/// "expanded" flag and the move that reached it (3 bits). Starting a search
/// bumps the generation instead of clearing the arrays, so a short search on
/// a large grid costs only what it touches.
#[derive(Debug, Default, Clone)]
pub struct PlannerWorkspace {
    /// `generation << 4 | expanded << 3 | move`, per padded cell.
    pub(crate) mark: Vec<u32>,
    /// Best known cost from the start (best-first searches only).
    pub(crate) cost: Vec<u64>,
    /// BFS frontier (padded indices).
    pub(crate) queue: VecDeque<u32>,
    /// Best-first frontier on the 8-connected grid.
    pub(crate) heap: RadixHeap,
    /// Best-first frontier on the 4-connected grid.
    pub(crate) buckets: BucketQueue,
    generation: u32,
    last_len: usize,
}

impl PlannerWorkspace {
    /// The "expanded" flag of a mark.
    pub(crate) const EXPANDED: u32 = 1 << 3;
    const LAST_GENERATION: u32 = (1 << 28) - 1;

    /// An empty workspace; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// The mark of a cell reached in search `generation` by move `k`.
    #[inline(always)]
    pub(crate) fn reached(generation: u32, k: usize) -> u32 {
        generation << 4 | k as u32
    }

    /// Whether a mark says "reached in search `generation`".
    #[inline(always)]
    pub(crate) fn is_reached(mark: u32, generation: u32) -> bool {
        mark >> 4 == generation
    }

    /// Whether a mark says "expanded in search `generation`".
    #[inline(always)]
    pub(crate) fn is_expanded(mark: u32, generation: u32) -> bool {
        mark >> 3 == generation << 1 | 1
    }

    /// The move that reached a cell.
    #[inline(always)]
    pub(crate) fn parent_move(mark: u32) -> usize {
        (mark & 7) as usize
    }

    /// Readies the buffers for a search over `len` padded cells and returns
    /// its generation.
    pub(crate) fn begin(&mut self, len: usize, with_cost: bool) -> u32 {
        if self.mark.len() != len {
            self.mark.clear();
            self.mark.resize(len, 0);
            self.generation = 0;
        }
        if with_cost && self.cost.len() != len {
            self.cost.clear();
            self.cost.resize(len, 0);
        }
        self.generation += 1;
        if self.generation > Self::LAST_GENERATION {
            self.mark.fill(0);
            self.generation = 1;
        }
        self.queue.clear();
        self.heap.clear();
        self.buckets.clear();
        self.last_len = len;
        self.generation
    }

    /// The cells expanded by the last search run with this workspace on
    /// `graph`, in row-major order (empty if the last search was on another
    /// graph size). For figures that shade the explored area.
    pub fn expanded_cells(&self, graph: &GridGraph) -> Vec<Cell> {
        if self.generation == 0 || self.last_len != graph.padded_len() {
            return Vec::new();
        }
        self.mark
            .iter()
            .enumerate()
            .filter(|&(_, &m)| Self::is_expanded(m, self.generation))
            .map(|(i, _)| graph.unpadded(i))
            .collect()
    }
}
