//! The sweep's files: `sweep.json` (which columns are axes and which are
//! metrics, and the named figures), `runs.csv` (one row a run, sorted by run
//! id once the sweep ends), `summary.csv` (mean, std, min, max of each metric
//! over the seeds of each parameter point), and, when the sweep collects
//! wall-clock metrics (`timing.*`), `timing.csv` and `timing_summary.csv`
//! beside them: those differ from run to run, so they are kept out of the
//! files that compare byte for byte.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::FigureSpec;
use crate::error::{Error, Result};

/// The columns of a sweep's files, and its figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Axis names, in order.
    pub axes: Vec<String>,
    /// Deterministic metric paths, in order (`runs.csv`).
    pub metrics: Vec<String>,
    /// Wall-clock metric paths (`timing.*`), in order (`timing.csv`).
    #[serde(default)]
    pub timing: Vec<String>,
    /// Figures named by the sweep file; none means one a metric.
    #[serde(default)]
    pub figures: Vec<FigureSpec>,
}

/// One run's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run id.
    pub run: usize,
    /// Axis values as written.
    pub values: Vec<String>,
    /// Metric values (NaN where the report had none).
    pub metrics: Vec<f64>,
    /// Wall-clock metric values (NaN where the report had none).
    pub timing: Vec<f64>,
    /// `pass`, `fail` or `error: ...`.
    pub verdict: String,
}

/// Where a metric's values are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// `Row::metrics[i]`.
    Metric(usize),
    /// `Row::timing[i]`.
    Timing(usize),
}

impl Column {
    /// This column's value in `row`.
    pub fn of(self, row: &Row) -> f64 {
        match self {
            Column::Metric(i) => row.metrics[i],
            Column::Timing(i) => row.timing[i],
        }
    }
}

/// Mean, sample standard deviation, min and max of some values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The statistics of the values that are not NaN; none if there are none.
    pub fn of(values: impl Iterator<Item = f64>) -> Option<Stats> {
        let v: Vec<f64> = values.filter(|v| !v.is_nan()).collect();
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = if v.len() > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Some(Stats {
            mean,
            std,
            min: v.iter().cloned().fold(f64::INFINITY, f64::min),
            max: v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// The runs of one parameter point (every axis but `seed`).
#[derive(Debug, Clone)]
pub struct Group<'a> {
    /// The values of the kept axes ([`Manifest::kept_axes`]).
    pub key: Vec<String>,
    /// Its runs, by run id.
    pub rows: Vec<&'a Row>,
}

impl Manifest {
    /// Whether `other` has the same columns (the figures may differ).
    pub fn same_columns(&self, other: &Manifest) -> bool {
        (&self.axes, &self.metrics, &self.timing) == (&other.axes, &other.metrics, &other.timing)
    }

    /// The `runs.csv` header.
    pub fn header(&self) -> String {
        let mut h = vec!["run".to_string()];
        h.extend(self.axes.iter().cloned());
        h.extend(self.metrics.iter().cloned());
        h.push("verdict".into());
        h.join(",")
    }

    fn timing_header(&self) -> String {
        let mut h = vec!["run".to_string()];
        h.extend(self.axes.iter().cloned());
        h.extend(self.timing.iter().cloned());
        h.join(",")
    }

    /// Where the metric `name` is kept.
    pub fn column(&self, name: &str) -> Option<Column> {
        self.metrics
            .iter()
            .position(|m| m == name)
            .map(Column::Metric)
            .or_else(|| {
                self.timing
                    .iter()
                    .position(|m| m == name)
                    .map(Column::Timing)
            })
    }

    /// Indices of the axes a parameter point is made of: all but `seed`.
    pub fn kept_axes(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&i| self.axes[i] != "seed")
            .collect()
    }

    /// The runs grouped by parameter point, in the order of each point's first run.
    pub fn groups<'a>(&self, rows: &'a [Row]) -> Vec<Group<'a>> {
        let keep = self.kept_axes();
        let mut groups: BTreeMap<usize, Group<'a>> = BTreeMap::new();
        let mut first_of: BTreeMap<Vec<String>, usize> = BTreeMap::new();
        let mut sorted: Vec<&Row> = rows.iter().collect();
        sorted.sort_by_key(|r| r.run);
        for r in sorted {
            let key: Vec<String> = keep.iter().map(|&i| r.values[i].clone()).collect();
            let id = *first_of.entry(key.clone()).or_insert(r.run);
            groups
                .entry(id)
                .or_insert_with(|| Group {
                    key,
                    rows: Vec::new(),
                })
                .rows
                .push(r);
        }
        groups.into_values().collect()
    }

    /// Reads `dir/sweep.json`.
    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join("sweep.json");
        serde_json::from_str(&crate::error::read_text(&path)?)
            .map_err(|e| Error::invalid(&path, "sweep.json", e.to_string()))
    }

    /// Writes `dir/sweep.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self).map_err(|e| Error::Request(e.to_string()))?;
        crate::error::write_atomic(&dir.join("sweep.json"), json.as_bytes())
    }
}

fn push_numbers(s: &mut String, values: &[f64]) {
    for m in values {
        if m.is_nan() {
            s.push(',');
        } else {
            let _ = write!(s, ",{m}");
        }
    }
}

impl Row {
    /// The row as a `runs.csv` line.
    pub fn line(&self) -> String {
        let mut s = self.run.to_string();
        for v in &self.values {
            let _ = write!(s, ",{v}");
        }
        push_numbers(&mut s, &self.metrics);
        let _ = write!(s, ",{}", self.verdict.replace(',', ";"));
        s
    }

