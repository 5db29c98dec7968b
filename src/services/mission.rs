//! A navigation run's services: the localizer's estimate, the navigator,
//! the goal list, the survey and the online map, and what the report says
//! of them. They see messages and the clock only: nothing here takes the
//! truth; the figures against it are the evaluation's
//! ([`crate::eval::evaluation`]), which exists only when a truth does.

use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::eval::drive_metrics::{Braking, OdometryDrift, UpdateRate};
use crate::msg::{LaserScan, Message, Time, Twist};
use crate::robot::RobotModel;
use crate::run::scenario::Scenario;
use crate::services::control::navigator::{Mode, NavEvent, NavState, Navigator, NavigatorConfig};
use crate::services::localize::Localizer;
use crate::services::magmap::FieldModel;
use crate::services::magmap::readings::SurveyReading;
use crate::services::plan::goal::Goal;
use crate::services::plan::graph::Connectivity;
use crate::services::survey::Survey;
use crate::services::survey::online::{MappingReport, OnlineMap};
use crate::services::survey::reading::ReadingFrame;
use crate::world::World;
use crate::world::planning_grid::world_grid;

/// One goal's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct GoalResult {
    /// As written.
    pub to: String,
    /// Where that is, m (null for a goal never started).
    #[serde(serialize_with = "crate::run::report::unknown_as_null")]
    pub point: (f64, f64),
    /// Whether the navigator arrived there.
    pub reached: bool,
    /// When it arrived, s.
    pub time_s: Option<f64>,
    /// Planned path length, m.
    pub planned_length_m: Option<f64>,
    /// Distance truly driven for this goal, m (evaluation: none without a truth).
    pub driven_m: Option<f64>,
    /// True distance from the goal at arrival (or at the end), m (evaluation).
    pub final_error_m: Option<f64>,
    /// For a field goal: how good the chosen point truly is (evaluation only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<FieldGoalCheck>,
}

/// A field goal's point against the true field's extreme over the same cells.
#[derive(Debug, Clone, Serialize)]
pub struct FieldGoalCheck {
    /// The true |B| at the goal's point, µT.
    pub true_b_ut: f64,
    /// The true extreme |B| over the grid's traversable cells, µT.
    pub true_extreme_ut: f64,
    /// Where that extreme is, m.
    pub true_extreme_at: (f64, f64),
    /// Distance from the goal's point to it, m.
    pub distance_m: f64,
}

/// The localizer, and its error against the truth over the run.
#[derive(Debug, Clone, Serialize)]
pub struct LocalizationStats {
    /// Which localizer.
    pub kind: String,
    /// Root-mean-square position error, m (evaluation).
    pub rmse_m: Option<f64>,
    /// Largest position error, m (evaluation).
    pub max_m: Option<f64>,
    /// Samples (one per control tick; 0 without a truth).
    pub samples: u64,
    /// Filter updates (AMCL), 0 for odometry alone.
    pub filter_updates: u64,
    /// Times the filter found itself lost and started over.
    pub relocalizations: u64,
    /// Filter updates per second of motion, and the published estimate's
    /// error (evaluation).
    pub update_rate: Option<UpdateRate>,
    /// When the estimate came within 0.3 m for good, and false locks
    /// (evaluation).
    pub lock: Option<crate::eval::lock::LockStats>,
}

/// The first plan's figures.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerMetrics {
    /// Algorithm.
    pub algorithm: &'static str,
    /// Path length, m.
    pub length_m: f64,
    /// Expanded nodes.
    pub expanded: usize,
    /// Search memory, KiB.
    pub memory_kib: f64,
}

/// A magnetometer reading asked for by `read_field`.
#[derive(Debug, Clone, Serialize)]
pub struct FieldReading {
    /// When, s.
    pub time: f64,
    /// Where the robot believed it was.
    pub estimate: (f64, f64),
    /// The reading, µT, sensor frame.
    pub field_ut: [f64; 3],
}

