//! Rerun recordings: an `.rrd` written for a short run and read back with
//! Rerun's own decoder, and the errors of `--spawn` and `--rrd`.
#![cfg(feature = "viewer")]

mod common;

use common::{root, temp_dir};

use std::process::Command;

use navtwin::edges::viewer::{Destinations, contents, entities};
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;

/// Runs the first `seconds` of scenario `file` into `DIR/run.rrd` (in a
/// fresh folder `name`): the report, the folder and what Rerun reads back.
fn recorded(
    file: &str,
    seconds: f64,
    name: &str,
) -> (
    navtwin::run::report::Report,
    std::path::PathBuf,
    contents::Contents,
) {
    let mut scenario = Scenario::load(&root().join("scenarios").join(file)).expect("loads");
    scenario.duration = seconds;
    let dir = temp_dir(name);
    let rrd = dir.join("run.rrd");
    let destinations = Destinations {
        rrd: Some(rrd.clone()),
        ..Default::default()
    };
    let (report, _) = navtwin::edges::viewer::with_recorder(&scenario.name, &destinations, |r| {
        runner::run_recorded(&scenario, None, &mut [r])
    })
    .expect("runs");
    let found = contents::read(&rrd).expect("Rerun decodes it");
    (report, dir, found)
}

#[test]
fn a_recording_holds_the_world_the_poses_and_every_scan() {
    let (report, dir, found) = recorded("station_to_door_amcl.toml", 12.0, "viewer_rrd");
    assert!(
        !dir.join("run.rrd.partial").exists(),
        "the partial file is renamed"
    );
    let (rows, statics) = (&found.rows, &found.statics);

    for entity in [
        entities::WALLS,
        entities::GRID,
        entities::LANDMARKS,
        entities::FIELD_MAGNITUDE,
        "robot",
    ] {
        assert!(
            statics.iter().any(|s| s == entity),
            "static {entity} in {statics:?}"
        );
    }
    // Poses at 10 Hz from t = 0 to the end, inclusive.
    let poses = (report.simulated_s / 0.1 + 1e-6).floor() as usize + 1;
    for entity in [entities::TRUTH, entities::ODOM, entities::ESTIMATE] {
        assert_eq!(rows.get(entity), Some(&poses), "{entity} rows");
    }
    // Every scan the robot published, from both poses.
    assert!(
        report.messages.scan >= 55,
        "5 Hz for 12 s: {}",
        report.messages.scan
    );
    for entity in [entities::SCAN_TRUTH, entities::SCAN_ESTIMATE] {
        assert_eq!(
            rows.get(entity).copied(),
            Some(report.messages.scan as usize),
            "{entity}"
        );
    }
    // The readings in pieces of 10 s: 0–10 s and 10–12 s.
    assert_eq!(found.count_under(entities::FIELD_READINGS), 2, "{rows:?}");
    assert!(report.messages.magnetic_field >= 115, "10 Hz for 12 s");
    for entity in [
        entities::PLAN_PATH,
        entities::PLAN_CORNERS,
        entities::PLAN_EXPANDED,
        entities::PARTICLES,
        entities::COVARIANCE,
        entities::EVENTS,
    ] {
        assert!(
            rows.get(entity).is_some_and(|&n| n > 0),
            "{entity} in {rows:?}"
        );
    }
    assert_eq!(
        found.rows_of(entities::SERIES_ERROR),
        poses,
        "error at 10 Hz"
    );
    for entity in [
        entities::SERIES_WHEELS,
        entities::SERIES_COMMAND,
        entities::SERIES_FIELD,
    ] {
        assert!(
            rows.get(entity).is_some_and(|&n| n > 10),
            "{entity} in {rows:?}"
        );
    }
    assert!(
        rows.keys().any(|k| k.starts_with("robot/truth/trail/")),
        "the trail is logged"
    );
}

