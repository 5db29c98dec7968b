//! Sweeps: the product, identical files (CSVs and figures) whatever the
//! workers, wall-clock metrics kept apart, shards that merge into the
//! unsharded result, resuming a cut-off sweep, and the shipped study files.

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
             metrics = [\"odometry_error.position_m\", \"distance_m\", \"messages.scan\", \"timing.wall_s\"]\n\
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

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The figures every tiny sweep draws: one a deterministic metric.
const FIGURES: [&str; 3] = [
    "odometry_error.position_m.png",
    "distance_m.png",
    "messages.scan.png",
];

/// Asserts `path` decodes as a PNG of the chart size.
fn assert_png(path: &Path) {
    let image = image::load_from_memory_with_format(&bytes(path), image::ImageFormat::Png)
        .unwrap_or_else(|e| panic!("{}: not a PNG: {e}", path.display()));
    assert_eq!(
        (image.width(), image.height()),
        navtwin::run::figures::chart::XY_CHART_SIZE,
        "{}",
        path.display()
    );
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
    for figure in FIGURES {
        assert_png(&one.join(figure));
        assert_eq!(
            bytes(&one.join(figure)),
            bytes(&two.join(figure)),
            "{figure} differs between --jobs 1 and --jobs 2"
        );
    }
    // The wall-clock metric is kept apart, in timing.csv and its summary
    // and figure, one row a run.
    let timing = read(&one.join("timing.csv"));
    let timing: Vec<&str> = timing.lines().collect();
    assert_eq!(timing.len(), 1 + 8);
    assert_eq!(
        timing[0],
        "run,duration,sensors.imu.gyro_bias_sigma,sensors.lidar.dropout,seed,timing.wall_s"
    );
    assert!(
        timing[1..].iter().all(|l| l
            .rsplit(',')
            .next()
            .and_then(|w| w.parse::<f64>().ok())
            .is_some_and(|w| w > 0.0)),
        "{timing:?}"
    );
    assert_eq!(read(&one.join("timing_summary.csv")).lines().count(), 1 + 2);
    assert_png(&one.join("timing.wall_s.png"));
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
    for figure in FIGURES {
        assert_eq!(
            bytes(&merged.join(figure)),
            bytes(&whole.join(figure)),
            "merged {figure}"
        );
    }
    assert_eq!(read(&merged.join("timing.csv")).lines().count(), 1 + 8);

    // Cut the sweep off after three runs, the last one half-written.
    let cut = dir.join("cut");
    std::fs::create_dir_all(&cut).expect("dir");
    std::fs::copy(whole.join("sweep.json"), cut.join("sweep.json")).expect("manifest");
    let full = read(&whole.join("runs.csv"));
    let mut partial: String = full.lines().take(4).map(|l| format!("{l}\n")).collect();
    // Cut inside the verdict: the right number of fields, but no newline.
    let fourth = full.lines().nth(4).expect("run 3");
    partial.push_str(&fourth[..fourth.len() - 2]);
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
        (
            "metrics = [\"distance_m\"]\n[[axes]]\npath = \"seed\"\nvalues = [1]\n\
             [[figures]]\nx = \"speed\"\ny = \"distance_m\"\n",
            "figures[0].x",
        ),
        (
            "metrics = [\"distance_m\"]\n[[axes]]\npath = \"seed\"\nvalues = [1]\n\
             [[figures]]\nx = \"seed\"\ny = \"collisions\"\n",
            "figures[0].y",
        ),
        (
            "metrics = [\"distance_m\"]\n[[axes]]\npath = \"seed\"\nvalues = [1]\n\
             [[figures]]\nx = \"seed\"\ny = \"distance_m\"\nonly = { seed = 2 }\n",
            "figures[0].only",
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

#[test]
fn every_shipped_study_loads_and_a_named_axis_sets_all_its_fields() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios/sweeps"))
        .expect("scenarios/sweeps/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    for file in &files {
        let sweep = navtwin::run::sweep::Sweep::load(file)
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(
            !sweep.figures.is_empty(),
            "{}: names no figure",
            file.display()
        );
    }
    let tuning =
        navtwin::run::sweep::Sweep::load(&root().join("scenarios/sweeps/amcl_tuning.toml"))
            .expect("loads");
    let point = tuning
        .points()
        .into_iter()
        .find(|p| p.values[0].as_integer() == Some(1000) && p.values[1].as_float() == Some(0.3))
        .expect("the point");
    let amcl = tuning
        .scenario_for(&point)
        .expect("scenario")
        .mission
        .localization
        .amcl;
    assert_eq!((amcl.min_particles, amcl.max_particles), (1000, 1000));
    assert_eq!(
        [
            amcl.odom_alpha1,
            amcl.odom_alpha2,
            amcl.odom_alpha3,
            amcl.odom_alpha4
        ],
        [0.3; 4]
    );
}
