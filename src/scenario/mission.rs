//! A navigation run: the localizer's estimate, the navigator, the goal list
//! and the figures the report and the expectations need. The services inside
//! see messages only; the truth passed in is for evaluation alone.

use serde::Serialize;

use super::Scenario;
use super::drive_metrics::{Braking, DriveMetrics, OdometryDrift, UpdateRate};
use crate::control::navigator::{Mode, NavEvent, NavState, Navigator, NavigatorConfig};
use crate::error::{Error, Result};
use crate::localize::Localizer;
use crate::magmap::FieldModel;
use crate::magmap::readings::SurveyReading;
use crate::msg::{LaserScan, Message, Time, Twist};
use crate::plan::goal::Goal;
use crate::plan::graph::Connectivity;
use crate::plan::world_grid::world_grid;
use crate::pose::Pose2;
use crate::robot::RobotModel;
use crate::sim::GroundTruth;
use crate::survey::Survey;
use crate::survey::online::{MappingReport, OnlineMap};
use crate::survey::reading::ReadingFrame;
use crate::world::World;

/// One goal's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct GoalResult {
    /// As written.
    pub to: String,
    /// Where that is, m (null for a goal never started).
    #[serde(serialize_with = "super::report::unknown_as_null")]
    pub point: (f64, f64),
    /// Whether the navigator arrived there.
    pub reached: bool,
    /// When it arrived, s.
    pub time_s: Option<f64>,
    /// Planned path length, m.
    pub planned_length_m: Option<f64>,
    /// Distance truly driven for this goal, m.
    pub driven_m: f64,
    /// True distance from the goal at arrival (or at the end), m (null for
    /// a goal never started).
    #[serde(serialize_with = "super::report::unknown_as_null")]
    pub final_error_m: f64,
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

