//! The lawnmower survey: boustrophedon lanes across the free space, each
//! lane's two ends a goal for the navigator, so the planner takes the robot
//! from one lane to the next around whatever is in between.
//!
//! Lanes run along x at y = min y + spacing/2 + k·spacing (and, cross-hatched,
//! along y at x = min x + spacing/2 + k·spacing too). Each lane is cut
//! into runs where the (inflated) planning grid is traversable at the lane
//! and `margin` either side of it, less `margin` at either end (so a small
//! localization error never puts the robot in an inflated cell, where no
//! plan starts); runs shorter than a cell pair are dropped. The runs are
//! then driven greedily: next the run whose nearer end is fewest grid steps
//! away (by a breadth-first search on the grid, so a wall between two rooms
//! counts), entered at that end — a room is finished before the next.

use crate::base::pose::Pose2;
use crate::base::shapes::Bounds;
use crate::msg::{LaserScan, Time, Twist};
use crate::services::control::navigator::{NavState, Navigator};
use crate::world::grid::{Cell, OccupancyGrid};

/// One run of a lane: drive from `from` to `to`, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// Start.
    pub from: (f64, f64),
    /// End.
    pub to: (f64, f64),
}

/// The runs of the lanes over `area` on `grid`, lane by lane: lanes along x,
/// then, with `crosshatch`, lanes along y across them (so a pocket narrower
/// in y than the robot's clearance, which no x lane enters, is surveyed too).
pub fn lanes(
    grid: &OccupancyGrid,
    area: &Bounds,
    spacing: f64,
    margin: f64,
    crosshatch: bool,
) -> Vec<Run> {
    let mut out = lanes_along(grid, area, spacing, margin, Axis::X);
    if crosshatch {
        out.extend(lanes_along(grid, area, spacing, margin, Axis::Y));
    }
    out
}

/// The axis a lane runs along.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    X,
    Y,
}

impl Axis {
    /// The point `along` the lane at `across` it, m.
    fn point(self, along: f64, across: f64) -> (f64, f64) {
        match self {
            Axis::X => (along, across),
            Axis::Y => (across, along),
        }
    }

    /// `area`'s extent along the lanes and across them: (min, max) each.
    fn extents(self, area: &Bounds) -> ((f64, f64), (f64, f64)) {
        let x = (area.min_x, area.max_x);
        let y = (area.min_y, area.max_y);
        match self {
            Axis::X => (x, y),
            Axis::Y => (y, x),
        }
    }
}

/// The runs of the lanes along `axis`, lane by lane.
fn lanes_along(
    grid: &OccupancyGrid,
    area: &Bounds,
    spacing: f64,
    margin: f64,
    axis: Axis,
) -> Vec<Run> {
    let res = grid.resolution();
    let ((along_min, along_max), (across_min, across_max)) = axis.extents(area);
    let mut out = Vec::new();
    let mut v = across_min + spacing / 2.0;
    let mut lane = 0usize;
    while v <= across_max - spacing / 4.0 {
        let mut runs: Vec<(f64, f64)> = Vec::new();
        let mut start: Option<f64> = None;
        let mut u = along_min + res / 2.0;
        let mut last_free = f64::NAN;
        while u <= along_max {
            let free = [v - margin, v, v + margin].iter().all(|&v| {
                let (x, y) = axis.point(u, v);
                grid.world_to_cell(x, y)
                    .is_some_and(|c: Cell| grid.is_traversable(c))
            });
            match (free, start) {
                (true, None) => start = Some(u),
                (false, Some(s)) => {
                    runs.push((s, last_free));
                    start = None;
                }
                _ => {}
            }
            if free {
                last_free = u;
            }
            u += res;
        }
        if let Some(s) = start {
            runs.push((s, last_free));
        }
        let mut runs: Vec<Run> = runs
            .into_iter()
            .filter_map(|(s, e)| {
                let (a, b) = (s + margin, e - margin);
                (b - a >= 2.0 * res).then_some(Run {
                    from: axis.point(a, v),
                    to: axis.point(b, v),
                })
            })
            .collect();
        if lane % 2 == 1 {
            runs.reverse();
            for r in &mut runs {
                std::mem::swap(&mut r.from, &mut r.to);
            }
        }
        out.extend(runs);
        lane += 1;
        v += spacing;
    }
    out
}

