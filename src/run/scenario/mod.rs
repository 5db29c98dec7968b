//! Scenario files: a world, a robot, a start pose, a seed, a duration and a
//! timeline of commands and obstacle events. Paths are relative to the
//! scenario file. The services' sections (`mode`, `[localization]`,
//! `[planner]`, `[follower]`, `[obstacle_stop]`, `[[goals]]`, `[survey]`,
//! `[mapping]`) are read into [`crate::services::mission::spec::MissionSpec`],
//! `[expect]` into [`crate::eval::expect::Expectations`].
//!
//! ```toml
//! name = "station_to_kitchen"        # optional, default: file stem
//! world = "../worlds/apartment.toml"
//! robot = "../robots/turtlebot3_waffle_pi.urdf"
//! seed = 7
//! duration = 40.0                    # simulated seconds
//! [start]                            # optional, default: the world's start
//! x = 0.0
//! y = 0.0
//! yaw = 0.0
//! [physics]                          # optional, see sim::config
//! rate = 500.0
//! [sensors.lidar]                    # optional, any sensor field
//! dropout = 0.0
//! [[timeline]]                       # a velocity command, held until the next
//! at = 0.0
//! linear = 0.1
//! angular = 0.0
//! [[timeline]]                       # place (or replace) a kinematic obstacle
//! at = 5.0
//! obstacle = "box"
//! shape = "box"                      # or "circle" with radius = ...
//! size = [0.3, 0.3]
//! x = 1.0
//! y = 0.0
//! [[timeline]]                       # move it (no shape: a move)
//! at = 8.0
//! obstacle = "box"
//! x = 1.2
//! y = 0.0
//! [[timeline]]                       # and take it away
//! at = 12.0
//! obstacle = "box"
//! remove = true
//! ```

pub mod fleet;

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::base::shapes::{Rect, Shape};
use crate::eval::expect::Expectations;
use crate::services::control::mode::Mode;
use crate::services::control::teleop::Key;
use crate::services::localize::config::LocalizationConfig;
use crate::services::mission::spec::{
    FollowerSpec, GoalSpec, MissionSpec, NavigationSpec, PlannerSpec,
};
use crate::services::plan::goal::Goal;
use crate::sim::config::{PhysicsConfig, SensorConfig};

/// The file as written.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: Option<String>,
    world: PathBuf,
    robot: PathBuf,
    #[serde(default)]
    seed: u64,
    duration: f64,
    start: Option<crate::base::pose::PoseSpec>,
    #[serde(default)]
    physics: PhysicsConfig,
    #[serde(default)]
    sensors: SensorConfig,
    #[serde(default)]
    timeline: Vec<EventSpec>,
    mode: Option<Mode>,
    #[serde(default)]
    localization: LocalizationConfig,
    #[serde(default)]
    planner: PlannerSpec,
    #[serde(default)]
    follower: FollowerSpec,
    #[serde(default)]
    obstacle_stop: crate::services::control::obstacle_stop::ObstacleStopConfig,
    #[serde(default)]
    goals: Vec<GoalSpec>,
    #[serde(default)]
    expect: Expectations,
    survey: Option<crate::services::survey::spec::SurveySpec>,
    mapping: Option<crate::services::survey::spec::MappingSpec>,
    #[serde(default)]
    robots: Vec<fleet::RobotEntry>,
    fleet: Option<fleet::FleetSpec>,
}

/// One timeline entry as written: which kind it is follows from its keys.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct EventSpec {
    at: f64,
    linear: Option<f64>,
    angular: Option<f64>,
    obstacle: Option<String>,
    shape: Option<String>,
    size: Option<[f64; 2]>,
    radius: Option<f64>,
    x: Option<f64>,
    y: Option<f64>,
    yaw: Option<f64>,
    remove: Option<bool>,
    mode: Option<Mode>,
    key: Option<Key>,
    go_to: Option<String>,
    read_field: Option<bool>,
    robot: Option<String>,
}

/// What happens at an instant of the timeline.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Hold this velocity command (re-sent at 10 Hz, as teleop does).
    Command {
        /// Forward speed, m/s.
        linear: f64,
        /// Turn rate, rad/s.
        angular: f64,
    },
    /// Place (or replace) a kinematic obstacle.
    PlaceObstacle {
        /// Its name.
        name: String,
        /// Its shape, in its own frame.
        shape: Shape,
        /// Where it goes.
        pose: Pose2,
    },
    /// Move an obstacle.
    MoveObstacle {
        /// Its name.
        name: String,
        /// Where it goes.
        pose: Pose2,
    },
    /// Remove an obstacle.
    RemoveObstacle {
        /// Its name.
        name: String,
    },
    /// Switch between manual and auto.
    SetMode(Mode),
    /// A teleop key (manual mode).
    Key(Key),
    /// Ask the navigator to go somewhere.
    GoTo(Goal),
    /// Report the magnetometer's reading now (the thesis's "read field" button).
    ReadField,
}

