//! The sweep's files: `sweep.json` (which columns are axes and which are
//! metrics), `runs.csv` (one row a run, sorted by run id once the sweep
//! ends) and `summary.csv` (mean, std, min, max of each metric over the
//! seeds of each parameter point).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};

/// The columns of a sweep's files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Axis paths, in order.
    pub axes: Vec<String>,
    /// Metric paths, in order.
    pub metrics: Vec<String>,
}

/// One row of `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run id.
    pub run: usize,
    /// Axis values as written.
    pub values: Vec<String>,
    /// Metric values (NaN where the report had none).
    pub metrics: Vec<f64>,
    /// `pass`, `fail` or `error: ...`.
    pub verdict: String,
}

impl Manifest {
    /// The `runs.csv` header.
    pub fn header(&self) -> String {
        let mut h = vec!["run".to_string()];
        h.extend(self.axes.iter().cloned());
        h.extend(self.metrics.iter().cloned());
        h.push("verdict".into());
        h.join(",")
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

impl Row {
    /// The row as a CSV line.
    pub fn line(&self) -> String {
        let mut s = self.run.to_string();
        for v in &self.values {
            let _ = write!(s, ",{v}");
        }
        for m in &self.metrics {
            if m.is_nan() {
                s.push(',');
            } else {
                let _ = write!(s, ",{m}");
            }
        }
        let _ = write!(s, ",{}", self.verdict.replace(',', ";"));
        s
    }
}

/// Reads `runs.csv` written for `manifest`; a missing file is no rows.
pub fn read_runs(path: &Path, manifest: &Manifest) -> Result<Vec<Row>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = crate::error::read_text(path)?;
    let mut lines = text.lines();
    if lines.next() != Some(manifest.header().as_str()) {
        return Err(Error::invalid(
            path,
            "line 1",
            format!("expected the header {}", manifest.header()),
        ));
    }
    let (na, nm) = (manifest.axes.len(), manifest.metrics.len());
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let at = format!("line {}", i + 2);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 2 + na + nm {
            // A line cut short by a crash is not a finished run.
            continue;
        }
        let run = f[0]
            .parse()
            .map_err(|_| Error::invalid(path, &at, "run id is not a number"))?;
        let metrics = f[1 + na..1 + na + nm]
            .iter()
            .map(|v| {
                if v.is_empty() {
                    Ok(f64::NAN)
                } else {
                    v.parse::<f64>()
                }
            })
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|_| Error::invalid(path, &at, "a metric is not a number"))?;
        rows.push(Row {
            run,
            values: f[1..1 + na].iter().map(|s| s.to_string()).collect(),
            metrics,
            verdict: f[1 + na + nm].to_string(),
        });
    }
    Ok(rows)
}

/// Writes `runs.csv` sorted by run id, whole.
pub fn write_runs(path: &Path, manifest: &Manifest, rows: &[Row]) -> Result<()> {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    let mut s = manifest.header() + "\n";
    for r in sorted {
        s.push_str(&r.line());
        s.push('\n');
    }
    crate::error::write_atomic(path, s.as_bytes())
}

/// Writes `summary.csv`: runs grouped by every axis but `seed`.
pub fn write_summary(path: &Path, manifest: &Manifest, rows: &[Row]) -> Result<()> {
    let keep: Vec<usize> = (0..manifest.axes.len())
        .filter(|&i| manifest.axes[i] != "seed")
        .collect();
    let mut groups: BTreeMap<usize, (Vec<String>, Vec<&Row>)> = BTreeMap::new();
    let mut first_of: BTreeMap<Vec<String>, usize> = BTreeMap::new();
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    for r in sorted {
        let key: Vec<String> = keep.iter().map(|&i| r.values[i].clone()).collect();
        let id = *first_of.entry(key.clone()).or_insert(r.run);
        groups
            .entry(id)
            .or_insert_with(|| (key, Vec::new()))
            .1
            .push(r);
    }
    let mut header: Vec<String> = keep.iter().map(|&i| manifest.axes[i].clone()).collect();
    header.push("runs".into());
    for m in &manifest.metrics {
        for stat in ["mean", "std", "min", "max"] {
            header.push(format!("{m}.{stat}"));
        }
    }
    let mut s = header.join(",") + "\n";
    for (_, (key, members)) in groups {
        let mut line = key.clone();
        line.push(members.len().to_string());
        for k in 0..manifest.metrics.len() {
            let v: Vec<f64> = members
                .iter()
                .map(|r| r.metrics[k])
                .filter(|v| !v.is_nan())
                .collect();
            if v.is_empty() {
                line.extend(["", "", "", ""].map(String::from));
                continue;
            }
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let std = if v.len() > 1 {
                (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
            } else {
                0.0
            };
            let min = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let max = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            line.extend([mean, std, min, max].map(|x| x.to_string()));
        }
        s.push_str(&line.join(","));
        s.push('\n');
    }
    crate::error::write_atomic(path, s.as_bytes())
}