    /// The row as a `timing.csv` line.
    pub fn timing_line(&self) -> String {
        let mut s = self.run.to_string();
        for v in &self.values {
            let _ = write!(s, ",{v}");
        }
        push_numbers(&mut s, &self.timing);
        s
    }
}

/// The lines of a CSV file after its header, split into fields. A last line
/// without its newline, and lines with another number of fields, were cut
/// short by a crash and are left out.
fn records(path: &Path, header: &str, fields: usize) -> Result<Vec<(String, Vec<String>)>> {
    let text = crate::error::read_text(path)?;
    let finished = match text.rfind('\n') {
        Some(end) => &text[..end],
        None => text.as_str(),
    };
    let mut lines = finished.lines();
    if lines.next() != Some(header) {
        return Err(Error::invalid(
            path,
            "line 1",
            format!("expected the header {header}"),
        ));
    }
    Ok(lines
        .enumerate()
        .map(|(i, line)| {
            (
                format!("line {}", i + 2),
                line.split(',').map(str::to_string).collect::<Vec<_>>(),
            )
        })
        .filter(|(_, f)| f.len() == fields)
        .collect())
}

fn numbers(path: &Path, at: &str, fields: &[String]) -> Result<Vec<f64>> {
    fields
        .iter()
        .map(|v| {
            if v.is_empty() {
                Ok(f64::NAN)
            } else {
                v.parse::<f64>()
            }
        })
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|_| Error::invalid(path, at, "a metric is not a number"))
}

fn run_id(path: &Path, at: &str, field: &str) -> Result<usize> {
    field
        .parse()
        .map_err(|_| Error::invalid(path, at, "run id is not a number"))
}

/// Reads the runs of `dir` (`runs.csv`, and `timing.csv` when the manifest
/// has wall-clock metrics) written for `manifest`; missing files are no rows.
pub fn read_runs(dir: &Path, manifest: &Manifest) -> Result<Vec<Row>> {
    let path = dir.join("runs.csv");
    if !path.exists() {
        return Ok(Vec::new());
    }
    let (na, nm, nt) = (
        manifest.axes.len(),
        manifest.metrics.len(),
        manifest.timing.len(),
    );
    let timing_path = dir.join("timing.csv");
    let mut timing: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    if nt > 0 && timing_path.exists() {
        for (at, f) in records(&timing_path, &manifest.timing_header(), 1 + na + nt)? {
            let run = run_id(&timing_path, &at, &f[0])?;
            timing.insert(run, numbers(&timing_path, &at, &f[1 + na..])?);
        }
    }
    let mut rows = Vec::new();
    for (at, f) in records(&path, &manifest.header(), 2 + na + nm)? {
        let run = run_id(&path, &at, &f[0])?;
        rows.push(Row {
            run,
            values: f[1..1 + na].to_vec(),
            metrics: numbers(&path, &at, &f[1 + na..1 + na + nm])?,
            timing: timing.remove(&run).unwrap_or_else(|| vec![f64::NAN; nt]),
            verdict: f[1 + na + nm].clone(),
        });
    }
    Ok(rows)
}

/// Removes a file an earlier sweep with wall-clock metrics left in the folder.
fn remove_stale(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io(path, e)),
        _ => Ok(()),
    }
}

/// Writes `runs.csv` (and `timing.csv`) into `dir`, sorted by run id, whole.
pub fn write_runs(dir: &Path, manifest: &Manifest, rows: &[Row]) -> Result<()> {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    let mut s = manifest.header() + "\n";
    for r in &sorted {
        s.push_str(&r.line());
        s.push('\n');
    }
    crate::error::write_atomic(&dir.join("runs.csv"), s.as_bytes())?;
    if manifest.timing.is_empty() {
        return remove_stale(&dir.join("timing.csv"));
    }
    let mut s = manifest.timing_header() + "\n";
    for r in &sorted {
        s.push_str(&r.timing_line());
        s.push('\n');
    }
    crate::error::write_atomic(&dir.join("timing.csv"), s.as_bytes())
}

/// Writes `summary.csv` (and `timing_summary.csv`) into `dir`: runs grouped
/// by every axis but `seed`.
pub fn write_summary(dir: &Path, manifest: &Manifest, rows: &[Row]) -> Result<()> {
    let groups = manifest.groups(rows);
    let table = |names: &[String], column: fn(usize) -> Column| -> String {
        let mut header: Vec<String> = manifest
            .kept_axes()
            .iter()
            .map(|&i| manifest.axes[i].clone())
            .collect();
        header.push("runs".into());
        for m in names {
            for stat in ["mean", "std", "min", "max"] {
                header.push(format!("{m}.{stat}"));
            }
        }
        let mut s = header.join(",") + "\n";
        for g in &groups {
            let mut line = g.key.clone();
            line.push(g.rows.len().to_string());
            for k in 0..names.len() {
                match Stats::of(g.rows.iter().map(|r| column(k).of(r))) {
                    Some(st) => {
                        line.extend([st.mean, st.std, st.min, st.max].map(|x| x.to_string()))
                    }
                    None => line.extend(["", "", "", ""].map(String::from)),
                }
            }
            s.push_str(&line.join(","));
            s.push('\n');
        }
        s
    };
    let summary = table(&manifest.metrics, Column::Metric);
    crate::error::write_atomic(&dir.join("summary.csv"), summary.as_bytes())?;
    if manifest.timing.is_empty() {
        return remove_stale(&dir.join("timing_summary.csv"));
    }
    let timing = table(&manifest.timing, Column::Timing);
    crate::error::write_atomic(&dir.join("timing_summary.csv"), timing.as_bytes())
}
