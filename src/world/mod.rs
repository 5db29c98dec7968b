//! Worlds as a service may know them, in the model layer with
//! [`crate::robot`]: the static geometry the robot drives in, its landmarks
//! and start pose, and the occupancy grid made of them ([`grid`],
//! [`raster`], [`planning_grid`]). Loaded from a TOML world file ([`file`])
//! or a ROS map_server map ([`map_server`]). The world's true
//! magnetic field is not here: it is the simulator's
//! (`crate::sim::true_world`), so a service given a [`World`] cannot read it.

pub mod file;
pub mod grid;
pub mod map_server;
pub mod planning_grid;
pub mod raster;

use crate::base::pose::Pose2;
use crate::base::shapes::{Bounds, Shape};

/// A named place in the world (a destination, the charging station, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Landmark {
    /// The name scenarios and the CLI use.
    pub name: String,
    /// x in metres (map frame).
    pub x: f64,
    /// y in metres (map frame).
    pub y: f64,
}

/// A loaded world.
#[derive(Debug, Clone)]
pub struct World {
    /// A short name for reports.
    pub name: String,
    /// The extent of the map.
    pub bounds: Bounds,
    /// Static solids.
    pub shapes: Vec<Shape>,
    /// Named places.
    pub landmarks: Vec<Landmark>,
    /// Where a robot starts unless a scenario says otherwise.
    pub start: Pose2,
}

impl World {
    /// Distance from a point to the nearest solid (infinite when there is none).
    pub fn clearance(&self, x: f64, y: f64) -> f64 {
        self.shapes
            .iter()
            .map(|s| s.distance(x, y))
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether a point is inside the bounds and outside every solid.
    pub fn is_free(&self, x: f64, y: f64) -> bool {
        self.bounds.contains(x, y) && !self.shapes.iter().any(|s| s.contains(x, y))
    }

    /// The landmark with this name, if any.
    pub fn landmark(&self, name: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.name == name)
    }

    /// The landmark with this name, or a message listing the ones there are.
    pub fn named_landmark(&self, name: &str) -> std::result::Result<&Landmark, String> {
        self.landmark(name).ok_or_else(|| {
            let names: Vec<&str> = self.landmarks.iter().map(|l| l.name.as_str()).collect();
            format!(
                "world {} has no landmark \"{}\"; it has: {}",
                self.name,
                crate::base::error::excerpt(name),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )
        })
    }
}