#[test]
fn spawn_without_a_viewer_on_path_is_a_clear_error_before_the_run() {
    let empty = temp_dir("viewer_no_path");
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .env("PATH", &empty)
        .args(["run", "scenarios/station_to_door_amcl.toml", "--spawn"])
        .output()
        .expect("navtwin runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--spawn: no `rerun` viewer found on PATH"),
        "{stderr}"
    );
    assert!(stderr.contains("pip install rerun-sdk==0.36.*"), "{stderr}");
    assert!(
        out.stdout.is_empty(),
        "nothing ran: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn an_rrd_in_a_missing_folder_is_a_clear_error_before_the_run() {
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args([
            "run",
            "scenarios/station_to_door_amcl.toml",
            "--rrd",
            "no/such/folder/run.rrd",
        ])
        .output()
        .expect("navtwin runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no/such/folder/run.rrd"), "{stderr}");
    assert!(stderr.contains("folder does not exist"), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing ran");
}

#[test]
fn connect_rejects_an_address_that_is_not_a_viewer() {
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args([
            "run",
            "scenarios/station_to_door_amcl.toml",
            "--connect",
            "ftp://example",
        ])
        .output()
        .expect("navtwin runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--connect ftp://example"), "{stderr}");
}

#[test]
fn connect_to_an_address_where_no_viewer_listens_is_a_clear_error_before_the_run() {
    // Bind a port, then free it: nothing listens there now.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args([
            "run",
            "scenarios/station_to_door_amcl.toml",
            "--connect",
            &url,
        ])
        .output()
        .expect("navtwin runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("no viewer listening at 127.0.0.1:{port}")),
        "{stderr}"
    );
    assert!(out.stdout.is_empty(), "nothing ran");
}

#[test]
fn the_online_map_is_shown_at_its_solves_and_after_the_last() {
    let mut scenario =
        Scenario::load(&root().join("scenarios/survey_lawnmower.toml")).expect("loads");
    scenario.duration = 45.0;
    scenario.mission.mapping = Some(
        toml::from_str("model = \"reduced-rank\"\nbasis = 200\nsolve_every = 20.0")
            .expect("[mapping]"),
    );
    let dir = temp_dir("viewer_gp");
    let rrd = dir.join("run.rrd");
    let destinations = Destinations {
        rrd: Some(rrd.clone()),
        ..Default::default()
    };
    let done = navtwin::edges::viewer::with_recorder(&scenario.name, &destinations, |r| {
        navtwin::run::survey::survey(&scenario, &mut [r])
    })
    .expect("runs");
    let map = done.online_map().expect("online map");
    assert_eq!(map.solves, 3, "at 20 s, 40 s and the end");
    let found = contents::read(&rrd).expect("Rerun decodes it");
    // Images at most every 30 s: the solve at 20 s, not the one at 40 s,
    // and the final map at 45 s.
    for entity in [entities::FIELD_GP_MEAN, entities::FIELD_GP_STD] {
        assert_eq!(found.rows_of(entity), 2, "{entity}");
    }
}

#[test]
fn a_fleets_recording_draws_every_robot_under_its_name_and_the_world_once() {
    let (report, dir, found) = recorded("fleet_face_to_face.toml", 6.0, "viewer_fleet");
    let rows = &found.rows;
    let poses = (report.simulated_s / 0.1 + 1e-6).floor() as usize + 1;
    for robot in ["tb3_0", "tb3_1"] {
        for entity in [
            format!("robot/{robot}/truth"),
            format!("robot/{robot}/estimate"),
        ] {
            assert_eq!(rows.get(&entity), Some(&poses), "{entity} in {rows:?}");
        }
        for entity in [
            format!("lidar/{robot}/scan/truth"),
            format!("plan/{robot}/path"),
            format!("series/error/{robot}"),
            format!("series/cmd_vel/{robot}"),
        ] {
            assert!(
                rows.get(&entity).is_some_and(|&n| n > 0),
                "{entity} in {rows:?}"
            );
        }
    }
    // The world is drawn once, by the first robot's recorder.
    assert!(found.statics.iter().any(|s| s == entities::WALLS));
    for lone in [
        entities::TRUTH,
        entities::SCAN_TRUTH,
        entities::SERIES_ERROR,
    ] {
        assert!(rows.get(lone).is_none(), "{lone} in a fleet's recording");
    }
    let _ = std::fs::remove_dir_all(dir);
}
