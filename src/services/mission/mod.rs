//! A navigation run's services: the localizer's estimate, the navigator,
//! the goal list, the survey and the online map, and what they end with.
//! They see messages and the clock only: nothing here can name the truth.
//! Goals on the true field ask a [`FieldOracle`] the runner hands in; the
//! figures against the truth are the evaluation's (`crate::eval`), which
//! exists only when a truth does.

pub mod outcome; // what the services end with and answer on the way
pub mod spec; // what the services are asked to do, as a scenario gives it

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::msg::{LaserScan, Message, Time, Twist};
use crate::robot::RobotModel;
use crate::services::control::event::EventKind;
use crate::services::control::mode::Mode;
use crate::services::control::navigator::{NavState, Navigator, NavigatorConfig};
use crate::services::control::teleop::Key;
use crate::services::control::tuning::Tuning;
use crate::services::localize::localizer::Localizer;
use crate::services::magmap::readings::SurveyReading;
use crate::services::magmap::{CellPrediction, FieldModel};
use crate::services::plan::goal::{FieldOracle, FieldSource, Goal};
use crate::services::survey::Survey;
use crate::services::survey::online::OnlineMap;
use crate::services::survey::reading::ReadingFrame;
use crate::world::World;
use crate::world::grid::OccupancyGrid;
use crate::world::planning_grid::{free_cells, world_grid};
use outcome::{
    FieldReading, GoToAnswer, GoalOutcome, LocalizerOutcome, MissionOutcome, PlannedPath,
    PlannerMetrics,
};
use spec::MissionSpec;

/// A navigation run in progress.
pub struct Mission {
    navigator: Navigator,
    grid: OccupancyGrid,
    estimate: Pose2,
    localizer: Box<dyn Localizer>,
    scan_mount: (f64, f64),
    sensor_height: f64,
    pending: Vec<(String, Goal)>,
    current: Option<GoalOutcome>,
    goals_started: usize,
    results: Vec<GoalOutcome>,
    scan: Option<LaserScan>,
    last_mag: Option<[f64; 3]>,
    published: Option<Pose2>,
    field_readings: Vec<FieldReading>,
    kind: crate::services::localize::kind::LocalizerKind,
    first_plan: Option<PlannedPath>,
    base: std::path::PathBuf,
    frame: ReadingFrame,
    last_reading: Option<SurveyReading>,
    last_odom: Option<Pose2>,
    readings: u64,
    survey: Option<Survey>,
    map: Option<OnlineMap>,
    map_source: usize,
    learned_map_out: Option<std::path::PathBuf>,
    field_cells: Option<OccupancyGrid>,
    shared: Option<(u64, f64)>,
    oracle: Option<Box<dyn FieldOracle>>,
    routes: std::collections::VecDeque<Vec<(f64, f64)>>,
}

/// Simulated seconds between online maps handed to the localizer.
const SHARE_EVERY: f64 = 60.0;

