//! The cooperative survey study: a fleet scenario's survey run with its
//! first 1, 2, … robots over several seeds. Each run's floor is shared out
//! among the robots it has, and the study sets its map's MSE against the
//! true field, the floor its readings covered and the time its survey took
//! beside the smallest fleet's (`navtwin survey study`).

use std::fmt::Write as _;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::run::batch::run_all;
use crate::run::figures::chart::{Series, xy_chart_with_errors};
use crate::run::report::Report;
use crate::run::scenario::Scenario;
use crate::services::survey::spec::SurveyMode;

/// One run's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRow {
    /// Robots in the run.
    pub robots: usize,
    /// Its seed.
    pub seed: u64,
    /// The map's MSE against the true field per axis, µT².
    pub mse_ut2: [f64; 3],
    /// The share of the free floor a reading came near, 0–1.
    pub coverage: f64,
    /// When the last robot's survey ended, s (none: one was still going).
    pub survey_s: Option<f64>,
    /// Contacts between robots.
    pub robot_contacts: u32,
    /// The smallest distance between two robots' footprints, m.
    pub min_separation_m: Option<f64>,
}

impl StudyRow {
    /// The MSE over the three axes, µT².
    pub fn mse_mean(&self) -> f64 {
        self.mse_ut2.iter().sum::<f64>() / 3.0
    }
}

/// One fleet size's means over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyMean {
    /// Robots.
    pub robots: usize,
    /// Mean and sample standard deviation of the three-axis MSE, µT².
    pub mse: (f64, f64),
    /// The mean MSE over the smallest fleet's.
    pub mse_ratio: f64,
    /// Mean survey time, s (over the runs whose survey ended).
    pub survey_s: f64,
    /// The mean survey time over the smallest fleet's.
    pub time_ratio: f64,
    /// Mean coverage, 0–1.
    pub coverage: f64,
    /// Contacts between robots, summed over the seeds.
    pub robot_contacts: u32,
    /// Runs whose survey did not end within the run.
    pub unfinished: usize,
}

impl StudyMean {
    /// Its figures in the order of `means.csv`'s columns.
    fn values(&self) -> [f64; 9] {
        [
            self.robots as f64,
            self.mse.0,
            self.mse.1,
            self.mse_ratio,
            self.survey_s,
            self.time_ratio,
            self.coverage,
            f64::from(self.robot_contacts),
            self.unfinished as f64,
        ]
    }
}

/// Runs `scenario` (a fleet with a lawnmower `[survey]` and `[mapping]`)
/// with its first `counts` robots, at each of `seeds`, `jobs` at once.
/// Each run lasts the scenario's duration times its largest count over the
/// run's (the scenario's duration is for its whole fleet), and leaves out
/// the scenario's goals and timeline: the survey alone.
pub fn run(
    scenario: &Scenario,
    counts: &[usize],
    seeds: &[u64],
    jobs: usize,
) -> Result<Vec<StudyRow>> {
    check(scenario, counts, seeds)?;
    let most = counts.iter().copied().max().unwrap_or(1);
    let runs: Vec<(usize, u64)> = counts
        .iter()
        .flat_map(|&k| seeds.iter().map(move |&s| (k, s)))
        .collect();
    let results = run_all(&runs, jobs.max(1), |&(k, seed)| {
        let mut s = scenario.clone();
        s.robots.truncate(k);
        // The survey alone: what the robots do after it is no part of it.
        s.timeline.clear();
        for r in &mut s.robots {
            r.goals.clear();
        }
        s.seed = seed;
        s.duration = scenario.duration * most as f64 / k as f64;
        let report = crate::run::fleet::run(&s, &mut [])?;
        row(&report, k, seed).ok_or_else(|| {
            Error::invalid(
                &scenario.path,
                "mapping",
                "the run made no scored map (a true field is needed)",
            )
        })
    })?;
    results.into_iter().collect()
}

