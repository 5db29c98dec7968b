//! Prioritised planning (Erdmann & Lozano-Pérez 1987): robots are planned
//! one after another, each in space and time around the routes of those
//! before it. The scenario's order is the first priority order tried; when
//! a robot finds no route under it, the order is turned (each robot first
//! once) and then reversed, as van den Berg & Overmars (2005, "Prioritized
//! motion planning for multiple robots", IROS) note that an order which
//! fails often has one near it that works.

use crate::services::fleet::precedence::{Precedence, Stuck};
use crate::services::fleet::reservations::Reservations;
use crate::services::fleet::route::TimedRoute;
use crate::services::fleet::spacetime::{LegFailure, LegRequest, plan_leg};
use crate::world::grid::{Cell, OccupancyGrid};

/// One robot's request: where it is and where it goes, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Its name, for messages.
    pub name: String,
    /// Where it starts, map frame, m.
    pub start: (f64, f64),
    /// Its goals, map frame, m.
    pub goals: Vec<(f64, f64)>,
}

/// Every robot's route, the priority order they were planned in, and the
/// precedence that keeps them in order while driving.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// The routes, one per request, in the requests' order.
    pub routes: Vec<TimedRoute>,
    /// The robots by priority, highest first.
    pub order: Vec<usize>,
    /// Who waits for whom where.
    pub precedence: Precedence,
}

/// The traversable cell a point is in, or the nearest one (a robot may
/// start nearer a wall than the grid's inflation; none outside the grid).
fn cell_of(grid: &OccupancyGrid, p: (f64, f64)) -> Option<Cell> {
    grid.world_to_cell(p.0, p.1)
        .and_then(|c| grid.nearest_traversable(c))
}

/// Plans a robot's legs around `reserved`; which leg failed and why when it cannot.
fn plan_robot(
    grid: &OccupancyGrid,
    reserved: &Reservations,
    request: &Request,
    separation: f64,
) -> Result<TimedRoute, (usize, LegFailure)> {
    let Some(mut from) = cell_of(grid, request.start) else {
        return Err((0, LegFailure::Unreachable));
    };
    let mut states: Vec<((f64, f64), u32)> = vec![(grid.cell_center(from), 0)];
    let mut ends = Vec::with_capacity(request.goals.len());
    for (k, &g) in request.goals.iter().enumerate() {
        let goal = grid
            .world_to_cell(g.0, g.1)
            .ok_or((k, LegFailure::GoalBlocked))?;
        let leg = LegRequest {
            from,
            start_tick: states.last().map_or(0, |s| s.1),
            goal,
            park: k + 1 == request.goals.len(),
        };
        let found = plan_leg(grid, reserved, leg, separation).map_err(|e| (k, e))?;
        states.extend(found.iter().skip(1).map(|&(c, t)| (grid.cell_center(c), t)));
        ends.push(states.len() - 1);
        from = goal;
    }
    Ok(TimedRoute::from_states(&states, &ends))
}

/// Where each robot stays at the end: its last goal, or its start.
fn end_of(q: &Request) -> (f64, f64) {
    q.goals.last().copied().unwrap_or(q.start)
}

/// Refuses, naming both, two robots that would end (or stand) closer than
/// `separation`: no order could plan them.
fn close_ends(requests: &[Request], separation: f64) -> Result<(), String> {
    for (i, a) in requests.iter().enumerate() {
        for b in &requests[i + 1..] {
            let d = crate::services::fleet::route::distance(end_of(a), end_of(b));
            if d < separation {
                return Err(format!(
                    "{} and {} would end {d:.2} m apart, closer than the separation ({separation:.2} m)",
                    a.name, b.name
                ));
            }
        }
    }
    Ok(())
}

/// The priority orders tried, in turn: the given one, each turn of it,
/// then its reverse.
fn orders(n: usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = (0..n)
        .map(|s| (0..n).map(|k| (s + k) % n).collect())
        .collect();
    if n > 2 {
        out.push((0..n).rev().collect());
    }
    out
}

