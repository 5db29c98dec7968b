//! The go-to-destination service (thesis use case "GoToDestination"): a small
//! state machine over manual and automatic modes that plans from the current
//! estimated pose, follows the path, and stops for obstacles. It sees only a
//! pose estimate and scans; it never sees the simulator.

use serde::Serialize;

use crate::base::pose::Pose2;
use crate::msg::{LaserScan, Time, Twist};
use crate::services::control::obstacle_stop::{ObstacleStop, ObstacleStopConfig};
use crate::services::control::pure_pursuit::{PurePursuit, PurePursuitConfig};
use crate::services::control::rotate_then_drive::{
    FollowState, RotateThenDrive, RotateThenDriveConfig,
};
use crate::services::control::teleop::{Key, Teleop};
use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::graph::Connectivity;
use crate::services::plan::metrics::Plan;
use crate::services::plan::planner::Planner;
use crate::services::plan::waypoints::taut_waypoints;
use crate::world::grid::{OCCUPIED, OccupancyGrid};

/// The states of the machine, as reports list them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NavState {
    /// Auto mode, nothing to do.
    Idle,
    /// Manual mode.
    Manual,
    /// Following a path.
    Following,
    /// Stopped for an obstacle, waiting.
    Blocked,
    /// At the last goal.
    Arrived,
}

use crate::services::control::event::{EventKind, NavEvent};
use crate::services::control::follower_kind::FollowerKind;
use crate::services::control::mode::Mode;
use crate::services::control::tuning::Tuning;

/// Settings of the navigator.
#[derive(Debug, Clone)]
pub struct NavigatorConfig {
    /// The planner.
    pub algorithm: Algorithm,
    /// The grid's connectivity.
    pub connectivity: Connectivity,
    /// The follower.
    pub follower: FollowerKind,
    /// Rotate-then-drive settings.
    pub rotate_then_drive: RotateThenDriveConfig,
    /// Pure-pursuit settings.
    pub pure_pursuit: PurePursuitConfig,
    /// Obstacle-stop settings.
    pub obstacle_stop: ObstacleStopConfig,
    /// Radius an obstacle's cells are marked with when replanning around it, m.
    pub obstacle_mark_radius: f64,
    /// Robot limits for teleop, m/s and rad/s.
    pub limits: (f64, f64),
    /// How far the robot's front is ahead of the LiDAR, m: an obstacle beyond
    /// the target plus this is not in the way.
    pub lidar_to_front: f64,
    /// Half the robot's width, m (the obstacle stop's strip).
    pub half_width: f64,
    /// The radius the grid was inflated by, m: obstacles marked for a replan
    /// are inflated by it too.
    pub inflation_radius: f64,
}

/// Clearance beyond the target within which a return still stops the robot, m.
const STOP_MARGIN: f64 = 0.05;

/// The longest a turn in place waits for its sweep to clear, s: a robot
/// passing by at the survey's 0.1 m/s clears a turning robot's circle in
/// about this.
const TURN_HOLD_S: f64 = 5.0;

/// A blocked robot turns to face its target when off by more than this, rad.
const FACE_TARGET_TOLERANCE: f64 = 0.1;

/// An outside velocity command lapses after this long without another, s
/// (the firmware's command timeout, facts §2.1).
const DRIVE_LAPSE: f64 = 0.5;

/// Refusals of outside commands in auto mode are logged at most this
/// often, s (a teleop sends ten a second).
const REFUSAL_EVERY: f64 = 1.0;

enum Follower {
    Corners(RotateThenDrive),
    Pursuit(PurePursuit),
}

