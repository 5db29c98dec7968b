//! The grid graph the planners search: traversable cells, their neighbours
//! and the move costs.
//!
//! The graph keeps a copy of the grid's traversability padded with a
//! one-cell blocked border, so the inner loops step by fixed index offsets
//! without bounds checks. Costs are integers in fixed point
//! ([`STRAIGHT`] per cell edge), so equal-cost ties are exact and the search
//! order is the same on every machine.

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::base::error::Error;
use crate::world::grid::{Cell, OccupancyGrid, is_traversable_value};

/// Cost of a move to an edge neighbour (one cell length), in fixed point.
pub const STRAIGHT: u64 = 1 << 16;
/// Cost of a diagonal move: ⌊√2 · [`STRAIGHT`]⌋ (√2 short by 7·10⁻⁶ of a
/// cell). 8-connected paths are optimal for these costs; their reported
/// lengths use the exact √2.
pub const DIAGONAL: u64 = 92_681;

/// Which neighbours a cell has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Connectivity {
    /// The four edge neighbours, unit cost (the thesis's grid).
    #[default]
    Four,
    /// Also the four diagonal neighbours, cost √2; a diagonal move is allowed
    /// only when both cells it passes between are traversable (no corner
    /// cutting).
    Eight,
}

impl Connectivity {
    /// Number of neighbours a cell has.
    pub fn degree(self) -> usize {
        match self {
            Connectivity::Four => 4,
            Connectivity::Eight => 8,
        }
    }
}

impl serde::Serialize for Connectivity {
    /// As its degree, 4 or 8, as files write it.
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_u8(self.degree() as u8)
    }
}

impl<'de> serde::Deserialize<'de> for Connectivity {
    /// 4 or 8.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        match i64::deserialize(d)? {
            4 => Ok(Connectivity::Four),
            8 => Ok(Connectivity::Eight),
            n => Err(serde::de::Error::custom(format!("must be 4 or 8, got {n}"))),
        }
    }
}

impl fmt::Display for Connectivity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Connectivity::Four => "4",
            Connectivity::Eight => "8",
        })
    }
}

impl FromStr for Connectivity {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        match s.trim() {
            "4" => Ok(Connectivity::Four),
            "8" => Ok(Connectivity::Eight),
            other => Err(Error::Request(format!(
                "unknown connectivity '{other}': expected 4 or 8"
            ))),
        }
    }
}

/// Moves in the fixed order the planners try them (the deterministic
/// tie-break among neighbours): +x, +y, −x, −y, then the diagonals.
pub(crate) const MOVES: [(i64, i64); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
];

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A grid prepared for searching: build it once per map, plan many times.
#[derive(Debug, Clone)]
pub struct GridGraph {
    grid: OccupancyGrid,
    connectivity: Connectivity,
    /// `(width + 2) × (height + 2)`, true where the robot's centre may be.
    pub(crate) open: Vec<bool>,
    /// Index offset of each move in the padded layout.
    pub(crate) offsets: [isize; 8],
    /// Cost of each move.
    pub(crate) costs: [u64; 8],
    /// `⌈2⁶⁴ / stride⌉`, to split a padded index into column and row with a
    /// multiplication instead of a division (see [`GridGraph::xy`]).
    stride_inverse: u64,
    /// Unique per constructed graph (shared by clones, which are equal), so
    /// a workspace knows whose blocked cells its marks hold.
    id: u64,
}

