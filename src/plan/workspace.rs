//! Search buffers reused across plans, so a query allocates nothing once
//! the buffers have grown to the grid's size.

use std::collections::{BinaryHeap, VecDeque};

use crate::plan::graph::GridGraph;
use crate::plan::grid::Cell;

/// Per-cell and frontier buffers of the planners.
///
/// Per-cell state is valid only where `mark` carries the current
/// generation: starting a search bumps the generation instead of clearing
/// the arrays, so a short search on a large grid costs only what it touches.
#[derive(Debug, Default, Clone)]
pub struct PlannerWorkspace {
    /// `2·gen` = reached in search `gen`, `2·gen + 1` = expanded.
    pub(crate) mark: Vec<u32>,
    /// The move (index into the move table) that reached each cell.
    pub(crate) parent: Vec<u8>,
    /// Best known cost from the start (best-first searches only).
    pub(crate) cost: Vec<u64>,
    /// BFS frontier (padded indices).
    pub(crate) queue: VecDeque<u32>,
    /// Best-first frontier of packed keys (see `best_first`).
    pub(crate) heap: BinaryHeap<u128>,
    generation: u32,
    last_len: usize,
}

impl PlannerWorkspace {
    /// An empty workspace; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Readies the buffers for a search over `len` padded cells and returns
    /// the generation mark meaning "reached" (`+1` means "expanded").
    pub(crate) fn begin(&mut self, len: usize, with_cost: bool) -> u32 {
        if self.mark.len() != len {
            self.mark.clear();
            self.mark.resize(len, 0);
            self.parent.clear();
            self.parent.resize(len, 0);
            self.generation = 0;
        }
        if with_cost && self.cost.len() != len {
            self.cost.clear();
            self.cost.resize(len, 0);
        }
        self.generation += 1;
        if self.generation >= u32::MAX / 2 {
            self.mark.fill(0);
            self.generation = 1;
        }
        self.queue.clear();
        self.heap.clear();
        self.last_len = len;
        2 * self.generation
    }

    /// The cells expanded by the last search run with this workspace on
    /// `graph`, in row-major order (empty if the last search was on another
    /// graph size). For figures that shade the explored area.
    pub fn expanded_cells(&self, graph: &GridGraph) -> Vec<Cell> {
        if self.generation == 0 || self.last_len != graph.padded_len() {
            return Vec::new();
        }
        let closed = 2 * self.generation + 1;
        self.mark
            .iter()
            .enumerate()
            .filter(|&(_, &m)| m == closed)
            .map(|(i, _)| graph.unpadded(i))
            .collect()
    }
}
