//! Where to go: a landmark by name, a point, or the free cell with the
//! strongest or weakest magnetic field — of the world's true field
//! (`max_field`, `min_field`: asked of a [`FieldOracle`], which only the
//! evaluation, holding the truth, can be), of the online GP map of a scenario's
//! `[mapping]` (`max_field@online`), or of a map file written by
//! `navtwin magmap --out` (`max_field@FILE.csv`, read for its `x`, `y` and
//! `b_norm` columns; relative to the scenario's folder in a scenario).

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use nalgebra::Vector2;

use crate::base::error::{Error, Result};
use crate::services::magmap::FieldModel;
use crate::world::World;
use crate::world::grid::{Cell, OccupancyGrid};

/// Answers the field goals on the truth (`max_field`, `min_field`): where
/// the true |B| is largest or smallest. A service cannot read the truth;
/// the evaluation, which holds it, implements this.
pub trait FieldOracle {
    /// The centre of `grid`'s traversable cell with the largest (`max`) or
    /// smallest true |B| at `height` m (ties go to the first cell, row by
    /// row); none when no cell is traversable.
    fn extreme(&self, grid: &OccupancyGrid, height: f64, max: bool) -> Option<(f64, f64)>;
}

/// Where a mapped field goal takes its map from.
#[derive(Debug, Clone, PartialEq)]
pub enum FieldSource {
    /// The mission's online GP map (a scenario's `[mapping]`).
    Online,
    /// A map CSV (`x`, `y`, `b_norm` columns), as `navtwin magmap --out` writes.
    File(PathBuf),
}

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
    /// The free cell where a map's |B| is largest (`max`) or smallest.
    MapField {
        /// Largest (true) or smallest.
        max: bool,
        /// Which map.
        source: FieldSource,
    },
}

impl FromStr for Goal {
    type Err = Error;

