//! The fleet's coordinator: plans every robot's goals at once in space and
//! time (prioritised planning, `prioritised`), hands each robot its legs as
//! corners to follow, and while they drive holds a robot back at the last
//! step it may enter (the precedence of `precedence`). It sees each robot's
//! own pose estimate only, as a fleet manager on the robots' network would.

use crate::base::pose::Pose2;
use crate::msg::Twist;
use crate::services::fleet::precedence::Precedence;
use crate::services::fleet::prioritised::{Request, schedule};
use crate::services::fleet::route::{TimedRoute, distance};
use crate::services::fleet::simplify::corners;
use crate::world::grid::OccupancyGrid;

/// How far a follower's legs may stray from the planned cells, m.
const CORNER_TOLERANCE: f64 = 0.08;

/// Steps ahead a robot's progress looks for a nearer one.
const LOOK_AHEAD: usize = 2;

/// The fleet's coordinator.
#[derive(Debug, Clone)]
pub struct Coordinator {
    routes: Vec<TimedRoute>,
    legs: Vec<Vec<Vec<(f64, f64)>>>,
    order: Vec<usize>,
    precedence: Precedence,
    progress: Vec<usize>,
    held: Vec<bool>,
    holds: Vec<u32>,
}

impl Coordinator {
    /// Plans `requests` on `grid`, robots `separation` metres apart; why
    /// not when no priority order gives every robot a route.
    pub fn plan(
        grid: &OccupancyGrid,
        requests: &[Request],
        separation: f64,
    ) -> Result<Coordinator, String> {
        let s = schedule(grid, requests, separation)?;
        let legs = s
            .routes
            .iter()
            .zip(requests)
            .map(|(route, q)| {
                (0..route.legs())
                    .map(|k| {
                        let points: Vec<(f64, f64)> = route.leg(k).iter().map(|s| s.at).collect();
                        let mut leg: Vec<(f64, f64)> = corners(grid, &points, CORNER_TOLERANCE)
                            .into_iter()
                            .map(|i| points[i])
                            .collect();
                        // Drive to the goal itself, not the centre of its cell.
                        if let Some(last) = leg.last_mut() {
                            *last = q.goals[k];
                        }
                        leg
                    })
                    .collect()
            })
            .collect();
        let n = requests.len();
        Ok(Coordinator {
            precedence: s.precedence,
            routes: s.routes,
            legs,
            order: s.order,
            progress: vec![0; n],
            held: vec![false; n],
            holds: vec![0; n],
        })
    }

    /// Robot `robot`'s legs, one per goal, as corners (map frame, m) from
    /// where it starts to its goal.
    pub fn legs(&self, robot: usize) -> &[Vec<(f64, f64)>] {
        &self.legs[robot]
    }

    /// The robots by priority, highest first.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Robot `robot`'s planned route.
    pub fn route(&self, robot: usize) -> &TimedRoute {
        &self.routes[robot]
    }

    /// The step of its route robot `robot` is at now.
    pub fn progress(&self, robot: usize) -> usize {
        self.progress[robot]
    }

    /// How many times robot `robot` has been held back so far.
    pub fn holds(&self, robot: usize) -> u32 {
        self.holds[robot]
    }

    /// Takes robot `robot`'s pose estimate: its progress moves on to a
    /// step up to [`LOOK_AHEAD`] ahead that is nearer (never back). The
    /// look-ahead lets a follower's corners cut a route's small bends; it
    /// can also take a one-cell step aside as done before it is driven
    /// (arc-length progress along the corners would not).
    pub fn observe(&mut self, robot: usize, estimate: &Pose2) {
        let steps = self.routes[robot].steps();
        let p = (estimate.x, estimate.y);
        let mut at = self.progress[robot];
        loop {
            let here = distance(steps[at].at, p);
            let ahead = (at + 1..steps.len().min(at + 1 + LOOK_AHEAD))
                .find(|&k| distance(steps[k].at, p) <= here);
            match ahead {
                Some(k) => at = k,
                None => break,
            }
        }
        self.progress[robot] = at;
    }

    /// Robot `robot` has reached the goals of its first `legs` legs: its
    /// progress is at least the last one's end (a follower stops within its
    /// tolerance of the goal, which may be nearer the step before).
    pub fn reached(&mut self, robot: usize, legs: usize) {
        let route = &self.routes[robot];
        if let Some(k) = legs.checked_sub(1).filter(|&k| k < route.legs()) {
            self.progress[robot] = self.progress[robot].max(route.leg_end(k));
        }
    }

    /// Robot `robot`'s command, held back when driving on would take it
    /// into a step it may not enter yet (turning in place stays allowed).
    pub fn gate(&mut self, robot: usize, cmd: Twist) -> Twist {
        let held = self
            .precedence
            .first_blocked(robot, &self.progress)
            .is_some_and(|b| self.progress[robot] + 1 >= b);
        if held && !self.held[robot] {
            self.holds[robot] += 1;
        }
        self.held[robot] = held;
        if held && cmd.linear.x > 0.0 {
            Twist::default()
        } else {
            cmd
        }
    }
}
