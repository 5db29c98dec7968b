//! Sweeps: a base scenario, axes of parameters to vary (any scenario field by
//! its dotted path, over a list or a range), and the report metrics to
//! collect. The cartesian product runs on worker threads; shards split it
//! for a cluster without a scheduler of our own.
//!
//! ```toml
//! scenario = "../station_to_table_amcl.toml"   # relative to this file
//! metrics = ["odometry_error.position_m", "mission.localization.rmse_m"]
//! [[axes]]
//! path = "follower.rotate_then_drive.speed"
//! values = [0.05, 0.1, 0.2]
//! [[axes]]
//! path = "seed"
//! range = { from = 1, to = 10, step = 1 }     # inclusive
//! ```

pub mod csv;
pub mod run;
pub mod shard;

use serde::Deserialize;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// One axis as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisSpec {
    path: String,
    values: Option<Vec<toml::Value>>,
    range: Option<RangeSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSpec {
    from: f64,
    to: f64,
    step: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    scenario: PathBuf,
    metrics: Vec<String>,
    axes: Vec<AxisSpec>,
}

/// A parameter to vary and its values.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Dotted path in the scenario file (`seed`, `sensors.imu.gyro_bias_sigma`, ...).
    pub path: String,
    /// The values, in order.
    pub values: Vec<toml::Value>,
}

/// A loaded sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file.
    pub path: PathBuf,
    /// The base scenario file.
    pub scenario: PathBuf,
    /// The base scenario as a TOML table.
    pub base: toml::Table,
    /// Report fields to collect, by dotted path.
    pub metrics: Vec<String>,
    /// The axes, the first varying slowest.
    pub axes: Vec<Axis>,
}

/// One point of the product: its index and a value per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPoint {
    /// Index in the product (the run's id).
    pub index: usize,
    /// One value per axis.
    pub values: Vec<toml::Value>,
}

impl Sweep {
    /// Reads and checks a sweep file and its base scenario.
    pub fn load(path: &Path) -> Result<Sweep> {
        let text = crate::error::read_text(path)?;
        let file: SweepFile = crate::error::parse_toml(path, &text)?;
        let scenario = path.parent().unwrap_or(Path::new(".")).join(&file.scenario);
        let base: toml::Table =
            crate::error::parse_toml(&scenario, &crate::error::read_text(&scenario)?)?;
        if file.metrics.is_empty() {
            return Err(Error::invalid(
                path,
                "metrics",
                "name at least one report field",
            ));
        }
        let mut axes = Vec::new();
        for (i, a) in file.axes.into_iter().enumerate() {
            let at = format!("axes[{i}]");
            let values = match (a.values, a.range) {
                (Some(v), None) if !v.is_empty() => v,
                (None, Some(r)) => {
                    range_values(&r).map_err(|m| Error::invalid(path, format!("{at}.range"), m))?
                }
                _ => {
                    return Err(Error::invalid(
                        path,
                        &at,
                        "give either values = [...] (not empty) or range = { from, to, step }",
                    ));
                }
            };
            axes.push(Axis {
                path: a.path,
                values,
            });
        }
        let sweep = Sweep {
            path: path.to_path_buf(),
            scenario,
            base,
            metrics: file.metrics,
            axes,
        };
        // Every axis must make a valid scenario with its first value.
        if let Some(first) = sweep.points().first() {
            sweep.scenario_for(first)?;
        }
        Ok(sweep)
    }

    /// Every point of the cartesian product, first axis slowest.
    pub fn points(&self) -> Vec<RunPoint> {
        let mut points = vec![Vec::new()];
        for axis in &self.axes {
            points = points
                .into_iter()
                .flat_map(|p: Vec<toml::Value>| {
                    axis.values.iter().map(move |v| {
                        let mut q = p.clone();
                        q.push(v.clone());
                        q
                    })
                })
                .collect();
        }
        points
            .into_iter()
            .enumerate()
            .map(|(index, values)| RunPoint { index, values })
            .collect()
    }

    /// The scenario of one point: the base with each axis's value set.
    pub fn scenario_for(&self, point: &RunPoint) -> Result<crate::scenario::Scenario> {
        let mut table = self.base.clone();
        for (axis, value) in self.axes.iter().zip(&point.values) {
            set_path(&mut table, &axis.path, value.clone())
                .map_err(|m| Error::invalid(&self.path, format!("axes path {}", axis.path), m))?;
        }
        let text = toml::to_string(&table)
            .map_err(|e| Error::Request(format!("sweep run {}: {e}", point.index)))?;
        crate::scenario::Scenario::from_text(&self.scenario, &text).map_err(|e| {
            Error::Request(format!(
                "sweep run {} ({}): {e}",
                point.index,
                describe(&self.axes, point)
            ))
        })
    }
}

/// `path=value` pairs of a point, for messages.
pub fn describe(axes: &[Axis], point: &RunPoint) -> String {
    axes.iter()
        .zip(&point.values)
        .map(|(a, v)| format!("{}={v}", a.path))
        .collect::<Vec<_>>()
        .join(", ")
}

fn range_values(r: &RangeSpec) -> std::result::Result<Vec<toml::Value>, String> {
    if !(r.from.is_finite()
        && r.to.is_finite()
        && r.step.is_finite()
        && r.step > 0.0
        && r.to >= r.from)
    {
        return Err("needs finite from ≤ to and a positive step".into());
    }
    let n = ((r.to - r.from) / r.step + 1e-9).floor() as usize + 1;
    if n > 100_000 {
        return Err(format!("{n} values is too many"));
    }
    let integral = [r.from, r.to, r.step].iter().all(|v| v.fract() == 0.0);
    Ok((0..n)
        .map(|k| {
            let v = r.from + k as f64 * r.step;
            if integral {
                toml::Value::Integer(v as i64)
            } else {
                toml::Value::Float(v)
            }
        })
        .collect())
}

/// Sets `a.b.c = value` in a TOML table, creating tables on the way.
fn set_path(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
) -> std::result::Result<(), String> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts
        .pop()
        .filter(|s| !s.is_empty())
        .ok_or("an empty path")?;
    let mut at = table;
    for part in parts {
        at = at
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("{part} is not a table"))?;
    }
    at.insert(last.to_string(), value);
    Ok(())
}
