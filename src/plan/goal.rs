//! Where to go: a landmark by name, a point, or the free cell with the
//! strongest or weakest magnetic field.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::plan::grid::{Cell, OccupancyGrid};
use crate::world::World;

/// A destination as a user names it.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// A world landmark by name.
    Landmark(String),
    /// A map-frame point, metres.
    Point(f64, f64),
    /// The free cell where the field magnitude is largest.
    MaxField,
    /// The free cell where the field magnitude is smallest.
    MinField,
}

impl FromStr for Goal {
    type Err = Error;

    /// `max_field`, `min_field`, `x,y` in metres, or a landmark name.
    fn from_str(s: &str) -> Result<Goal> {
        match s {
            "max_field" => return Ok(Goal::MaxField),
            "min_field" => return Ok(Goal::MinField),
            _ => {}
        }
        if let Some((x, y)) = s.split_once(',') {
            let parse = |v: &str| v.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            return match (parse(x), parse(y)) {
                (Some(x), Some(y)) => Ok(Goal::Point(x, y)),
                _ => Err(Error::Request(format!(
                    "\"{s}\" is not a point: expected x,y in metres"
                ))),
            };
        }
        if s.is_empty() {
            return Err(Error::Request(
                "an empty goal: give a landmark name, x,y, max_field or min_field".into(),
            ));
        }
        Ok(Goal::Landmark(s.to_string()))
    }
}

impl fmt::Display for Goal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Goal::Landmark(name) => f.write_str(name),
            Goal::Point(x, y) => write!(f, "{x},{y}"),
            Goal::MaxField => f.write_str("max_field"),
            Goal::MinField => f.write_str("min_field"),
        }
    }
}

impl Goal {
    /// The map-frame point this goal stands for. Field goals search the
    /// grid's traversable cells for the extreme magnitude of the world's true
    /// field at `sensor_height` metres (ties go to the lowest cell index).
    pub fn resolve(
        &self,
        world: &World,
        grid: &OccupancyGrid,
        sensor_height: f64,
    ) -> Result<(f64, f64)> {
        match self {
            Goal::Point(x, y) => Ok((*x, *y)),
            Goal::Landmark(name) => world.landmark(name).map(|l| (l.x, l.y)).ok_or_else(|| {
                let names: Vec<&str> = world.landmarks.iter().map(|l| l.name.as_str()).collect();
                Error::Request(format!(
                    "world {} has no landmark \"{name}\"; it has: {}",
                    world.name,
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ))
            }),
            Goal::MaxField | Goal::MinField => {
                let sign = if *self == Goal::MaxField { 1.0 } else { -1.0 };
                let mut best: Option<(f64, Cell)> = None;
                for y in 0..grid.height() {
                    for x in 0..grid.width() {
                        let cell = Cell::new(x, y);
                        if !grid.is_traversable(cell) {
                            continue;
                        }
                        let (cx, cy) = grid.cell_center(cell);
                        let b = world
                            .field
                            .at(nalgebra::Vector3::new(cx, cy, sensor_height))
                            .norm();
                        if best.is_none_or(|(v, _)| sign * b > v) {
                            best = Some((sign * b, cell));
                        }
                    }
                }
                best.map(|(_, c)| grid.cell_center(c)).ok_or_else(|| {
                    Error::Request(format!("world {} has no free cell to go to", world.name))
                })
            }
        }
    }
}