/// Fails, naming the field, unless `scenario` is a fleet with a lawnmower
/// survey and an online map, and `counts` (each from 1 to its robots) and
/// `seeds` are given.
fn check(scenario: &Scenario, counts: &[usize], seeds: &[u64]) -> Result<()> {
    let bad = |field: &str, why: String| Err(Error::invalid(&scenario.path, field, why));
    let n = scenario.robots.len();
    if n == 0 {
        return bad("robots", "the study needs a fleet: add [[robots]]".into());
    }
    if !scenario
        .mission
        .survey
        .as_ref()
        .is_some_and(|s| s.mode == SurveyMode::Lawnmower)
    {
        return bad("survey", "the study needs a lawnmower [survey]".into());
    }
    if scenario.mission.mapping.is_none() {
        return bad(
            "mapping",
            "the study scores the online map: add [mapping]".into(),
        );
    }
    if let Some(k) = counts.iter().find(|&&k| k == 0 || k > n) {
        return Err(Error::Request(format!(
            "--robots {k}: from 1 to the scenario's {n} robots"
        )));
    }
    if counts.is_empty() || seeds.is_empty() {
        return Err(Error::Request(
            "--robots and --seeds need a value each".into(),
        ));
    }
    Ok(())
}

/// The figures of one run's report; none without a scored map.
fn row(report: &Report, robots: usize, seed: u64) -> Option<StudyRow> {
    let fleet = report.fleet.as_ref()?;
    let mse = report.mission.as_ref()?.mapping.as_ref()?.mse_ut2;
    mse.iter().all(|m| m.is_finite()).then_some(StudyRow {
        robots,
        seed,
        mse_ut2: mse,
        coverage: fleet.survey_coverage.unwrap_or(0.0),
        survey_s: fleet.survey_finished_s,
        robot_contacts: fleet.robot_contacts,
        min_separation_m: fleet.min_separation_m,
    })
}

