//! Space-time A* for one leg of one robot (Silver 2005, "Cooperative
//! pathfinding", AIIDE): states are (cell, tick), moves go to the eight
//! neighbours or wait, and a state is open only when every route reserved
//! before stays at least the separation away at that tick. The heuristic
//! is the exact distance to the goal on the static grid (Silver's "true
//! distance"), so the search is optimal in time for the reservations it
//! is given. A leg that parks (the robot's last) may end only once no
//! reserved route comes near its goal again.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use crate::services::fleet::reservations::Reservations;
use crate::services::fleet::route::{DIAGONAL_TICKS, STRAIGHT_TICKS};
use crate::world::grid::{Cell, OccupancyGrid};

/// States a leg's search may expand before it gives up.
const MAX_EXPANSIONS: usize = 600_000;

/// The eight moves and what each costs, ticks.
const MOVES: [(i64, i64, u32); 8] = [
    (1, 0, STRAIGHT_TICKS),
    (-1, 0, STRAIGHT_TICKS),
    (0, 1, STRAIGHT_TICKS),
    (0, -1, STRAIGHT_TICKS),
    (1, 1, DIAGONAL_TICKS),
    (1, -1, DIAGONAL_TICKS),
    (-1, 1, DIAGONAL_TICKS),
    (-1, -1, DIAGONAL_TICKS),
];

/// Ticks from every cell to `goal` on the static grid (8-connected, the
/// moves' costs); `u32::MAX` where the goal cannot be reached.
pub fn ticks_to(grid: &OccupancyGrid, goal: Cell) -> Vec<u32> {
    ticks_to_nearest(grid, &[goal])
}

/// Ticks from every cell to the nearest of `goals` on the static grid, as
/// [`ticks_to`]; `u32::MAX` where none can be reached.
pub fn ticks_to_nearest(grid: &OccupancyGrid, goals: &[Cell]) -> Vec<u32> {
    let mut ticks = vec![u32::MAX; grid.len()];
    let mut open = BinaryHeap::new();
    for g in goals.iter().filter_map(|&g| grid.index(g)) {
        ticks[g] = 0;
        open.push(Reverse((0u32, g)));
    }
    while let Some(Reverse((t, i))) = open.pop() {
        if t > ticks[i] {
            continue;
        }
        let Some(cell) = grid.cell_at(i) else {
            continue;
        };
        for (n, cost) in neighbours(grid, cell) {
            let j = grid.index(n).unwrap_or(i);
            if t + cost < ticks[j] {
                ticks[j] = t + cost;
                open.push(Reverse((t + cost, j)));
            }
        }
    }
    ticks
}

/// The traversable neighbours of `cell` and the ticks to each; a diagonal
/// move needs both cells beside it free (no cutting a wall's corner).
fn neighbours(grid: &OccupancyGrid, cell: Cell) -> impl Iterator<Item = (Cell, u32)> + '_ {
    let at = move |dx: i64, dy: i64| {
        let (x, y) = (cell.x as i64 + dx, cell.y as i64 + dy);
        (x >= 0 && y >= 0)
            .then(|| Cell::new(x as usize, y as usize))
            .filter(|&c| grid.is_traversable(c))
    };
    MOVES.iter().filter_map(move |&(dx, dy, cost)| {
        let n = at(dx, dy)?;
        if dx != 0 && dy != 0 && (at(dx, 0).is_none() || at(0, dy).is_none()) {
            return None;
        }
        Some((n, cost))
    })
}

/// One leg to plan.
#[derive(Debug, Clone, Copy)]
pub struct LegRequest {
    /// Where it starts.
    pub from: Cell,
    /// The tick it starts at.
    pub start_tick: u32,
    /// Where it ends.
    pub goal: Cell,
    /// Whether the robot stays at the goal for ever after.
    pub park: bool,
}

/// Why a leg found no route.
#[derive(Debug, Clone, PartialEq)]
pub enum LegFailure {
    /// The goal is in a solid or too near one for the robot's centre.
    GoalBlocked,
    /// No path leads there even on the empty grid.
    Unreachable,
    /// The reservations leave no way within the search's bounds.
    Blocked,
}

