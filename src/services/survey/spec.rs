//! The `[survey]` and `[mapping]` sections of a scenario file.
//!
//! ```toml
//! [survey]
//! mode = "random_walk"          # or "lawnmower"
//! speed = 0.05                  # m/s (the thesis surveyed at 0.05)
//! duration = 600.0              # s of surveying before the goals; default: until the lanes are done
//!                               # (lawnmower) or the run ends (random walk)
//! lane_spacing = 0.4            # m, lawnmower
//! crosshatch = false            # lawnmower: lanes along y across the lanes along x too
//! area = [[-0.8, -0.3], [4.5, 1.4]]  # lawnmower: [min, max] corners, m; default the world's box
//! margin = 0.1                  # m kept free beyond the robot's radius at lane ends
//! min_turn_deg = 60.0           # random walk: a turn is a random angle of this much to 180°
//! thesis_mode = false           # keep bx/by only when the heading is within heading_tolerance of 0
//! heading_tolerance = 0.05      # rad
//! [survey.calibration]          # applied to every reading: value = raw · gain + offset
//! offset_ut = [-1.5, 0.8, -0.6] # µT, sensor frame
//! gain = [1.0, 1.0, 1.0]
//!
//! [mapping]
//! model = "reduced-rank"        # or "curl-free"
//! basis = 800                   # eigenfunctions m
//! solve_every = 20.0            # s of simulated time between solves
//! optimise = false              # true: re-optimise the hyperparameters at every solve
//! spacing = 0.05                # m of sensor path between readings fed (0: every reading)
//! length = 0.3                  # fixed hyperparameters (the defaults, see survey::online)
//! sigma_noise = 0.3
//! sigma_se = 8.0                # reduced-rank only
//! sigma_const = 1.0             # reduced-rank only
//! sigma_lin = 1.0               # curl-free only
//! sigma_f = 2.4                 # curl-free only
//! ```

use serde::{Deserialize, Serialize};

use crate::base::shapes::Bounds;
use crate::robot::calibration::Calibration;
use crate::world::grid::OccupancyGrid;

/// How the survey drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SurveyMode {
    /// Straight lines, a seeded random turn whenever the LiDAR sees an
    /// obstacle ahead (the thesis's manual random path).
    RandomWalk,
    /// Boustrophedon lanes over the free space, each lane end a navigator goal.
    Lawnmower,
}

impl SurveyMode {
    /// The name as written in a scenario.
    pub fn name(self) -> &'static str {
        match self {
            SurveyMode::RandomWalk => "random_walk",
            SurveyMode::Lawnmower => "lawnmower",
        }
    }
}

/// `[survey]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SurveySpec {
    /// How to drive.
    pub mode: SurveyMode,
    /// Driving speed, m/s.
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Seconds of surveying before the goals start; `None`: until the lanes
    /// are done (lawnmower) or the run ends (random walk).
    pub duration: Option<f64>,
    /// Distance between lawnmower lanes, m.
    #[serde(default = "default_spacing")]
    pub lane_spacing: f64,
    /// Lawnmower: drive lanes along y across the lanes along x too, so the
    /// pockets no x lane fits in are surveyed (about twice the driving).
    #[serde(default)]
    pub crosshatch: bool,
    /// The lawnmower's rectangle `[[min x, min y], [max x, max y]]`, m;
    /// default: the world's box (lanes keep to the free cells either way).
    pub area: Option<[[f64; 2]; 2]>,
    /// Clearance beyond the robot's radius kept at lane ends, m.
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// Random walk: the smallest turn, degrees (turns are uniform in
    /// [min_turn_deg, 180] either way).
    #[serde(default = "default_min_turn")]
    pub min_turn_deg: f64,
    /// Keep the horizontal components only near heading 0 (the thesis).
    #[serde(default)]
    pub thesis_mode: bool,
    /// How close to heading 0 counts as heading 0 in thesis mode, rad.
    #[serde(default = "default_tolerance")]
    pub heading_tolerance: f64,
    /// The magnetometer calibration applied to every reading.
    #[serde(default)]
    pub calibration: Calibration,
    /// A fleet's robot: the planning grid with every cell outside its part
    /// of the floor closed, which its lanes and ways keep to (set by the
    /// fleet's run, never written in a scenario).
    #[serde(skip)]
    pub region: Option<OccupancyGrid>,
}