/// The navigator.
pub struct Navigator {
    config: NavigatorConfig,
    base_grid: OccupancyGrid,
    planner: Planner,
    follower: Follower,
    stop: ObstacleStop,
    teleop: Teleop,
    mode: Mode,
    goal: Option<(f64, f64)>,
    last_plan: Option<Plan>,
    plans_made: u64,
    driven: Option<(Twist, f64)>,
    last_refusal: Option<f64>,
    /// When a clamped `/cmd_vel` was last said, s.
    last_clamp: Option<f64>,
    was_blocked: bool,
    /// The last tick a turn in place was free to sweep, s.
    turn_free_at: Option<f64>,
    /// Whether the path was given (a fleet's route), not planned here: it
    /// is waited on, never replanned around an obstacle.
    path_given: bool,
    states: Vec<NavState>,
    events: Vec<NavEvent>,
}

impl Navigator {
    /// A navigator planning on `grid`, starting in `mode`.
    pub fn new(grid: OccupancyGrid, config: NavigatorConfig, mode: Mode) -> Navigator {
        let follower = match config.follower {
            FollowerKind::RotateThenDrive => {
                Follower::Corners(RotateThenDrive::new(config.rotate_then_drive.clone()))
            }
            FollowerKind::PurePursuit => {
                Follower::Pursuit(PurePursuit::new(config.pure_pursuit.clone()))
            }
        };
        let mut nav = Navigator {
            planner: Planner::new(&grid, config.connectivity),
            base_grid: grid,
            follower,
            stop: ObstacleStop::new(config.obstacle_stop.clone(), config.half_width),
            teleop: Teleop::new(config.limits.0, config.limits.1),
            mode,
            goal: None,
            last_plan: None,
            plans_made: 0,
            driven: None,
            last_refusal: None,
            last_clamp: None,
            was_blocked: false,
            turn_free_at: None,
            path_given: false,
            states: Vec::new(),
            events: Vec::new(),
            config,
        };
        nav.note_state();
        nav
    }

    fn event(&mut self, now: Time, kind: EventKind) {
        self.events.push(NavEvent {
            time: now.seconds(),
            kind,
        });
    }

    fn note_state(&mut self) {
        let s = self.state();
        if self.states.last() != Some(&s) {
            self.states.push(s);
        }
    }

    /// The state now.
    pub fn state(&self) -> NavState {
        if self.mode == Mode::Manual {
            return NavState::Manual;
        }
        let following = match &self.follower {
            Follower::Corners(f) => {
                f.state() != FollowState::Idle && f.state() != FollowState::Arrived
            }
            Follower::Pursuit(p) => p.active(),
        };
        let arrived = match &self.follower {
            Follower::Corners(f) => f.state() == FollowState::Arrived,
            Follower::Pursuit(p) => p.arrived(),
        };
        match (following, self.stop.blocked(), arrived) {
            (true, true, _) => NavState::Blocked,
            (true, false, _) => NavState::Following,
            (false, _, true) => NavState::Arrived,
            _ => NavState::Idle,
        }
    }

    /// The mode now.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Every state the machine has been in, in order.
    pub fn states(&self) -> &[NavState] {
        &self.states
    }

    /// Every event so far.
    pub fn events(&self) -> &[NavEvent] {
        &self.events
    }

    /// The last plan made.
    pub fn last_plan(&self) -> Option<&Plan> {
        self.last_plan.as_ref()
    }

    /// Switches mode; switching to manual during a goal stops the goal.
    pub fn set_mode(&mut self, mode: Mode, now: Time) {
        if mode == self.mode {
            return;
        }
        if mode == Mode::Manual && self.goal.is_some() {
            self.cancel();
            self.event(now, EventKind::GoalCancelled { by_manual: true });
        }
        self.mode = mode;
        self.driven = None;
        self.teleop.press(Key::Stop);
        self.event(now, EventKind::Mode(mode));
        self.note_state();
    }

