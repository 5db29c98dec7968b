//! The planner study (the thesis's Figures 43–47): plans between random free
//! start/goal pairs with every algorithm and relates expanded nodes, time and
//! memory to the straight-line distance.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::run::figures::chart::{Series, xy_chart};
use crate::run::plan::compare::{PlanSummary, compare};
use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::graph::Connectivity;
use crate::services::plan::planner::Planner;
use crate::world::grid::{Cell, OccupancyGrid};

/// One pair's result for one algorithm.
#[derive(Debug, Clone)]
pub struct StudyRow {
    /// Pair number.
    pub pair: usize,
    /// Start, m.
    pub start: (f64, f64),
    /// Goal, m.
    pub goal: (f64, f64),
    /// Straight-line distance, m.
    pub distance_m: f64,
    /// The planner's figures.
    pub summary: PlanSummary,
}

/// Per-algorithm means over the study.
#[derive(Debug, Clone)]
pub struct StudyAverage {
    /// Algorithm name.
    pub algorithm: &'static str,
    /// Mean path length, m.
    pub length_m: f64,
    /// Mean expanded nodes.
    pub expanded: f64,
    /// Mean median time, µs.
    pub time_us: f64,
    /// Mean memory, KiB.
    pub memory_kib: f64,
}

/// Plans `pairs` random connected pairs of traversable cells (seeded) with
/// each algorithm. Pairs without a path are drawn again (up to a limit).
pub fn run(
    grid: &OccupancyGrid,
    connectivity: Connectivity,
    algorithms: &[Algorithm],
    pairs: usize,
    seed: u64,
    repeats: usize,
) -> Result<Vec<StudyRow>> {
    let free: Vec<Cell> = (0..grid.len())
        .filter_map(|i| grid.cell_at(i))
        .filter(|&c| grid.is_traversable(c))
        .collect();
    if free.len() < 2 {
        return Err(Error::Request(
            "the grid has fewer than two free cells".into(),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut planner = Planner::new(grid, connectivity);
    let mut rows = Vec::with_capacity(pairs * algorithms.len());
    let mut attempts = 0;
    let mut pair = 0;
    while pair < pairs {
        attempts += 1;
        if attempts > pairs * 20 + 100 {
            return Err(Error::Request(format!(
                "found only {pair} connected pairs in {attempts} draws"
            )));
        }
        let pick = |rng: &mut ChaCha8Rng| free[rand::RngExt::random_range(rng, 0..free.len())];
        let (a, b) = (pick(&mut rng), pick(&mut rng));
        if a == b {
            continue;
        }
        let (start, goal) = (grid.cell_center(a), grid.cell_center(b));
        let Ok(results) = compare(&mut planner, connectivity, algorithms, start, goal, repeats)
        else {
            continue;
        };
        let distance_m = (goal.0 - start.0).hypot(goal.1 - start.1);
        rows.extend(results.into_iter().map(|c| StudyRow {
            pair,
            start,
            goal,
            distance_m,
            summary: c.summary,
        }));
        pair += 1;
    }
    Ok(rows)
}

/// The per-algorithm means, in the order the algorithms first appear.
pub fn averages(rows: &[StudyRow]) -> Vec<StudyAverage> {
    let mut names: Vec<&'static str> = Vec::new();
    for r in rows {
        if !names.contains(&r.summary.algorithm) {
            names.push(r.summary.algorithm);
        }
    }
    names
        .into_iter()
        .map(|name| {
            let mine: Vec<&PlanSummary> = rows
                .iter()
                .map(|r| &r.summary)
                .filter(|s| s.algorithm == name)
                .collect();
            let mean = |f: &dyn Fn(&PlanSummary) -> f64| {
                mine.iter().map(|s| f(s)).sum::<f64>() / mine.len() as f64
            };
            StudyAverage {
                algorithm: name,
                length_m: mean(&|s| s.length_m),
                expanded: mean(&|s| s.expanded as f64),
                time_us: mean(&|s| s.time_us),
                memory_kib: mean(&|s| s.memory_kib),
            }
        })
        .collect()
}

/// Writes `study.csv`, `averages.csv` and the three figures into `dir`.
pub fn write(dir: &Path, rows: &[StudyRow]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut csv = String::from(
        "pair,algorithm,start_x,start_y,goal_x,goal_y,distance_m,length_m,cells,corners,expanded,time_us,memory_kib\n",
    );
    for r in rows {
        let s = &r.summary;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.pair,
            s.algorithm,
            r.start.0,
            r.start.1,
            r.goal.0,
            r.goal.1,
            r.distance_m,
            s.length_m,
            s.cells,
            s.corners,
            s.expanded,
            s.time_us,
            s.memory_kib
        );
    }
    crate::base::error::write_numbers(&dir.join("study.csv"), &csv)?;
    let mut avg = String::from("algorithm,length_m,expanded,time_us,memory_kib\n");
    for a in averages(rows) {
        let _ = writeln!(
            avg,
            "{},{},{},{},{}",
            a.algorithm, a.length_m, a.expanded, a.time_us, a.memory_kib
        );
    }
    crate::base::error::write_numbers(&dir.join("averages.csv"), &avg)?;
    let figure =
        |file: &str, what: &str, unit: &str, value: &dyn Fn(&PlanSummary) -> f64| -> Result<()> {
            let series: Vec<Series> = averages(rows)
                .iter()
                .map(|a| Series {
                    name: a.algorithm.to_string(),
                    points: rows
                        .iter()
                        .filter(|r| r.summary.algorithm == a.algorithm)
                        .map(|r| (r.distance_m, value(&r.summary)))
                        .collect(),
                    line: false,
                })
                .collect();
            xy_chart(
                &dir.join(file),
                &format!("{what} against straight-line distance"),
                "distance (m)",
                unit,
                &series,
            )
        };
    figure("expanded.png", "Expanded nodes", "expanded nodes", &|s| {
        s.expanded as f64
    })?;
    figure("time.png", "Planning time", "time (µs)", &|s| s.time_us)?;
    figure("memory.png", "Search memory", "memory (KiB)", &|s| {
        s.memory_kib
    })
}

/// The averages as a text table.
pub fn averages_table(rows: &[StudyRow]) -> String {
    let mut s = format!(
        "{:<16} {:>10} {:>10} {:>10} {:>11}\n",
        "algorithm", "length m", "expanded", "time µs", "memory KiB"
    );
    for a in averages(rows) {
        let _ = writeln!(
            s,
            "{:<16} {:>10.3} {:>10.1} {:>10.1} {:>11.1}",
            a.algorithm, a.length_m, a.expanded, a.time_us, a.memory_kib
        );
    }
    s
}