impl Mission {
    /// Prepares the services `spec` asks for on `world`, the robot starting
    /// at `start`, their randomness seeded from `seed`; field goals on the
    /// truth ask `oracle` (none: they fail, saying the world gives no true
    /// field).
    pub fn new(
        spec: &MissionSpec,
        world: &World,
        robot: &RobotModel,
        start: Pose2,
        seed: u64,
        oracle: Option<Box<dyn FieldOracle>>,
    ) -> Result<Mission> {
        let nav = &spec.navigation;
        let radius = inflation_radius(spec, robot);
        let grid = Mission::planning_grid(spec, world, robot)?;
        let config = navigator_config(spec, robot, radius);
        let map = world_grid(world, nav.planner.resolution, 0.0)?;
        let base = spec.base();
        let localizer = localizer(spec, world, robot, (start, seed), &map)?;
        let field_cells = localizer.wants_online_map().then(|| map.clone());
        let pending = nav
            .goals
            .iter()
            .map(|g| {
                g.to.parse::<Goal>()
                    .map(|goal| (g.to.clone(), goal.relative_to(&base)))
            })
            .collect::<Result<Vec<_>>>()?;
        let survey = spec
            .survey
            .as_ref()
            .map(|s| crate::services::survey::build(s, start, seed, world, robot, &grid, &config));
        let thesis_mode = spec.survey.as_ref().is_some_and(|s| s.thesis_mode);
        let map = spec
            .mapping
            .as_ref()
            .map(|m| OnlineMap::new(m, world, thesis_mode))
            .transpose()
            .map_err(|e| Error::invalid(&spec.path, "mapping", e.to_string()))?;
        let loc = &spec.localization;
        Ok(Mission {
            field_cells,
            shared: None,
            oracle,
            routes: Default::default(),
            learned_map_out: loc
                .slam
                .as_ref()
                .and_then(|s| s.map_out.as_ref())
                .map(|p| base.join(p)),
            frame: ReadingFrame::new(robot.mag_mount, spec.survey.as_ref()),
            last_reading: None,
            last_odom: None,
            readings: 0,
            survey,
            map,
            map_source: 0,
            base,
            navigator: Navigator::new(grid.clone(), config, nav.mode.unwrap_or(Mode::Auto)),
            grid,
            estimate: localizer.estimate().pose,
            localizer,
            scan_mount: (robot.scan_mount.x, robot.scan_mount.y),
            sensor_height: robot.mag_mount.z,
            pending: pending.into_iter().rev().collect(),
            current: None,
            goals_started: 0,
            results: Vec::new(),
            scan: None,
            last_mag: None,
            published: None,
            field_readings: Vec::new(),
            kind: loc.method,
            first_plan: None,
        })
    }

    /// The grid the navigator of `spec` plans on for `robot` on `world`:
    /// the world's, inflated by the planner's radius for the footprint.
    pub fn planning_grid(
        spec: &MissionSpec,
        world: &World,
        robot: &RobotModel,
    ) -> Result<OccupancyGrid> {
        let radius = inflation_radius(spec, robot);
        world_grid(world, spec.navigation.planner.resolution, radius)
    }

    /// Takes a message; returns true when it is time for a control tick (a
    /// new odometry estimate). A magnetometer reading becomes a survey
    /// reading at the current estimate and feeds the online map.
    pub fn on_message(&mut self, m: &Message) -> Result<bool> {
        self.published = self.localizer.update(m).map(|e| e.pose);
        if let Message::Odom(o) = m {
            self.last_odom = Some(o.pose.pose.to_pose2());
        }
        if let Message::Mag(b) = m {
            let mut r = self.frame.reading(&self.estimate, b);
            r.odom = self.last_odom;
            if let Some(map) = self.map.as_mut() {
                map.add(self.map_source, &r)?;
            }
            self.last_reading = Some(r);
            self.readings += 1;
        }
        Ok(match m {
            Message::Odom(_) => {
                self.estimate = self.localizer.estimate().pose;
                true
            }
            Message::Scan(s) => {
                self.scan = Some(s.clone());
                false
            }
            Message::Mag(b) => {
                let f = &b.magnetic_field;
                self.last_mag = Some([f.x * 1e6, f.y * 1e6, f.z * 1e6]);
                false
            }
            _ => false,
        })
    }

    /// Where `goal` is: field goals @online use the current map, solved
    /// first if readings came since its last solve.
    fn resolve(&mut self, goal: &Goal, world: &World) -> Result<(f64, f64)> {
        if goal.needs_online_map() {
            self.solve_map()?;
        }
        let online = self.map.as_ref().and_then(|m| m.current()).map(|c| c.0);
        goal.resolve_with(
            world,
            &self.grid,
            self.sensor_height,
            online,
            self.oracle.as_deref(),
        )
    }

    /// Switches the navigator between manual and auto.
    pub fn set_mode(&mut self, mode: Mode, now: Time) {
        self.navigator.set_mode(mode, now);
    }

    /// A teleop key (manual mode).
    pub fn key(&mut self, key: Key, now: Time) {
        self.navigator.key(key, now);
    }