    /// Changes a setting while running (logged as an event).
    pub fn tune(&mut self, tuning: Tuning, now: Time) {
        match tuning {
            Tuning::Speed { follower, speed } => {
                match follower {
                    FollowerKind::RotateThenDrive => self.config.rotate_then_drive.speed = speed,
                    FollowerKind::PurePursuit => self.config.pure_pursuit.speed = speed,
                }
                match &mut self.follower {
                    Follower::Corners(f) if follower == FollowerKind::RotateThenDrive => {
                        f.set_speed(speed)
                    }
                    Follower::Pursuit(p) if follower == FollowerKind::PurePursuit => {
                        p.set_speed(speed)
                    }
                    _ => {}
                }
            }
            Tuning::StopEnabled(on) => {
                self.config.obstacle_stop.enabled = on;
                self.stop.set_enabled(on);
            }
            Tuning::StopDistance(d) => {
                self.config.obstacle_stop.stop_distance = d;
                self.stop.set_stop_distance(d);
            }
        }
        self.event(now, EventKind::Tuned(tuning));
    }

    /// Drops the goal being driven to (the operator's cancel); false when
    /// there was none.
    pub fn cancel_goal(&mut self, now: Time) -> bool {
        if self.goal.is_none() {
            return false;
        }
        self.cancel();
        self.event(now, EventKind::GoalCancelled { by_manual: false });
        self.note_state();
        true
    }

    /// A velocity command from outside (a client's `/cmd_vel`): in manual
    /// mode it drives until the next one, a key, or [`DRIVE_LAPSE`] without
    /// another; in auto mode it is refused (an event, at most once a second).
    /// Returns whether it was taken.
    pub fn drive(&mut self, cmd: Twist, now: Time) -> bool {
        if self.mode == Mode::Manual {
            // The keys' held command yields to the client's, and stays off
            // once the client's lapses.
            self.teleop.press(Key::Stop);
            self.driven = Some((cmd, now.seconds() + DRIVE_LAPSE));
            return true;
        }
        let t = now.seconds();
        if self
            .last_refusal
            .is_none_or(|last| t - last >= REFUSAL_EVERY)
        {
            self.last_refusal = Some(t);
            self.event(now, EventKind::CmdVelRefused);
        }
        false
    }

    /// A client's message or call was refused (`what`: which, and why).
    pub fn refuse_input(&mut self, now: Time, what: String) {
        self.event(now, EventKind::InputRefused(what));
    }

    /// A client's `/cmd_vel` was clamped to the robot's limits (said at
    /// most once every few seconds, as refusals are).
    pub fn note_clamped(&mut self, now: Time, linear: f64, angular: f64) {
        let t = now.seconds();
        if self.last_clamp.is_none_or(|last| t - last >= REFUSAL_EVERY) {
            self.last_clamp = Some(t);
            self.event(now, EventKind::CmdVelClamped { linear, angular });
        }
    }

    /// Plans made so far (a new one is published on `/plan`).
    pub fn plans_made(&self) -> u64 {
        self.plans_made
    }

    fn cancel(&mut self) {
        self.goal = None;
        match &mut self.follower {
            Follower::Corners(f) => f.cancel(),
            Follower::Pursuit(p) => p.set_path(Vec::new()),
        }
    }

    /// A teleop key; ignored (with an event) in auto mode.
    pub fn key(&mut self, key: Key, now: Time) {
        if self.mode != Mode::Manual {
            self.event(now, EventKind::TeleopIgnored);
            return;
        }
        self.driven = None;
        self.teleop.press(key);
    }

    /// Asks to go to `goal` from the estimated pose `from`. Refused in manual
    /// mode ("manual control active"); a planning failure is an event and
    /// returns the reason.
    pub fn go_to(&mut self, goal: (f64, f64), from: &Pose2, now: Time) -> Result<(), String> {
        if self.mode == Mode::Manual {
            self.event(now, EventKind::ManualControlActive);
            return Err("manual control active".into());
        }
        self.goal = Some(goal);
        self.path_given = false;
        self.replan(from, now)
    }

