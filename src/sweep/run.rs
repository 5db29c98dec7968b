//! Runs a sweep: the shard's points not yet in `runs.csv`, on N worker
//! threads, each run independent and seeded by its own scenario. Each
//! finished run is appended to `runs.csv` at once, so an interrupted sweep
//! loses no finished run; at the end the file is rewritten sorted, so the
//! result does not depend on the number of workers.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::fs::OpenOptions;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;

use super::csv::{Manifest, Row, read_runs, write_runs, write_summary};
use super::shard::Shard;
use super::{RunPoint, Sweep};
use crate::error::{Error, Result};
use crate::viz::sweep_figure;

/// How a sweep ran.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepOutcome {
    /// Runs carried out now.
    pub ran: usize,
    /// Runs skipped because `runs.csv` had them.
    pub skipped: usize,
    /// Runs that failed their expectations or could not run.
    pub failed: usize,
    /// The figures written (file names in the output folder).
    pub figures: Vec<String>,
}

/// The value at a dotted path of a JSON report (array items by number:
/// `mission.goals.0.final_error_m`), as a number.
fn metric(report: &serde_json::Value, path: &str) -> f64 {
    path.split('.')
        .try_fold(report, |v, k| match v {
            serde_json::Value::Array(items) => k.parse::<usize>().ok().and_then(|i| items.get(i)),
            _ => v.get(k),
        })
        .and_then(|v| v.as_f64())
        .unwrap_or(f64::NAN)
}

/// An axis value as `runs.csv` writes it.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Runs `sweep`'s `shard` into `out` with `jobs` workers; `resume` keeps the
/// runs already in `out/runs.csv`.
pub fn run(
    sweep: &Sweep,
    out: &Path,
    jobs: usize,
    shard: Shard,
    resume: bool,
) -> Result<SweepOutcome> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let manifest = sweep.manifest();
    let runs_path = out.join("runs.csv");
    let timing_path = out.join("timing.csv");
    let done = if resume {
        if out.join("sweep.json").exists() && !Manifest::read(out)?.same_columns(&manifest) {
            return Err(Error::invalid(
                &out.join("sweep.json"),
                "axes/metrics",
                "another sweep wrote this folder",
            ));
        }
        read_runs(out, &manifest)?
    } else {
        Vec::new()
    };
    manifest.write(out)?;
    write_runs(out, &manifest, &done)?;
    let todo: Vec<RunPoint> = sweep
        .points()
        .into_iter()
        .filter(|p| shard.owns(p.index) && !done.iter().any(|r| r.run == p.index))
        .collect();
    // Check every scenario before the first run: a bad axis value fails now.
    let scenarios = todo
        .iter()
        .map(|p| sweep.scenario_for(p))
        .collect::<Result<Vec<_>>>()?;
    let append = |path: &Path| {
        OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))
    };
    let timing_file = if manifest.timing.is_empty() {
        None
    } else {
        Some(append(&timing_path)?)
    };
    let files = Mutex::new((append(&runs_path)?, timing_file));
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {msg} failed, ETA {eta}")
            .map_err(|e| Error::Request(e.to_string()))?,
    );
    bar.set_message("0");
    let failed = Mutex::new(0usize);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| Error::Request(format!("--jobs {jobs}: {e}")))?;
    let rows: Vec<Result<Row>> = pool.install(|| {
        todo.par_iter()
            .zip(scenarios.par_iter())
            .map(|(point, scenario)| {
                let outcome = crate::scenario::runner::run(scenario, None);
                let (json, verdict) = match &outcome {
                    Ok(report) => (
                        serde_json::to_value(report).unwrap_or(serde_json::Value::Null),
                        report.verdict.clone(),
                    ),
                    Err(e) => (serde_json::Value::Null, format!("error: {e}")),
                };
                let collect = |names: &[String]| -> Vec<f64> {
                    names.iter().map(|m| metric(&json, m)).collect()
                };
                let row = Row {
                    run: point.index,
                    values: point.values.iter().map(value_text).collect(),
                    metrics: collect(&manifest.metrics),
                    timing: collect(&manifest.timing),
                    verdict,
                };
                if row.verdict != "pass"
                    && let Ok(mut f) = failed.lock()
                {
                    *f += 1;
                    bar.set_message(f.to_string());
                }
                let mut f = files
                    .lock()
                    .map_err(|_| Error::Request("runs.csv writer poisoned".into()))?;
                writeln!(f.0, "{}", row.line()).map_err(|e| Error::io(&runs_path, e))?;
                if let Some(t) = f.1.as_mut() {
                    writeln!(t, "{}", row.timing_line()).map_err(|e| Error::io(&timing_path, e))?;
                }
                bar.inc(1);
                Ok(row)
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut all = done;
    let skipped = all.len();
    for row in rows {
        all.push(row?);
    }
    let figures = write_outputs(out, &manifest, &all)?;
    let failed = failed.into_inner().unwrap_or(0);
    Ok(SweepOutcome {
        ran: all.len() - skipped,
        skipped,
        failed,
        figures,
    })
}

/// Writes the runs, the summaries and the figures of `rows` into `out`;
/// returns the figures' file names.
fn write_outputs(out: &Path, manifest: &Manifest, rows: &[Row]) -> Result<Vec<String>> {
    write_runs(out, manifest, rows)?;
    write_summary(out, manifest, rows)?;
    sweep_figure::write_all(out, manifest, rows)
}

/// Joins the outputs of shards into `out`: the union of their runs (a run
/// in two shards must agree), the summary over all, and the figures.
/// Returns the number of runs and the figures' file names.
pub fn merge(dirs: &[&Path], out: &Path) -> Result<(usize, Vec<String>)> {
    let first = dirs
        .first()
        .ok_or_else(|| Error::Request("sweep merge needs at least one folder".into()))?;
    let manifest = Manifest::read(first)?;
    let mut all: Vec<Row> = Vec::new();
    for dir in dirs {
        if !Manifest::read(dir)?.same_columns(&manifest) {
            return Err(Error::invalid(
                &dir.join("sweep.json"),
                "axes/metrics",
                "a different sweep than the first folder",
            ));
        }
        for row in read_runs(dir, &manifest)? {
            match all.iter().find(|r| r.run == row.run) {
                Some(r) if r.line() != row.line() => {
                    return Err(Error::invalid(
                        &dir.join("runs.csv"),
                        format!("run {}", row.run),
                        "differs from another shard",
                    ));
                }
                Some(_) => {}
                None => all.push(row),
            }
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    manifest.write(out)?;
    let figures = write_outputs(out, &manifest, &all)?;
    Ok((all.len(), figures))
}