/// Routes for every request on `grid`, keeping robots `separation` metres
/// apart at every tick; robots with no goals stand where they are, and are
/// kept clear of. Why not, naming the robot and goal, when no order works.
pub fn schedule(
    grid: &OccupancyGrid,
    requests: &[Request],
    separation: f64,
) -> Result<Schedule, String> {
    close_ends(requests, separation)?;
    let mut last_failure = String::new();
    'order: for order in orders(requests.len()) {
        let mut reserved = Reservations::default();
        let mut routes: Vec<Option<TimedRoute>> = vec![None; requests.len()];
        for (r, q) in requests.iter().enumerate() {
            if q.goals.is_empty() {
                let standing = TimedRoute::standing(q.start);
                reserved.add(standing.clone());
                routes[r] = Some(standing);
            }
        }
        for &r in order.iter().filter(|&&r| !requests[r].goals.is_empty()) {
            match plan_robot(grid, &reserved, &requests[r], separation) {
                Ok(route) => {
                    reserved.add(route.clone());
                    routes[r] = Some(route);
                }
                Err((goal, why)) => {
                    let name = &requests[r].name;
                    last_failure = match why {
                        LegFailure::GoalBlocked => {
                            let (x, y) = requests[r].goals[goal];
                            format!(
                                "{name}'s goal {goal} at ({x}, {y}) is in a solid or too near one"
                            )
                        }
                        LegFailure::Unreachable => {
                            format!("{name}'s goal {goal} cannot be reached from its start")
                        }
                        LegFailure::Blocked => {
                            format!("{name} finds no way to its goal {goal} around the others")
                        }
                    };
                    if why != LegFailure::Blocked {
                        break 'order;
                    }
                    continue 'order;
                }
            }
        }
        let routes: Vec<TimedRoute> = routes.into_iter().flatten().collect();
        match Precedence::new(&routes, separation) {
            Ok(precedence) => {
                return Ok(Schedule {
                    routes,
                    order,
                    precedence,
                });
            }
            Err(Stuck::OnParked { robot, on }) => {
                let (a, b) = (&requests[robot].name, &requests[on].name);
                last_failure = format!("{a} would wait for ever for {b} to leave its goal");
            }
            Err(Stuck::Circle) => {
                last_failure = "the robots would wait on each other in a circle".into();
            }
        }
    }
    Err(format!(
        "no priority order gives every robot a route: {last_failure}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::services::fleet::route::distance;
    use crate::world::grid::{FREE, OCCUPIED};

    fn request(name: &str, start: (f64, f64), goals: &[(f64, f64)]) -> Request {
        Request {
            name: name.into(),
            start,
            goals: goals.to_vec(),
        }
    }

    /// Two rooms 2 m × 1.5 m joined by a door one cell wide, 0.1 m cells.
    fn two_rooms() -> OccupancyGrid {
        let mut g = OccupancyGrid::new(41, 15, 0.1, 0.0, 0.0, FREE).unwrap();
        for y in 0..15 {
            if y != 7 {
                g.set(Cell::new(20, y), OCCUPIED);
            }
        }
        g
    }

    #[test]
    fn two_robots_swap_rooms_through_one_door_and_never_come_near() {
        let g = two_rooms();
        let requests = [
            request("a", (0.55, 0.75), &[(3.55, 0.75)]),
            request("b", (3.55, 0.75), &[(0.55, 0.75)]),
        ];
        let s = schedule(&g, &requests, 0.6).unwrap();
        let end = s.routes.iter().map(TimedRoute::end_tick).max().unwrap();
        for t in 0..=end {
            let (a, b) = (s.routes[0].position_at(t), s.routes[1].position_at(t));
            // Checked at the searched ticks; between them a cell's slack.
            assert!(distance(a, b) >= 0.5, "tick {t}: {a:?} {b:?}");
        }
        for (r, q) in s.routes.iter().zip(&requests) {
            assert!(distance(r.steps().last().unwrap().at, q.goals[0]) < 0.1);
        }
        assert_eq!(s.order, vec![0, 1]);
    }

    #[test]
    fn an_unreachable_goal_is_named() {
        let mut g = two_rooms();
        g.set(Cell::new(20, 7), OCCUPIED);
        let requests = [request("a", (0.55, 0.75), &[(3.55, 0.75)])];
        let why = schedule(&g, &requests, 0.6).unwrap_err();
        assert!(why.contains("a's goal 0 cannot be reached"), "{why}");
    }

    #[test]
    fn robots_that_would_end_too_close_are_named_together() {
        let requests = [
            request("a", (0.55, 0.75), &[(3.55, 0.75)]),
            request("b", (3.55, 1.25), &[]),
        ];
        let why = schedule(&two_rooms(), &requests, 0.6).unwrap_err();
        assert!(why.contains("a and b would end 0.50 m apart"), "{why}");
    }

    #[test]
    fn orders_turn_then_reverse() {
        assert_eq!(orders(2), vec![vec![0, 1], vec![1, 0]]);
        assert_eq!(orders(3)[1], vec![1, 2, 0]);
        assert_eq!(orders(3)[3], vec![2, 1, 0]);
    }
}