    /// Follows `corners` (map frame, m; the first where the robot is, the
    /// last the goal) as given, planning nothing: a fleet's route, kept in
    /// time with the others by the coordinator. Refused in manual mode and
    /// for no corners; returns the path's length, m.
    pub fn follow(&mut self, corners: Vec<(f64, f64)>, now: Time) -> Result<f64, String> {
        if self.mode == Mode::Manual {
            self.event(now, EventKind::ManualControlActive);
            return Err("manual control active".into());
        }
        let Some(&goal) = corners.last() else {
            return Err("a route needs at least one point".into());
        };
        let length_m = corners
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum();
        match &mut self.follower {
            Follower::Corners(f) => f.set_path(corners),
            Follower::Pursuit(p) => p.set_path(corners),
        }
        self.goal = Some(goal);
        self.path_given = true;
        self.last_plan = None;
        self.event(now, EventKind::Planned { length_m, goal });
        self.plans_made += 1;
        self.note_state();
        Ok(length_m)
    }

    fn replan(&mut self, from: &Pose2, now: Time) -> Result<(), String> {
        let Some(goal) = self.goal else { return Ok(()) };
        match self
            .planner
            .plan_points(self.config.algorithm, (from.x, from.y), goal)
        {
            Ok(plan) => {
                match &mut self.follower {
                    Follower::Corners(f) => {
                        let grid = self.planner.graph().grid();
                        let waypoints = taut_waypoints(grid, &plan.cells);
                        let mut points: Vec<(f64, f64)> =
                            waypoints.iter().map(|&c| grid.cell_center(c)).collect();
                        // Drive to the goal itself, not the centre of its cell.
                        if let Some(last) = points.last_mut() {
                            *last = goal;
                        }
                        f.set_path(points)
                    }
                    Follower::Pursuit(p) => p.set_path(plan.points.clone()),
                }
                self.event(
                    now,
                    EventKind::Planned {
                        length_m: plan.length_m,
                        goal,
                    },
                );
                self.last_plan = Some(plan);
                self.plans_made += 1;
                self.note_state();
                Ok(())
            }
            Err(e) => {
                let reason = crate::base::error::Error::from(e).to_string();
                self.event(now, EventKind::PlanFailed(reason.clone()));
                self.cancel();
                Err(reason)
            }
        }
    }

    /// Marks the obstacle seen in `scan` from `pose` in a copy of the grid and
    /// replans around it.
    fn replan_around(&mut self, scan: &LaserScan, pose: &Pose2, scan_mount: (f64, f64), now: Time) {
        let mut grid = self.base_grid.clone();
        let (ox, oy) = pose.transform_point(scan_mount.0, scan_mount.1);
        let half = self.config.obstacle_stop.cone_deg.to_radians();
        let reach = self.config.obstacle_mark_radius + self.config.inflation_radius;
        for (i, &r) in scan.ranges.iter().enumerate() {
            let r = r as f64;
            let a = crate::base::pose::wrap_angle(
                scan.angle_min as f64 + i as f64 * scan.angle_increment as f64,
            );
            if r < scan.range_min as f64
                || r > self.config.obstacle_stop.stop_distance * 2.0
                || a.abs() > half
            {
                continue;
            }
            let (hx, hy) = (ox + r * (pose.yaw + a).cos(), oy + r * (pose.yaw + a).sin());
            let res = grid.resolution();
            let n = (reach / res).ceil() as i64;
            for dy in -n..=n {
                for dx in -n..=n {
                    let (x, y) = (hx + dx as f64 * res, hy + dy as f64 * res);
                    if (dx as f64 * res).hypot(dy as f64 * res) <= reach
                        && let Some(c) = grid.world_to_cell(x, y)
                    {
                        grid.set(c, OCCUPIED);
                    }
                }
            }
        }
        self.planner = Planner::new(&grid, self.config.connectivity);
        self.event(now, EventKind::Replanning);
        let _ = self.replan(pose, now);
        self.planner = Planner::new(&self.base_grid, self.config.connectivity);
    }

