//! What a plan returns: the path and the figures the planners are compared
//! on (length, expanded nodes, time, memory).

use std::time::Duration;

use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::corners;
use crate::services::plan::graph::Connectivity;
use crate::world::grid::Cell;

/// The raw result of one search, before the path is read back.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Outcome {
    pub found: bool,
    pub expanded: usize,
    pub frontier_peak: usize,
    pub frontier_entry_bytes: usize,
    pub per_cell_bytes: usize,
}

/// Memory held by a search's own structures, counted exactly from their
/// element counts and sizes (not from the process). Counts the elements a
/// search needed at its peak, not spare capacity left over in a reused
/// workspace, so the figure is the same for a fresh or a reused workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SearchMemory {
    /// Per-cell arrays (one entry per cell of the padded grid): the one-byte
    /// visit mark with the parent move and, for A* on the 4-connected grid,
    /// the move count modulo 256, or for 8-connected best-first searches,
    /// the cost so far.
    pub per_cell_bytes: usize,
    /// The frontier (BFS queue or radix heap) at its most entries.
    pub frontier_peak_bytes: usize,
}

impl SearchMemory {
    /// Total peak bytes.
    pub fn total_bytes(&self) -> usize {
        self.per_cell_bytes + self.frontier_peak_bytes
    }
}

/// A planned path and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The planner used.
    pub algorithm: Algorithm,
    /// The grid connectivity used.
    pub connectivity: Connectivity,
    /// The path, start to goal inclusive.
    pub cells: Vec<Cell>,
    /// The same path as cell centres in the map frame, metres.
    pub points: Vec<(f64, f64)>,
    /// Path length in cell lengths (edge moves 1, diagonal moves √2).
    pub length_cells: f64,
    /// Path length in metres.
    pub length_m: f64,
    /// Cells taken off the frontier and expanded (the goal included).
    pub expanded: usize,
    /// Wall-clock time of the search and path read-back.
    pub time: Duration,
    /// Peak memory of the search structures.
    pub memory: SearchMemory,
}

impl Plan {
    /// The corner cells of the path (both ends and every turn).
    pub fn corners(&self) -> Vec<Cell> {
        corners::corners(&self.cells)
    }

    /// The corners as map-frame points, metres.
    pub fn corner_points(&self) -> Vec<(f64, f64)> {
        corners::corner_indices(&self.cells)
            .into_iter()
            .map(|i| self.points[i])
            .collect()
    }
}
