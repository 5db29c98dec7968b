//! A*'s estimates of the cost to go — Euclidean, Manhattan, octile — in
//! the fixed-point costs the searches use, and where each is admissible.

use crate::services::plan::buckets::UNITS_PER_MOVE;
use crate::services::plan::graph::{Connectivity, DIAGONAL, STRAIGHT};
use crate::world::grid::Cell;

/// `⌊√(dx² + dy²) · DIAGONAL / √2⌋`, computed exactly in integers.
///
/// Scaling by `DIAGONAL / √2` (just below `STRAIGHT`) keeps the estimate
/// under the fixed-point diagonal cost too; taking the exact floor of an
/// exactly consistent real estimate keeps it consistent with integer costs
/// (a float rounding can break that by one unit).
#[inline(always)]
fn euclid_fixed(ax: u64, ay: u64) -> u64 {
    const D2: u64 = DIAGONAL * DIAGONAL;
    let d2 = ax * ax + ay * ay;
    if d2 >= 1 << 31 {
        return euclid_fixed_wide(d2);
    }
    // m < 2^31 · 2^33 / 2 = 2^63 fits in u64; the float root is off by at most one.
    let m = d2 * (D2 / 2) + d2 * (D2 % 2) / 2;
    let mut s = (m as f64).sqrt() as u64;
    if s * s > m {
        s -= 1;
    } else if (s + 1) * (s + 1) <= m {
        s += 1;
    }
    s
}

#[cold]
fn euclid_fixed_wide(d2: u64) -> u64 {
    let m = d2 as u128 * (DIAGONAL as u128 * DIAGONAL as u128) / 2;
    m.isqrt() as u64
}

/// The estimate A* uses for the cost to go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Heuristic {
    /// Straight-line distance √(dx² + dy²): admissible on both connectivities.
    Euclidean,
    /// `|dx| + |dy|`: exact on an empty 4-connected grid, so the tightest
    /// admissible estimate there; *not* admissible on the 8-connected grid.
    ///
    /// The thesis's MATLAB listing computed `dx + dy` without the absolute
    /// values, which is negative whenever the goal lies below or left of the
    /// cell; here the absolute values are taken.
    Manhattan,
    /// `max(|dx|, |dy|) + (√2 − 1)·min(|dx|, |dy|)`: exact on an empty
    /// 8-connected grid (the 8-connected counterpart of Manhattan).
    Octile,
}

impl Heuristic {
    /// The estimate from `from` to `to`, in cell lengths, exactly as the
    /// search on `connectivity` uses it: in fixed point (see
    /// `graph::STRAIGHT`), and on the 4-connected grid rounded down to 1/64
    /// of a cell (the bucket queue's key unit).
    pub fn estimate(self, connectivity: Connectivity, from: Cell, to: Cell) -> f64 {
        let dx = to.x as i64 - from.x as i64;
        let dy = to.y as i64 - from.y as i64;
        match connectivity {
            Connectivity::Four => units4(self, dx, dy) as f64 / UNITS_PER_MOVE as f64,
            Connectivity::Eight => fixed(self, dx, dy) as f64 / STRAIGHT as f64,
        }
    }

    /// Whether the estimate never exceeds the true cost on this connectivity.
    pub fn admissible(self, eight_connected: bool) -> bool {
        !(eight_connected && self == Heuristic::Manhattan)
    }
}

#[inline(always)]
pub(crate) fn fixed(h: Heuristic, dx: i64, dy: i64) -> u64 {
    let (ax, ay) = (dx.unsigned_abs(), dy.unsigned_abs());
    match h {
        Heuristic::Manhattan => (ax + ay) * STRAIGHT,
        Heuristic::Euclidean => euclid_fixed(ax, ay),
        Heuristic::Octile => {
            let (lo, hi) = (ax.min(ay), ax.max(ay));
            (hi - lo) * STRAIGHT + lo * DIAGONAL
        }
    }
}

