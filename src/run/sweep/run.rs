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

use crate::base::error::{Error, Result};
use crate::run::scenario::Scenario;
use crate::run::sweep::csv::{Manifest, Row, RunEnd, read_runs, write_runs, write_summary};
use crate::run::sweep::figure;
use crate::run::sweep::shard::Shard;
use crate::run::sweep::{RunPoint, Sweep, value_text};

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

/// How a sweep treats an output folder that already holds files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Existing {
    /// Refuse a folder that is not empty.
    Refuse,
    /// Keep the runs in `runs.csv` whose axis values match the sweep's and
    /// run the rest; refuse a changed sweep.
    Resume,
    /// Remove the earlier sweep's files and start over.
    Replace,
}

/// The files a sweep writes into its folder, besides the figures.
const OUTPUTS: [&str; 5] = [
    "sweep.json",
    "runs.csv",
    "timing.csv",
    "summary.csv",
    "timing_summary.csv",
];

/// Runs `sweep`'s `shard` into `out` with `jobs` workers; `existing` says
/// what to do with the files already there. Every point is checked (its
/// scenario, and against its world and robot) before the first run, and so
/// are the metric paths; a run that fails or panics is recorded as failed
/// and the sweep goes on. SIGINT/SIGTERM (see [`crate::base::interrupt`]) stop it
/// between runs, the finished runs kept.
pub fn run(
    sweep: &Sweep,
    out: &Path,
    jobs: usize,
    shard: Shard,
    existing: Existing,
) -> Result<SweepOutcome> {
    let manifest = sweep.manifest();
    let points: Vec<RunPoint> = sweep
        .points()
        .into_iter()
        .filter(|p| shard.owns(p.index))
        .collect();
    crate::base::bounds::check_flag(
        "--jobs",
        jobs as f64,
        &[("runs", points.len().max(1) as f64)],
    )?;
    let done = kept_runs(sweep, out, &manifest, existing)?;
    let todo: Vec<RunPoint> = points
        .into_iter()
        .filter(|p| !done.iter().any(|r| r.run == p.index))
        .collect();
    // Check every scenario before the first run: a bad axis value fails now.
    let scenarios = todo
        .iter()
        .map(|p| sweep.scenario_for(p))
        .collect::<Result<Vec<_>>>()?;
    preflight(sweep, &todo, &scenarios)?;
    // Only now, with everything checked, touch the folder.
    if existing == Existing::Replace {
        remove_outputs(out)?;
    }
    let files = RunFiles::open(out, &manifest, &done)?;
    let bar = progress_bar(todo.len())?;
    let failed = Mutex::new(0usize);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| Error::Request(format!("--jobs {jobs}: {e}")))?;
    let rows: Vec<Option<Result<Row>>> = pool.install(|| {
        todo.par_iter()
            .zip(scenarios.par_iter())
            .map(|(point, scenario)| {
                let row = run_point(point, scenario, &manifest)?;
                if !row.verdict.passed()
                    && let Ok(mut f) = failed.lock()
                {
                    *f += 1;
                    bar.set_message(f.to_string());
                }
                let written = files.append(&row);
                bar.inc(1);
                Some(written.map(|()| row))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut all = done;
    let skipped = all.len();
    for row in rows.into_iter().flatten() {
        all.push(row?);
    }
    if let Some(signal) = crate::base::interrupt::requested() {
        write_runs(out, &manifest, &all)?;
        return Err(Error::Interrupted(signal));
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

/// Checks every point's scenario against its world and robot (each loaded
/// once), and the metric paths against the first.
fn preflight(sweep: &Sweep, todo: &[RunPoint], scenarios: &[Scenario]) -> Result<()> {
    let mut worlds = std::collections::HashMap::new();
    let mut robots = std::collections::HashMap::new();
    for (point, scenario) in todo.iter().zip(scenarios) {
        if !worlds.contains_key(&scenario.world) {
            let world = crate::sim::true_world::TrueWorld::load(&scenario.world)?;
            worlds.insert(scenario.world.clone(), world);
        }
        if !robots.contains_key(&scenario.robot) {
            let robot = crate::robot::RobotModel::load(&scenario.robot)?;
            robots.insert(scenario.robot.clone(), robot);
        }
        let (world, robot) = (&worlds[&scenario.world], &robots[&scenario.robot]);
        crate::run::preflight::check(scenario, world, robot).map_err(|e| {
            Error::Request(format!(
                "sweep run {} ({}): {e}",
                point.index,
                crate::run::sweep::describe(&sweep.axes, point)
            ))
        })?;
    }
    if let Some(first) = scenarios.first() {
        crate::run::sweep::metrics::check(sweep, first)?;
    }
    Ok(())
}

/// The sweep's row files, open for appending: `runs.csv`, and
/// `timing.csv` when the manifest has wall-clock metrics.
struct RunFiles {
    files: Mutex<(std::fs::File, Option<std::fs::File>)>,
    runs_path: std::path::PathBuf,
    timing_path: std::path::PathBuf,
}

impl RunFiles {
    /// Creates `out`, writes the manifest and the rows kept (`done`), and
    /// opens the row files to append to.
    fn open(out: &Path, manifest: &Manifest, done: &[Row]) -> Result<RunFiles> {
        std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
        let runs_path = out.join("runs.csv");
        let timing_path = out.join("timing.csv");
        manifest.write(out)?;
        write_runs(out, manifest, done)?;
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
        Ok(RunFiles {
            files: Mutex::new((append(&runs_path)?, timing_file)),
            runs_path,
            timing_path,
        })
    }

    /// Appends `row`'s lines.
    fn append(&self, row: &Row) -> Result<()> {
        self.files
            .lock()
            .map_err(|_| Error::Request("runs.csv writer poisoned".into()))
            .and_then(|mut f| {
                f.0.write_all(row.line().as_bytes())
                    .map_err(|e| Error::io(&self.runs_path, e))?;
                if let Some(t) = f.1.as_mut() {
                    t.write_all(row.timing_line().as_bytes())
                        .map_err(|e| Error::io(&self.timing_path, e))?;
                }
                Ok(())
            })
    }
}

/// The progress bar of `runs` runs, with the failures as its message.
fn progress_bar(runs: usize) -> Result<ProgressBar> {
    let bar = ProgressBar::new(runs as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {msg} failed, ETA {eta}")
            .map_err(|e| Error::Request(e.to_string()))?,
    );
    bar.set_message("0");
    Ok(bar)
}

/// Runs one point and makes its row; none when a signal stopped the sweep
/// before or during it.
fn run_point(point: &RunPoint, scenario: &Scenario, manifest: &Manifest) -> Option<Row> {
    if crate::base::interrupt::requested().is_some() {
        return None;
    }
    let (json, verdict) = match one_run(scenario) {
        Ok(report) => (
            serde_json::to_value(&report).unwrap_or(serde_json::Value::Null),
            RunEnd::Verdict(report.verdict),
        ),
        Err(Error::Interrupted(_)) => return None,
        Err(e) => (serde_json::Value::Null, RunEnd::Error(e.to_string())),
    };
    let collect = |names: &[String]| -> Vec<f64> {
        names
            .iter()
            .map(|m| crate::run::sweep::metrics::value(&json, m))
            .collect()
    };
    Some(Row {
        run: point.index,
        values: point.values.iter().map(value_text).collect(),
        metrics: collect(&manifest.metrics),
        timing: collect(&manifest.timing),
        verdict,
    })
}

/// One run of a sweep; a panic inside it is that run's error, not the
/// sweep's end.
fn one_run(scenario: &Scenario) -> Result<crate::run::report::Report> {
    std::panic::catch_unwind(|| crate::run::runner::run(scenario, None)).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(Error::Request(format!("the run panicked: {what}")))
    })
}

/// Removes the files an earlier sweep wrote into `out`.
fn remove_outputs(out: &Path) -> Result<()> {
    let figures = Manifest::read(out)
        .map(|m| crate::run::sweep::figure::file_names(&m))
        .unwrap_or_default();
    for name in OUTPUTS.iter().map(|s| s.to_string()).chain(figures) {
        let path = out.join(name);
        match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io(&path, e)),
            _ => {}
        }
    }
    Ok(())
}

/// The runs of `out` that `existing` keeps, read and checked without
/// writing anything.
fn kept_runs(
    sweep: &Sweep,
    out: &Path,
    manifest: &Manifest,
    existing: Existing,
) -> Result<Vec<Row>> {
    let occupied = std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_some());
    match existing {
        Existing::Refuse if occupied => Err(Error::Request(format!(
            "{}: the folder is not empty; --resume finishes the sweep there, --force replaces its files",
            out.display()
        ))),
        Existing::Refuse | Existing::Replace => Ok(Vec::new()),
        Existing::Resume => {
            if out.join("sweep.json").exists() && !Manifest::read(out)?.same_columns(manifest) {
                return Err(Error::invalid(
                    &out.join("sweep.json"),
                    "axes/metrics",
                    "another sweep wrote this folder; --force replaces its files",
                ));
            }
            let points = sweep.points();
            let kept = read_runs(out, manifest)?;
            for (line, row) in &kept {
                let expected = points
                    .get(row.run)
                    .map(|p| p.values.iter().map(value_text).collect::<Vec<_>>());
                if expected.as_ref() != Some(&row.values) {
                    let now = expected.map_or_else(|| "no such run".to_string(), |v| v.join(", "));
                    return Err(Error::invalid(
                        &out.join("runs.csv"),
                        format!("line {line}"),
                        format!(
                            "run {} was made with {} but the sweep now gives {now}: the sweep changed; --force starts over",
                            row.run,
                            row.values.join(", ")
                        ),
                    ));
                }
            }
            Ok(kept.into_iter().map(|(_, row)| row).collect())
        }
    }
}

/// Writes the runs, the summaries and the figures of `rows` into `out`;
/// returns the figures' file names.
fn write_outputs(out: &Path, manifest: &Manifest, rows: &[Row]) -> Result<Vec<String>> {
    write_runs(out, manifest, rows)?;
    write_summary(out, manifest, rows)?;
    figure::write_all(out, manifest, rows)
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
        for (_, row) in read_runs(dir, &manifest)? {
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