    /// Notes the magnetometer's last reading at the estimate (the thesis's
    /// "read field" button); nothing before the first reading.
    pub fn read_field(&mut self, now: Time) {
        if let Some(field_ut) = self.last_mag {
            self.field_readings.push(FieldReading {
                time: now.seconds(),
                estimate: (self.estimate.x, self.estimate.y),
                field_ut,
            });
        }
    }

    /// Asks the navigator to go to `goal`: refused in manual mode (the
    /// thesis's "manual control active"), or when no path leads there. A
    /// goal that names nothing (an unknown landmark) is an error.
    pub fn go_to(&mut self, goal: &Goal, now: Time, world: &World) -> Result<GoToAnswer> {
        let goal = goal.clone().relative_to(&self.base);
        let point = self.resolve(&goal, world)?;
        if self.navigator.mode() == Mode::Manual {
            // Refused, and recorded as an event by the navigator.
            let _ = self.navigator.go_to(point, &self.estimate, now);
            return Ok(GoToAnswer {
                accepted: false,
                message: "manual control active: switch to auto mode first".into(),
                point,
            });
        }
        let planned = self.start_goal(goal.to_string(), point, now);
        Ok(GoToAnswer {
            accepted: planned.is_ok(),
            message: planned
                .err()
                .unwrap_or_else(|| format!("going to {goal} at ({:.2}, {:.2})", point.0, point.1)),
            point,
        })
    }

    /// A velocity command from outside: drives in manual mode, refused in
    /// auto mode. Returns whether it was taken.
    pub fn drive(&mut self, cmd: Twist, now: Time) -> bool {
        self.navigator.drive(cmd, now)
    }

    /// A client's message or call was refused: an event (and `/rosout`).
    pub fn refuse_input(&mut self, now: Time, what: String) {
        self.navigator.refuse_input(now, what);
    }

    /// A client's `/cmd_vel` was clamped to the robot's limits.
    pub fn note_clamped(&mut self, now: Time, linear: f64, angular: f64) {
        self.navigator.note_clamped(now, linear, angular);
    }

    /// Drops the goal being driven to (recorded as not reached); false when
    /// there was none.
    pub fn cancel(&mut self, now: Time) -> bool {
        self.navigator.cancel_goal(now)
    }

    /// Changes a setting of the driving navigator while running.
    pub fn tune(&mut self, tuning: Tuning, now: Time) {
        self.navigator.tune(tuning, now);
    }

