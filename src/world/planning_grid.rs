//! The planning grid of a world: rasterised at a resolution, inflated by the
//! robot's radius (plus a margin), and exported as a ROS map_server map.

use std::path::Path;

use nalgebra::Vector2;

use crate::base::error::Result;
use crate::base::pose::Pose2;
use crate::world::World;
use crate::world::grid::{INFLATED, OCCUPIED, OccupancyGrid};
use crate::world::map_server::{self, MapServerMap};
use crate::world::raster::{DEFAULT_RESOLUTION, inflate, rasterize};

/// How far the robot's centre must keep from obstacles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inflation {
    /// The robot's radius (circumscribed about `base_footprint`, since the
    /// follower turns in place there) plus this margin, metres.
    Robot {
        /// Extra clearance, metres.
        margin: f64,
    },
    /// A fixed radius in metres; 0 plans on the raw grid, as the thesis did.
    Radius(f64),
}

impl Inflation {
    /// The radius for a robot of circumscribed radius `robot_radius`.
    pub fn radius(&self, robot_radius: f64) -> f64 {
        match *self {
            Inflation::Robot { margin } => robot_radius + margin,
            Inflation::Radius(r) => r,
        }
    }
}

/// Rasterises `world` at `resolution` and inflates it by `radius` metres.
pub fn world_grid(world: &World, resolution: f64, radius: f64) -> Result<OccupancyGrid> {
    let raw = rasterize(&world.bounds, &world.shapes, resolution)?;
    if radius > 0.0 {
        inflate(&raw, radius)
    } else {
        Ok(raw)
    }
}

/// The grid as a map_server map (inflated cells export as occupied).
pub fn to_map_server(grid: &OccupancyGrid) -> MapServerMap {
    let (ox, oy) = grid.origin();
    MapServerMap {
        resolution: grid.resolution(),
        origin: Pose2::new(ox, oy, 0.0),
        width: grid.width(),
        height: grid.height(),
        cells: grid
            .cells()
            .iter()
            .map(|&v| if v == INFLATED { OCCUPIED } else { v })
            .collect(),
    }
}

/// Writes the grid as `yaml_path` plus its `.pgm` image beside it.
pub fn export(grid: &OccupancyGrid, yaml_path: &Path) -> Result<()> {
    map_server::save(&to_map_server(grid), yaml_path)
}

/// The centres of the free cells of `world`'s grid (0.05 m, no inflation),
/// and the grid.
pub fn free_cells(world: &World) -> Result<(Vec<Vector2<f64>>, OccupancyGrid)> {
    let grid = world_grid(world, DEFAULT_RESOLUTION, 0.0)?;
    let points = (0..grid.len())
        .filter_map(|i| grid.cell_at(i))
        .filter(|c| grid.is_traversable(*c))
        .map(|c| {
            let (x, y) = grid.cell_center(c);
            Vector2::new(x, y)
        })
        .collect();
    Ok((points, grid))
}