impl GridGraph {
    /// Prepares `grid` for search with the given connectivity.
    pub fn new(grid: &OccupancyGrid, connectivity: Connectivity) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let pw = w + 2;
        let mut open = vec![false; pw * (h + 2)];
        for (y, row) in grid.cells().chunks_exact(w).enumerate() {
            let base = (y + 1) * pw + 1;
            for (o, &v) in open[base..base + w].iter_mut().zip(row) {
                *o = is_traversable_value(v);
            }
        }
        let mut offsets = [0isize; 8];
        let mut costs = [0u64; 8];
        for (k, &(dx, dy)) in MOVES.iter().enumerate() {
            offsets[k] = dy as isize * pw as isize + dx as isize;
            costs[k] = if dx != 0 && dy != 0 {
                DIAGONAL
            } else {
                STRAIGHT
            };
        }
        GridGraph {
            grid: grid.clone(),
            connectivity,
            open,
            offsets,
            costs,
            stride_inverse: u64::MAX / pw as u64 + 1,
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        }
    }

    /// The graph's identity (see the `id` field).
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// The grid the graph was built from.
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The connectivity the graph was built with.
    pub fn connectivity(&self) -> Connectivity {
        self.connectivity
    }

    /// Whether a cell is inside the grid and traversable.
    pub fn is_open(&self, cell: Cell) -> bool {
        self.grid.contains(cell) && self.open[self.padded(cell)]
    }

    /// Width of a padded row.
    pub(crate) fn stride(&self) -> usize {
        self.grid.width() + 2
    }

    /// Number of entries of the padded layout (the size of the per-cell buffers).
    pub(crate) fn padded_len(&self) -> usize {
        self.open.len()
    }

    /// Padded index of an in-grid cell.
    pub(crate) fn padded(&self, cell: Cell) -> usize {
        (cell.y + 1) * self.stride() + cell.x + 1
    }

    /// Padded column and row of a padded index.
    ///
    /// `⌊i · ⌈2⁶⁴/s⌉ / 2⁶⁴⌋ = ⌊i / s⌋` exactly for 32-bit `i` and `s`
    /// (Lemire, Kaser & Kurz 2019), and padded indices fit in 32 bits (see
    /// `grid::checked_len`); a division would cost several times more.
    #[inline(always)]
    pub(crate) fn xy(&self, index: usize) -> (i64, i64) {
        debug_assert!(index < self.open.len());
        let row = ((self.stride_inverse as u128 * index as u128) >> 64) as usize;
        ((index - row * self.stride()) as i64, row as i64)
    }

    /// The cell of a padded index (inside the border).
    pub(crate) fn unpadded(&self, index: usize) -> Cell {
        let s = self.stride();
        Cell::new(index % s - 1, index / s - 1)
    }

    /// Whether the move `k` from padded index `u` is allowed (target open,
    /// and for diagonals both side cells open).
    #[inline(always)]
    pub(crate) fn can_move(&self, u: usize, k: usize) -> bool {
        let v = u.wrapping_add_signed(self.offsets[k]);
        if !self.open[v] {
            return false;
        }
        if k < 4 {
            return true;
        }
        let (dx, dy) = MOVES[k];
        self.open[u.wrapping_add_signed(dx as isize)]
            && self.open[u.wrapping_add_signed(dy as isize * self.stride() as isize)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_cost_is_floor_sqrt2() {
        let exact = std::f64::consts::SQRT_2 * STRAIGHT as f64;
        assert_eq!(DIAGONAL, exact.floor() as u64);
    }

    #[test]
    fn padding_round_trips() {
        let g = OccupancyGrid::new(3, 2, 1.0, 0.0, 0.0, 0).unwrap();
        let graph = GridGraph::new(&g, Connectivity::Four);
        for c in [Cell::new(0, 0), Cell::new(2, 1)] {
            assert_eq!(graph.unpadded(graph.padded(c)), c);
            assert!(graph.is_open(c));
        }
        assert!(!graph.is_open(Cell::new(3, 0)));
        assert_eq!(graph.open.iter().filter(|&&o| o).count(), 6);
    }

    #[test]
    fn xy_splits_padded_indices_exactly() {
        for (w, h) in [(1, 1), (3, 2), (62, 7), (2000, 3)] {
            let g = OccupancyGrid::new(w, h, 1.0, 0.0, 0.0, 0).unwrap();
            let graph = GridGraph::new(&g, Connectivity::Four);
            let s = graph.stride();
            for i in 0..graph.padded_len() {
                assert_eq!(graph.xy(i), ((i % s) as i64, (i / s) as i64));
            }
        }
        // The identity holds for any 32-bit index, not only in-grid ones.
        for s in [3u64, 7, 2002, 65_537, 1 << 20] {
            let inv = u64::MAX / s + 1;
            for i in [u32::MAX as u64, u32::MAX as u64 - 1, 1 << 31, 123_456_789] {
                assert_eq!(((inv as u128 * i as u128) >> 64) as u64, i / s);
            }
        }
    }
}