/// A timeline event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Simulated time, s.
    pub at: f64,
    /// What happens.
    pub action: Action,
    /// In a fleet, the robot whose services it is for (obstacles are the
    /// world's and name none).
    pub robot: Option<String>,
}

/// A loaded scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from.
    pub path: PathBuf,
    /// Its name.
    pub name: String,
    /// The world file.
    pub world: PathBuf,
    /// The robot URDF.
    pub robot: PathBuf,
    /// The run's one seed.
    pub seed: u64,
    /// Simulated seconds to run.
    pub duration: f64,
    /// Start pose, if not the world's.
    pub start: Option<Pose2>,
    /// Physics settings.
    pub physics: PhysicsConfig,
    /// Sensor settings.
    pub sensors: SensorConfig,
    /// Events in time order.
    pub timeline: Vec<Event>,
    /// What the services are asked to do.
    pub mission: MissionSpec,
    /// `[expect]`: what must hold for the run to pass.
    pub expect: Expectations,
    /// `[[robots]]`: a fleet's robots, each with its start and goals (empty:
    /// the one robot of `robot`, `start` and `[[goals]]`).
    pub robots: Vec<fleet::FleetRobot>,
    /// `[fleet]`: how a fleet's goals share the floor.
    pub fleet: fleet::FleetSpec,
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn load(path: &Path) -> Result<Scenario> {
        Scenario::from_text(path, &crate::base::error::read_text(path)?)
    }

    /// Reads and checks a scenario from `text`, as if it were the file at `path`
    /// (relative paths resolve from its folder; errors name it).
    pub fn from_text(path: &Path, text: &str) -> Result<Scenario> {
        let text = text.to_string();
        let file: ScenarioFile = crate::base::error::parse_toml(path, &text)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let bad = |field: &str, msg: String| {
            Error::invalid(path, crate::base::error::display_field(field), msg)
        };
        crate::base::bounds::check(
            crate::base::bounds::Source::Scenario,
            &crate::base::leaves::of(&file),
            &crate::base::bounds::memory_context(),
        )
        .map_err(|v| v.in_file(path))?;
        let start = file.start.map(|s| s.pose());
        let mut timeline = Vec::with_capacity(file.timeline.len());
        for (i, spec) in file.timeline.into_iter().enumerate() {
            let event = event_from_spec(spec).map_err(|msg| bad(&format!("timeline[{i}]"), msg))?;
            timeline.push(event);
        }
        timeline.sort_by(|a, b| a.at.total_cmp(&b.at));
        file.localization
            .check()
            .map_err(|(field, msg)| bad(&format!("localization.{field}"), msg))?;
        let initial_pose_given = initial_pose_given(path, &text)?;
        let navigation = NavigationSpec {
            mode: file.mode,
            planner: file.planner,
            follower: file.follower,
            obstacle_stop: file.obstacle_stop,
            goals: file.goals,
        };
        navigation
            .check()
            .map_err(|(field, msg)| bad(&field, msg))?;
        if let Some(s) = &file.survey {
            s.check().map_err(|(field, msg)| bad(&field, msg))?;
        }
        if let Some(m) = &file.mapping {
            m.check().map_err(|(field, msg)| bad(&field, msg))?;
        }
        if file.mapping.is_none()
            && let Some(field) = needs_online_map(&navigation, &file.robots, &timeline)
        {
            return Err(bad(
                &field,
                "a goal @online needs the online map: add a [mapping] section".into(),
            ));
        }
        let drives = navigation.drives() || file.survey.is_some() || file.mapping.is_some();
        if mixes_commands_with_services(drives, &timeline) {
            return Err(bad("timeline", "raw velocity commands (linear/angular) cannot mix with goals, modes, go_to, [survey] or [mapping]: use key events in manual mode".into()));
        }
        if !file.robots.is_empty() {
            let own = [
                ("start", file.start.is_some()),
                ("goals", !navigation.goals.is_empty()),
            ];
            if let Some((field, _)) = own.iter().find(|(_, given)| *given) {
                return Err(bad(
                    field,
                    "a fleet's robots each have their own start and goals in [[robots]]; a fleet takes no scenario-wide start or goals".into(),
                ));
            }
        }
        check_timeline_robots(&timeline, &file.robots).map_err(|(field, msg)| bad(&field, msg))?;
        let coordinated = file
            .fleet
            .as_ref()
            .is_some_and(|f| f.coordination == fleet::Coordination::Prioritised);
        if coordinated && file.survey.is_some() {
            return Err(bad(
                "fleet.coordination",
                "a coordinated fleet cannot survey yet: its routes are planned from the starts, before the survey; with coordination = \"none\" each robot's survey keeps to its own part of the floor".into(),
            ));
        }
        if file.robots.is_empty() && file.fleet.is_some() {
            return Err(bad("fleet", "[fleet] needs a fleet: add [[robots]]".into()));
        }
        let robots = fleet::fleet(file.robots, base, &base.join(&file.robot))
            .map_err(|(field, msg)| bad(&field, msg))?;
        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Scenario {
            path: path.to_path_buf(),
            name,
            world: base.join(file.world),
            robot: base.join(file.robot),
            seed: file.seed,
            duration: file.duration,
            start,
            physics: file.physics,
            sensors: file.sensors,
            timeline,
            mission: MissionSpec {
                path: path.to_path_buf(),
                navigation,
                localization: file.localization,
                initial_pose_given,
                survey: file.survey,
                mapping: file.mapping,
            },
            expect: file.expect,
            robots,
            fleet: file.fleet.unwrap_or_default(),
        })
    }

    /// Whether the run drives by the services (navigator, survey, mapping)
    /// rather than raw timeline commands.
    pub fn drives(&self) -> bool {
        !self.robots.is_empty()
            || self.mission.navigation.drives()
            || self.mission.survey.is_some()
            || self.mission.mapping.is_some()
            || self.timeline.iter().any(|e| e.action.needs_navigator())
    }
}

