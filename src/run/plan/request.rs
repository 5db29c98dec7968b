//! A planning request as the command line makes it: a world, a robot, two
//! goals, the algorithms, the grid settings. Loads and checks everything.

use std::path::{Path, PathBuf};

use crate::base::error::{Error, Result};
use crate::robot::RobotModel;
use crate::run::plan::compare::{Compared, compare};
use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::goal::FieldOracle;
use crate::services::plan::goal::Goal;
use crate::services::plan::graph::Connectivity;
use crate::services::plan::planner::Planner;
use crate::sim::true_world::TrueWorld;
use crate::world::World;
use crate::world::grid::OccupancyGrid;
use crate::world::planning_grid::{Inflation, world_grid};

/// What to plan.
#[derive(Debug, Clone)]
pub struct PlanRequest {
    /// World file.
    pub world: PathBuf,
    /// Robot URDF (for its radius and magnetometer height).
    pub robot: PathBuf,
    /// Start.
    pub from: Goal,
    /// Goal.
    pub to: Goal,
    /// Algorithms to compare.
    pub algorithms: Vec<Algorithm>,
    /// Grid connectivity.
    pub connectivity: Connectivity,
    /// Cell size, m.
    pub resolution: f64,
    /// Obstacle inflation.
    pub inflation: Inflation,
    /// Searches per algorithm (the time is their median).
    pub repeats: usize,
}

/// What a request produced.
pub struct Planned {
    /// The world.
    pub world: World,
    /// The inflated grid planned on.
    pub grid: OccupancyGrid,
    /// Start and goal, map frame, m.
    pub endpoints: ((f64, f64), (f64, f64)),
    /// One plan per algorithm.
    pub plans: Vec<Compared>,
}

/// Parses an algorithm list: a name, or `all` for every algorithm that is
/// optimal on `connectivity`.
pub fn algorithms(name: &str, connectivity: Connectivity) -> Result<Vec<Algorithm>> {
    if name == "all" {
        return Ok(Algorithm::for_connectivity(connectivity).to_vec());
    }
    name.parse::<Algorithm>()
        .map(|a| vec![a])
        .map_err(|e| Error::Request(format!("--algo {name}: {e}")))
}

/// Loads a world and a robot and makes the world's planning grid.
pub fn load_grid(
    world: &Path,
    robot: &Path,
    resolution: f64,
    inflation: Inflation,
) -> Result<(TrueWorld, RobotModel, OccupancyGrid)> {
    let world = TrueWorld::load(world)?;
    let robot = RobotModel::load(robot)?;
    let half_size = [(
        "world.half_size",
        0.5 * world.bounds.width().min(world.bounds.height()),
    )];
    crate::base::bounds::check_flag("--resolution", resolution, &[])?;
    match inflation {
        Inflation::Radius(r) => crate::base::bounds::check_flag("--inflation", r, &half_size)?,
        Inflation::Robot { margin } => {
            crate::base::bounds::check_flag("--margin", margin, &half_size)?
        }
    }
    let radius = inflation.radius(robot.footprint.circumscribed_radius());
    let grid = world_grid(&world, resolution, radius)?;
    Ok((world, robot, grid))
}

impl PlanRequest {
    /// Loads the world and the robot, builds the grid and plans.
    pub fn run(&self) -> Result<Planned> {
        let (world, robot, grid) =
            load_grid(&self.world, &self.robot, self.resolution, self.inflation)?;
        let height = robot.mag_mount.z;
        let oracle = world.true_field().map(|f| f as &dyn FieldOracle);
        let start = self
            .from
            .resolve(&world, &grid, height, oracle)
            .map_err(|e| Error::Request(format!("--from: {e}")))?;
        let goal = self
            .to
            .resolve(&world, &grid, height, oracle)
            .map_err(|e| Error::Request(format!("--to: {e}")))?;
        let mut planner = Planner::new(&grid, self.connectivity);
        let plans = compare(
            &mut planner,
            self.connectivity,
            &self.algorithms,
            start,
            goal,
            self.repeats,
        )?;
        Ok(Planned {
            world: world.world,
            grid,
            endpoints: (start, goal),
            plans,
        })
    }
}
