//! The occupancy grid, with `nav_msgs/OccupancyGrid` semantics.
//!
//! Cells are `i8`, row-major starting from the bottom row (row 0 is the
//! lowest y), `-1` unknown, `0` free, `100` occupied. Cell `(x, y)` covers
//! `[origin_x + x·res, origin_x + (x+1)·res) × [origin_y + y·res, …)` in the
//! map frame; the grid is axis-aligned (origin yaw 0).

use std::fmt;

use crate::base::error::{Error, Result};

/// Value of an unknown cell.
pub const UNKNOWN: i8 = -1;
/// Value of a free cell.
pub const FREE: i8 = 0;
/// Value of a cell covered by an obstacle.
pub const OCCUPIED: i8 = 100;
/// Value of a cell blocked only by inflation (free in the raw map, but too
/// close to an obstacle for the robot's centre). Above map_server's default
/// occupied threshold, so exported maps show it as occupied.
pub const INFLATED: i8 = 99;
/// Cells with a value at or above this are obstacles (occupancy ≥ 50 %).
pub const OCCUPIED_THRESHOLD: i8 = 50;

/// A cell of a grid: column `x` (from the left) and row `y` (from the bottom).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Cell {
    /// Column, 0 at `origin_x`.
    pub x: usize,
    /// Row, 0 at `origin_y`.
    pub y: usize,
}

impl Cell {
    /// A cell from its column and row.
    pub const fn new(x: usize, y: usize) -> Self {
        Cell { x, y }
    }
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// An occupancy grid map (`nav_msgs/OccupancyGrid`).
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    resolution: f64,
    origin_x: f64,
    origin_y: f64,
    cells: Vec<i8>,
}

impl OccupancyGrid {
    /// A grid of `width × height` cells, all set to `fill`.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin_x: f64,
        origin_y: f64,
        fill: i8,
    ) -> Result<Self> {
        let n = checked_len(width, height)?;
        Self::from_cells(width, height, resolution, origin_x, origin_y, vec![fill; n])
    }

    /// A grid from its raw cells (row-major, bottom row first), as a
    /// map_server map gives them. Checks the size and every value.
    pub fn from_cells(
        width: usize,
        height: usize,
        resolution: f64,
        origin_x: f64,
        origin_y: f64,
        cells: Vec<i8>,
    ) -> Result<Self> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::Request(format!(
                "grid resolution must be a positive number of metres, got {resolution}"
            )));
        }
        if !(origin_x.is_finite() && origin_y.is_finite()) {
            return Err(Error::Request(format!(
                "grid origin must be finite, got ({origin_x}, {origin_y})"
            )));
        }
        let n = checked_len(width, height)?;
        if cells.len() != n {
            return Err(Error::Request(format!(
                "a {width} × {height} grid needs {n} cells, got {}",
                cells.len()
            )));
        }
        if let Some(i) = cells.iter().position(|&v| !(-1..=100).contains(&v)) {
            return Err(Error::Request(format!(
                "grid cell {} has value {}, expected -1 (unknown) or 0..=100",
                Cell::new(i % width, i / width),
                cells[i]
            )));
        }
        Ok(OccupancyGrid {
            width,
            height,
            resolution,
            origin_x,
            origin_y,
            cells,
        })
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells (`width × height`).
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether the grid has no cells (never true for a constructed grid).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Cell edge length in metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Map-frame position of the lower-left corner of cell (0, 0).
    pub fn origin(&self) -> (f64, f64) {
        (self.origin_x, self.origin_y)
    }

    /// The raw cells, row-major from the bottom row (`nav_msgs` `data`).
    pub fn cells(&self) -> &[i8] {
        &self.cells
    }

    /// Row-major index of a cell; `None` outside the grid.
    pub fn index(&self, cell: Cell) -> Option<usize> {
        self.contains(cell).then(|| cell.y * self.width + cell.x)
    }

    /// The cell at a row-major index; `None` past the end.
    pub fn cell_at(&self, index: usize) -> Option<Cell> {
        (index < self.cells.len()).then(|| Cell::new(index % self.width, index / self.width))
    }

    /// Whether a cell lies inside the grid.
    pub fn contains(&self, cell: Cell) -> bool {
        cell.x < self.width && cell.y < self.height
    }

    /// The value of a cell; `None` outside the grid.
    pub fn get(&self, cell: Cell) -> Option<i8> {
        self.index(cell).map(|i| self.cells[i])
    }

    /// Sets a cell's value (clamped to `-1..=100`); returns false outside the grid.
    pub fn set(&mut self, cell: Cell, value: i8) -> bool {
        match self.index(cell) {
            Some(i) => {
                self.cells[i] = value.clamp(-1, 100);
                true
            }
            None => false,
        }
    }

    /// Whether the robot's centre may be in a cell: inside the grid, known,
    /// and below [`OCCUPIED_THRESHOLD`]. Unknown cells are not traversable.
    pub fn is_traversable(&self, cell: Cell) -> bool {
        self.get(cell).is_some_and(is_traversable_value)
    }

    /// The cell containing a map-frame point; `None` outside the grid.
    pub fn world_to_cell(&self, x: f64, y: f64) -> Option<Cell> {
        let fx = ((x - self.origin_x) / self.resolution).floor();
        let fy = ((y - self.origin_y) / self.resolution).floor();
        if !(fx >= 0.0 && fy >= 0.0 && fx < self.width as f64 && fy < self.height as f64) {
            return None;
        }
        Some(Cell::new(fx as usize, fy as usize))
    }

    /// The map-frame centre of a cell, in metres (also defined outside the grid).
    pub fn cell_center(&self, cell: Cell) -> (f64, f64) {
        (
            self.origin_x + (cell.x as f64 + 0.5) * self.resolution,
            self.origin_y + (cell.y as f64 + 0.5) * self.resolution,
        )
    }

    /// The traversable cell nearest to `cell` (Euclidean distance between
    /// cell centres; ties go to the lowest row-major index), or `None` if the
    /// grid has none. `cell` itself is returned when it is traversable.
    pub fn nearest_traversable(&self, cell: Cell) -> Option<Cell> {
        let (w, h) = (self.width as i64, self.height as i64);
        let (cx, cy) = (cell.x as i64, cell.y as i64);
        let mut best: Option<(i64, usize)> = None;
        // Rings of growing Chebyshev radius; stop once a ring cannot beat the best.
        for r in 0..=w.max(h) + cx.max(cy) {
            if let Some((d2, _)) = best
                && r * r > d2
            {
                break;
            }
            let mut visit = |x: i64, y: i64| {
                if x < 0 || y < 0 || x >= w || y >= h {
                    return;
                }
                let i = (y * w + x) as usize;
                if !is_traversable_value(self.cells[i]) {
                    return;
                }
                let d2 = (x - cx).pow(2) + (y - cy).pow(2);
                if best.is_none_or(|(bd, bi)| (d2, i) < (bd, bi)) {
                    best = Some((d2, i));
                }
            };
            if r == 0 {
                visit(cx, cy);
                continue;
            }
            for x in cx - r..=cx + r {
                visit(x, cy - r);
                visit(x, cy + r);
            }
            for y in cy - r + 1..cy + r {
                visit(cx - r, y);
                visit(cx + r, y);
            }
        }
        best.map(|(_, i)| Cell::new(i % self.width, i / self.width))
    }
}

