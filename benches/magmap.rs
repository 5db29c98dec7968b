//! Magnetic-map benchmarks: fit time, the model's own peak bytes and the
//! whole process's peak resident set (VmHWM) for each model and size, on
//! the apartment's analytic field along lawnmower paths at z = 0.2 m with
//! 15 nT noise.
//!
//! A timed harness rather than criterion: one fit takes seconds and the
//! process peak has to be read per configuration, so each configuration
//! runs once in its own child process (this binary re-run with
//! `MAGMAP_BENCH=<name>`), which prints one JSON line; the parent prints a
//! table. Run: `cargo bench --bench magmap` (all) or
//! `MAGMAP_BENCH=curl-free-22k cargo bench --bench magmap`.
//!
//! Peak memory is measured twice: the model's own counted matrices
//! (`FitReport::peak_bytes`, exact) and the child process's peak resident
//! set (`VmHWM` of /proc/self/status, read after the fit and prediction),
//! which includes the survey, the test points and the allocator's slack.
//!
//! `MAGMAP_EXPORT=DIR` makes `individual-2k` also write its training data
//! (`DIR/train_2k.csv`) and its unseen test points with the true field
//! (`DIR/test_unseen.csv`), columns x, y, bx, by, bz (m, µT), for
//! `benches/sklearn_reference.py`.

#[path = "../tests/magmap_data/mod.rs"]
mod magmap_data;

use std::process::Command;
use std::time::Instant;

use magmap_data::*;
use nalgebra::{Vector2, Vector3};
use navtwin::services::magmap::curlfree::{CurlFreeGp, CurlFreeOptions};
use navtwin::services::magmap::exact::ExactOptions;
use navtwin::services::magmap::individual::IndividualGp;
use navtwin::services::magmap::joint::JointGp;
use navtwin::services::magmap::reduced::{ReducedOptions, ReducedRankGp};
use navtwin::services::magmap::{FieldModel, Sample, StreamingModel};

const CONFIGS: [&str; 6] = [
    "individual-2k",
    "joint-2k",
    "reduced-rank-22k",
    "curl-free-22k",
    "reduced-rank-1m",
    "curl-free-1m",
];

/// A lawnmower path with exactly `n` points: passes `spacing` apart, then
/// evenly strided down to n.
fn path(mask: &FreeMask, n: usize, spacing: f64) -> Vec<Vector2<f64>> {
    let mut step = 0.05;
    loop {
        let (p, _) = lawnmower(mask, spacing, step);
        if p.len() >= n {
            return (0..n).map(|i| p[i * p.len() / n]).collect();
        }
        step *= 0.8;
    }
}

/// Test points half-way between the passes (unseen paths) and the truth.
fn unseen(
    mask: &FreeMask,
    field: &navtwin::sim::field::MagneticField,
    spacing: f64,
) -> (Vec<Vector2<f64>>, Vec<Vector3<f64>>) {
    let (p, _) = lawnmower(mask, spacing, 0.1);
    let p: Vec<Vector2<f64>> = p
        .into_iter()
        .map(|q| q + Vector2::new(0.0, spacing / 2.0))
        .filter(|q| mask.is_free(*q))
        .collect();
    let t = p.iter().map(|&q| field_ut(field, q, SENSOR_Z)).collect();
    (p, t)
}