/// Each fleet size's means, in the order the sizes first appear; the
/// ratios are against the first size's.
pub fn means(rows: &[StudyRow]) -> Vec<StudyMean> {
    let mut sizes: Vec<usize> = Vec::new();
    for r in rows {
        if !sizes.contains(&r.robots) {
            sizes.push(r.robots);
        }
    }
    let mut out: Vec<StudyMean> = Vec::with_capacity(sizes.len());
    for k in sizes {
        let of: Vec<&StudyRow> = rows.iter().filter(|r| r.robots == k).collect();
        let n = of.len() as f64;
        let mse: Vec<f64> = of.iter().map(|r| r.mse_mean()).collect();
        let mean = mse.iter().sum::<f64>() / n;
        let std = if of.len() > 1 {
            (mse.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        let times: Vec<f64> = of.iter().filter_map(|r| r.survey_s).collect();
        let survey_s = times.iter().sum::<f64>() / times.len().max(1) as f64;
        let (mse_ratio, time_ratio) = out.first().map_or((1.0, 1.0), |first| {
            (mean / first.mse.0, survey_s / first.survey_s)
        });
        out.push(StudyMean {
            robots: k,
            mse: (mean, std),
            mse_ratio,
            survey_s,
            time_ratio,
            coverage: of.iter().map(|r| r.coverage).sum::<f64>() / n,
            robot_contacts: of.iter().map(|r| r.robot_contacts).sum(),
            unfinished: of.len() - times.len(),
        });
    }
    out
}

/// Writes `runs.csv`, `means.csv`, `map_mse.png` and `survey_time.png`
/// into `dir`.
pub fn write(dir: &Path, rows: &[StudyRow]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut csv = String::from(
        "robots,seed,mse_x_ut2,mse_y_ut2,mse_z_ut2,mse_mean_ut2,coverage,survey_s,robot_contacts,min_separation_m\n",
    );
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            r.robots,
            r.seed,
            r.mse_ut2[0],
            r.mse_ut2[1],
            r.mse_ut2[2],
            r.mse_mean(),
            r.coverage,
            cell(r.survey_s),
            r.robot_contacts,
            cell(r.min_separation_m),
        );
    }
    crate::base::error::write_numbers(&dir.join("runs.csv"), &csv)?;
    let means = means(rows);
    let mut csv = String::from(
        "robots,mse_mean_ut2,mse_std_ut2,mse_ratio,survey_s,time_ratio,coverage,robot_contacts,unfinished\n",
    );
    for m in &means {
        let row: Vec<String> = m.values().iter().map(f64::to_string).collect();
        let _ = writeln!(csv, "{}", row.join(","));
    }
    crate::base::error::write_numbers(&dir.join("means.csv"), &csv)?;
    let at = |f: &dyn Fn(&StudyMean) -> f64| -> Vec<(f64, f64)> {
        means.iter().map(|m| (m.robots as f64, f(m))).collect()
    };
    let first = means.first();
    let first_mse = first.map_or(0.0, |f| f.mse.0);
    let band = |share: f64| Series {
        name: format!("smallest fleet's {:+.0} %", (share - 1.0) * 100.0),
        points: at(&|_| first_mse * share),
        line: true,
    };
    xy_chart_with_errors(
        &dir.join("map_mse.png"),
        "Cooperative survey: map MSE against the number of robots",
        "robots",
        "map MSE, mean of the axes (µT², mean ± std over seeds)",
        &[
            Series {
                name: "map MSE".into(),
                points: at(&|m| m.mse.0),
                line: true,
            },
            band(1.1),
            band(0.9),
        ],
        &[means.iter().map(|m| m.mse.1).collect()],
    )?;
    xy_chart_with_errors(
        &dir.join("survey_time.png"),
        "Cooperative survey: time to survey against the number of robots",
        "robots",
        "survey time (s)",
        &[
            Series {
                name: "survey time".into(),
                points: at(&|m| m.survey_s),
                line: true,
            },
            Series {
                name: "smallest fleet's time × its size / N".into(),
                points: at(&|m| {
                    first.map_or(0.0, |f| f.survey_s * f.robots as f64 / m.robots as f64)
                }),
                line: true,
            },
        ],
        &[],
    )
}

/// The means as a text table.
pub fn means_table(rows: &[StudyRow]) -> String {
    let mut out = String::from(
        "robots  map MSE (µT²)    vs first  survey (s)  vs first  coverage  robot contacts\n",
    );
    for m in means(rows) {
        let [
            robots,
            mse,
            std,
            mse_ratio,
            survey_s,
            time_ratio,
            coverage,
            contacts,
            unfinished,
        ] = m.values();
        let _ = write!(
            out,
            "{robots:>6}  {mse:>6.2} ± {std:<5.2}  {mse_ratio:>7.3}  {survey_s:>10.1}  {time_ratio:>8.3}  {:>7.1} %  {contacts:>4}",
            coverage * 100.0,
        );
        if unfinished > 0.0 {
            let _ = write!(out, "  ({unfinished} unfinished)");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(robots: usize, seed: u64, mse: f64, survey_s: f64) -> StudyRow {
        StudyRow {
            robots,
            seed,
            mse_ut2: [mse; 3],
            coverage: 0.8,
            survey_s: Some(survey_s),
            robot_contacts: 0,
            min_separation_m: None,
        }
    }

    #[test]
    fn the_means_set_each_fleet_beside_the_first() {
        let rows = [
            row(1, 1, 10.0, 1000.0),
            row(1, 2, 12.0, 1100.0),
            row(2, 1, 11.0, 500.0),
            row(2, 2, 11.0, 550.0),
        ];
        let m = means(&rows);
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].mse, (11.0, 2.0f64.sqrt()));
        assert_eq!((m[0].mse_ratio, m[0].time_ratio), (1.0, 1.0));
        assert_eq!(m[1].mse, (11.0, 0.0));
        assert!((m[1].time_ratio - 0.5).abs() < 1e-12);
    }
}