/// Whether a cell value lets the robot's centre in (known and below the threshold).
pub fn is_traversable_value(v: i8) -> bool {
    (0..OCCUPIED_THRESHOLD).contains(&v)
}

/// `width × height`, if non-zero and small enough for the planners: their
/// cell indices are `u32`, over the grid padded with a one-cell border.
fn checked_len(width: usize, height: usize) -> Result<usize> {
    let padded = width
        .checked_add(2)
        .zip(height.checked_add(2))
        .and_then(|(w, h)| w.checked_mul(h));
    match width.checked_mul(height) {
        Some(n)
            if n > 0
                && n < u32::MAX as usize / 2
                && padded.is_some_and(|p| p <= u32::MAX as usize) =>
        {
            Ok(n)
        }
        _ => Err(Error::Request(format!(
            "grid size {width} × {height} is empty or too large"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_and_cell_round_trip() {
        let g = OccupancyGrid::new(10, 5, 0.05, -1.0, 2.0, FREE).unwrap();
        let c = g.world_to_cell(-0.76, 2.11).unwrap();
        assert_eq!(c, Cell::new(4, 2));
        let (x, y) = g.cell_center(c);
        assert!((x + 0.775).abs() < 1e-12 && (y - 2.125).abs() < 1e-12);
        assert_eq!(g.world_to_cell(x, y), Some(c));
        assert_eq!(g.world_to_cell(-1.01, 2.1), None);
        assert_eq!(g.world_to_cell(-0.49, 2.1), None);
        assert_eq!(g.index(Cell::new(3, 1)), Some(13));
        assert_eq!(g.cell_at(13), Some(Cell::new(3, 1)));
    }

    #[test]
    fn from_cells_checks_size_and_values() {
        assert!(OccupancyGrid::from_cells(2, 2, 0.1, 0.0, 0.0, vec![0; 3]).is_err());
        let e = OccupancyGrid::from_cells(2, 2, 0.1, 0.0, 0.0, vec![0, 0, 0, -5]).unwrap_err();
        assert!(e.to_string().contains("(1, 1)"), "{e}");
        assert!(OccupancyGrid::from_cells(2, 2, 0.0, 0.0, 0.0, vec![0; 4]).is_err());
        assert!(OccupancyGrid::from_cells(2, 2, 0.1, 0.0, 0.0, vec![0, 100, -1, 50]).is_ok());
    }

    #[test]
    fn padded_size_must_fit_32_bit_indices() {
        // 1.6 G cells, but 4.8 G once padded: refused before allocating.
        assert!(OccupancyGrid::new(1, 3 << 29, 0.1, 0.0, 0.0, FREE).is_err());
        assert!(OccupancyGrid::new(0, 5, 0.1, 0.0, 0.0, FREE).is_err());
        assert!(checked_len(2, 1 << 29).is_ok());
    }

    #[test]
    fn nearest_traversable_prefers_the_closest_centre() {
        let mut g = OccupancyGrid::new(7, 7, 1.0, 0.0, 0.0, OCCUPIED).unwrap();
        g.set(Cell::new(6, 3), FREE);
        g.set(Cell::new(3, 1), FREE);
        assert_eq!(
            g.nearest_traversable(Cell::new(3, 3)),
            Some(Cell::new(3, 1))
        );
        assert_eq!(
            g.nearest_traversable(Cell::new(3, 1)),
            Some(Cell::new(3, 1))
        );
        let full = OccupancyGrid::new(3, 3, 1.0, 0.0, 0.0, OCCUPIED).unwrap();
        assert_eq!(full.nearest_traversable(Cell::new(1, 1)), None);
    }
}
