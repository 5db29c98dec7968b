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
//! [[axes]]                                     # several fields set to one value
//! name = "odom_alpha"                          # the column; default the paths joined by +
//! path = ["localization.amcl.odom_alpha1", "localization.amcl.odom_alpha2"]
//! values = [0.05, 0.2]
//! [[figures]]                                  # optional; default one a metric
//! x = "follower.rotate_then_drive.speed"       # a numeric axis
//! y = ["odometry_error.position_m"]            # metrics (a string for one)
//! file = "odometry.png"                        # default: the first metric's name
//! title = "Odometry error against speed"
//! only = { "localization.method" = "amcl" }    # optional: a slice of the other axes
//! ```
//!
//! Metrics under `timing.` are wall-clock figures: they go to `timing.csv`
//! and `timing_summary.csv`, apart from the files that compare byte for byte.

pub mod csv;
pub mod figure;
pub mod metrics;
pub mod run;
pub mod shard;

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use crate::base::bounds::{self, Source};
use crate::base::error::{Error, Result};
use crate::base::leaves::Leaf;

/// One axis as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisSpec {
    path: OneOrMany,
    name: Option<String>,
    values: Option<Vec<toml::Value>>,
    range: Option<RangeSpec>,
}

/// A string, or a list of them.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum OneOrMany {
    One(String),
    Many(Vec<String>),
}

impl OneOrMany {
    fn into_vec(self) -> Vec<String> {
        match self {
            OneOrMany::One(s) => vec![s],
            OneOrMany::Many(v) => v,
        }
    }
}

/// One `[[figures]]` entry as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FigureFile {
    x: String,
    y: OneOrMany,
    file: Option<String>,
    title: Option<String>,
    only: Option<toml::Table>,
}

/// A figure of a sweep: metrics (mean ± std over the seeds) against a numeric
/// axis, a line per metric and per combination of the other varying axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FigureSpec {
    /// The axis along x (its name).
    pub x: String,
    /// The metrics along y.
    pub y: Vec<String>,
    /// File name in the output folder (`.png`).
    pub file: String,
    /// Caption.
    pub title: String,
    /// Only the runs with these (axis, value) pairs, values as in `runs.csv`.
    #[serde(default)]
    pub only: Vec<(String, String)>,
}

/// Where wall-clock metrics live in a report.
pub const TIMING_PREFIX: &str = "timing.";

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
    #[serde(default)]
    figures: Vec<FigureFile>,
}

