//! The planner comparison of `navtwin plan`: each requested algorithm on the
//! same grid and endpoints, its time the median of repeated searches.

use serde::Serialize;
use std::time::Duration;

use crate::base::error::{Error, Result};
use crate::services::plan::algorithm::Algorithm;
use crate::services::plan::graph::Connectivity;
use crate::services::plan::metrics::Plan;
use crate::services::plan::planner::Planner;
use crate::world::grid::Cell;

/// One algorithm's row of the comparison.
#[derive(Debug, Clone, Serialize)]
pub struct PlanSummary {
    /// Algorithm name.
    pub algorithm: &'static str,
    /// 4 or 8.
    pub connectivity: u8,
    /// Path length, m.
    pub length_m: f64,
    /// Path cells, start and goal included.
    pub cells: usize,
    /// Path corners, both ends included.
    pub corners: usize,
    /// Expanded nodes.
    pub expanded: usize,
    /// Median planning time, µs.
    pub time_us: f64,
    /// Peak memory of the search structures, KiB.
    pub memory_kib: f64,
    /// The corners, map frame, m: what the follower drives between.
    pub corner_points: Vec<(f64, f64)>,
}

/// A plan with its comparison row and the cells it expanded.
pub struct Compared {
    /// The plan of the last repeat.
    pub plan: Plan,
    /// Its row.
    pub summary: PlanSummary,
    /// The cells the search expanded (for figures).
    pub expanded_cells: Vec<Cell>,
}

/// Plans from `start` to `goal` (map frame, m) with each algorithm,
/// `repeats` times each, reporting the median time.
pub fn compare(
    planner: &mut Planner,
    connectivity: Connectivity,
    algorithms: &[Algorithm],
    start: (f64, f64),
    goal: (f64, f64),
    repeats: usize,
) -> Result<Vec<Compared>> {
    let mut out = Vec::with_capacity(algorithms.len());
    for &algorithm in algorithms {
        let mut times = Vec::with_capacity(repeats.max(1));
        let mut last = None;
        for _ in 0..repeats.max(1) {
            let plan = planner
                .plan_points(algorithm, start, goal)
                .map_err(Error::from)?;
            times.push(plan.time);
            last = Some(plan);
        }
        let plan = last.ok_or_else(|| Error::Request("no plan was made".into()))?;
        times.sort();
        let median: Duration = times[times.len() / 2];
        let summary = PlanSummary {
            algorithm: algorithm.name(),
            connectivity: match connectivity {
                Connectivity::Four => 4,
                Connectivity::Eight => 8,
            },
            length_m: plan.length_m,
            cells: plan.cells.len(),
            corners: plan.corners().len(),
            expanded: plan.expanded,
            time_us: median.as_secs_f64() * 1e6,
            memory_kib: plan.memory.total_bytes() as f64 / 1024.0,
            corner_points: plan.corner_points(),
        };
        out.push(Compared {
            expanded_cells: planner.expanded_cells(),
            plan,
            summary,
        });
    }
    Ok(out)
}

/// The comparison as a text table.
pub fn table(rows: &[PlanSummary]) -> String {
    let mut s = format!(
        "{:<16} {:>10} {:>7} {:>8} {:>9} {:>10} {:>11}\n",
        "algorithm", "length m", "cells", "corners", "expanded", "time µs", "memory KiB"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<16} {:>10.3} {:>7} {:>8} {:>9} {:>10.1} {:>11.1}\n",
            r.algorithm, r.length_m, r.cells, r.corners, r.expanded, r.time_us, r.memory_kib
        ));
    }
    s
}