    /// `max_field`, `min_field`, `x,y` in metres, or a landmark name.
    fn from_str(s: &str) -> Result<Goal> {
        let quoted = || crate::base::error::excerpt(s);
        match s {
            "max_field" => return Ok(Goal::MaxField),
            "min_field" => return Ok(Goal::MinField),
            _ => {}
        }
        if let Some((which, map)) = s.split_once('@') {
            let max = match which {
                "max_field" => true,
                "min_field" => false,
                _ => {
                    return Err(Error::Request(format!(
                        "\"{}\": only max_field and min_field take @online or @FILE",
                        quoted()
                    )));
                }
            };
            let source = match map {
                "online" => FieldSource::Online,
                "" => {
                    return Err(Error::Request(format!(
                        "\"{}\": give @online or @FILE after {which}",
                        quoted()
                    )));
                }
                file => FieldSource::File(PathBuf::from(file)),
            };
            return Ok(Goal::MapField { max, source });
        }
        if let Some((x, y)) = s.split_once(',') {
            let parse = |v: &str| v.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            return match (parse(x), parse(y)) {
                (Some(x), Some(y)) => Ok(Goal::Point(x, y)),
                _ => Err(Error::Request(format!(
                    "\"{}\" is not a point: expected x,y in metres",
                    quoted()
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
            Goal::MapField { max, source } => {
                f.write_str(if *max { "max_field@" } else { "min_field@" })?;
                match source {
                    FieldSource::Online => f.write_str("online"),
                    FieldSource::File(p) => write!(f, "{}", p.display()),
                }
            }
        }
    }
}

impl Goal {
    /// The goal with a map file's relative path taken from `base`.
    pub fn relative_to(self, base: &Path) -> Goal {
        match self {
            Goal::MapField {
                max,
                source: FieldSource::File(p),
            } if p.is_relative() => Goal::MapField {
                max,
                source: FieldSource::File(base.join(p)),
            },
            other => other,
        }
    }

    /// Whether the goal needs the online map.
    pub fn needs_online_map(&self) -> bool {
        matches!(
            self,
            Goal::MapField {
                source: FieldSource::Online,
                ..
            }
        )
    }

    /// The map-frame point this goal stands for; see [`Goal::resolve_with`]
    /// (without an online map).
    pub fn resolve(
        &self,
        world: &World,
        grid: &OccupancyGrid,
        sensor_height: f64,
        oracle: Option<&dyn FieldOracle>,
    ) -> Result<(f64, f64)> {
        self.resolve_with(world, grid, sensor_height, None, oracle)
    }

    /// The map-frame point this goal stands for. Field goals search the
    /// grid's traversable cells for the extreme magnitude of the world's true
    /// field at `sensor_height` metres (the `oracle`'s answer), of the
    /// `online` map's mean, or of a map file's points that fall in
    /// traversable cells (ties go to the first cell or row).
    pub fn resolve_with(
        &self,
        world: &World,
        grid: &OccupancyGrid,
        sensor_height: f64,
        online: Option<&dyn FieldModel>,
        oracle: Option<&dyn FieldOracle>,
    ) -> Result<(f64, f64)> {
        let none = || Error::Request(format!("world {} has no free cell to go to", world.name));
        match self {
            Goal::Point(x, y) => Ok((*x, *y)),
            Goal::Landmark(name) => world
                .named_landmark(name)
                .map(|l| (l.x, l.y))
                .map_err(Error::Request),
            Goal::MaxField | Goal::MinField => {
                let oracle = oracle.ok_or_else(|| {
                    Error::Request(format!(
                        "{self} needs the world's true field, and world {} gives none ([field]): \
                         use {self}@online (the run's online map) or {self}@FILE.csv (a map from navtwin magmap --out)",
                        world.name
                    ))
                })?;
                oracle
                    .extreme(grid, sensor_height, *self == Goal::MaxField)
                    .ok_or_else(none)
            }
            Goal::MapField {
                max,
                source: FieldSource::Online,
            } => {
                let model = online.ok_or_else(|| {
                    Error::Request(format!(
                        "{self}: there is no online map yet (it needs a [mapping] section and a first solve)"
                    ))
                })?;
                let cells: Vec<(f64, f64)> = traversable(grid).collect();
                let points: Vec<Vector2<f64>> =
                    cells.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
                let mean = model.predict(&points).mean;
                extreme(cells.into_iter().zip(mean.iter().map(|b| b.norm())), *max).ok_or_else(none)
            }
            Goal::MapField {
                max,
                source: FieldSource::File(path),
            } => {
                let rows = crate::services::magmap::map_file::read_norms(path)?;
                let free = rows.into_iter().filter(|((x, y), _)| {
                    grid.world_to_cell(*x, *y)
                        .is_some_and(|c| grid.is_traversable(c))
                });
                extreme(free, *max).ok_or_else(|| {
                    Error::Request(format!(
                        "{}: no point of the map lies in a free cell of world {}",
                        path.display(),
                        world.name
                    ))
                })
            }
        }
    }
}

/// The centres of the grid's traversable cells, row by row.
pub fn traversable(grid: &OccupancyGrid) -> impl Iterator<Item = (f64, f64)> + '_ {
    (0..grid.height())
        .flat_map(move |y| (0..grid.width()).map(move |x| Cell::new(x, y)))
        .filter(|c| grid.is_traversable(*c))
        .map(|c| grid.cell_center(c))
}

/// The point of the largest (`max`) or smallest value; the first on ties.
pub fn extreme(values: impl Iterator<Item = ((f64, f64), f64)>, max: bool) -> Option<(f64, f64)> {
    let sign = if max { 1.0 } else { -1.0 };
    let mut best: Option<((f64, f64), f64)> = None;
    for (p, v) in values {
        if best.is_none_or(|(_, b)| sign * v > b) {
            best = Some((p, sign * v));
        }
    }
    best.map(|(p, _)| p)
}