/// `MAGMAP_BASIS` / `MAGMAP_MARGIN` override the reduced-rank models'
/// basis size, margin and length-scale guard (`MAGMAP_RESOLUTION`), for
/// sizing studies.
fn tune_basis(default: usize) -> usize {
    std::env::var("MAGMAP_BASIS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn tune(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn reduced_options(basis: usize) -> ReducedOptions {
    let d = ReducedOptions::default();
    ReducedOptions {
        basis: tune_basis(basis),
        margin: tune("MAGMAP_MARGIN", d.margin),
        resolution_factor: tune("MAGMAP_RESOLUTION", d.resolution_factor),
        ..d
    }
}

fn curl_options(basis: usize) -> CurlFreeOptions {
    let d = CurlFreeOptions::default();
    CurlFreeOptions {
        basis: tune_basis(basis),
        margin: tune("MAGMAP_MARGIN", d.margin),
        resolution_factor: tune("MAGMAP_RESOLUTION", d.resolution_factor),
        ..d
    }
}

fn run(name: &str) -> String {
    let world = apartment();
    let mask = FreeMask::new(&world, 0.05, 0.12);
    let (lo, hi) = mask.bounds();
    let spacing = 0.25;
    let (test, truth) = unseen(&mask, &world.field, spacing);
    let t0 = Instant::now();
    let cpu0 = cpu_seconds().unwrap_or(f64::NAN);
    let (n, model): (usize, Box<dyn FieldModel>) = match name {
        "individual-2k" | "joint-2k" => {
            let s = survey(
                &world.field,
                &path(&mask, 2000, spacing),
                SENSOR_Z,
                NOISE_UT,
                1,
            );
            if let Ok(dir) = std::env::var("MAGMAP_EXPORT") {
                export(std::path::Path::new(&dir), &s, &test, &truth);
            }
            let opt = ExactOptions::default();
            if name == "joint-2k" {
                (2000, Box::new(JointGp::fit(&s, &opt).expect("fit")))
            } else {
                (2000, Box::new(IndividualGp::fit(&s, &opt).expect("fit")))
            }
        }
        "reduced-rank-22k" | "curl-free-22k" => {
            let s = survey(
                &world.field,
                &path(&mask, 22_000, spacing),
                SENSOR_Z,
                NOISE_UT,
                2,
            );
            if name == "curl-free-22k" {
                let opt = curl_options(CurlFreeOptions::default().basis);
                (
                    22_000,
                    Box::new(CurlFreeGp::fit(&s, lo, hi, &opt).expect("fit")),
                )
            } else {
                let opt = reduced_options(ReducedOptions::default().basis);
                (
                    22_000,
                    Box::new(ReducedRankGp::fit(&s, lo, hi, &opt).expect("fit")),
                )
            }
        }
        "reduced-rank-1m" | "curl-free-1m" => {
            let n = 1_000_000;
            let mut model: Box<dyn StreamingModel> = if name == "curl-free-1m" {
                Box::new(
                    CurlFreeGp::new(lo, hi, &curl_options(CurlFreeOptions::default().basis))
                        .expect("model"),
                )
            } else {
                Box::new(
                    ReducedRankGp::new(lo, hi, &reduced_options(ReducedOptions::default().basis))
                        .expect("model"),
                )
            };
            stream(&mask, &world.field, n, &mut *model);
            model.solve().expect("solve");
            (n, boxed(model))
        }
        other => panic!("unknown configuration {other}"),
    };
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds().unwrap_or(f64::NAN) - cpu0;
    let pred = model.predict(&test);
    let e = mse(&pred.mean, &truth);
    let r = model.report();
    format!(
        "{{\"config\":\"{name}\",\"n\":{n},\"fit_s\":{:.2},\"wall_s\":{wall:.2},\"cpu_s\":{cpu:.2},\"model_peak_mb\":{:.1},\"process_peak_mb\":{:.1},\"evals\":{},\"mse_unseen\":[{:.3},{:.3},{:.3}],\"field_var\":[{:.2},{:.2},{:.2}],\"hyper\":\"{}\"}}",
        r.fit_seconds,
        r.peak_bytes as f64 / 1e6,
        vm_hwm_bytes().unwrap_or(0) as f64 / 1e6,
        r.evaluations,
        e[0],
        e[1],
        e[2],
        variance(&truth)[0],
        variance(&truth)[1],
        variance(&truth)[2],
        model
            .hyperparameters()
            .iter()
            .map(|(k, v)| format!("{k}={v:.3}"))
            .collect::<Vec<_>>()
            .join(" "),
    )
}

/// Writes the training samples and the test points with their truth as
/// CSV (x, y, bx, by, bz) into `dir`.
fn export(dir: &std::path::Path, train: &[Sample], test: &[Vector2<f64>], truth: &[Vector3<f64>]) {
    use std::fmt::Write as _;
    let table = |rows: &mut dyn Iterator<Item = (Vector2<f64>, Vector3<f64>)>| {
        let mut s = String::from("x,y,bx,by,bz\n");
        for (p, b) in rows {
            let _ = writeln!(s, "{},{},{},{},{}", p.x, p.y, b.x, b.y, b.z);
        }
        s
    };
    std::fs::create_dir_all(dir).expect("export folder");
    let train = table(&mut train.iter().map(|s| (s.position, s.field)));
    let test = table(&mut test.iter().copied().zip(truth.iter().copied()));
    std::fs::write(dir.join("train_2k.csv"), train).expect("train_2k.csv");
    std::fs::write(dir.join("test_unseen.csv"), test).expect("test_unseen.csv");
}

fn boxed(m: Box<dyn StreamingModel>) -> Box<dyn FieldModel> {
    struct Wrap(Box<dyn StreamingModel>);
    impl FieldModel for Wrap {
        fn name(&self) -> &'static str {
            self.0.name()
        }
        fn predict(&self, p: &[Vector2<f64>]) -> navtwin::services::magmap::Prediction {
            self.0.predict(p)
        }
        fn hyperparameters(&self) -> Vec<(String, f64)> {
            self.0.hyperparameters()
        }
        fn report(&self) -> &navtwin::services::magmap::FitReport {
            self.0.report()
        }
    }
    Box::new(Wrap(m))
}

