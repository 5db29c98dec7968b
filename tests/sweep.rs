//! Sweeps: the product, identical files whatever the workers, shards that
//! merge into the unsharded result, and resuming a cut-off sweep.

mod common;

use common::{root, temp_dir};

use std::path::{Path, PathBuf};
use std::process::Command;

/// A 2 × 2 × 2-seed sweep of the bare teleop scenario, cut to 6 s a run.
fn sweep_file(dir: &Path) -> PathBuf {
    let path = dir.join("tiny.toml");
    std::fs::write(
        &path,
        format!(
            "scenario = \"{}\"\n\
             metrics = [\"odometry_error.position_m\", \"distance_m\", \"messages.scan\"]\n\
             [[axes]]\npath = \"duration\"\nvalues = [6.0]\n\
             [[axes]]\npath = \"sensors.imu.gyro_bias_sigma\"\nvalues = [0.0, 0.002]\n\
             [[axes]]\npath = \"sensors.lidar.dropout\"\nvalues = [0.0, 0.0]\n\
             [[axes]]\npath = \"seed\"\nrange = {{ from = 1, to = 2, step = 1 }}\n",
            root().join("scenarios/station_to_kitchen.toml").display()
        ),
    )
    .expect("write sweep");
    path
}

fn sweep(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .arg("sweep")
        .args(args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_tiny_sweep_writes_every_run_the_same_way_whatever_the_workers() {
    let dir = temp_dir("tiny");
    let file = sweep_file(&dir);
    let (one, two) = (dir.join("one"), dir.join("two"));
    sweep(&[
        file.to_str().unwrap(),
        "--jobs",
        "1",
        "--out",
        one.to_str().unwrap(),
    ]);
    sweep(&[
        file.to_str().unwrap(),
        "--jobs",
        "2",
        "--out",
        two.to_str().unwrap(),
    ]);
    let runs = read(&one.join("runs.csv"));
    assert_eq!(runs, read(&two.join("runs.csv")));
    assert_eq!(
        read(&one.join("summary.csv")),
        read(&two.join("summary.csv"))
    );
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 1 + 8);
    assert_eq!(
        lines[0],
        "run,duration,sensors.imu.gyro_bias_sigma,sensors.lidar.dropout,seed,odometry_error.position_m,distance_m,messages.scan,verdict"
    );
    // Runs 0..3 and 4..7 repeat the same dropout value: identical rows but the id.
    let tail = |l: &str| l.split_once(',').expect("id").1.to_string();
    for k in 0..2 {
        assert_eq!(
            tail(lines[1 + k]),
            tail(lines[3 + k]),
            "same parameters and seed, same row"
        );
    }
    assert_ne!(tail(lines[1]), tail(lines[2]), "another seed, another row");
    assert!(lines[1].ends_with(",30,pass"), "{}", lines[1]);
    // The summary groups the runs by parameter point over the seeds: the two
    // equal dropout values make one point, so 2 points of 4 runs each.
    let summary = read(&one.join("summary.csv"));
    assert_eq!(summary.lines().count(), 1 + 2, "{summary}");
    assert!(
        summary
            .lines()
            .skip(1)
            .all(|l| l.split(',').nth(3) == Some("4")),
        "{summary}"
    );
}

#[test]
fn shards_merge_into_the_whole_sweep_and_resume_completes_a_cut_off_one() {
    let dir = temp_dir("shards");
    let file = sweep_file(&dir);
    let f = file.to_str().unwrap();
    let whole = dir.join("whole");
    sweep(&[f, "--out", whole.to_str().unwrap()]);
    for k in ["1/2", "2/2"] {
        let out = dir.join(format!("shard{}", &k[..1]));
        sweep(&[f, "--shard", k, "--out", out.to_str().unwrap()]);
    }
    assert_eq!(read(&dir.join("shard1/runs.csv")).lines().count(), 1 + 4);
    let merged = dir.join("merged");
    sweep(&[
        "merge",
        dir.join("shard1").to_str().unwrap(),
        dir.join("shard2").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(
        read(&merged.join("runs.csv")),
        read(&whole.join("runs.csv"))
    );
    assert_eq!(
        read(&merged.join("summary.csv")),
        read(&whole.join("summary.csv"))
    );

    // Cut the sweep off after three runs, the last one half-written.
    let cut = dir.join("cut");
    std::fs::create_dir_all(&cut).expect("dir");
    std::fs::copy(whole.join("sweep.json"), cut.join("sweep.json")).expect("manifest");
    let full = read(&whole.join("runs.csv"));
    let mut partial: String = full.lines().take(4).map(|l| format!("{l}\n")).collect();
    partial.push_str("3,6.0,0.002");
    std::fs::write(cut.join("runs.csv"), partial).expect("partial");
    sweep(&[f, "--resume", "--out", cut.to_str().unwrap()]);
    assert_eq!(read(&cut.join("runs.csv")), full);
}

#[test]
fn bad_sweeps_are_named_errors() {
    let dir = temp_dir("bad");
    let cases = [
        (
            "metrics = []\n[[axes]]\npath = \"seed\"\nvalues = [1]\n",
            "metrics",
        ),
        (
            "metrics = [\"distance_m\"]\n[[axes]]\npath = \"seed\"\n",
            "axes[0]",
        ),
        (
            "metrics = [\"distance_m\"]\n[[axes]]\npath = \"duration\"\nvalues = [-1.0]\n",
            "duration",
        ),
    ];
    for (body, needle) in cases {
        let path = dir.join("bad.toml");
        std::fs::write(
            &path,
            format!(
                "scenario = \"{}\"\n{body}",
                root().join("scenarios/station_to_kitchen.toml").display()
            ),
        )
        .expect("write");
        let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
            .arg("sweep")
            .arg(&path)
            .arg("--out")
            .arg(dir.join("o"))
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle) && !err.contains("panicked"),
            "{body}: {err}"
        );
    }
}