/// Localization error against the truth over the run.
#[derive(Debug, Clone, Serialize)]
pub struct LocalizationStats {
    /// Which localizer.
    pub kind: String,
    /// Root-mean-square position error, m.
    pub rmse_m: f64,
    /// Largest position error, m.
    pub max_m: f64,
    /// Samples (one per control tick).
    pub samples: u64,
    /// Filter updates (AMCL), 0 for odometry alone.
    pub filter_updates: u64,
    /// Filter updates per second of motion, and the published estimate's error.
    pub update_rate: UpdateRate,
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
    /// Smallest clearance to walls and obstacles seen, m.
    pub min_clearance_m: f64,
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
    pub survey: Option<crate::survey::SurveyReport>,
    /// The online map, if the scenario has `[mapping]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mapping: Option<MappingReport>,
    /// Odometry against the truth over time.
    pub odometry: OdometryDrift,
    /// Each obstacle stop and the braking after it.
    pub braking: Vec<Braking>,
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
    grid: crate::plan::OccupancyGrid,
    estimate: Pose2,
    localizer: Box<dyn Localizer>,
    scan_mount: (f64, f64),
    sensor_height: f64,
    pending: Vec<(String, Goal)>,
    current: Option<GoalResult>,
    goal_started_at: f64,
    results: Vec<GoalResult>,
    scan: Option<LaserScan>,
    last_mag: Option<[f64; 3]>,
    error_sq: f64,
    error_max: f64,
    samples: u64,
    min_clearance: f64,
    field_readings: Vec<FieldReading>,
    kind: String,
    first_plan: Option<PlannedPath>,
    base: std::path::PathBuf,
    frame: ReadingFrame,
    last_reading: Option<SurveyReading>,
    readings: u64,
    survey: Option<Survey>,
    map: Option<OnlineMap>,
    drive: DriveMetrics,
}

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
        let localizer = crate::localize::create(loc.method, &map, &params, scenario.seed)
            .map_err(|e| bad("localization", e.to_string()))?;
        let base = scenario
            .path
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .to_path_buf();
        let pending = nav
            .goals
            .iter()
            .map(|g| {
                g.to.parse::<Goal>()
                    .map(|goal| (g.to.clone(), goal.relative_to(&base)))
            })
            .collect::<Result<Vec<_>>>()?;
        let survey = scenario.survey.as_ref().map(|spec| {
            crate::survey::build(spec, start, scenario.seed, world, robot, &grid, &config)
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
        let initial = localizer.estimate().pose;
        Ok(Mission {
            drive: DriveMetrics::new(start, initial),
            frame: ReadingFrame::new(robot.mag_mount, scenario.survey.as_ref()),
            last_reading: None,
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
            goal_started_at: 0.0,
            results: Vec::new(),
            scan: None,
            last_mag: None,
            error_sq: 0.0,
            error_max: 0.0,
            samples: 0,
            min_clearance: f64::INFINITY,
            field_readings: Vec::new(),
            kind: loc.method.name().to_string(),
            first_plan: None,
        })
    }

    /// Takes a message; returns true when it is time for a control tick (a
    /// new odometry estimate). A magnetometer reading becomes a survey
    /// reading at the current estimate and feeds the online map.
    pub fn on_message(&mut self, m: &Message) -> Result<bool> {
        let published = self.localizer.update(m);
        self.drive.on_message(m, published.map(|e| e.pose));
        if let Message::Mag(b) = m {
            let r = self.frame.reading(&self.estimate, b);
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
    /// first if readings came since its last solve; field goals are checked
    /// against the true field (evaluation only).
    fn resolve(
        &mut self,
        goal: &Goal,
        world: &World,
    ) -> Result<((f64, f64), Option<FieldGoalCheck>)> {
        if goal.needs_online_map() {
            self.solve_map()?;
        }
        let online = self.map.as_ref().and_then(|m| m.current()).map(|c| c.0);
        let h = self.sensor_height;
        let point = goal.resolve_with(world, &self.grid, h, online)?;
        let max = match goal {
            Goal::MaxField => true,
            Goal::MinField => false,
            Goal::MapField { max, .. } => *max,
            _ => return Ok((point, None)),
        };
        let truth = if max { Goal::MaxField } else { Goal::MinField };
        let at = truth.resolve(world, &self.grid, h)?;
        let b = |(x, y): (f64, f64)| world.field.at(nalgebra::Vector3::new(x, y, h)).norm() * 1e6;
        Ok((
            point,
            Some(FieldGoalCheck {
                true_b_ut: b(point),
                true_extreme_ut: b(at),
                true_extreme_at: at,
                distance_m: (point.0 - at.0).hypot(point.1 - at.1),
            }),
        ))
    }

    /// Carries out a timeline action that concerns the navigator.
    pub fn apply(&mut self, action: &super::Action, now: Time, world: &World) -> Result<()> {
        match action {
            super::Action::SetMode(mode) => self.navigator.set_mode(*mode, now),
            super::Action::Key(key) => self.navigator.key(*key, now),
            super::Action::GoTo(goal) => {
                let goal = goal.clone().relative_to(&self.base);
                let (point, check) = self.resolve(&goal, world)?;
                if self.navigator.mode() == Mode::Manual {
                    // Refused, and recorded as an event by the navigator.
                    let _ = self.navigator.go_to(point, &self.estimate, now);
                } else {
                    self.start_goal(goal.to_string(), point, check, now);
                }
            }
            super::Action::ReadField => {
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

    fn start_goal(
        &mut self,
        to: String,
        point: (f64, f64),
        field: Option<FieldGoalCheck>,
        now: Time,
    ) {
        self.finish_goal(false, 0.0, None);
        let planned = self
            .navigator
            .go_to(point, &self.estimate, now)
            .ok()
            .and_then(|_| self.navigator.last_plan().map(|p| p.length_m));
        if self.first_plan.is_none() {
            self.first_plan = self.navigator.last_plan().map(|p| PlannedPath {
                points: p.points.clone(),
                corners: p.corner_points(),
            });
        }
        self.goal_started_at = 0.0;
        self.current = Some(GoalResult {
            to,
            point,
            reached: false,
            time_s: None,
            planned_length_m: planned,
            driven_m: 0.0,
            final_error_m: f64::NAN,
            field,
        });
    }

    fn finish_goal(&mut self, reached: bool, error: f64, time: Option<f64>) {
        if let Some(mut g) = self.current.take() {
            g.reached = reached;
            g.time_s = time;
            if g.final_error_m.is_nan() {
                g.final_error_m = error;
            }
            self.results.push(g);
        }
    }

    /// One control tick at `now`; `truth` and `distance` (truly driven so far)
    /// are for evaluation only. Returns the command to send.
    pub fn tick(
        &mut self,
        now: Time,
        world: &World,
        truth: &GroundTruth,
        distance: f64,
    ) -> Result<Twist> {
        let error = self.estimate.distance(&truth.pose);
        self.error_sq += error * error;
        self.error_max = self.error_max.max(error);
        self.samples += 1;
        if let Some(map) = self.map.as_mut() {
            map.tick(now.seconds())?;
        }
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
            let (point, check) = self.resolve(&goal, world)?;
            self.start_goal(to, point, check, now);
            self.goal_started_at = distance;
        }
        let cmd = self
            .navigator
            .update(now, &self.estimate, scan.as_ref(), self.scan_mount);
        self.drive.on_tick(
            now.seconds(),
            truth,
            distance,
            self.localizer.filter_updates(),
            self.navigator.events(),
        );
        if let Some(g) = self.current.as_mut() {
            g.driven_m = distance - self.goal_started_at;
            if !self.navigator.busy() {
                let arrived = self.navigator.state() == NavState::Arrived;
                let off = truth.pose.distance(&Pose2::new(g.point.0, g.point.1, 0.0));
                self.finish_goal(arrived, off, arrived.then_some(now.seconds()));
            }
        }
        Ok(cmd)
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

    /// Records the clearance measured now, m.
    pub fn clearance(&mut self, clearance: f64) {
        self.min_clearance = self.min_clearance.min(clearance);
    }

    /// Closes the run: unfinished goals are recorded as not reached, the
    /// online map is solved a last time and scored on `world`'s true field.
    pub fn finish(mut self, truth: &GroundTruth, world: &World) -> Result<MissionReport> {
        if let Some(g) = self.current.as_ref() {
            let off = truth.pose.distance(&Pose2::new(g.point.0, g.point.1, 0.0));
            self.finish_goal(false, off, None);
        }
        while let Some((to, _)) = self.pending.pop() {
            self.results.push(GoalResult {
                to,
                point: (f64::NAN, f64::NAN),
                reached: false,
                time_s: None,
                planned_length_m: None,
                driven_m: 0.0,
                final_error_m: f64::NAN,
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
        Ok(MissionReport {
            goals: self.results,
            localization: LocalizationStats {
                kind: self.kind,
                rmse_m: if self.samples > 0 {
                    (self.error_sq / self.samples as f64).sqrt()
                } else {
                    0.0
                },
                max_m: self.error_max,
                samples: self.samples,
                filter_updates: self.localizer.filter_updates(),
                update_rate: self.drive.update_rate(),
            },
            planner,
            stop_events: events
                .iter()
                .filter(|e| e.what.starts_with("obstacle stop"))
                .count(),
            min_clearance_m: self.min_clearance,
            states: self.navigator.states().to_vec(),
            events,
            field_readings: self.field_readings,
            readings: self.readings,
            survey: self.survey.as_ref().map(|s| s.report()),
            mapping,
            odometry: self.drive.drift(),
            braking: self.drive.braking().to_vec(),
        })
    }
}
