//! Path corners (the thesis's "edges of the path"): the cells where a path
//! changes direction, plus both ends. The follower drives straight between
//! consecutive corners.

use crate::world::grid::Cell;

/// Indices into `path` of its corners: the first cell, every cell where the
/// direction of the incoming move differs from the outgoing one, and the last
/// cell. A one-cell path has one corner; an empty path none.
pub fn corner_indices(path: &[Cell]) -> Vec<usize> {
    let step = |a: Cell, b: Cell| (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
    let mut out = Vec::new();
    if path.is_empty() {
        return out;
    }
    out.push(0);
    for i in 1..path.len().saturating_sub(1) {
        if step(path[i - 1], path[i]) != step(path[i], path[i + 1]) {
            out.push(i);
        }
    }
    if path.len() > 1 {
        out.push(path.len() - 1);
    }
    out
}

/// The corner cells of `path` (see [`corner_indices`]).
pub fn corners(path: &[Cell]) -> Vec<Cell> {
    corner_indices(path).into_iter().map(|i| path[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_path_has_only_its_ends() {
        let p: Vec<Cell> = (0..5).map(|x| Cell::new(x, 2)).collect();
        assert_eq!(corners(&p), vec![Cell::new(0, 2), Cell::new(4, 2)]);
        assert_eq!(corners(&p[..1]), vec![Cell::new(0, 2)]);
        assert!(corners(&[]).is_empty());
    }

    #[test]
    fn staircase_turns_at_every_cell() {
        let p = [
            Cell::new(0, 0),
            Cell::new(1, 0),
            Cell::new(1, 1),
            Cell::new(2, 1),
        ];
        assert_eq!(corner_indices(&p), vec![0, 1, 2, 3]);
    }
}
