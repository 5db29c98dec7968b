//! The runs of the magnetic-localization studies and tests, as scenario
//! text: a survey and its map, tours of the landmarks, a kidnapped random
//! walk, the shipped kidnapped AMCL scenario with the field fused, and SLAM
//! tours. Paths are absolute (from the repository `root`), so a scenario
//! parsed anywhere finds its world and robot.

use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::base::noise::NoiseStream;
use crate::base::pose::Pose2;
use crate::robot::RobotModel;
use crate::run::magmap::{self as evaluate, MapRequest, Target};
use crate::run::scenario::Scenario;
use crate::services::magmap::select::ModelKind;
use crate::services::magmap::{map_file, readings};
use crate::sim::true_world::TrueWorld;
use crate::world::World;
use crate::world::planning_grid::world_grid;

/// The calibration the surveys and the localizers apply (the rotate-in-place
/// ellipse fit of `scenarios/survey_lawnmower.toml`).
pub const CALIBRATION: &str = "offset_ut = [-1.4775, 0.8166, 0.0]\ngain = [1.0021, 0.9979, 1.0]\n";

/// The landmarks of one counter-clockwise loop of the apartment (about
/// 10 m): living room, through the bedroom opening, the bedroom and
/// kitchen, back through the kitchen opening.
pub const TOUR: [&str; 7] = [
    "desk", "window", "shelf", "bed", "table", "kitchen", "station",
];

/// Where the study's files live: the repository root.
#[derive(Debug, Clone)]
pub struct Paths {
    /// The repository root (worlds/, robots/, scenarios/).
    pub root: PathBuf,
}

impl Paths {
    /// A world file by name.
    pub fn world(&self, name: &str) -> PathBuf {
        self.root.join("worlds").join(name)
    }

    /// The Waffle Pi's URDF.
    pub fn robot(&self) -> PathBuf {
        self.root.join("robots/turtlebot3_waffle_pi.urdf")
    }

    /// The head of a scenario on `world`: world, robot, seed and duration.
    pub fn head(&self, world: &str, seed: u64, duration: f64) -> String {
        format!(
            "world = \"{}\"\nrobot = \"{}\"\nseed = {seed}\nduration = {duration}\n",
            self.world(world).display(),
            self.robot().display()
        )
    }

    /// Parses scenario `text` as if it were `scenarios/NAME`.
    pub fn scenario(&self, name: &str, text: &str) -> Result<Scenario> {
        Scenario::from_text(&self.root.join("scenarios").join(name), text)
    }
}

/// `loops` tours of the landmarks as `[[goals]]` entries.
pub fn tour_goals(loops: usize) -> String {
    let mut s = String::new();
    for _ in 0..loops {
        for to in TOUR {
            s.push_str(&format!("[[goals]]\nto = \"{to}\"\n"));
        }
    }
    s
}

/// The `[localization]` sections of the magnetic filter on `map`: the
/// `[localization.amcl]` lines `amcl`, `[localization.magnetic]` lines
/// `extra`, and the calibration.
pub fn magnetic(map: &Path, amcl: &str, extra: &str) -> String {
    format!(
        "[localization]\nmethod = \"magnetic\"\n[localization.amcl]\n{amcl}\n\
         [localization.magnetic]\nmap = \"{}\"\n{extra}\n[localization.magnetic.calibration]\n{CALIBRATION}",
        map.display()
    )
}

/// A survey of `world` (cross-hatched lawnmower lanes 0.25 m apart at 0.1 m/s on AMCL,
/// as `scenarios/survey_lawnmower_strong_floor.toml`), the curl-free map
/// fitted on it written to `dir/map.csv`, and that map's hyperparameters.
pub fn field_map(paths: &Paths, world: &str, dir: &Path) -> Result<(PathBuf, Vec<(String, f64)>)> {
    let text = format!(
        "{}[localization]\nmethod = \"amcl\"\n[survey]\nmode = \"lawnmower\"\nspeed = 0.1\nlane_spacing = 0.25\ncrosshatch = true\n[survey.calibration]\n{CALIBRATION}",
        paths.head(world, 3, 1100.0)
    );
    let run = crate::run::survey::survey(&paths.scenario("survey.toml", &text)?, &mut [])?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let survey = dir.join("survey.csv");
    readings::write_readings(&survey, &run.readings)?;
    let w = TrueWorld::load(&paths.world(world))?;
    let req = MapRequest {
        kind: ModelKind::CurlFree,
        basis: None,
        seed: 0,
        sensor_height: RobotModel::load(&paths.robot())?.mag_mount.z,
        spacing: crate::services::magmap::thin::DEFAULT_SPACING,
        holdout: false,
        force: false,
        score: false,
        pose_sigma: 0.0,
        target: Target::Grid(&w),
    };
    let (report, map) = evaluate::evaluate(&survey, &run.readings, &req)?;
    let path = dir.join("map.csv");
    map_file::write_map(&path, &map.points, &map.prediction)?;
    Ok((path, report.hyperparameters))
}