/// What a navigation run adds to the report.
#[derive(Debug, Clone, Serialize)]
pub struct MissionReport {
    /// Per goal.
    pub goals: Vec<GoalResult>,
    /// Localization error.
    pub localization: LocalizationStats,
    /// The first plan.
    pub planner: Option<PlannerMetrics>,
    /// Obstacle stops.
    pub stop_events: usize,
    /// Smallest clearance to walls and obstacles seen, m (the twin only).
    pub min_clearance_m: Option<f64>,
    /// The states the navigator went through.
    pub states: Vec<NavState>,
    /// Everything that happened.
    pub events: Vec<NavEvent>,
    /// `read_field` answers.
    pub field_readings: Vec<FieldReading>,
    /// Magnetometer readings taken (the survey file's rows).
    pub readings: u64,
    /// The survey drive, if the scenario has `[survey]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey: Option<crate::services::survey::SurveyReport>,
    /// The online map, if the scenario has `[mapping]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mapping: Option<MappingReport>,
    /// The map a SLAM localizer ends with, against the true field on the
    /// world's free cells (when the world has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub learned_map: Option<crate::run::magmap::Score>,
    /// Odometry against the truth over time (evaluation).
    pub odometry: Option<OdometryDrift>,
    /// Each obstacle stop and the braking after it (evaluation).
    pub braking: Option<Vec<Braking>>,
}

/// The answer to a go-to request.
#[derive(Debug, Clone, PartialEq)]
pub struct GoToAnswer {
    /// Whether the navigator took it (planned a path there).
    pub accepted: bool,
    /// Why not, or where to.
    pub message: String,
    /// Where the destination is, m.
    pub point: (f64, f64),
}

/// A plan as figures draw it: the path's cell centres and its corners, m.
#[derive(Debug, Clone, Default)]
pub struct PlannedPath {
    /// Every cell centre, start to goal.
    pub points: Vec<(f64, f64)>,
    /// The corners.
    pub corners: Vec<(f64, f64)>,
}

/// A navigation run in progress.
pub struct Mission {
    navigator: Navigator,
    grid: crate::world::grid::OccupancyGrid,
    estimate: Pose2,
    localizer: Box<dyn Localizer>,
    scan_mount: (f64, f64),
    sensor_height: f64,
    pending: Vec<(String, Goal)>,
    current: Option<GoalResult>,
    goals_started: usize,
    results: Vec<GoalResult>,
    scan: Option<LaserScan>,
    last_mag: Option<[f64; 3]>,
    published: Option<Pose2>,
    field_readings: Vec<FieldReading>,
    kind: String,
    first_plan: Option<PlannedPath>,
    base: std::path::PathBuf,
    frame: ReadingFrame,
    last_reading: Option<SurveyReading>,
    last_odom: Option<Pose2>,
    readings: u64,
    survey: Option<Survey>,
    map: Option<OnlineMap>,
    learned_map_out: Option<std::path::PathBuf>,
    field_cells: Option<crate::world::grid::OccupancyGrid>,
    shared: Option<(u64, f64)>,
}

/// Simulated seconds between online maps handed to the localizer.
const SHARE_EVERY: f64 = 60.0;