    /// One control tick: the pose estimate now and, when a scan arrived, the scan.
    /// `scan_mount` is the LiDAR's (x, y) on the robot, for replanning.
    pub fn update(
        &mut self,
        now: Time,
        pose: &Pose2,
        scan: Option<&LaserScan>,
        scan_mount: (f64, f64),
    ) -> Twist {
        if let Some(scan) = scan {
            // How far ahead, along the heading, the robot is headed before it turns.
            let within = self.target().map_or(f64::INFINITY, |t| {
                let ahead = (t.0 - pose.x) * pose.yaw.cos() + (t.1 - pose.y) * pose.yaw.sin();
                ahead.max(0.0) + self.config.lidar_to_front + STOP_MARGIN
            });
            let blocked = self.stop.update(scan, within, scan_mount);
            if self.mode == Mode::Auto && self.goal.is_some() {
                if blocked && !self.was_blocked {
                    self.event(
                        now,
                        EventKind::ObstacleStop {
                            distance_m: self.stop.nearest().unwrap_or(0.0),
                        },
                    );
                } else if !blocked && self.was_blocked {
                    self.event(now, EventKind::ObstacleCleared);
                }
                if blocked && !self.path_given && self.stop.should_replan(now) {
                    self.replan_around(scan, pose, scan_mount, now);
                    self.stop = ObstacleStop::new(
                        self.config.obstacle_stop.clone(),
                        self.config.half_width,
                    );
                }
            }
            self.was_blocked = blocked;
        }
        let cmd = match self.mode {
            Mode::Manual => match self.driven {
                Some((cmd, until)) if now.seconds() < until => cmd,
                _ => self.teleop.command(),
            },
            Mode::Auto => match &mut self.follower {
                Follower::Corners(f) => f.update(pose),
                Follower::Pursuit(p) => p.update(pose, self.stop.nearest()),
            },
        };
        // The stop holds the robot back. Turning in place stays allowed: a
        // follower that cut a corner turns to face where it is headed, which
        // takes a wall beside the path out of the way; an obstacle dead
        // ahead keeps it waiting.
        let cmd = if self.mode == Mode::Auto && self.stop.blocked() && cmd.linear.x > 0.0 {
            let bearing = self.target().map_or(0.0, |t| {
                crate::base::pose::angle_diff((t.1 - pose.y).atan2(t.0 - pose.x), pose.yaw)
            });
            if bearing.abs() > FACE_TARGET_TOLERANCE {
                Twist::planar(0.0, (2.0 * bearing).clamp(-0.5, 0.5))
            } else {
                Twist::default()
            }
        } else {
            cmd
        };
        // A turn in place waits while it would sweep into something, for a
        // while: what passes by goes, a wall stays.
        let turning = cmd.linear.x == 0.0 && cmd.angular.z != 0.0;
        let hold = self.mode == Mode::Auto && turning && self.stop.turn_blocked();
        if !hold {
            self.turn_free_at = Some(now.seconds());
        }
        // The hold counts from the last tick the turn was free.
        let free_at = *self.turn_free_at.get_or_insert(now.seconds());
        let cmd = if hold && now.seconds() - free_at < TURN_HOLD_S {
            Twist::default()
        } else {
            cmd
        };
        let before = self.states.last().copied();
        self.note_state();
        if self.states.last() == Some(&NavState::Arrived)
            && before != Some(NavState::Arrived)
            && let Some(g) = self.goal.take()
        {
            self.event(now, EventKind::GoalReached { goal: g });
        }
        cmd
    }

    /// The corner or look-ahead point being driven to, if any.
    pub fn target(&self) -> Option<(f64, f64)> {
        match &self.follower {
            Follower::Corners(f) => f.target(),
            Follower::Pursuit(p) => p.last_lookahead().or(self.goal),
        }
    }

    /// The grid being planned on (obstacles seen so far marked), for display.
    pub fn grid(&self) -> &OccupancyGrid {
        self.planner.graph().grid()
    }

    /// The cells the last search expanded, for display (a pass over the grid).
    pub fn expanded_cells(&self) -> Vec<crate::world::grid::Cell> {
        self.planner.expanded_cells()
    }

    /// Whether a goal is being pursued.
    pub fn busy(&self) -> bool {
        self.goal.is_some()
    }
}