    /// Restarts the localizer at `pose` with variances (x, y, yaw), as
    /// `/initialpose` does.
    pub fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]) {
        self.localizer.set_initial_pose(pose, var);
        self.estimate = self.localizer.estimate().pose;
    }

    /// The destination being driven to, as written.
    pub fn destination(&self) -> Option<&str> {
        self.current.as_ref().map(|g| g.to.as_str())
    }

    /// Every destination `go_to` takes by name, and where each is now: the
    /// landmarks, the field extremes of the world's map and, once solved,
    /// of the online map.
    pub fn destinations(&self, world: &World) -> Vec<(String, (f64, f64))> {
        let online = self.map.as_ref().and_then(|m| m.current()).map(|c| c.0);
        let mut goals: Vec<Goal> = world
            .landmarks
            .iter()
            .map(|l| Goal::Landmark(l.name.clone()))
            .chain([Goal::MaxField, Goal::MinField])
            .collect();
        if online.is_some() {
            goals.extend([true, false].map(|max| Goal::MapField {
                max,
                source: FieldSource::Online,
            }));
        }
        goals
            .into_iter()
            .filter_map(|g| {
                let at = g
                    .resolve_with(
                        world,
                        &self.grid,
                        self.sensor_height,
                        online,
                        self.oracle.as_deref(),
                    )
                    .ok()?;
                Some((g.to_string(), at))
            })
            .collect()
    }

    /// Where each goal still to come is, in order (for a fleet's planner);
    /// a goal on the online map cannot be placed before the run.
    pub fn goal_points(&mut self, world: &World) -> Result<Vec<(f64, f64)>> {
        let goals: Vec<Goal> = self.pending.iter().rev().map(|(_, g)| g.clone()).collect();
        goals.iter().map(|g| self.resolve(g, world)).collect()
    }

    /// The routes to the goals still to come, one per goal in order, as
    /// corners (map frame, m): each goal is then driven by its route, not
    /// planned alone.
    pub fn set_routes(&mut self, routes: Vec<Vec<(f64, f64)>>) {
        self.routes = routes.into();
    }

    fn start_goal(
        &mut self,
        to: String,
        point: (f64, f64),
        now: Time,
    ) -> std::result::Result<(), String> {
        self.start_goal_by(to, point, now, None)
    }

    /// Starts the goal `to` at `point`: along `route` when given, else by
    /// the navigator's own plan.
    fn start_goal_by(
        &mut self,
        to: String,
        point: (f64, f64),
        now: Time,
        route: Option<Vec<(f64, f64)>>,
    ) -> std::result::Result<(), String> {
        self.finish_goal(false, None);
        self.goals_started += 1;
        let (outcome, planned) = match route {
            Some(route) => match self.navigator.follow(route, now) {
                Ok(length) => (Ok(()), Some(length)),
                Err(why) => (Err(why), None),
            },
            None => {
                let outcome = self.navigator.go_to(point, &self.estimate, now);
                let planned = outcome
                    .as_ref()
                    .ok()
                    .and_then(|_| self.navigator.last_plan().map(|p| p.length_m));
                (outcome, planned)
            }
        };
        if self.first_plan.is_none() {
            self.first_plan = self.navigator.last_plan().map(|p| PlannedPath {
                points: p.points.clone(),
                corners: p.corner_points(),
            });
        }
        self.current = Some(GoalOutcome {
            to,
            point,
            reached: false,
            time_s: None,
            planned_length_m: planned,
        });
        outcome
    }

    fn finish_goal(&mut self, reached: bool, time: Option<f64>) {
        if let Some(mut g) = self.current.take() {
            g.reached = reached;
            g.time_s = time;
            self.results.push(g);
        }
    }

    /// One control tick at `now`. Returns the command to send.
    pub fn tick(&mut self, now: Time, world: &World) -> Result<Twist> {
        if let Some(map) = self.map.as_mut() {
            map.tick(now.seconds())?;
        }
        self.share_online_map(now.seconds());
        let scan = self.scan.take();
        if let Some(survey) = self.survey.as_mut()
            && let Some(cmd) = survey.update(now, &self.estimate, scan.as_ref(), self.scan_mount)
        {
            return Ok(cmd);
        }
        if self.current.is_none()
            && self.navigator.mode() == Mode::Auto
            && let Some((to, goal)) = self.pending.pop()
        {
            let point = self.resolve(&goal, world)?;
            let route = self.routes.pop_front();
            // A goal no path leads to ends as not reached (its event says why).
            let _ = self.start_goal_by(to, point, now, route);
        }
        let cmd = self
            .navigator
            .update(now, &self.estimate, scan.as_ref(), self.scan_mount);
        if self.current.is_some() && !self.navigator.busy() {
            let arrived = self.navigator.state() == NavState::Arrived;
            self.finish_goal(arrived, arrived.then_some(now.seconds()));
        }
        Ok(cmd)
    }

    /// The estimate the localizer published on the last message, if it did.
    pub fn just_published(&self) -> Option<Pose2> {
        self.published
    }

    /// The goals finished so far, in order.
    pub fn finished_goals(&self) -> &[GoalOutcome] {
        &self.results
    }

    /// The goal being driven to.
    pub fn current_goal(&self) -> Option<&GoalOutcome> {
        self.current.as_ref()
    }

    /// Goals started so far.
    pub fn goals_started(&self) -> usize {
        self.goals_started
    }

    /// The grid the navigator plans on (inflated), without obstacles seen.
    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The localizer's pose estimate now.
    pub fn estimate(&self) -> Pose2 {
        self.estimate
    }

    /// The navigator (its plans, target and events), for display.
    pub fn navigator(&self) -> &Navigator {
        &self.navigator
    }

    /// The navigator driving now: the lawnmower survey's while it runs,
    /// else the goals' (for display).
    pub fn driving_navigator(&self) -> &Navigator {
        self.survey_navigator().unwrap_or(&self.navigator)
    }

    /// The lawnmower survey's navigator while the survey runs.
    pub fn survey_navigator(&self) -> Option<&Navigator> {
        self.survey
            .as_ref()
            .filter(|s| !s.finished())
            .and_then(|s| s.navigator())
    }

    /// The last magnetometer reading as a survey row (estimated pose, map
    /// frame; no truth).
    pub fn last_reading(&self) -> Option<SurveyReading> {
        self.last_reading
    }

    /// Magnetometer readings taken so far.
    pub fn readings(&self) -> u64 {
        self.readings
    }

    /// The online map and its version (one per solve), once solved.
    pub fn field_map(&self) -> Option<(&dyn FieldModel, u64)> {
        self.map.as_ref().and_then(|m| m.current())
    }

    /// Solves the online map (if any) when readings came since its last
    /// solve.
    pub fn solve_map(&mut self) -> Result<()> {
        if let Some(map) = self.map.as_mut() {
            map.solve()?;
        }
        Ok(())
    }

    /// A fleet's robot `source`: the readings these services feed the
    /// online map are thinned as that robot's path.
    pub fn set_map_source(&mut self, source: usize) {
        self.map_source = source;
    }

    /// Swaps the online maps of these services and `other`'s: a fleet's one
    /// map is handed to each robot's services in turn, so that every
    /// robot's readings (at the pose it believes) feed it and every robot's
    /// goals and localizer read it.
    pub fn swap_map(&mut self, other: &mut Mission) {
        std::mem::swap(&mut self.map, &mut other.map);
    }

    /// Wall seconds of each online-map solve (timing only).
    pub fn map_solve_seconds(&self) -> &[f64] {
        self.map.as_ref().map_or(&[], |m| m.solve_seconds())
    }

    /// The localization service, for display.
    pub fn localizer(&self) -> &dyn Localizer {
        self.localizer.as_ref()
    }

    /// The first plan: its path (cell centres) and its corners, map frame, m.
    pub fn first_plan(&self) -> Option<&PlannedPath> {
        self.first_plan.as_ref()
    }

    /// Mean wall-clock time of one filter update so far, ms; none before
    /// the first update (or for odometry alone). Not deterministic: it
    /// belongs in the report's `timing`.
    pub fn filter_update_ms(&self) -> Option<f64> {
        let n = self.localizer.filter_updates();
        (n > 0).then(|| self.localizer.filter_update_time().as_secs_f64() * 1e3 / n as f64)
    }

    /// Hands a new solve of the online map to a localizer that reads it, as
    /// a grid on every other free cell of the raw map (0.1 m, fine for the
    /// field's 0.3 m scales), at most every [`SHARE_EVERY`] seconds (a
    /// grid's variance costs O(m²) a cell).
    fn share_online_map(&mut self, now: f64) {
        let (Some(cells), Some((model, version))) = (
            self.field_cells.as_ref(),
            self.map.as_ref().and_then(|m| m.current()),
        ) else {
            return;
        };
        let due = self
            .shared
            .is_none_or(|(v, t)| v != version && now >= t + SHARE_EVERY);
        if due {
            let grid = crate::services::localize::magnetic::field_grid::FieldGrid::from_model(
                model, cells, 2,
            );
            self.localizer.set_field_map(grid);
            self.shared = Some((version, now));
        }
    }

    /// The localizer's learned map on the world's free cells, written to
    /// `[localization.slam] map_out` if set.
    fn learned_map(&self, world: &World) -> Result<Option<CellPrediction>> {
        let (cells, _) = free_cells(world)?;
        let Some(pred) = self.localizer.learned_map(&cells) else {
            return Ok(None);
        };
        if let Some(path) = &self.learned_map_out {
            crate::services::magmap::map_file::write_map(path, &cells, &pred)?;
        }
        Ok(Some(CellPrediction {
            cells,
            prediction: Some(pred),
        }))
    }

    /// Closes the run: unfinished goals are recorded as not reached, the
    /// online map is solved a last time, and the outcome is handed over for
    /// the evaluation to measure against the truth.
    pub fn finish(mut self, world: &World) -> Result<MissionOutcome> {
        self.finish_goal(false, None);
        while let Some((to, _)) = self.pending.pop() {
            self.results.push(GoalOutcome {
                to,
                point: (f64::NAN, f64::NAN),
                reached: false,
                time_s: None,
                planned_length_m: None,
            });
        }
        let planner = self.navigator.last_plan().map(|p| PlannerMetrics {
            algorithm: p.algorithm,
            length_m: p.length_m,
            expanded: p.expanded,
            memory_kib: p.memory.total_bytes() as f64 / 1024.0,
        });
        let mut events = self.navigator.events().to_vec();
        if let Some(nav) = self.survey.as_ref().and_then(|s| s.navigator()) {
            events.extend_from_slice(nav.events());
            events.sort_by(|a, b| a.time.total_cmp(&b.time));
        }
        self.solve_map()?;
        let mapping = self.map.as_ref().map(|m| m.report(world)).transpose()?;
        let learned_map = self.learned_map(world)?;
        Ok(MissionOutcome {
            goals: self.results,
            localizer: LocalizerOutcome {
                kind: self.kind,
                filter_updates: self.localizer.filter_updates(),
                relocalizations: self.localizer.relocalizations(),
                challenges: self.localizer.challenges().to_vec(),
            },
            planner,
            stop_events: events
                .iter()
                .filter(|e| matches!(e.kind, EventKind::ObstacleStop { .. }))
                .count(),
            states: self.navigator.states().to_vec(),
            events,
            field_readings: self.field_readings,
            readings: self.readings,
            survey: self.survey.as_ref().map(|s| s.report()),
            mapping,
            learned_map,
        })
    }
}