impl Mission {
    /// Prepares the navigator for `scenario` on `world` from `start`.
    pub fn new(
        scenario: &Scenario,
        world: &World,
        robot: &RobotModel,
        start: Pose2,
    ) -> Result<Mission> {
        let nav = &scenario.navigation;
        let bad = |field: &str, e: String| Error::invalid(&scenario.path, field, e);
        let radius = nav
            .inflation()
            .map_err(|e| bad("planner.inflation", e))?
            .radius(robot.footprint.circumscribed_radius());
        let grid = world_grid(world, nav.planner.resolution, radius)?;
        let algorithm = nav
            .planner
            .algorithm
            .parse()
            .map_err(|e: Error| bad("planner.algorithm", e.to_string()))?;
        let connectivity = if nav.planner.connectivity == 8 {
            Connectivity::Eight
        } else {
            Connectivity::Four
        };
        let config = NavigatorConfig {
            algorithm,
            connectivity,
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
        };
        let loc = &scenario.localization;
        let mut params = loc.amcl.clone();
        if !scenario.initial_pose_given {
            (
                params.initial_pose_x,
                params.initial_pose_y,
                params.initial_pose_a,
            ) = (start.x, start.y, start.yaw);
        }
        let map = world_grid(world, nav.planner.resolution, 0.0)?;
        let base = scenario
            .path
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .to_path_buf();
        let setup = crate::services::localize::Setup {
            grid: &map,
            mag_mount: robot.mag_mount,
            base: &base,
            calibration: scenario
                .survey
                .as_ref()
                .map(|s| s.calibration)
                .unwrap_or_default(),
            domain: world.bounds,
        };
        let localizer =
            crate::services::localize::create_configured(loc, &params, scenario.seed, &setup)
                .map_err(|e| bad("localization", e.to_string()))?;
        let field_cells = localizer.wants_online_map().then(|| map.clone());
        let pending = nav
            .goals
            .iter()
            .map(|g| {
                g.to.parse::<Goal>()
                    .map(|goal| (g.to.clone(), goal.relative_to(&base)))
            })
            .collect::<Result<Vec<_>>>()?;
        let survey = scenario.survey.as_ref().map(|spec| {
            crate::services::survey::build(spec, start, scenario.seed, world, robot, &grid, &config)
        });
        let map = scenario
            .mapping
            .as_ref()
            .map(|spec| {
                let thesis_mode = scenario.survey.as_ref().is_some_and(|s| s.thesis_mode);
                OnlineMap::new(spec, world, thesis_mode)
            })
            .transpose()
            .map_err(|e| bad("mapping", e.to_string()))?;
        Ok(Mission {
            field_cells,
            shared: None,
            learned_map_out: loc
                .slam
                .as_ref()
                .and_then(|s| s.map_out.as_ref())
                .map(|p| base.join(p)),
            frame: ReadingFrame::new(robot.mag_mount, scenario.survey.as_ref()),
            last_reading: None,
            last_odom: None,
            readings: 0,
            survey,
            map,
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
            kind: loc.method.name().to_string(),
            first_plan: None,
        })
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
                map.add(&r)?;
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
        goal.resolve_with(world, &self.grid, self.sensor_height, online)
    }

