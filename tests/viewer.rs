//! Rerun recordings: an `.rrd` written for a short run and read back with
//! Rerun's own decoder, and the errors of `--spawn` and `--rrd`.

mod common;

use common::{root, temp_dir};

use std::collections::BTreeMap;
use std::io::BufReader;
use std::process::Command;

use navtwin::scenario::{Scenario, runner};
use navtwin::viewer::{Destinations, entities};
use re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

/// Rows logged on the timeline (not static) per entity path, and the static
/// entity paths, decoded from an `.rrd`.
fn decode(path: &std::path::Path) -> (BTreeMap<String, usize>, Vec<String>) {
    let file = std::fs::File::open(path).expect("the recording exists");
    let mut rows = BTreeMap::new();
    let mut statics = Vec::new();
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        let LogMsg::ArrowMsg(store, arrow) = msg.expect("decodes") else {
            continue;
        };
        if store.is_blueprint() {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
        let entity = chunk
            .entity_path()
            .to_string()
            .trim_start_matches('/')
            .to_string();
        if chunk.is_static() {
            statics.push(entity);
        } else {
            *rows.entry(entity).or_default() += chunk.num_rows();
        }
    }
    (rows, statics)
}

#[test]
fn a_recording_holds_the_world_the_poses_and_every_scan() {
    let mut scenario =
        Scenario::load(&root().join("scenarios/station_to_door_amcl.toml")).expect("loads");
    scenario.duration = 12.0;
    let dir = temp_dir("viewer_rrd");
    let rrd = dir.join("run.rrd");
    let destinations = Destinations {
        rrd: Some(rrd.clone()),
        ..Default::default()
    };
    let (report, _) = navtwin::viewer::with_recorder(&scenario.name, &destinations, |r| {
        runner::run_recorded(&scenario, None, &mut [r])
    })
    .expect("runs");
    assert!(
        !dir.join("run.rrd.partial").exists(),
        "the partial file is renamed"
    );
    let (rows, statics) = decode(&rrd);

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
    let readings = rows
        .keys()
        .filter(|k| k.starts_with(entities::FIELD_READINGS))
        .count();
    assert_eq!(
        readings as u64, report.messages.magnetic_field,
        "one point per reading"
    );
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
    for series in [
        "error/position_m",
        "error/heading_rad",
        "wheels/left",
        "cmd_vel/linear",
        "field/bz",
    ] {
        let entity = format!("series/{series}");
        assert!(
            rows.get(&entity).is_some_and(|&n| n > 10),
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