/// Whether each timeline event names a robot as it must: in a fleet, every
/// event for the services names one of `[[robots]]` and obstacle events
/// name none; without a fleet, none does. The field at fault and why.
fn check_timeline_robots(
    timeline: &[Event],
    robots: &[fleet::RobotEntry],
) -> std::result::Result<(), (String, String)> {
    for (i, e) in timeline.iter().enumerate() {
        let field = format!("timeline[{i}].robot");
        let world_event = matches!(
            e.action,
            Action::PlaceObstacle { .. }
                | Action::MoveObstacle { .. }
                | Action::RemoveObstacle { .. }
        );
        if !robots.is_empty() && matches!(e.action, Action::Command { .. }) {
            return Err((
                format!("timeline[{i}]"),
                "a fleet's robots drive by their services: use mode and key events".into(),
            ));
        }
        match (&e.robot, robots.is_empty(), world_event) {
            (Some(_), true, _) => {
                return Err((
                    field,
                    "names a robot, but there is no [[robots]] fleet".into(),
                ));
            }
            (Some(_), false, true) => {
                return Err((
                    field,
                    "an obstacle is the world's: it names no robot".into(),
                ));
            }
            (Some(name), false, false) if !robots.iter().any(|r| &r.name == name) => {
                return Err((field, format!("{name} is not one of [[robots]]")));
            }
            (None, false, false) => {
                return Err((
                    field,
                    "a fleet's timeline event for the services says which robot it is for".into(),
                ));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Whether raw velocity commands would mix with the services: a timeline
/// holds both commands and what the navigator does, or the file's sections
/// (`drives`) have the services drive.
fn mixes_commands_with_services(drives: bool, timeline: &[Event]) -> bool {
    let drives = drives || timeline.iter().any(|e| e.action.needs_navigator());
    drives
        && timeline
            .iter()
            .any(|e| matches!(e.action, Action::Command { .. }))
}

/// The first goal (the scenario's or a fleet robot's) or timeline go-to
/// `@online` (which needs `[mapping]`), as its field.
fn needs_online_map(
    navigation: &NavigationSpec,
    robots: &[fleet::RobotEntry],
    timeline: &[Event],
) -> Option<String> {
    let online = |to: &str| to.parse::<Goal>().is_ok_and(|g| g.needs_online_map());
    let goal_needs = navigation
        .goals
        .iter()
        .enumerate()
        .find_map(|(i, g)| online(&g.to).then(|| format!("goals[{i}].to")));
    let robot_needs = robots.iter().enumerate().find_map(|(r, robot)| {
        robot
            .goals
            .iter()
            .enumerate()
            .find_map(|(i, g)| online(&g.to).then(|| format!("robots[{r}].goals[{i}].to")))
    });
    let event_needs = timeline.iter().enumerate().find_map(|(i, e)| {
        matches!(&e.action, Action::GoTo(g) if g.needs_online_map())
            .then(|| format!("timeline[{i}]"))
    });
    goal_needs.or(robot_needs).or(event_needs)
}

/// Whether the file `text` gives AMCL an initial pose
/// (`[localization.amcl] initial_pose_*`).
fn initial_pose_given(path: &Path, text: &str) -> Result<bool> {
    Ok(crate::base::error::parse_toml::<toml::Table>(path, text)?
        .get("localization")
        .and_then(|l| l.get("amcl"))
        .and_then(|a| a.as_table())
        .is_some_and(|a| a.keys().any(|k| k.starts_with("initial_pose_"))))
}

impl Action {
    /// Whether this action needs the navigator (goals, modes, teleop keys).
    pub fn needs_navigator(&self) -> bool {
        matches!(self, Action::SetMode(_) | Action::Key(_) | Action::GoTo(_))
    }
}

fn event_from_spec(s: EventSpec) -> std::result::Result<Event, String> {
    let kinds = [
        s.linear.is_some() || s.angular.is_some(),
        s.obstacle.is_some(),
        s.mode.is_some(),
        s.key.is_some(),
        s.go_to.is_some(),
        s.read_field.is_some(),
    ];
    if kinds.iter().filter(|k| **k).count() > 1 {
        return Err("an event is one of: a command (linear/angular), an obstacle event, mode, key, go_to or read_field".into());
    }
    if let Some(mode) = s.mode {
        return Ok(Event {
            at: s.at,
            robot: s.robot.clone(),
            action: Action::SetMode(mode),
        });
    }
    if let Some(key) = s.key {
        return Ok(Event {
            at: s.at,
            robot: s.robot.clone(),
            action: Action::Key(key),
        });
    }
    if let Some(to) = &s.go_to {
        let goal = to.parse::<Goal>().map_err(|e| format!("go_to: {e}"))?;
        return Ok(Event {
            at: s.at,
            robot: s.robot.clone(),
            action: Action::GoTo(goal),
        });
    }
    if s.read_field == Some(true) {
        return Ok(Event {
            at: s.at,
            robot: s.robot.clone(),
            action: Action::ReadField,
        });
    }
    let is_command = s.linear.is_some() || s.angular.is_some();
    let action = match (&s.obstacle, is_command) {
        (Some(_), true) => {
            return Err(
                "an event is either a command (linear/angular) or an obstacle event, not both"
                    .into(),
            );
        }
        (None, false) => {
            return Err(
                "an event needs linear/angular (a command) or obstacle (an obstacle event)".into(),
            );
        }
        (None, true) => Action::Command {
            linear: s.linear.unwrap_or(0.0),
            angular: s.angular.unwrap_or(0.0),
        },
        (Some(name), false) => {
            let name = name.clone();
            if s.remove == Some(true) {
                Action::RemoveObstacle { name }
            } else {
                let pose = Pose2::new(
                    s.x.ok_or("an obstacle event needs x")?,
                    s.y.ok_or("an obstacle event needs y")?,
                    s.yaw.unwrap_or(0.0),
                );
                match s.shape.as_deref() {
                    None => Action::MoveObstacle { name, pose },
                    Some(kind) => Action::PlaceObstacle {
                        name,
                        shape: obstacle_shape(kind, s.size, s.radius)?,
                        pose,
                    },
                }
            }
        }
    };
    Ok(Event {
        at: s.at,
        action,
        robot: s.robot,
    })
}

fn obstacle_shape(
    kind: &str,
    size: Option<[f64; 2]>,
    radius: Option<f64>,
) -> std::result::Result<Shape, String> {
    match kind {
        "box" => {
            let [w, h] = size.ok_or("a box needs size = [width, height]")?;
            Ok(Shape::Rect(Rect {
                cx: 0.0,
                cy: 0.0,
                half_x: w / 2.0,
                half_y: h / 2.0,
                yaw: 0.0,
            }))
        }
        "circle" => {
            let r = radius.ok_or("a circle needs radius")?;
            Ok(Shape::Circle {
                cx: 0.0,
                cy: 0.0,
                radius: r,
            })
        }
        other => Err(format!(
            "shape must be \"box\" or \"circle\", got \"{other}\""
        )),
    }
}