    /// Carries out a timeline action that concerns the navigator.
    pub fn apply(
        &mut self,
        action: &crate::run::scenario::Action,
        now: Time,
        world: &World,
    ) -> Result<()> {
        match action {
            crate::run::scenario::Action::SetMode(mode) => self.navigator.set_mode(*mode, now),
            crate::run::scenario::Action::Key(key) => self.navigator.key(*key, now),
            crate::run::scenario::Action::GoTo(goal) => {
                self.go_to(goal, now, world)?;
            }
            crate::run::scenario::Action::ReadField => {
                if let Some(field_ut) = self.last_mag {
                    self.field_readings.push(FieldReading {
                        time: now.seconds(),
                        estimate: (self.estimate.x, self.estimate.y),
                        field_ut,
                    });
                }
            }
            _ => {}
        }
        Ok(())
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

    /// Drops the goal being driven to (recorded as not reached); false when
    /// there was none.
    pub fn cancel(&mut self, now: Time) -> bool {
        self.navigator.cancel_goal(now)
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
                source: crate::services::plan::goal::FieldSource::Online,
            }));
        }
        goals
            .into_iter()
            .filter_map(|g| {
                let at = g
                    .resolve_with(world, &self.grid, self.sensor_height, online)
                    .ok()?;
                Some((g.to_string(), at))
            })
            .collect()
    }

    fn start_goal(
        &mut self,
        to: String,
        point: (f64, f64),
        now: Time,
    ) -> std::result::Result<(), String> {
        self.finish_goal(false, None);
        self.goals_started += 1;
        let outcome = self.navigator.go_to(point, &self.estimate, now);
        let planned = outcome
            .as_ref()
            .ok()
            .and_then(|_| self.navigator.last_plan().map(|p| p.length_m));
        if self.first_plan.is_none() {
            self.first_plan = self.navigator.last_plan().map(|p| PlannedPath {
                points: p.points.clone(),
                corners: p.corner_points(),
            });
        }
        self.current = Some(GoalResult {
            to,
            point,
            reached: false,
            time_s: None,
            planned_length_m: planned,
            driven_m: None,
            final_error_m: None,
            field: None,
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
            // A goal no path leads to ends as not reached (its event says why).
            let _ = self.start_goal(to, point, now);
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
    pub fn finished_goals(&self) -> &[GoalResult] {
        &self.results
    }

    /// The goal being driven to.
    pub fn current_goal(&self) -> Option<&GoalResult> {
        self.current.as_ref()
    }

    /// Goals started so far.
    pub fn goals_started(&self) -> usize {
        self.goals_started
    }

    /// The grid the navigator plans on (inflated), without obstacles seen.
    pub fn grid(&self) -> &crate::world::grid::OccupancyGrid {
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
    /// `[localization.slam] map_out` if set and, when the world has a true
    /// field, scored on it (as the online map's report is).
    fn learned_map(&self, world: &World) -> Result<Option<crate::run::magmap::Score>> {
        use crate::run::magmap as evaluate;
        let (points, _) = evaluate::free_cells(world)?;
        let Some(pred) = self.localizer.learned_map(&points) else {
            return Ok(None);
        };
        if let Some(path) = &self.learned_map_out {
            crate::services::magmap::map_file::write_map(path, &points, &pred)?;
        }
        if world.true_field().is_none() {
            return Ok(None);
        }
        // Scored where the map has seen the field: the cells whose RMS σ is
        // at most half the largest (the prior's, far from the route).
        let rms = |v: &nalgebra::Vector3<f64>| (v.sum() / 3.0).sqrt();
        let largest = pred.variance.iter().map(rms).fold(0.0, f64::max);
        let (seen, mean): (Vec<_>, Vec<_>) = points
            .iter()
            .zip(pred.mean.iter().zip(&pred.variance))
            .filter(|(_, (_, v))| rms(v) <= 0.5 * largest)
            .map(|(p, (m, _))| (*p, *m))
            .unzip();
        let truth = evaluate::true_field(world, &seen, self.sensor_height);
        Ok(Some(evaluate::score(
            "the true field on the free cells the map has seen (RMS σ at most half its largest)",
            &mean,
            &evaluate::complete(&truth),
        )))
    }

    /// Closes the run: unfinished goals are recorded as not reached, the
    /// online map is solved a last time and, when the world has a true
    /// field, scored on it. The figures against the truth are left empty
    /// for the evaluation to fill.
    pub fn finish(mut self, world: &World) -> Result<MissionReport> {
        self.finish_goal(false, None);
        while let Some((to, _)) = self.pending.pop() {
            self.results.push(GoalResult {
                to,
                point: (f64::NAN, f64::NAN),
                reached: false,
                time_s: None,
                planned_length_m: None,
                driven_m: None,
                final_error_m: None,
                field: None,
            });
        }
        let planner = self.navigator.last_plan().map(|p| PlannerMetrics {
            algorithm: p.algorithm.name(),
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
        let mapping = match self.map.as_ref() {
            Some(map) => Some(map.report(world, self.sensor_height)?),
            None => None,
        };
        let learned_map = self.learned_map(world)?;
        Ok(MissionReport {
            goals: self.results,
            localization: LocalizationStats {
                kind: self.kind,
                rmse_m: None,
                max_m: None,
                samples: 0,
                filter_updates: self.localizer.filter_updates(),
                relocalizations: self.localizer.relocalizations(),
                update_rate: None,
                lock: None,
            },
            planner,
            stop_events: events
                .iter()
                .filter(|e| {
                    matches!(
                        e.kind,
                        crate::services::control::event::EventKind::ObstacleStop { .. }
                    )
                })
                .count(),
            min_clearance_m: None,
            states: self.navigator.states().to_vec(),
            events,
            field_readings: self.field_readings,
            readings: self.readings,
            survey: self.survey.as_ref().map(|s| s.report()),
            mapping,
            learned_map,
            odometry: None,
            braking: None,
        })
    }
}
