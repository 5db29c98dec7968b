//! The random-walk survey (the thesis's manual random path, automated):
//! drive straight; when the LiDAR sees an obstacle ahead, turn in place by a
//! seeded random angle towards a clear direction, and drive on.
//!
//! The obstacle stop ([`ObstacleStop`], the scenario's `[obstacle_stop]`)
//! watches the strip ahead; a second rule keeps every return at least
//! `clearance` (the robot's circumscribed radius plus a margin) from
//! `base_footprint` in the half-plane ahead. The robot only ever moves
//! forward, which brings nearer only what is ahead, so nothing is ever
//! inside that circle and turning in place cannot touch anything. The turns
//! and the straight lines are the rotate-then-drive follower's, aimed at a
//! point far along the chosen heading.

use crate::base::noise::NoiseStream;
use crate::base::pose::{Pose2, wrap_angle};
use crate::msg::{LaserScan, Twist};
use crate::services::control::obstacle_stop::{ObstacleStop, ObstacleStopConfig};
use crate::services::control::rotate_then_drive::{
    FollowState, RotateThenDrive, RotateThenDriveConfig,
};

/// How far ahead the follower's target is put, m (beyond any room).
const FAR: f64 = 1000.0;
/// Random turns tried before taking the clearest of a fan of headings.
const TRIES: usize = 24;
/// Headings of that fan.
const FAN: usize = 72;

/// The random walk's state.
pub struct RandomWalk {
    follower: RotateThenDrive,
    stop: ObstacleStop,
    noise: NoiseStream,
    min_turn: f64,
    clearance: f64,
    scan_mount: (f64, f64),
    turns: usize,
    started: bool,
}

impl RandomWalk {
    /// A walk at `speed` (m/s) turning by at least `min_turn` (rad), keeping
    /// `clearance` (m) free around `base_footprint`; the LiDAR sits at
    /// `scan_mount` (x, y) on the robot; turns are drawn from `seed`.
    pub fn new(
        speed: f64,
        min_turn: f64,
        clearance: f64,
        stop: ObstacleStopConfig,
        half_width: f64,
        scan_mount: (f64, f64),
        seed: u64,
    ) -> RandomWalk {
        RandomWalk {
            follower: RotateThenDrive::new(RotateThenDriveConfig {
                speed,
                ..RotateThenDriveConfig::default()
            }),
            stop: ObstacleStop::new(stop, half_width),
            noise: NoiseStream::new(seed, "survey/random_walk"),
            min_turn,
            clearance,
            scan_mount,
            turns: 0,
            started: false,
        }
    }

    /// Turns made so far.
    pub fn turns(&self) -> usize {
        self.turns
    }

    /// Whether driving along the current heading turned by `turn` (rad) is
    /// clear in `scan`: nothing in the stop's strip, and nothing within the
    /// clearance ahead of the turned heading.
    fn clear(&mut self, scan: &LaserScan, turn: f64) -> bool {
        let mut turned = scan.clone();
        turned.angle_min -= turn as f32;
        turned.angle_max -= turn as f32;
        if self.stop.update(&turned, f64::INFINITY, self.scan_mount) {
            return false;
        }
        let (sx, sy) = self.scan_mount;
        !scan.ranges.iter().enumerate().any(|(i, &r)| {
            let r = r as f64;
            if !(r >= scan.range_min as f64 && r <= scan.range_max as f64) {
                return false;
            }
            let a = scan.angle_min as f64 + i as f64 * scan.angle_increment as f64;
            let (px, py) = (sx + r * a.cos(), sy + r * a.sin());
            let bearing = wrap_angle(py.atan2(px) - turn);
            px.hypot(py) < self.clearance && bearing.abs() < std::f64::consts::FRAC_PI_2
        })
    }

    /// A seeded random turn that is clear, or the clearest of a fan.
    fn choose_turn(&mut self, scan: &LaserScan) -> f64 {
        let span = std::f64::consts::PI - self.min_turn;
        for _ in 0..TRIES {
            let side = if self.noise.uniform() < 0.5 {
                -1.0
            } else {
                1.0
            };
            let turn = side * (self.min_turn + span * self.noise.uniform());
            if self.clear(scan, turn) {
                return turn;
            }
        }
        let (sx, sy) = self.scan_mount;
        let free = |turn: f64| {
            // The nearest return within ±30° of the turned heading.
            scan.ranges
                .iter()
                .enumerate()
                .filter_map(|(i, &r)| {
                    let r = r as f64;
                    let a = scan.angle_min as f64 + i as f64 * scan.angle_increment as f64;
                    let (px, py) = (sx + r * a.cos(), sy + r * a.sin());
                    (r >= scan.range_min as f64 && wrap_angle(py.atan2(px) - turn).abs() < 0.5)
                        .then_some(px.hypot(py))
                })
                .fold(f64::INFINITY, f64::min)
        };
        (0..FAN)
            .map(|k| std::f64::consts::TAU * k as f64 / FAN as f64 - std::f64::consts::PI)
            .max_by(|a, b| free(*a).total_cmp(&free(*b)))
            .unwrap_or(std::f64::consts::PI)
    }

    fn head(&mut self, pose: &Pose2, heading: f64) {
        let far = (pose.x + FAR * heading.cos(), pose.y + FAR * heading.sin());
        self.follower.set_path(vec![(pose.x, pose.y), far]);
    }

    /// One control tick at the estimated `pose`, with the scan if one came.
    pub fn update(&mut self, pose: &Pose2, scan: Option<&LaserScan>) -> Twist {
        if let Some(scan) = scan {
            if !self.started {
                self.started = true;
                let turn = if self.clear(scan, 0.0) {
                    0.0
                } else {
                    self.choose_turn(scan)
                };
                self.head(pose, pose.yaw + turn);
            } else if self.follower.state() == FollowState::Driving && !self.clear(scan, 0.0) {
                let turn = self.choose_turn(scan);
                self.turns += 1;
                self.head(pose, pose.yaw + turn);
            }
        }
        if !self.started {
            return Twist::default();
        }
        self.follower.update(pose)
    }
}