/// How far the planner of `spec` inflates the walls for `robot`, m.
fn inflation_radius(spec: &MissionSpec, robot: &RobotModel) -> f64 {
    spec.navigation
        .planner
        .inflation()
        .radius(robot.footprint.circumscribed_radius())
}

/// The navigator's settings from `spec` and the robot's model.
fn navigator_config(spec: &MissionSpec, robot: &RobotModel, radius: f64) -> NavigatorConfig {
    let nav = &spec.navigation;
    NavigatorConfig {
        algorithm: nav.planner.algorithm,
        connectivity: nav.planner.connectivity,
        follower: nav.follower.kind,
        rotate_then_drive: nav.follower.rotate_then_drive.clone(),
        pure_pursuit: nav.follower.pure_pursuit.clone(),
        obstacle_stop: nav.obstacle_stop.clone(),
        obstacle_mark_radius: 0.1,
        limits: (
            robot.params.drive.max_linear,
            robot.params.drive.max_angular,
        ),
        lidar_to_front: robot.footprint.max_x - robot.scan_mount.x,
        half_width: robot.footprint.max_y.max(-robot.footprint.min_y),
        inflation_radius: radius,
    }
}

/// The localizer `spec` asks for on the raw grid `map`, started at `start`
/// unless the file gave AMCL an initial pose, seeded from `seed`.
fn localizer(
    spec: &MissionSpec,
    world: &World,
    robot: &RobotModel,
    (start, seed): (Pose2, u64),
    map: &OccupancyGrid,
) -> Result<Box<dyn Localizer>> {
    let loc = &spec.localization;
    let mut params = loc.amcl.clone();
    if !spec.initial_pose_given {
        (
            params.initial_pose_x,
            params.initial_pose_y,
            params.initial_pose_a,
        ) = (start.x, start.y, start.yaw);
    }
    let base = spec.base();
    let setup = crate::services::localize::factory::Setup {
        grid: map,
        mag_mount: robot.mag_mount,
        base: &base,
        calibration: spec
            .survey
            .as_ref()
            .map(|s| s.calibration)
            .unwrap_or_default(),
        domain: world.bounds,
    };
    crate::services::localize::factory::create_configured(loc, &params, seed, &setup)
        .map_err(|e| Error::invalid(&spec.path, "localization", e.to_string()))
}
