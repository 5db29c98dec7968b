//! `navtwin localize --study`: the magnetic-localization studies of issue
//! 16 on each field (the apartment's own, the strong floor, the weak
//! office), each map made by a survey of that field: tracking on worn
//! odometry, the kidnapped robot with unknown heading, LiDAR + field fusion
//! on the kidnapped AMCL scenario, SLAM without a prior map, and the real
//! magnetometer: 20-minute tours with the sensor's `real` preset on the
//! strong floor and with its cabinet moved since the survey, counting the
//! lost test's alarms and replacements while the estimate was on the truth
//! and the longest loss of the lock. Every map is made from a survey whose
//! readings carry the poses AMCL believed, not the truth. Writes a CSV per
//! study and its figures; runs on `jobs` threads.

pub mod scenarios;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::run::figures::chart::{Series, xy_chart};
use crate::run::report::Report;
use crate::run::runner;
use crate::world::World;
use scenarios::Paths;

/// The fields studied, by world file.
pub const FIELDS: [&str; 3] = [
    "apartment_strong_floor.toml",
    "apartment.toml",
    "apartment_weak_office.toml",
];

/// How many seeds each study runs.
#[derive(Debug, Clone, Copy)]
pub struct Seeds {
    /// Tracking tours (20 loops, 238 m) per field.
    pub tracking: u64,
    /// Kidnapped random walks per field.
    pub kidnapped: u64,
    /// Kidnapped AMCL runs per laser model, with and without the field.
    pub fusion: u64,
    /// SLAM tours (13 loops, 153 m) per field.
    pub slam: u64,
    /// Tours of 20 minutes (about 135 m) with the real magnetometer, on
    /// the strong floor and with its cabinet moved.
    pub real: u64,
}

/// The worlds the real-magnetometer tours drive, all on the strong floor's
/// map: as surveyed, and with a cabinet moved since.
pub const REAL_WORLDS: [&str; 2] = [
    "apartment_strong_floor.toml",
    "apartment_strong_floor_moved_cabinet.toml",
];

/// One run's figures.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Which study.
    pub study: String,
    /// Which field (world file), or the laser model for fusion.
    pub case: String,
    /// The seed.
    pub seed: u64,
    /// Distance truly driven, m.
    pub distance_m: f64,
    /// RMS position error of the estimate, m.
    pub rmse_m: f64,
    /// RMS position error of the odometry, m (from its 10 s samples).
    pub odometry_rmse_m: f64,
    /// Largest odometry error, m.
    pub odometry_max_m: f64,
    /// Distance driven when the estimate came within 0.3 m for good, m.
    pub lock_distance_m: Option<f64>,
    /// Time of that lock, s.
    pub lock_time_s: Option<f64>,
    /// Longest claimed-but-false lock, s.
    pub longest_false_lock_s: f64,
    /// Times a fresh cloud replaced the held one.
    pub relocalizations: u64,
    /// Times the lost test fired.
    pub challenges: u64,
    /// Times it fired while the estimate was within 0.3 m of the truth.
    pub false_alarms: u64,
    /// Times a fresh cloud replaced a held one within 0.3 m of the truth.
    pub false_replacements: u64,
    /// The longest stretch outside 0.3 m after the first lock, s.
    pub longest_loss_s: f64,
    /// Mean wall-clock ms of a filter update (not deterministic).
    pub update_ms: f64,
    /// Simulated over wall-clock seconds (not deterministic).
    pub real_time_factor: f64,
    /// Whether the scenario's expectations held.
    pub passed: bool,
}

