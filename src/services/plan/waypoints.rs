//! Waypoints for a follower: a grid path pulled taut. A 4-connected path
//! turns at every step of a staircase; its corners (the thesis's "edges of
//! the path") would make a rotate-then-drive follower stop and turn dozens of
//! times. From each waypoint this keeps the farthest later path cell still in
//! straight line of sight over traversable cells, so the follower drives the
//! same corridor in a few straight legs.

use crate::world::grid::{Cell, OccupancyGrid};

/// Whether every cell the segment between two cell centres passes through
/// (corner touches included) is traversable.
pub fn line_of_sight(grid: &OccupancyGrid, a: Cell, b: Cell) -> bool {
    let (x0, y0) = (a.x as f64 + 0.5, a.y as f64 + 0.5);
    let (dx, dy) = (b.x as f64 - a.x as f64, b.y as f64 - a.y as f64);
    let steps = (dx.abs().max(dy.abs()) * 4.0).ceil().max(1.0) as usize;
    // Sampling at a quarter cell and checking both neighbours at ties keeps
    // the test conservative without a full supercover walk.
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let (x, y) = (x0 + dx * t, y0 + dy * t);
        for (ex, ey) in [
            (0.0, 0.0),
            (1e-6, 1e-6),
            (-1e-6, -1e-6),
            (1e-6, -1e-6),
            (-1e-6, 1e-6),
        ] {
            let (cx, cy) = ((x + ex).floor(), (y + ey).floor());
            if cx < 0.0 || cy < 0.0 || !grid.is_traversable(Cell::new(cx as usize, cy as usize)) {
                return false;
            }
        }
    }
    true
}

/// The taut waypoints of `path` (start and goal included), as cells.
pub fn taut_waypoints(grid: &OccupancyGrid, path: &[Cell]) -> Vec<Cell> {
    let Some(&first) = path.first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut j = i + 1;
        while j + 1 < path.len() && line_of_sight(grid, path[i], path[j + 1]) {
            j += 1;
        }
        out.push(path[j]);
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::grid::{FREE, OCCUPIED};

    #[test]
    fn a_staircase_in_open_space_is_one_straight_leg() {
        let grid = OccupancyGrid::new(10, 10, 0.1, 0.0, 0.0, FREE).unwrap();
        let path: Vec<Cell> = (0..9)
            .flat_map(|k| [Cell::new(k, k), Cell::new(k + 1, k)])
            .collect();
        assert_eq!(
            taut_waypoints(&grid, &path),
            vec![Cell::new(0, 0), Cell::new(9, 8)]
        );
    }

    #[test]
    fn a_wall_keeps_its_corner() {
        let mut grid = OccupancyGrid::new(10, 10, 0.1, 0.0, 0.0, FREE).unwrap();
        for y in 0..8 {
            grid.set(Cell::new(5, y), OCCUPIED);
        }
        // Up the left side, over the wall's end, down the right side.
        let mut path: Vec<Cell> = (0..=9).map(|y| Cell::new(4, y)).collect();
        path.extend((5..=6).map(|x| Cell::new(x, 9)));
        path.extend((0..9).rev().map(|y| Cell::new(6, y)));
        let w = taut_waypoints(&grid, &path);
        assert!(w.len() >= 3, "{w:?}");
        for pair in w.windows(2) {
            assert!(line_of_sight(&grid, pair[0], pair[1]));
        }
        assert!(!line_of_sight(&grid, Cell::new(4, 0), Cell::new(6, 0)));
    }
}
