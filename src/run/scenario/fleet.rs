//! `[[robots]]`: a fleet in one world. Each robot has a name (its
//! namespace: `tb3_0`, `tb3_1`, …), a URDF (the scenario's unless given), a
//! start, and its own goals; the scenario's other sections (localization,
//! planner, follower, obstacle stop, sensors, physics) are every robot's.
//!
//! ```toml
//! [[robots]]
//! name = "tb3_0"
//! start = { x = 0.5, y = 1.0, yaw = 0.0 }
//! goals = [{ to = "aisle_1" }]
//! [[robots]]
//! name = "tb3_1"
//! start = { x = 1.5, y = 1.0, yaw = 0.0 }
//! goals = [{ to = "aisle_2" }]
//! mode = "manual"   # its own mode: driven from outside (teleop, `navtwin drive`)
//! ```
//!
//! `[fleet]` says how their goals share the floor: `coordination = "none"`
//! (the default: each robot plans alone and its LiDAR stop keeps it off
//! the others) or `"prioritised"` (every robot's goals planned at once in
//! space and time, in the order of `[[robots]]` as priorities, and kept in
//! that order while driving; `services::fleet`).
//!
//! A fleet's `[survey]` and `[mapping]` are cooperative: a lawnmower's
//! floor is shared out among the robots (`services::fleet::partition`),
//! each surveying its own part, and every robot's readings feed one online
//! map, which every robot's `@online` goals and magnetic localizer read.
//! `survey_overlap_m` is how far each part reaches into its neighbours'
//! (default 0.3 m, so the lanes either side of an edge meet); where parts
//! overlap, robots keep apart by their LiDAR stops and turn guards.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::base::pose::{Pose2, PoseSpec};
use crate::services::control::mode::Mode;
use crate::services::mission::spec::GoalSpec;

/// One `[[robots]]` entry as written.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEntry {
    /// Its name and namespace.
    pub name: String,
    /// Its URDF, relative to the scenario (default: the scenario's `robot`).
    pub robot: Option<PathBuf>,
    /// Where it starts in the map.
    pub start: PoseSpec,
    /// Its goals, in order.
    #[serde(default)]
    pub goals: Vec<GoalSpec>,
    /// Its navigator's starting mode (default: the scenario's `mode`):
    /// `"manual"` for a robot driven from outside (teleop, `navtwin drive`).
    #[serde(default)]
    pub mode: Option<Mode>,
}

/// How a fleet's goals share the floor.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Coordination {
    /// Each robot plans alone; the LiDAR stop keeps it off the others.
    #[default]
    None,
    /// Prioritised planning in space and time, kept in order while driving.
    Prioritised,
}

/// `[fleet]`: how the robots of `[[robots]]` share the floor.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct FleetSpec {
    /// How their goals are planned.
    pub coordination: Coordination,
    /// The distance planned routes keep between robots' centres, m
    /// (default: enough that no robot's LiDAR stop sees another).
    pub separation_m: Option<f64>,
    /// A cooperative survey: how far each robot's part of the floor
    /// reaches into the others', m (default [`DEFAULT_SURVEY_OVERLAP`]).
    pub survey_overlap_m: Option<f64>,
}

/// How far a cooperative survey's parts overlap by default, m: with less,
/// the strips along the parts' edges go unsurveyed (the lanes keep a
/// margin from a part's end and the magnetometer rides 0.18 m behind the
/// wheels). On the strong floor with four robots, parts that touch map
/// 19 % worse than one robot (`navtwin survey study`).
pub const DEFAULT_SURVEY_OVERLAP: f64 = 0.3;

/// One robot of a fleet, checked.
#[derive(Debug, Clone)]
pub struct FleetRobot {
    /// Its name and namespace.
    pub name: String,
    /// Its URDF.
    pub robot: PathBuf,
    /// Where it starts in the map.
    pub start: Pose2,
    /// Its goals, in order.
    pub goals: Vec<GoalSpec>,
    /// Its navigator's starting mode, when not the scenario's.
    pub mode: Option<Mode>,
}

/// Whether `name` can be a ROS namespace: a letter, then letters, digits
/// and underscores.
fn is_namespace(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The fleet of `entries` (URDFs relative to `base`, `robot` the
/// scenario's); the field at fault and why when a name is not a namespace
/// or is taken twice.
pub fn fleet(
    entries: Vec<RobotEntry>,
    base: &Path,
    robot: &Path,
) -> Result<Vec<FleetRobot>, (String, String)> {
    let mut out: Vec<FleetRobot> = Vec::with_capacity(entries.len());
    for (i, e) in entries.into_iter().enumerate() {
        let field = format!("robots[{i}].name");
        if !is_namespace(&e.name) {
            return Err((
                field,
                format!(
                    "{:?} is not a namespace: a letter, then letters, digits and underscores",
                    e.name
                ),
            ));
        }
        if out.iter().any(|r| r.name == e.name) {
            return Err((field, format!("{} names two robots", e.name)));
        }
        out.push(FleetRobot {
            name: e.name,
            robot: e
                .robot
                .map_or_else(|| robot.to_path_buf(), |r| base.join(r)),
            start: e.start.pose(),
            goals: e.goals,
            mode: e.mode,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(name: &str) -> RobotEntry {
        RobotEntry {
            name: name.into(),
            robot: None,
            start: PoseSpec {
                x: 1.0,
                y: 2.0,
                yaw: 0.5,
            },
            goals: Vec::new(),
            mode: None,
        }
    }

    #[test]
    fn names_are_namespaces_and_each_names_one_robot() {
        let base = Path::new("scenarios");
        let urdf = Path::new("robots/tb3.urdf");
        let f = fleet(vec![entry("tb3_0"), entry("tb3_1")], base, urdf).unwrap();
        assert_eq!(f[1].name, "tb3_1");
        assert_eq!(f[0].robot, urdf);
        assert_eq!(f[0].start, Pose2::new(1.0, 2.0, 0.5));
        let mut own = entry("scout");
        own.robot = Some("burger.urdf".into());
        assert_eq!(
            fleet(vec![own], base, urdf).unwrap()[0].robot,
            base.join("burger.urdf")
        );
        for bad in ["", "0tb3", "tb3/1", "tb 3"] {
            let (field, why) = fleet(vec![entry(bad)], base, urdf).unwrap_err();
            assert_eq!(field, "robots[0].name");
            assert!(why.contains("namespace"), "{why}");
        }
        let (field, why) = fleet(vec![entry("a"), entry("a")], base, urdf).unwrap_err();
        assert_eq!(
            (field.as_str(), why.contains("two")),
            ("robots[1].name", true)
        );
    }
}