/// The leg's states, (cell, tick) from its start to its goal, avoiding
/// `reserved` by `separation` metres.
pub fn plan_leg(
    grid: &OccupancyGrid,
    reserved: &Reservations,
    leg: LegRequest,
    separation: f64,
) -> Result<Vec<(Cell, u32)>, LegFailure> {
    if !grid.is_traversable(leg.goal) {
        return Err(LegFailure::GoalBlocked);
    }
    let h = ticks_to(grid, leg.goal);
    let (Some(from), Some(goal)) = (grid.index(leg.from), grid.index(leg.goal)) else {
        return Err(LegFailure::Unreachable);
    };
    if h[from] == u32::MAX {
        return Err(LegFailure::Unreachable);
    }
    let free_from = if leg.park {
        match reserved.last_within(grid.cell_center(leg.goal), separation) {
            Some(u32::MAX) => return Err(LegFailure::Blocked),
            Some(t) => t + 1,
            None => 0,
        }
    } else {
        0
    };
    // Long enough to wait out every reservation and then drive there.
    let horizon = leg
        .start_tick
        .max(reserved.end_tick())
        .saturating_add(free_from)
        .saturating_add(h[from].saturating_mul(3))
        .saturating_add(100 * STRAIGHT_TICKS);
    let mut parent: HashMap<(usize, u32), (usize, u32)> = HashMap::new();
    let start = (from, leg.start_tick);
    parent.insert(start, start);
    // Smallest f first; at equal f the later tick (nearer the goal).
    let mut open = BinaryHeap::from([(Reverse(leg.start_tick + h[from]), leg.start_tick, from)]);
    let mut expanded = 0;
    while let Some((_, t, i)) = open.pop() {
        if i == goal && t >= free_from {
            return Ok(unwind(grid, &parent, (i, t)));
        }
        expanded += 1;
        if expanded > MAX_EXPANSIONS {
            break;
        }
        let Some(cell) = grid.cell_at(i) else {
            continue;
        };
        let wait = std::iter::once((cell, STRAIGHT_TICKS));
        for (n, cost) in neighbours(grid, cell).chain(wait) {
            let (j, tn) = (grid.index(n).unwrap_or(i), t.saturating_add(cost));
            if tn > horizon || h[j] == u32::MAX || parent.contains_key(&(j, tn)) {
                continue;
            }
            // Every tick of the move, not its end alone: two robots must not
            // pass each other between samples.
            let (a, b) = (grid.cell_center(cell), grid.cell_center(n));
            let clash = (1..=cost).any(|k| {
                let f = f64::from(k) / f64::from(cost);
                let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
                reserved.conflicts(p, t + k, separation)
            });
            if clash {
                continue;
            }
            parent.insert((j, tn), (i, t));
            // A parked leg cannot end before its goal is free: waiting for
            // it counts in the estimate (still a lower bound).
            let estimate = h[j].max(free_from.saturating_sub(tn));
            open.push((Reverse(tn.saturating_add(estimate)), tn, j));
        }
    }
    Err(LegFailure::Blocked)
}

/// The states from the start to `end`, following `parent`.
fn unwind(
    grid: &OccupancyGrid,
    parent: &HashMap<(usize, u32), (usize, u32)>,
    end: (usize, u32),
) -> Vec<(Cell, u32)> {
    let mut out = Vec::new();
    let mut at = end;
    loop {
        if let Some(c) = grid.cell_at(at.0) {
            out.push((c, at.1));
        }
        let p = parent[&at];
        if p == at {
            break;
        }
        at = p;
    }
    out.reverse();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::services::fleet::route::TimedRoute;
    use crate::world::grid::{FREE, OCCUPIED};

    fn open_grid(w: usize, h: usize) -> OccupancyGrid {
        OccupancyGrid::new(w, h, 0.1, 0.0, 0.0, FREE).unwrap()
    }

    #[test]
    fn on_an_empty_grid_a_leg_takes_the_octile_time() {
        let g = open_grid(20, 10);
        let leg = LegRequest {
            from: Cell::new(1, 1),
            start_tick: 0,
            goal: Cell::new(11, 4),
            park: true,
        };
        let states = plan_leg(&g, &Reservations::default(), leg, 0.5).unwrap();
        // 3 diagonal and 7 straight moves.
        assert_eq!(
            states.last().unwrap().1,
            3 * DIAGONAL_TICKS + 7 * STRAIGHT_TICKS
        );
        assert_eq!(states.first().unwrap().0, Cell::new(1, 1));
        assert_eq!(states.last().unwrap().0, Cell::new(11, 4));
    }

    #[test]
    fn a_robot_waits_for_a_reserved_one_to_cross_its_way() {
        // A corridor one cell wide along y = 5 with a side niche at x = 10;
        // the reserved robot drives through the junction westward.
        let mut g = open_grid(21, 11);
        for x in 0..21 {
            for y in 0..11 {
                if y != 5 && x != 10 {
                    g.set(Cell::new(x, y), OCCUPIED);
                }
            }
        }
        let other: Vec<((f64, f64), u32)> = (0..21)
            .rev()
            .enumerate()
            .map(|(k, x)| (g.cell_center(Cell::new(x, 5)), k as u32 * STRAIGHT_TICKS))
            .collect();
        let mut reserved = Reservations::default();
        reserved.add(TimedRoute::from_states(&other, &[other.len() - 1]));
        // Ours comes down the niche to the junction and on east.
        let leg = LegRequest {
            from: Cell::new(10, 0),
            start_tick: 0,
            goal: Cell::new(15, 5),
            park: false,
        };
        let states = plan_leg(&g, &reserved, leg, 0.35).unwrap();
        let free = plan_leg(&g, &Reservations::default(), leg, 0.35).unwrap();
        assert!(states.last().unwrap().1 > free.last().unwrap().1);
        for &(c, t) in &states {
            let them = reserved.routes()[0].position_at(t);
            let us = g.cell_center(c);
            assert!(crate::services::fleet::route::distance(them, us) >= 0.35);
        }
    }

    #[test]
    fn a_walled_off_goal_is_unreachable() {
        let mut g = open_grid(10, 10);
        for y in 0..10 {
            g.set(Cell::new(5, y), OCCUPIED);
        }
        let leg = LegRequest {
            from: Cell::new(1, 1),
            start_tick: 0,
            goal: Cell::new(8, 8),
            park: true,
        };
        assert_eq!(
            plan_leg(&g, &Reservations::default(), leg, 0.3),
            Err(LegFailure::Unreachable)
        );
    }
}