/// Streams `n` readings along a dense lawnmower (passes 4 mm apart, a point
/// every 5 mm, generated pass by pass) in batches of 10,000, never holding
/// more than one batch.
fn stream(
    mask: &FreeMask,
    field: &navtwin::sim::field::MagneticField,
    n: usize,
    model: &mut dyn StreamingModel,
) {
    let (min, max) = mask.bounds();
    let (spacing, step) = (0.004, 0.005);
    let ncols = ((max.x - min.x) / step) as usize;
    let mut batch = Vec::with_capacity(10_000);
    let mut seed = 10;
    let mut total = 0;
    let mut row = 0;
    while total < n {
        let y = min.y + (row as f64 + 0.5) * spacing;
        if y > max.y {
            row = 0;
            continue;
        }
        for k in 0..ncols {
            let p = Vector2::new(min.x + (k as f64 + 0.5) * step, y);
            if total + batch.len() < n && mask.is_free(p) {
                batch.push(p);
            }
            if batch.len() == 10_000 {
                flush(&mut batch, field, &mut seed, &mut total, model);
            }
        }
        row += 1;
        if total + batch.len() >= n {
            flush(&mut batch, field, &mut seed, &mut total, model);
        }
    }
}

fn flush(
    batch: &mut Vec<Vector2<f64>>,
    field: &navtwin::sim::field::MagneticField,
    seed: &mut u64,
    total: &mut usize,
    model: &mut dyn StreamingModel,
) {
    if batch.is_empty() {
        return;
    }
    let s: Vec<Sample> = survey(field, batch, SENSOR_Z, NOISE_UT, *seed);
    *seed += 1;
    model.accumulate(&s).expect("accumulate");
    *total += batch.len();
    batch.clear();
}

fn main() {
    if let Ok(name) = std::env::var("MAGMAP_BENCH")
        && std::env::var("MAGMAP_CHILD").is_ok()
    {
        println!("{}", run(&name));
        return;
    }
    let only = std::env::var("MAGMAP_BENCH").ok();
    let exe = std::env::current_exe().expect("own path");
    for name in CONFIGS
        .iter()
        .filter(|c| only.as_deref().is_none_or(|o| o == **c))
    {
        let out = Command::new(&exe)
            .env("MAGMAP_BENCH", name)
            .env("MAGMAP_CHILD", "1")
            .output()
            .expect("child runs");
        let text = String::from_utf8_lossy(&out.stdout);
        match text.lines().last() {
            Some(line) if out.status.success() => println!("{line}"),
            _ => println!(
                "{{\"config\":\"{name}\",\"error\":{:?}}}",
                String::from_utf8_lossy(&out.stderr)
            ),
        }
    }
}