/// A parameter to vary and its values.
#[derive(Debug, Clone)]
pub struct Axis {
    /// The column name: the path, or the `name` given.
    pub name: String,
    /// Dotted paths in the scenario file (`seed`, `sensors.imu.gyro_bias_sigma`,
    /// ...), each set to the axis's value.
    pub paths: Vec<String>,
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
    /// The figures the file names (none: one a metric).
    pub figures: Vec<FigureSpec>,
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
        let text = crate::base::error::read_text(path)?;
        let file: SweepFile = crate::base::error::parse_toml(path, &text)?;
        let table: toml::Table = crate::base::error::parse_toml(path, &text)?;
        bounds::check(Source::Sweep, &crate::base::leaves::of(&table), &[])
            .map_err(|v| v.in_file(path))?;
        let scenario = path.parent().unwrap_or(Path::new(".")).join(&file.scenario);
        let base: toml::Table =
            crate::base::error::parse_toml(&scenario, &crate::base::error::read_text(&scenario)?)?;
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
            let paths = a.path.into_vec();
            if paths.is_empty() || paths.iter().any(|p| p.is_empty()) {
                return Err(Error::invalid(path, format!("{at}.path"), "name a field"));
            }
            let name = a.name.unwrap_or_else(|| paths.join("+"));
            if name.contains(',') || axes.iter().any(|b: &Axis| b.name == name) {
                return Err(Error::invalid(
                    path,
                    format!("{at}.name"),
                    format!("\"{name}\" must be unique and without commas"),
                ));
            }
            axes.push(Axis {
                name,
                paths,
                values,
            });
        }
        let runs = axes
            .iter()
            .try_fold(1usize, |n, a: &Axis| n.checked_mul(a.values.len()))
            .unwrap_or(usize::MAX);
        bounds::check(
            Source::Sweep,
            &[("runs".into(), Leaf::Int(runs as i128))],
            &[],
        )
        .map_err(|v| v.in_file(path))?;
        let figures = file
            .figures
            .into_iter()
            .enumerate()
            .map(|(i, f)| figure(path, i, f, &axes, &file.metrics))
            .collect::<Result<Vec<_>>>()?;
        let sweep = Sweep {
            path: path.to_path_buf(),
            scenario,
            base,
            metrics: file.metrics,
            axes,
            figures,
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
    pub fn scenario_for(&self, point: &RunPoint) -> Result<crate::run::scenario::Scenario> {
        let mut table = self.base.clone();
        for (axis, value) in self.axes.iter().zip(&point.values) {
            for path in &axis.paths {
                set_path(&mut table, path, value.clone())
                    .map_err(|m| Error::invalid(&self.path, format!("axes path {path}"), m))?;
            }
        }
        let text = toml::to_string(&table)
            .map_err(|e| Error::Request(format!("sweep run {}: {e}", point.index)))?;
        crate::run::scenario::Scenario::from_text(&self.scenario, &text).map_err(|e| {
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
        .map(|(a, v)| format!("{}={v}", a.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An axis value as `runs.csv` writes it.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Checks a `[[figures]]` entry against the axes and metrics.
fn figure(
    path: &Path,
    index: usize,
    f: FigureFile,
    axes: &[Axis],
    metrics: &[String],
) -> Result<FigureSpec> {
    let at = |field: &str| format!("figures[{index}].{field}");
    let numeric = |v: &toml::Value| v.is_integer() || v.is_float();
    match axes.iter().find(|a| a.name == f.x) {
        Some(a) if a.values.iter().all(numeric) => {}
        Some(_) => {
            return Err(Error::invalid(
                path,
                at("x"),
                format!("axis {} has values that are not numbers", f.x),
            ));
        }
        None => {
            return Err(Error::invalid(
                path,
                at("x"),
                format!("{} is not an axis of this sweep", f.x),
            ));
        }
    }
    let mut only = Vec::new();
    for (name, value) in f.only.unwrap_or_default() {
        let value = value_text(&value);
        match axes.iter().find(|a| a.name == name) {
            Some(a) if a.values.iter().any(|v| value_text(v) == value) => only.push((name, value)),
            _ => {
                return Err(Error::invalid(
                    path,
                    at("only"),
                    format!("{name} = {value} is not a value of an axis of this sweep"),
                ));
            }
        }
    }
    let y = f.y.into_vec();
    if y.is_empty() {
        return Err(Error::invalid(path, at("y"), "name at least one metric"));
    }
    if let Some(m) = y.iter().find(|m| !metrics.contains(m)) {
        return Err(Error::invalid(
            path,
            at("y"),
            format!("{m} is not among the sweep's metrics"),
        ));
    }
    let file = f.file.unwrap_or_else(|| format!("{}.png", y[0]));
    if file.contains(['/', '\\']) || !file.ends_with(".png") {
        return Err(Error::invalid(
            path,
            at("file"),
            "a file name ending in .png, without folders",
        ));
    }
    Ok(FigureSpec {
        title: f
            .title
            .unwrap_or_else(|| format!("{} against {}", y.join(", "), f.x)),
        x: f.x,
        y,
        file,
        only,
    })
}

/// The most values one axis's range may make.
const MAX_AXIS_VALUES: f64 = 100_000.0;

fn range_values(r: &RangeSpec) -> std::result::Result<Vec<toml::Value>, String> {
    let count = ((r.to - r.from) / r.step + 1e-9).floor() + 1.0;
    if !(1.0..=MAX_AXIS_VALUES).contains(&count) {
        return Err(format!(
            "from {} to {} by {} makes {count} values; an axis takes 1 to {MAX_AXIS_VALUES}",
            r.from, r.to, r.step
        ));
    }
    let n = count as usize;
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
