//! Scenario files, the runner, reports and logs: determinism and bad input.

mod common;

use common::{root, temp_dir};

use navtwin::run::runner;
use navtwin::run::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

fn write_scenario(dir: &Path, body: &str) -> PathBuf {
    let path = dir.join("s.toml");
    let head = format!(
        "world = \"{}\"\nrobot = \"{}\"\n",
        root().join("worlds/empty_6x6.toml").display(),
        root().join("robots/turtlebot3_waffle_pi.urdf").display()
    );
    std::fs::write(&path, head + body).expect("write scenario");
    path
}

fn report_without_timing(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("report")).expect("json");
    v.as_object_mut().expect("object").remove("timing");
    v
}

#[test]
fn same_seed_gives_byte_identical_logs_and_reports() {
    let dir = temp_dir("determinism");
    let scenario = root().join("scenarios/station_to_kitchen.toml");
    let bin = env!("CARGO_BIN_EXE_navtwin");
    for run in ["a", "b"] {
        let status = Command::new(bin)
            .args(["run"])
            .arg(&scenario)
            .arg("--report")
            .arg(dir.join(format!("{run}.json")))
            .arg("--log")
            .arg(dir.join(run))
            .status()
            .expect("navtwin runs");
        assert!(status.success());
    }
    let mut files = 0;
    for entry in std::fs::read_dir(dir.join("a")).expect("log dir") {
        let name = entry.expect("entry").file_name();
        let a = std::fs::read(dir.join("a").join(&name)).expect("a");
        let b = std::fs::read(dir.join("b").join(&name)).expect("b");
        assert!(a == b, "{name:?} differs between runs");
        assert!(a.len() > 100, "{name:?} is nearly empty");
        files += 1;
    }
    assert_eq!(files, 7, "one CSV per stream");
    assert_eq!(
        report_without_timing(&dir.join("a.json")),
        report_without_timing(&dir.join("b.json"))
    );
    let raw = std::fs::read_to_string(dir.join("a.json")).expect("report");
    assert!(raw.contains("\"real_time_factor\""));

    let status = Command::new(bin)
        .args(["run"])
        .arg(&scenario)
        .args(["--seed", "8", "--log"])
        .arg(dir.join("c"))
        .status()
        .expect("navtwin runs");
    assert!(status.success());
    let a = std::fs::read(dir.join("a/scan.csv")).expect("a");
    let c = std::fs::read(dir.join("c/scan.csv")).expect("c");
    assert_ne!(a, c, "another seed gives other LiDAR noise");
}

#[test]
fn the_report_holds_what_the_run_did() {
    let dir = temp_dir("report");
    let path = write_scenario(
        &dir,
        "seed = 3\nduration = 6.0\n[[timeline]]\nat = 0.0\nlinear = 0.2\n[[timeline]]\nat = 5.0\nlinear = 0.0\n",
    );
    let report = runner::run(&Scenario::load(&path).expect("loads"), None).expect("runs");
    // 5 s at 0.2 m/s less the wheel lag (τ = 0.05 s): about 0.99 m, then braking.
    assert!(
        (report.distance_m.unwrap() - 1.0).abs() < 0.03,
        "driven {:?}",
        report.distance_m
    );
    assert!((report.odometry_distance_m - report.distance_m.unwrap()).abs() < 0.01);
    assert!(report.odometry_error.unwrap().position_m < 0.02);
    assert_eq!(report.collisions, Some(0));
    assert_eq!(report.messages.scan, 30);
    assert_eq!(report.messages.imu, 1201);
    assert_eq!(report.messages.odom, 181);
    assert_eq!(report.messages.magnetic_field, 61);
    assert!((report.simulated_s - 6.0).abs() < 1e-9);
}

#[test]
fn obstacles_in_the_timeline_stop_the_robot() {
    let dir = temp_dir("obstacle");
    let path = write_scenario(
        &dir,
        "duration = 8.0\n\
         [[timeline]]\nat = 0.0\nlinear = 0.2\n\
         [[timeline]]\nat = 0.5\nobstacle = \"crate\"\nshape = \"box\"\nsize = [0.3, 0.6]\nx = 0.8\ny = 0.0\n",
    );
    let report = runner::run(&Scenario::load(&path).expect("loads"), None).expect("runs");
    // The crate's near face is at 0.65 m, the robot's front 0.069 m ahead of its origin.
    assert!(report.collisions.unwrap() >= 1);
    assert!(
        report.final_truth.unwrap().x < 0.65 - 0.069 + 0.01,
        "x {:?}",
        report.final_truth
    );
    assert!(report.max_penetration_m.unwrap() < 0.01);
}

