//! The navigation sections of a scenario file: planner, follower, obstacle
//! stop, starting mode, goals, and expectations.
//!
//! ```toml
//! mode = "auto"                     # or "manual"; default auto
//! [planner]
//! algorithm = "astar-euclid"        # bfs, dijkstra, astar-euclid, astar-manhattan, astar-octile
//! connectivity = 4                  # or 8
//! resolution = 0.05                 # m
//! inflation = "robot"               # or a radius in metres (0 = the raw grid)
//! margin = 0.0                      # added to the robot's radius, m
//! [follower]
//! kind = "rotate_then_drive"        # or "pure_pursuit"
//! [follower.rotate_then_drive]      # any field of RotateThenDriveConfig
//! speed = 0.1
//! [obstacle_stop]
//! cone_deg = 20.0
//! stop_distance = 0.5
//! replan_after = 5.0                # s; omit to wait forever (the thesis)
//! [[goals]]                         # visited in order
//! to = "door"                       # a landmark, "x,y", max_field or min_field
//! [expect]
//! reach_all_goals = true
//! goal_tolerance_m = 0.1
//! max_time_s = 60.0
//! no_collision = true
//! max_localization_error_m = 0.1
//! min_obstacle_clearance_m = 0.2
//! expect_event = ["obstacle stop"]
//! field_goal_margin_ut = 2.0         # a field goal's true |B| within this of the true extreme
//! field_goal_within_m = 0.5          # a field goal's point within this of the true extreme
//! max_map_mse_ut2 = 4.0              # the online map's final MSE, every axis ([mapping])
//! min_readings = 1000                # magnetometer readings taken
//! ```

use serde::{Deserialize, Serialize};

use crate::services::control::navigator::{FollowerKind, Mode};
use crate::services::control::obstacle_stop::ObstacleStopConfig;
use crate::services::control::pure_pursuit::PurePursuitConfig;
use crate::services::control::rotate_then_drive::RotateThenDriveConfig;

/// `[planner]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSpec {
    /// Algorithm name.
    pub algorithm: String,
    /// 4 or 8.
    pub connectivity: u8,
    /// Cell size, m.
    pub resolution: f64,
    /// `"robot"` or a radius in metres.
    pub inflation: toml::Value,
    /// Added to the robot's radius, m.
    pub margin: f64,
}

impl Default for PlannerSpec {
    fn default() -> Self {
        PlannerSpec {
            algorithm: "astar-euclid".into(),
            connectivity: 4,
            resolution: crate::world::raster::DEFAULT_RESOLUTION,
            inflation: toml::Value::String("robot".into()),
            margin: 0.0,
        }
    }
}

/// `[follower]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct FollowerSpec {
    /// Which follower.
    pub kind: FollowerKind,
    /// Its settings if rotate-then-drive.
    pub rotate_then_drive: RotateThenDriveConfig,
    /// Its settings if pure pursuit.
    pub pure_pursuit: PurePursuitConfig,
}

impl Default for FollowerSpec {
    fn default() -> Self {
        FollowerSpec {
            kind: FollowerKind::RotateThenDrive,
            rotate_then_drive: RotateThenDriveConfig::default(),
            pure_pursuit: PurePursuitConfig::default(),
        }
    }
}

/// One `[[goals]]` entry.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Where: a landmark, `"x,y"`, `max_field` or `min_field`.
    pub to: String,
}

/// `[expect]`: what must hold for the run to pass.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Expectations {
    /// Every goal reached within `goal_tolerance_m`.
    pub reach_all_goals: Option<bool>,
    /// How close to a goal counts as reached, m (default: the follower's tolerance).
    pub goal_tolerance_m: Option<f64>,
    /// All goals reached by this simulated time, s.
    pub max_time_s: Option<f64>,
    /// No contact with walls or obstacles.
    pub no_collision: Option<bool>,
    /// The localizer's estimate never further than this from the truth, m.
    pub max_localization_error_m: Option<f64>,
    /// The robot never closer than this to a wall or obstacle, m.
    pub min_obstacle_clearance_m: Option<f64>,
    /// Events that must happen (substrings of event texts).
    #[serde(default)]
    pub expect_event: Vec<String>,
    /// Each field goal's point has a true |B| within this of the true
    /// extreme over the same cells, µT.
    pub field_goal_margin_ut: Option<f64>,
    /// Each field goal's point is within this of the true extreme, m.
    pub field_goal_within_m: Option<f64>,
    /// The online map's final MSE against the true field, every axis, µT².
    pub max_map_mse_ut2: Option<f64>,
    /// At least this many magnetometer readings taken.
    pub min_readings: Option<u64>,
}

/// Everything a navigation scenario adds.
#[derive(Debug, Clone, Default)]
pub struct NavigationSpec {
    /// Starting mode.
    pub mode: Option<Mode>,
    /// Planner.
    pub planner: PlannerSpec,
    /// Follower.
    pub follower: FollowerSpec,
    /// Obstacle stop.
    pub obstacle_stop: ObstacleStopConfig,
    /// Goals in order.
    pub goals: Vec<GoalSpec>,
    /// Expectations.
    pub expect: Expectations,
}

impl NavigationSpec {
    /// Whether the scenario drives by the navigator rather than raw commands.
    pub fn drives(&self) -> bool {
        self.mode.is_some() || !self.goals.is_empty()
    }
}

impl NavigationSpec {
    /// Checks what the bounds registry cannot (names, 4 or 8, the inflation's
    /// form, the goals): returns the field and the problem.
    pub fn check(&self) -> Result<(), (String, String)> {
        let p = &self.planner;
        if p.algorithm
            .parse::<crate::services::plan::Algorithm>()
            .is_err()
        {
            return Err((
                "planner.algorithm".into(),
                format!("unknown algorithm \"{}\"", p.algorithm),
            ));
        }
        if p.connectivity != 4 && p.connectivity != 8 {
            return Err((
                "planner.connectivity".into(),
                format!("must be 4 or 8, got {}", p.connectivity),
            ));
        }
        self.inflation()
            .map_err(|m| ("planner.inflation".to_string(), m))?;
        for (i, g) in self.goals.iter().enumerate() {
            g.to.parse::<crate::services::plan::goal::Goal>()
                .map_err(|e| (format!("goals[{i}].to"), e.to_string()))?;
        }
        Ok(())
    }

    /// The planner's inflation setting.
    pub fn inflation(&self) -> Result<crate::world::planning_grid::Inflation, String> {
        use crate::world::planning_grid::Inflation;
        match &self.planner.inflation {
            toml::Value::String(s) if s == "robot" => Ok(Inflation::Robot {
                margin: self.planner.margin,
            }),
            toml::Value::Float(r) if r.is_finite() && *r >= 0.0 => Ok(Inflation::Radius(*r)),
            toml::Value::Integer(r) if *r >= 0 => Ok(Inflation::Radius(*r as f64)),
            other => Err(format!(
                "expected \"robot\" or a radius ≥ 0 in metres, got {other}"
            )),
        }
    }
}
