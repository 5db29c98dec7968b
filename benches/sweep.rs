//! Sweep throughput: one small sweep (16 runs of the bare teleop scenario,
//! 60 simulated seconds each, so the sweep's one-off CSV summary and
//! figures weigh as little as in a real study) with one worker and with two. Criterion reports
//! the runs per second of each (`Throughput::Elements`); the issue asks for
//! `--jobs 2` to give at least 1.7 times the runs per minute of `--jobs 1` on
//! a 2-core machine. Each iteration writes into a fresh output folder, so no
//! run is resumed.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use navtwin::run::sweep::{Sweep, run, shard::Shard};

/// Runs in the benchmark's sweep.
const RUNS: u64 = 16;

/// Writes the sweep file into `dir` and loads it.
fn small_sweep(dir: &Path) -> Sweep {
    let path = dir.join("bench.toml");
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/station_to_kitchen.toml");
    std::fs::write(
        &path,
        format!(
            "scenario = \"{}\"\n\
             metrics = [\"odometry_error.position_m\", \"distance_m\"]\n\
             [[axes]]\npath = \"duration\"\nvalues = [60.0]\n\
             [[axes]]\npath = \"seed\"\nrange = {{ from = 1, to = {RUNS}, step = 1 }}\n",
            base.display()
        ),
    )
    .expect("write the sweep file");
    Sweep::load(&path).expect("the sweep loads")
}

fn throughput(c: &mut Criterion) {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("navtwin-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let sweep = small_sweep(&dir);
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.throughput(Throughput::Elements(RUNS));
    for jobs in [1usize, 2] {
        let out = dir.join(format!("jobs{jobs}"));
        // As a user runs it: `navtwin sweep FILE --jobs N --out DIR`.
        group.bench_function(format!("{RUNS}_runs_jobs_{jobs}_cli"), |b| {
            b.iter(|| {
                let _ = std::fs::remove_dir_all(&out);
                let status = Command::new(env!("CARGO_BIN_EXE_navtwin"))
                    .args(["sweep", &sweep.path.to_string_lossy(), "--jobs"])
                    .arg(jobs.to_string())
                    .arg("--out")
                    .arg(&out)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status()
                    .expect("navtwin runs");
                assert!(status.success());
            })
        });
        // The same through the library, in this process.
        group.bench_function(format!("{RUNS}_runs_jobs_{jobs}_library"), |b| {
            b.iter(|| {
                let _ = std::fs::remove_dir_all(&out);
                let outcome = run::run(&sweep, &out, jobs, Shard::ALL, run::Existing::Refuse)
                    .expect("sweep runs");
                assert_eq!(outcome.ran as u64, RUNS);
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, throughput);
criterion_main!(benches);