impl Row {
    fn of(study: &str, case: &str, seed: u64, r: &Report) -> Row {
        // The studies run the twin: every truth figure is there (NaN, and a
        // row that says so, if one were not).
        let m = r.mission.as_ref();
        let l = m.map(|m| &m.localization);
        let lock = l.and_then(|l| l.lock);
        let odometry = m.and_then(|m| m.odometry.as_ref());
        let drift = odometry.map_or(&[][..], |o| &o.every_10s_m[..]);
        let odometry_rmse_m = if drift.is_empty() {
            0.0
        } else {
            (drift.iter().map(|e| e * e).sum::<f64>() / drift.len() as f64).sqrt()
        };
        Row {
            study: study.into(),
            case: case.trim_end_matches(".toml").into(),
            seed,
            distance_m: r.distance_m.unwrap_or(f64::NAN),
            rmse_m: l.and_then(|l| l.rmse_m).unwrap_or(f64::NAN),
            odometry_rmse_m,
            odometry_max_m: odometry.map_or(f64::NAN, |o| o.max_m),
            lock_distance_m: lock.and_then(|l| l.lock_distance_m),
            lock_time_s: lock.and_then(|l| l.lock_time_s),
            longest_false_lock_s: lock.map_or(f64::NAN, |l| l.longest_false_lock_s),
            relocalizations: l.map_or(0, |l| l.relocalizations),
            challenges: l.map_or(0, |l| l.challenges.len() as u64),
            false_alarms: l.map_or(0, |l| l.false_alarms),
            false_replacements: l.map_or(0, |l| l.false_replacements),
            longest_loss_s: lock.map_or(f64::NAN, |l| l.longest_loss_s),
            update_ms: r.timing.filter_update_ms.unwrap_or(0.0),
            real_time_factor: r.timing.real_time_factor,
            passed: r.passed(),
        }
    }
}

/// A field's map and the hyperparameters fitted on its survey.
struct FieldMap {
    world: &'static str,
    map: PathBuf,
    length: f64,
    sigma_f: f64,
}