/// Grid steps (4-connected, traversable cells) from `from` to every cell;
/// `usize::MAX` where it cannot go.
fn steps_from(grid: &OccupancyGrid, from: (f64, f64)) -> Vec<usize> {
    let mut dist = vec![usize::MAX; grid.len()];
    let mut queue = std::collections::VecDeque::new();
    if let Some(i) = grid
        .world_to_cell(from.0, from.1)
        .and_then(|c| grid.index(c))
    {
        dist[i] = 0;
        queue.push_back(i);
    }
    let w = grid.width();
    while let Some(i) = queue.pop_front() {
        let (x, y) = (i % w, i / w);
        let next = [
            (x > 0).then(|| i - 1),
            (x + 1 < w).then(|| i + 1),
            (y > 0).then(|| i - w),
            (y + 1 < grid.height()).then(|| i + w),
        ];
        for j in next.into_iter().flatten() {
            if dist[j] == usize::MAX && grid.cell_at(j).is_some_and(|c| grid.is_traversable(c)) {
                dist[j] = dist[i] + 1;
                queue.push_back(j);
            }
        }
    }
    dist
}

/// Orders `runs` greedily from `start`: each next run is the one whose
/// nearer end is fewest grid steps from where the last ended, driven from
/// that end; runs it cannot reach go last, in lane order.
pub fn order(grid: &OccupancyGrid, start: (f64, f64), runs: Vec<Run>) -> Vec<Run> {
    let at = |d: &[usize], p: (f64, f64)| {
        grid.world_to_cell(p.0, p.1)
            .and_then(|c| grid.index(c))
            .map_or(usize::MAX, |i| d[i])
    };
    let mut left = runs;
    let mut out = Vec::with_capacity(left.len());
    let mut here = start;
    while !left.is_empty() {
        let d = steps_from(grid, here);
        let best = left
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let (a, b) = (at(&d, r.from), at(&d, r.to));
                (k, a.min(b), b < a)
            })
            .min_by_key(|&(k, steps, _)| (steps, k));
        let Some((k, steps, flip)) = best else { break };
        if steps == usize::MAX {
            out.append(&mut left);
            break;
        }
        let mut run = left.remove(k);
        if flip {
            std::mem::swap(&mut run.from, &mut run.to);
        }
        here = run.to;
        out.push(run);
    }
    out
}

/// Where the lawnmower is in its run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Leg {
    /// Going to the run's start.
    ToStart,
    /// Driving the run.
    Along,
}

/// The lawnmower's state.
pub struct Lawnmower {
    navigator: Navigator,
    runs: Vec<Run>,
    next: usize,
    leg: Option<Leg>,
    done_runs: usize,
    skipped: usize,
}

impl Lawnmower {
    /// Drives `runs` with `navigator` (set up at the survey's speed).
    pub fn new(navigator: Navigator, runs: Vec<Run>) -> Lawnmower {
        Lawnmower {
            navigator,
            runs,
            next: 0,
            leg: None,
            done_runs: 0,
            skipped: 0,
        }
    }

    /// Runs driven end to end, runs skipped (a goal not reached), and all runs.
    pub fn progress(&self) -> (usize, usize, usize) {
        (self.done_runs, self.skipped, self.runs.len())
    }

    /// Whether every run has been driven or skipped.
    pub fn finished(&self) -> bool {
        self.next >= self.runs.len() && !self.navigator.busy()
    }

    /// The navigator driving the lanes.
    pub fn navigator(&self) -> &Navigator {
        &self.navigator
    }

    /// Hands the next goal to the navigator when it is free.
    fn advance(&mut self, pose: &Pose2, now: Time) {
        while !self.navigator.busy() && self.next < self.runs.len() {
            let reached = self.navigator.state() == NavState::Arrived;
            let run = self.runs[self.next];
            let (leg, goal) = match self.leg {
                None => (Leg::ToStart, run.from),
                Some(Leg::ToStart) if reached => (Leg::Along, run.to),
                Some(Leg::Along) if reached => {
                    self.done_runs += 1;
                    self.next += 1;
                    self.leg = None;
                    continue;
                }
                Some(_) => {
                    // Not reached (no plan, or given up): skip the run.
                    self.skipped += 1;
                    self.next += 1;
                    self.leg = None;
                    continue;
                }
            };
            self.leg = Some(leg);
            if self.navigator.go_to(goal, pose, now).is_err() {
                // The navigator logged why; the next pass skips the run.
                continue;
            }
        }
    }

    /// One control tick at the estimated `pose`, with the scan if one came.
    pub fn update(
        &mut self,
        now: Time,
        pose: &Pose2,
        scan: Option<&LaserScan>,
        scan_mount: (f64, f64),
    ) -> Twist {
        self.advance(pose, now);
        self.navigator.update(now, pose, scan, scan_mount)
    }
}
