//! Search buffers reused across plans, so a query allocates nothing once
//! the buffers have grown to the grid's size.

use crate::services::plan::buckets::BucketQueue;
use crate::services::plan::fifo::Fifo;
use crate::services::plan::graph::GridGraph;
use crate::services::plan::queue::RadixHeap;
use crate::world::grid::Cell;

/// Per-cell and frontier buffers of the planners.
///
/// Each cell's `mark` is one byte: the search generation (upper 4 bits),
/// an "expanded" flag and the move that reached it (3 bits), or
/// [`BLOCKED`](Self::BLOCKED) for a cell the robot may not enter, which
/// compares as reached and expanded in every generation, so the inner loops
/// test one byte per neighbour. Starting a search bumps the generation
/// instead of clearing the array; only every 14th search (or on another
/// graph) rewrites it from the graph. One byte per cell keeps the marks of
/// a large grid in cache: a search there is bound by cache misses.
#[derive(Debug, Default, Clone)]
pub struct PlannerWorkspace {
    /// `generation << 4 | expanded << 3 | move`, or `BLOCKED`, per padded cell.
    pub(crate) mark: Vec<u8>,
    /// The number of moves from the start, modulo 256 (4-connected A*: see
    /// `best_first`).
    pub(crate) steps: Vec<u8>,
    /// Best known fixed-point cost from the start (8-connected best-first
    /// searches).
    pub(crate) cost: Vec<u64>,
    /// BFS frontier (padded indices).
    pub(crate) queue: Fifo,
    /// Best-first frontier on the 8-connected grid.
    pub(crate) heap: RadixHeap,
    /// Best-first frontier on the 4-connected grid.
    pub(crate) buckets: BucketQueue,
    generation: u8,
    /// The graph whose blocked cells `mark` holds (0: none yet).
    graph_id: u64,
}

impl PlannerWorkspace {
    /// The "expanded" flag of a mark.
    pub(crate) const EXPANDED: u8 = 1 << 3;
    /// The mark of a cell that is not traversable (or the border).
    pub(crate) const BLOCKED: u8 = 0xFF;
    /// Generations run 1..=14, so no mark of a search equals `BLOCKED`.
    const LAST_GENERATION: u8 = 14;

    /// An empty workspace; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// The mark of a cell reached in search `generation` by move `k`; the
    /// smallest mark of the generation for `k = 0`.
    #[inline(always)]
    pub(crate) fn reached(generation: u8, k: usize) -> u8 {
        generation << 4 | k as u8
    }

    /// Whether a mark says "reached in search `generation`, or blocked".
    /// Generations only grow between rewrites, so this is one comparison.
    #[inline(always)]
    pub(crate) fn is_reached(mark: u8, generation: u8) -> bool {
        mark >= Self::reached(generation, 0)
    }

    /// Whether a mark says "expanded in search `generation`" (never for a
    /// blocked cell).
    #[inline(always)]
    pub(crate) fn is_expanded(mark: u8, generation: u8) -> bool {
        mark >> 3 == (generation << 1 | 1)
    }

    /// The move that reached a cell.
    #[inline(always)]
    pub(crate) fn parent_move(mark: u8) -> usize {
        (mark & 7) as usize
    }

    /// Readies the marks for a search on `graph` and returns its
    /// generation. The searches size their cost arrays with [`sized`].
    pub(crate) fn begin(&mut self, graph: &GridGraph) -> u8 {
        if self.graph_id != graph.id() || self.generation == Self::LAST_GENERATION {
            self.mark.clear();
            self.mark.extend(
                graph
                    .open
                    .iter()
                    .map(|&o| if o { 0 } else { Self::BLOCKED }),
            );
            self.graph_id = graph.id();
            self.generation = 0;
        }
        self.generation += 1;
        self.queue.clear();
        self.heap.clear();
        self.generation
    }

    /// The cells expanded by the last search run with this workspace on
    /// `graph`, in row-major order (empty if the last search was on another
    /// graph). For figures that shade the explored area.
    pub fn expanded_cells(&self, graph: &GridGraph) -> Vec<Cell> {
        if self.generation == 0 || self.graph_id != graph.id() {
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

/// `buffer` resized to `len` entries; its values are only read for cells
/// reached in the current search, so they are not cleared.
pub(crate) fn sized<T: Copy + Default>(buffer: &mut Vec<T>, len: usize) -> &mut [T] {
    if buffer.len() != len {
        buffer.clear();
        buffer.resize(len, T::default());
    }
    buffer
}