/// `loops` tours at 0.2 m/s on worn odometry with the `[localization]`
/// sections `localization` and any further `extra` sections (100 s a loop
/// at most).
pub fn tour(
    paths: &Paths,
    world: &str,
    loops: usize,
    seed: u64,
    localization: &str,
    extra: &str,
) -> String {
    let seconds = 100.0 * loops as f64;
    timed_tour(paths, world, loops, seconds, seed, localization, extra)
}

/// As [`tour`], cut off after `seconds` of simulated time.
pub fn timed_tour(
    paths: &Paths,
    world: &str,
    loops: usize,
    seconds: f64,
    seed: u64,
    localization: &str,
    extra: &str,
) -> String {
    format!(
        "{}{localization}\n[sensors.odometry]\nwear = \"worn\"\n[follower.rotate_then_drive]\nspeed = 0.2\n{extra}\n{}",
        paths.head(world, seed, seconds),
        tour_goals(loops)
    )
}

/// A start drawn from `seed`: a free cell of `world` the robot fits in
/// with 0.1 m to spare, any heading.
pub fn random_start(paths: &Paths, world: &World, seed: u64) -> Result<Pose2> {
    let robot = RobotModel::load(&paths.robot())?;
    let radius = robot.footprint.circumscribed_radius() + 0.1;
    let grid = world_grid(world, 0.05, radius)?;
    let free: Vec<(f64, f64)> = (0..grid.len())
        .filter_map(|i| grid.cell_at(i))
        .filter(|c| grid.is_traversable(*c))
        .map(|c| grid.cell_center(c))
        .collect();
    if free.is_empty() {
        return Err(Error::Request(format!(
            "{}: no free cell to start in",
            world.name
        )));
    }
    let mut rng = NoiseStream::new(seed, "kidnapped-start");
    let k = ((rng.uniform() * free.len() as f64) as usize).min(free.len() - 1);
    let (x, y) = free[k];
    Ok(Pose2::new(
        x,
        y,
        (rng.uniform() * 2.0 - 1.0) * std::f64::consts::PI,
    ))
}

/// A kidnapped robot on `map`: 20,000 particles over the map's surveyed
/// cells, any heading, a random walk at 0.2 m/s on worn odometry from
/// `start` for `seconds`.
pub fn kidnapped(
    paths: &Paths,
    world: &str,
    map: &Path,
    start: Pose2,
    seed: u64,
    seconds: f64,
) -> String {
    format!(
        "{}[start]\nx = {}\ny = {}\nyaw = {}\n{}\n[sensors.odometry]\nwear = \"worn\"\n[survey]\nmode = \"random_walk\"\nspeed = 0.2\n",
        paths.head(world, seed, seconds),
        start.x,
        start.y,
        start.yaw,
        magnetic(
            map,
            "global_localization = true\nmin_particles = 500\nmax_particles = 20000",
            ""
        ),
    )
}

/// The shipped kidnapped scenario (global start, a turn in place, then to
/// the desk) with 3,000 particles and the laser model `laser_model`; the
/// field on `map` fused with the LiDAR when given.
pub fn kidnapped_amcl(
    paths: &Paths,
    seed: u64,
    laser_model: &str,
    map: Option<&Path>,
) -> Result<Scenario> {
    let path = paths.root.join("scenarios/kidnapped_global_amcl.toml");
    let mut text = crate::base::error::read_text(&path)?
        .replace("seed = 31", &format!("seed = {seed}"))
        .replace(
            "max_particles = 10000",
            &format!("max_particles = 3000\nlaser_model_type = \"{laser_model}\""),
        );
    if let Some(map) = map {
        text.push_str(&format!(
            "\n[localization.magnetic]\nmap = \"{}\"\n[localization.magnetic.calibration]\n{CALIBRATION}",
            map.display()
        ));
    }
    Scenario::from_text(&path, &text)
}

/// The `[localization]` sections of SLAM with `basis` functions and the
/// field's `length` (m) and `sigma_f` (µT·m), its map written to `map_out`.
pub fn slam(basis: usize, length: f64, sigma_f: f64, map_out: Option<&Path>) -> String {
    let out = map_out.map_or(String::new(), |p| {
        format!("map_out = \"{}\"\n", p.display())
    });
    format!(
        "[localization]\nmethod = \"magnetic-slam\"\n[localization.slam]\nbasis = {basis}\nlength = {length}\nsigma_f = {sigma_f}\n{out}[localization.slam.calibration]\n{CALIBRATION}"
    )
}