/// One run to do.
enum Job<'a> {
    Tracking(&'a FieldMap, u64),
    Kidnapped(&'a FieldMap, u64),
    Fusion(&'static str, u64, Option<&'a FieldMap>),
    Slam(&'a FieldMap, u64),
    Real(&'a FieldMap, &'static str, u64),
}

/// Runs every study into `out` (maps under `out/maps/`), `jobs` at once;
/// returns every run's row.
pub fn run(root: &Path, out: &Path, seeds: Seeds, jobs: usize) -> Result<Vec<Row>> {
    let paths = Paths {
        root: std::path::absolute(root).map_err(|e| Error::io(root, e))?,
    };
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| Error::Request(format!("--jobs {jobs}: {e}")))?;
    let maps: Vec<FieldMap> = pool.install(|| {
        FIELDS
            .par_iter()
            .map(|&world| {
                let dir = out.join("maps").join(world.trim_end_matches(".toml"));
                let (map, hyper) = scenarios::field_map(&paths, world, &dir)?;
                let get = |k: &str| hyper.iter().find(|(n, _)| n == k).map(|h| h.1);
                Ok(FieldMap {
                    world,
                    map,
                    length: get("length").unwrap_or(0.3),
                    sigma_f: get("sigma_f").unwrap_or(3.0),
                })
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let mut jobs_list = Vec::new();
    for f in &maps {
        jobs_list.extend((1..=seeds.tracking).map(|s| Job::Tracking(f, s)));
        jobs_list.extend((1..=seeds.kidnapped).map(|s| Job::Kidnapped(f, s)));
        jobs_list.extend((1..=seeds.slam).map(|s| Job::Slam(f, s)));
    }
    if let Some(strong) = maps.iter().find(|f| f.world == REAL_WORLDS[0]) {
        for world in REAL_WORLDS {
            jobs_list.extend((1..=seeds.real).map(|s| Job::Real(strong, world, s)));
        }
    }
    let own = maps.iter().find(|f| f.world == "apartment.toml");
    for model in ["likelihood_field_product", "likelihood_field"] {
        for s in 1..=seeds.fusion {
            jobs_list.push(Job::Fusion(model, s, None));
            jobs_list.push(Job::Fusion(model, s, own));
        }
    }
    let rows: Vec<Row> = pool.install(|| {
        jobs_list
            .par_iter()
            .map(|job| run_job(&paths, out, job))
            .collect::<Result<Vec<_>>>()
    })?;
    write_csv(&out.join("runs.csv"), &rows)?;
    figures(out, &rows)?;
    Ok(rows)
}

fn run_job(paths: &Paths, out: &Path, job: &Job) -> Result<Row> {
    let go = |name: &str, text: String| -> Result<Report> {
        runner::run(&paths.scenario(name, &text)?, None)
    };
    Ok(match *job {
        Job::Tracking(f, seed) => {
            let loc = scenarios::magnetic(&f.map, "min_particles = 500\nmax_particles = 2000", "");
            let r = go(
                "tour.toml",
                scenarios::tour(paths, f.world, 20, seed, &loc, ""),
            )?;
            Row::of("tracking", f.world, seed, &r)
        }
        Job::Kidnapped(f, seed) => {
            let world = World::load(&paths.world(f.world))?;
            let start = scenarios::random_start(paths, &world, seed)?;
            let text = scenarios::kidnapped(paths, f.world, &f.map, start, seed, 60.0);
            Row::of("kidnapped", f.world, seed, &go("kidnapped.toml", text)?)
        }
        Job::Fusion(model, seed, f) => {
            let r = runner::run(
                &scenarios::kidnapped_amcl(paths, seed, model, f.map(|f| f.map.as_path()))?,
                None,
            )?;
            let case = format!("{model}{}", if f.is_some() { "+field" } else { "" });
            Row::of("fusion", &case, seed, &r)
        }
        Job::Slam(f, seed) => {
            let map_out = out
                .join("maps")
                .join(f.world.trim_end_matches(".toml"))
                .join(format!("slam_{seed}.csv"));
            let loc = scenarios::slam(300, f.length, f.sigma_f, Some(&map_out));
            let r = go(
                "slam.toml",
                scenarios::tour(paths, f.world, 13, seed, &loc, ""),
            )?;
            Row::of("slam", f.world, seed, &r)
        }
        Job::Real(f, world, seed) => {
            let loc = scenarios::magnetic(&f.map, "min_particles = 500\nmax_particles = 2000", "");
            let real = "[sensors.magnetometer]\npreset = \"real\"";
            // 16 loops are more than 20 minutes drive: the tour is cut.
            let text = scenarios::timed_tour(paths, world, 16, 1200.0, seed, &loc, real);
            let r = go("real.toml", text)?;
            Row::of("real", world, seed, &r)
        }
    })
}

fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    // A figure not known (no truth) is an empty cell, never NaN.
    let cell = |v: Option<f64>, digits: usize| {
        v.filter(|v| v.is_finite())
            .map_or(String::new(), |v| format!("{v:.digits$}"))
    };
    let mut s = String::from(
        "study,case,seed,distance_m,rmse_m,odometry_rmse_m,odometry_max_m,lock_distance_m,lock_time_s,longest_false_lock_s,relocalizations,challenges,false_alarms,false_replacements,longest_loss_s,update_ms,real_time_factor,passed\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.study,
            r.case,
            r.seed,
            cell(Some(r.distance_m), 2),
            cell(Some(r.rmse_m), 4),
            cell(Some(r.odometry_rmse_m), 4),
            cell(Some(r.odometry_max_m), 4),
            cell(r.lock_distance_m, 4),
            cell(r.lock_time_s, 4),
            cell(Some(r.longest_false_lock_s), 2),
            r.relocalizations,
            r.challenges,
            r.false_alarms,
            r.false_replacements,
            cell(Some(r.longest_loss_s), 2),
            cell(Some(r.update_ms), 3),
            cell(Some(r.real_time_factor), 1),
            r.passed
        );
    }
    crate::base::error::write_numbers(path, &s)
}

/// The cases of `study`, in first-seen order.
fn cases<'a>(rows: &'a [Row], study: &str) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for r in rows.iter().filter(|r| r.study == study) {
        if !out.contains(&r.case.as_str()) {
            out.push(&r.case);
        }
    }
    out
}

/// The fraction of runs locked within `d` metres (or seconds) of travel,
/// against `d`: a success curve.
fn success_curve(values: &[Option<f64>], limit: f64) -> Vec<(f64, f64)> {
    let n = values.len().max(1) as f64;
    (0..=100)
        .map(|k| {
            let d = limit * k as f64 / 100.0;
            let locked = values.iter().filter(|v| v.is_some_and(|v| v <= d)).count();
            (d, locked as f64 / n)
        })
        .collect()
}

fn figures(out: &Path, rows: &[Row]) -> Result<()> {
    let of = |study: &str, case: &str| -> Vec<&Row> {
        rows.iter()
            .filter(|r| r.study == study && r.case == case)
            .collect()
    };
    let per_seed = |study: &str, f: fn(&Row) -> f64, suffix: &str| -> Vec<Series> {
        cases(rows, study)
            .into_iter()
            .map(|c| Series {
                name: format!("{c}{suffix}"),
                points: of(study, c).iter().map(|r| (r.seed as f64, f(r))).collect(),
                line: true,
            })
            .collect()
    };
    let mut tracking = per_seed("tracking", |r| r.rmse_m, " magnetic");
    tracking.extend(per_seed("tracking", |r| r.odometry_rmse_m, " odometry"));
    if !tracking.is_empty() {
        xy_chart(
            &out.join("tracking.png"),
            "Tracking 238 m on worn odometry: RMSE per seed",
            "seed",
            "RMSE (m)",
            &tracking,
        )?;
    }
    let lock_curves = |study: &str, pick: fn(&Row) -> Option<f64>, limit: f64| -> Vec<Series> {
        cases(rows, study)
            .into_iter()
            .map(|c| Series {
                name: c.to_string(),
                points: success_curve(
                    &of(study, c).iter().map(|r| pick(r)).collect::<Vec<_>>(),
                    limit,
                ),
                line: true,
            })
            .collect()
    };
    let kidnapped = lock_curves("kidnapped", |r| r.lock_distance_m, 6.0);
    if !kidnapped.is_empty() {
        xy_chart(
            &out.join("kidnapped.png"),
            "Kidnapped, unknown heading, 20,000 particles: share locked within 0.3 m",
            "distance travelled (m)",
            "share of seeds locked",
            &kidnapped,
        )?;
    }
    let fusion = lock_curves("fusion", |r| r.lock_time_s.filter(|_| r.passed), 30.0);
    if !fusion.is_empty() {
        xy_chart(
            &out.join("fusion.png"),
            "Kidnapped AMCL, 3,000 particles: share locked within 0.3 m, LiDAR alone and with the field",
            "time (s)",
            "share of seeds locked",
            &fusion,
        )?;
    }
    let mut real = per_seed("real", |r| r.rmse_m, " magnetic");
    real.extend(per_seed("real", |r| r.odometry_rmse_m, " odometry"));
    if !real.is_empty() {
        xy_chart(
            &out.join("real.png"),
            "20 minutes with the real magnetometer preset on worn odometry: RMSE per seed",
            "seed",
            "RMSE (m)",
            &real,
        )?;
    }
    let mut slam = per_seed("slam", |r| r.rmse_m, " SLAM");
    slam.extend(per_seed("slam", |r| r.odometry_rmse_m, " odometry"));
    if !slam.is_empty() {
        xy_chart(
            &out.join("slam.png"),
            "SLAM without a prior map, 153 m: RMSE per seed",
            "seed",
            "RMSE (m)",
            &slam,
        )?;
    }
    Ok(())
}

/// A table of each study and case: runs, mean RMSE and the lock figures.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "study      case                                       runs  RMSE mean / max (m)  odometry RMSE (m)  locked ≤ 5 m  false lock ≥ 10 s  alarms  on truth  replaced  on truth  longest loss (s)  update ms\n",
    );
    for study in ["tracking", "kidnapped", "fusion", "slam", "real"] {
        for case in cases(rows, study) {
            let rs: Vec<&Row> = rows
                .iter()
                .filter(|r| r.study == study && r.case == case)
                .collect();
            let n = rs.len() as f64;
            let mean = |f: fn(&Row) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / n;
            let max = rs.iter().map(|r| r.rmse_m).fold(0.0, f64::max);
            let locked = rs
                .iter()
                .filter(|r| r.lock_distance_m.is_some_and(|d| d <= 5.0) && r.passed)
                .count();
            let false_locks = rs.iter().filter(|r| r.longest_false_lock_s >= 10.0).count();
            let total = |f: fn(&Row) -> u64| rs.iter().map(|r| f(r)).sum::<u64>();
            let longest_loss = rs
                .iter()
                .map(|r| r.longest_loss_s)
                .filter(|l| l.is_finite())
                .fold(0.0, f64::max);
            let _ = writeln!(
                s,
                "{study:<10} {case:<42} {:>4}  {:>8.3} / {:<8.3}  {:>17.3}  {:>5} of {:<3}  {:>17}  {:>6}  {:>8}  {:>8}  {:>8}  {:>16.1}  {:>9.2}",
                rs.len(),
                mean(|r| r.rmse_m),
                max,
                mean(|r| r.odometry_rmse_m),
                locked,
                rs.len(),
                false_locks,
                total(|r| r.challenges),
                total(|r| r.false_alarms),
                total(|r| r.relocalizations),
                total(|r| r.false_replacements),
                longest_loss,
                mean(|r| r.update_ms)
            );
        }
    }
    s
}