#[test]
fn bad_scenarios_name_the_file_and_the_field() {
    let dir = temp_dir("bad");
    let cases = [
        ("duration = -1.0\n", "duration"),
        ("duration = 1.0\ncolour = 3\n", "colour"),
        (
            "duration = 1.0\n[[timeline]]\nat = 0.0\nlinear = 0.1\nobstacle = \"x\"\n",
            "timeline[0]",
        ),
        (
            "duration = 1.0\n[[timeline]]\nat = -2.0\nlinear = 0.1\n",
            "timeline[0]",
        ),
        (
            "duration = 1.0\n[[timeline]]\nat = 0.0\nobstacle = \"b\"\nshape = \"cone\"\nx = 1.0\ny = 0.0\n",
            "cone",
        ),
        (
            "duration = 1.0\n[sensors.lidar]\ndropout = 2.0\n",
            "[sensors.lidar] dropout",
        ),
        ("duration = 1.0\n[start]\nx = 0.0\ny = nan\n", "start"),
    ];
    for (body, needle) in cases {
        let path = write_scenario(&dir, body);
        let err = Scenario::load(&path).expect_err(body).to_string();
        assert!(
            err.contains("s.toml") && err.contains(needle),
            "{body:?} gave {err}"
        );
    }
    let missing = dir.join("missing.toml");
    let err = Scenario::load(&missing)
        .expect_err("missing file")
        .to_string();
    assert!(err.contains("missing.toml"), "{err}");

    let path = write_scenario(&dir, "duration = 1.0\n[start]\nx = 3.05\ny = 0.0\n");
    let err = runner::run(&Scenario::load(&path).expect("loads"), None)
        .expect_err("start in a wall")
        .to_string();
    assert!(err.contains("start"), "{err}");

    let path = write_scenario(
        &dir,
        "duration = 1.0\n[[timeline]]\nat = 0.1\nobstacle = \"ghost\"\nremove = true\n",
    );
    let err = runner::run(&Scenario::load(&path).expect("loads"), None)
        .expect_err("no such obstacle")
        .to_string();
    assert!(err.contains("ghost"), "{err}");
}

#[test]
fn the_command_line_fails_cleanly_on_bad_input() {
    let bin = env!("CARGO_BIN_EXE_navtwin");
    let dir = temp_dir("cli");
    let out = Command::new(bin)
        .args(["run", "no/such/file.toml"])
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no/such/file.toml") && !err.contains("panicked"),
        "{err}"
    );

    let scenario = root().join("scenarios/station_to_kitchen.toml");
    let out = Command::new(bin)
        .arg("run")
        .arg(&scenario)
        .arg("--report")
        .arg(dir.join("nope/report.json"))
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nope/report.json"), "{err}");
    assert!(out.stdout.is_empty(), "failed before the run, not after it");

    let bad_urdf = dir.join("bad.urdf");
    std::fs::write(
        &bad_urdf,
        "<robot name=\"x\"><link name=\"base_footprint\"/></robot>",
    )
    .expect("write");
    std::fs::write(
        dir.join("bad.toml"),
        std::fs::read(root().join("robots/turtlebot3_waffle_pi.toml")).expect("params"),
    )
    .expect("write");
    let out = Command::new(bin)
        .arg("robot")
        .arg(&bad_urdf)
        .output()
        .expect("runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.urdf") && err.contains("wheel_left_joint"),
        "{err}"
    );
}

#[test]
fn the_run_summary_figure_is_drawn() {
    let dir = temp_dir("figure");
    let png = dir.join("run.png");
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .arg("run")
        .arg(root().join("scenarios/box_slides_in.toml"))
        .arg("--png")
        .arg(&png)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&png).expect("a PNG");
    assert!(image.width() >= 1000, "map and error panels side by side");
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .arg("run")
        .arg(root().join("scenarios/box_slides_in.toml"))
        .arg("--png")
        .arg(dir.join("missing/run.png"))
        .output()
        .expect("runs");
    assert!(
        !out.status.success() && out.stdout.is_empty(),
        "fails before the run"
    );
}