fn default_speed() -> f64 {
    0.05
}
fn default_spacing() -> f64 {
    0.4
}
fn default_margin() -> f64 {
    0.1
}
fn default_min_turn() -> f64 {
    60.0
}
fn default_tolerance() -> f64 {
    0.05
}

impl SurveySpec {
    /// The lawnmower's rectangle: `area`, or `world` (the world's box)
    /// without one.
    pub fn area_or(&self, world: Bounds) -> Bounds {
        self.area.map_or(world, |[lo, hi]| Bounds {
            min_x: lo[0],
            min_y: lo[1],
            max_x: hi[0],
            max_y: hi[1],
        })
    }

    /// Checks what the bounds registry cannot: that the area's corners are
    /// in order. Returns the dotted field and the problem.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        match self.area {
            Some([lo, hi]) if !(lo[0] < hi[0] && lo[1] < hi[1]) => Err((
                "survey.area".into(),
                format!(
                    "must be [[min x, min y], [max x, max y]] with min < max, got {lo:?}, {hi:?}"
                ),
            )),
            _ => Ok(()),
        }
    }
}

/// Which streaming model maps online.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub enum OnlineModel {
    /// Per-axis SE + constant, reduced-rank.
    #[serde(rename = "reduced-rank")]
    ReducedRank,
    /// Scalar potential (SE + linear), reduced-rank.
    #[serde(rename = "curl-free")]
    CurlFree,
}

impl OnlineModel {
    /// The name as written.
    pub fn name(self) -> &'static str {
        match self {
            OnlineModel::ReducedRank => "reduced-rank",
            OnlineModel::CurlFree => "curl-free",
        }
    }
}

/// Hyperparameter keys with their values.
type Keys<'a> = &'a [(&'a str, Option<f64>)];

/// `[mapping]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MappingSpec {
    /// The model.
    pub model: OnlineModel,
    /// Number of eigenfunctions m.
    #[serde(default = "default_basis")]
    pub basis: usize,
    /// Simulated seconds between solves.
    #[serde(default = "default_solve_every")]
    pub solve_every: f64,
    /// Re-optimise the hyperparameters at every solve instead of keeping
    /// the fixed ones.
    #[serde(default)]
    pub optimise: bool,
    /// Feed one reading per this many metres of sensor path (0: every one);
    /// see [`crate::services::magmap::thin`].
    #[serde(default = "default_map_spacing")]
    pub spacing: f64,
    /// Length-scale, m (both models).
    pub length: Option<f64>,
    /// Noise standard deviation, µT (both models).
    pub sigma_noise: Option<f64>,
    /// SE standard deviation of each axis, µT (reduced-rank).
    pub sigma_se: Option<f64>,
    /// Standard deviation of each axis's constant, µT (reduced-rank).
    pub sigma_const: Option<f64>,
    /// Standard deviation of the constant field, µT (curl-free).
    pub sigma_lin: Option<f64>,
    /// Standard deviation of the potential, µT·m (curl-free).
    pub sigma_f: Option<f64>,
}

fn default_basis() -> usize {
    800
}
fn default_solve_every() -> f64 {
    20.0
}
fn default_map_spacing() -> f64 {
    crate::services::magmap::thin::DEFAULT_SPACING
}

impl MappingSpec {
    /// Checks what the bounds registry cannot: that the hyperparameters
    /// given are the model's. Returns the dotted field and the problem.
    pub fn check(&self) -> std::result::Result<(), (String, String)> {
        let other: Keys = match self.model {
            OnlineModel::ReducedRank => &[("sigma_lin", self.sigma_lin), ("sigma_f", self.sigma_f)],
            OnlineModel::CurlFree => &[
                ("sigma_se", self.sigma_se),
                ("sigma_const", self.sigma_const),
            ],
        };
        if let Some((name, _)) = other.iter().find(|(_, v)| v.is_some()) {
            return Err((
                format!("mapping.{name}"),
                format!("is not a hyperparameter of the {} model", self.model.name()),
            ));
        }
        Ok(())
    }
}
