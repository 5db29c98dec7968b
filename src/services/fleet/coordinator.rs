//! The fleet's coordinator: plans every robot's goals at once in space and
//! time (prioritised planning, `prioritised`), hands each robot its legs as
//! corners to follow, and while they drive holds a robot back at the last
//! step it may enter (the precedence of `precedence`). It sees each robot's
//! own pose estimate only, as a fleet manager on the robots' network would.

use crate::base::pose::Pose2;
use crate::msg::Twist;
use crate::services::fleet::precedence::Precedence;
use crate::services::fleet::prioritised::{Request, schedule};
use crate::services::fleet::route::TimedRoute;
use crate::services::fleet::simplify::corners;
use crate::services::fleet::track::Track;
use crate::world::grid::OccupancyGrid;

/// How far a follower's legs may stray from the planned cells, m.
const CORNER_TOLERANCE: f64 = 0.08;

/// The fleet's coordinator.
#[derive(Debug, Clone)]
pub struct Coordinator {
    routes: Vec<TimedRoute>,
    legs: Vec<Vec<Vec<(f64, f64)>>>,
    tracks: Vec<Track>,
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
        let mut legs = Vec::with_capacity(requests.len());
        let mut tracks = Vec::with_capacity(requests.len());
        for (route, q) in s.routes.iter().zip(requests) {
            let (robot_legs, track) = follow(grid, route, &q.goals);
            legs.push(robot_legs);
            tracks.push(track);
        }
        let n = requests.len();
        Ok(Coordinator {
            precedence: s.precedence,
            routes: s.routes,
            legs,
            tracks,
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

    /// Takes robot `robot`'s pose estimate: its progress is the last step
    /// it has reached along the corners it follows (never back).
    pub fn observe(&mut self, robot: usize, estimate: &Pose2) {
        let track = &mut self.tracks[robot];
        track.observe((estimate.x, estimate.y));
        self.progress[robot] = self.progress[robot].max(track.step());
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

/// A route's legs as corners for the follower (each leg's last corner the
/// goal itself, not the centre of its cell), and the track that measures
/// the robot's progress along them.
fn follow(
    grid: &OccupancyGrid,
    route: &TimedRoute,
    goals: &[(f64, f64)],
) -> (Vec<Vec<(f64, f64)>>, Track) {
    let steps: Vec<(f64, f64)> = route.steps().iter().map(|s| s.at).collect();
    let mut legs = Vec::with_capacity(route.legs());
    let (mut all, mut at) = (vec![steps[0]], vec![0]);
    let mut first = 0;
    for (k, &goal) in goals.iter().enumerate().take(route.legs()) {
        let end = route.leg_end(k);
        let kept = corners(grid, &steps[first..=end], CORNER_TOLERANCE);
        let mut leg: Vec<(f64, f64)> = kept.iter().map(|&i| steps[first + i]).collect();
        if let Some(last) = leg.last_mut() {
            *last = goal;
        }
        for (&i, &c) in kept.iter().zip(&leg).skip(1) {
            all.push(c);
            at.push(first + i);
        }
        legs.push(leg);
        first = end;
    }
    let track = Track::new(&steps, all, &at);
    (legs, track)
}