/// Fixed-point cost units per bucket-queue key unit.
const FIXED_PER_UNIT: u64 = STRAIGHT / UNITS_PER_MOVE;

/// Euclidean scale in bucket units: `DIAGONAL / (√2 · FIXED_PER_UNIT)` ≈
/// 63.9994, safely below the 64 units of an edge move.
const EUCLID_UNITS: f64 = DIAGONAL as f64 / (std::f64::consts::SQRT_2 * FIXED_PER_UNIT as f64);

/// The 4-connected estimate in the bucket queue's key units: [`fixed`]
/// rounded down to a whole unit (still admissible and consistent, as every
/// move costs a whole number of units).
///
/// The Euclidean one is computed in floating point: `EUCLID_UNITS` is below
/// 64 by 6·10⁻⁴, far more than the rounding error for distances under 2²⁰
/// cells, so `h(u) ≤ 64 + h(v)` still holds for every move after the floor.
#[inline(always)]
pub(crate) fn units4(h: Heuristic, dx: i64, dy: i64) -> u64 {
    let (ax, ay) = (dx.unsigned_abs(), dy.unsigned_abs());
    match h {
        Heuristic::Manhattan => (ax + ay) * UNITS_PER_MOVE,
        Heuristic::Euclidean if ax.max(ay) < 1 << 20 => {
            let d = ((ax * ax + ay * ay) as f64).sqrt();
            (d * EUCLID_UNITS) as u64
        }
        _ => fixed(h, dx, dy) / FIXED_PER_UNIT,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euclid_is_the_exact_floor() {
        for (ax, ay) in [
            (0u64, 0u64),
            (1, 0),
            (1, 1),
            (3, 4),
            (40, 40),
            (46_340, 46_340),
            (70_000, 3),
        ] {
            let wide = euclid_fixed_wide(ax * ax + ay * ay);
            assert_eq!(euclid_fixed(ax, ay), wide, "({ax}, {ay})");
            let real =
                ((ax * ax + ay * ay) as f64).sqrt() * DIAGONAL as f64 / std::f64::consts::SQRT_2;
            assert!((wide as f64 - real).abs() <= 1.0);
        }
    }

    #[test]
    fn manhattan_takes_absolute_values() {
        let c = Cell::new(5, 5);
        let four = Connectivity::Four;
        assert_eq!(Heuristic::Manhattan.estimate(four, c, Cell::new(2, 9)), 7.0);
        assert_eq!(Heuristic::Manhattan.estimate(four, c, Cell::new(1, 1)), 8.0);
    }

    #[test]
    fn estimates_are_consistent_with_the_move_costs() {
        // h(u) ≤ c(u, v) + h(v) for every move, at many offsets.
        for h in [
            Heuristic::Euclidean,
            Heuristic::Manhattan,
            Heuristic::Octile,
        ] {
            for dx in -40i64..=40 {
                for dy in -40i64..=40 {
                    let moves: &[(i64, i64)] = if h == Heuristic::Manhattan {
                        &crate::services::plan::graph::MOVES[..4]
                    } else {
                        &crate::services::plan::graph::MOVES
                    };
                    for &(mx, my) in moves {
                        let c = if mx != 0 && my != 0 {
                            DIAGONAL
                        } else {
                            STRAIGHT
                        };
                        assert!(
                            units4(h, dx, dy) <= UNITS_PER_MOVE + units4(h, dx - mx, dy - my)
                                || c != STRAIGHT,
                            "{h:?} 4-connected ({dx}, {dy})"
                        );
                        assert!(
                            fixed(h, dx, dy) <= c + fixed(h, dx - mx, dy - my),
                            "{h:?} ({dx}, {dy}) by ({mx}, {my}): {} > {c} + {}",
                            fixed(h, dx, dy),
                            fixed(h, dx - mx, dy - my)
                        );
                    }
                }
            }
        }
    }
}
