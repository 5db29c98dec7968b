//! A fleet on the wire: `navtwin serve` of a `[[robots]]` scenario puts
//! each robot under its name (rosbridge and DDS), with one `/map` and one
//! `/clock`; each robot takes the commands on its own topics, what clients
//! did is recorded robot by robot and replays headless, and `navtwin drive`
//! drives one robot of the fleet. A fleet's bag holds every robot. Clients
//! no one here wrote: roslibpy, Cyclone DDS, rosbags and mcap-ros2-support.

mod common;

use std::path::{Path, PathBuf};
use std::time::Duration;

use common::interop::{Served, dds_check, python};
use common::{navtwin, number, report_without_timing, root, temp_dir};
use serde_json::Value;

const MINUTE: Duration = Duration::from_secs(60);

/// Two robots in the apartment, both in manual mode.
fn pair() -> PathBuf {
    root().join("scenarios/fleet_pair_by_hand.toml")
}

fn report(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("a report")).expect("JSON")
}

/// Each robot's true distance driven, from a fleet's report, by name.
fn driven(r: &Value) -> Vec<(String, f64)> {
    r["fleet"]["robots"]
        .as_array()
        .expect("a fleet's robots")
        .iter()
        .map(|m| {
            (
                m["name"].as_str().unwrap().to_string(),
                number(&m["distance_m"]),
            )
        })
        .collect()
}

#[test]
fn roslibpy_drives_tb3_1_alone_and_the_session_replays_headless() {
    let dir = temp_dir("fleet-roslibpy");
    let (inputs, served_report, replayed) = (
        dir.join("inputs.jsonl"),
        dir.join("served.json"),
        dir.join("replayed.json"),
    );
    let served = Served::start(
        &pair(),
        &[
            "--speed",
            "2",
            "--duration",
            "60",
            "--record-inputs",
            inputs.to_str().unwrap(),
            "--report",
            served_report.to_str().unwrap(),
        ],
    );
    let port = served.port.to_string();
    let r = python("roslibpy_fleet.py", &["127.0.0.1", &port, "2"], 2 * MINUTE);
    let (status, log) = served.wait();
    assert!(status.success(), "{log}");
    let moved = (
        number(&r["moved_m"]["tb3_1"]),
        number(&r["moved_m"]["tb3_0"]),
    );
    assert!((moved.0 - 0.5).abs() <= 0.025 && moved.1 <= 0.002, "{r}");
    assert_eq!(
        r["tb3_1_frames"],
        serde_json::json!(["map", "tb3_1/base_footprint", "tb3_1/odom"]),
        "{r}"
    );

    // What each robot was sent is recorded as its own.
    let recorded = std::fs::read_to_string(&inputs).expect("inputs recorded");
    for line in [
        r#""robot":"tb3_0","input":{"set_mode":{"auto":true}}"#,
        r#""robot":"tb3_1","input":{"cmd_vel""#,
        r#""robot":"tb3_0","input":{"cmd_vel""#,
        r#""robot":"tb3_1","input":"read_field""#,
    ] {
        assert!(recorded.contains(line), "{line} recorded:\n{recorded}");
    }
    let served_json = report(&served_report);
    let by_robot = driven(&served_json);
    assert_eq!(by_robot[0].0, "tb3_0");
    assert!(
        by_robot[0].1 <= 0.002 && (by_robot[1].1 - 0.5).abs() <= 0.03,
        "{by_robot:?}"
    );

    // The same inputs headless, at their times: the same run.
    let out = navtwin(&[
        "run",
        pair().to_str().unwrap(),
        "--inputs",
        inputs.to_str().unwrap(),
        "--report",
        replayed.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        report_without_timing(&served_report),
        report_without_timing(&replayed),
        "the served fleet and its headless replay differ"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_fleets_one_reset_restarts_every_robot() {
    let served = Served::start(&pair(), &["--speed", "2"]);
    let port = served.port.to_string();
    let r = python(
        "roslibpy_fleet.py",
        &["127.0.0.1", &port, "2", "RESET"],
        MINUTE,
    );
    let (status, log) = served.stop();
    assert!(status.success(), "{log}");
    assert!(number(&r["driven_m"]) >= 0.2, "{r}");
    for robot in ["tb3_0", "tb3_1"] {
        assert!(number(&r["after_reset_m"][robot]) <= 0.01, "{r}");
    }
}

#[test]
fn navtwin_drive_takes_one_robot_of_a_served_fleet_to_the_table_and_leaves_the_other() {
    let dir = temp_dir("fleet-drive");
    let (served_report, driven_report) = (dir.join("served.json"), dir.join("driven.json"));
    let served = Served::start(
        &pair(),
        &["--speed", "3", "--report", served_report.to_str().unwrap()],
    );
    let out = navtwin(&[
        "drive",
        "--robot",
        &served.url,
        "--namespace",
        "tb3_0",
        "--truth",
        "/tb3_0/navtwin/truth",
        "--duration",
        "75",
        "scenarios/drive_station_to_table.toml",
        "--report",
        driven_report.to_str().unwrap(),
    ]);
    let (status, log) = served.stop();
    assert!(status.success(), "{log}");
    assert!(out.status.success(), "{out:?}");
    let d = report(&driven_report);
    let goal = &d["mission"]["goals"][0];
    assert_eq!(goal["reached"], true, "{d}");
    assert!(number(&goal["final_error_m"]) <= 0.1, "{goal}");
    assert_eq!(d["link"]["mounts_from_tf_static"], true, "{d}");
    let s = report(&served_report);
    let by_robot = driven(&s);
    assert!(
        by_robot[0].1 >= 3.0 && by_robot[1].1 <= 0.002,
        "tb3_0 drove to the table, tb3_1 stayed: {by_robot:?}"
    );
    assert_eq!(s["fleet"]["robot_contacts"], 0, "{s}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn on_dds_each_robot_is_under_its_name_and_its_cmd_vel_moves_it_alone() {
    let r = dds_check(&["fleet"], 2 * MINUTE);
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(r["scan_frames"]["tb3_0"], "tb3_0/base_scan", "{r}");
    assert_eq!(r["map_frame"], "map", "{r}");
    assert!(number(&r["moved_m"]["tb3_0"]) <= 0.002, "{r}");
    // ros_discovery_info: each robot's bringup nodes under its name.
    let nodes = r["nodes"].to_string();
    for node in [
        "/tb3_0/turtlebot3_node",
        "/tb3_1/turtlebot3_node",
        "/tb3_1/amcl",
    ] {
        assert!(nodes.contains(node), "{node}: {r}");
    }
}

#[test]
fn a_fleets_bag_and_log_hold_every_robot_under_its_name_and_one_map_and_clock() {
    let dir = temp_dir("fleet-bag");
    let (bag, log, json) = (dir.join("fleet.mcap"), dir.join("log"), dir.join("r.json"));
    let out = navtwin(&[
        "run",
        "scenarios/fleet_face_to_face.toml",
        "--mcap",
        bag.to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
        "--report",
        json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    // The log: the first robot's streams at its top, the others' each in
    // the folder of its name; each truth ends where the report says.
    let report = report(&json);
    for (k, folder) in [(0, log.clone()), (1, log.join("tb3_1"))] {
        let scans = std::fs::read_to_string(folder.join("scan.csv")).expect("scan.csv");
        assert_eq!(scans.lines().count(), 301, "a header and 300 scans");
        let truth = std::fs::read_to_string(folder.join("truth.csv")).expect("truth.csv");
        let last: Vec<f64> = truth
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect();
        let end = &report["fleet"]["robots"][k]["final_truth"];
        assert!(
            (last[1] - number(&end["x"])).abs() < 1e-4
                && (last[2] - number(&end["y"])).abs() < 1e-4,
            "robot {k}: {last:?} against {end}"
        );
    }
    let r = python("bags.py", &["topics", bag.to_str().unwrap()], MINUTE);
    let counts = &r["counts"]["rosbags"];
    assert_eq!(counts, &r["counts"]["mcap_ros2"], "the two readers agree");
    // 60 s: the LDS-01's 5 Hz, /clock's 100 Hz.
    assert_eq!(
        (&counts["/map"], &counts["/clock"]),
        (&1.into(), &6000.into())
    );
    for robot in ["tb3_0", "tb3_1"] {
        assert_eq!(counts[format!("/{robot}/scan")], 300, "{r}");
        assert_eq!(counts[format!("/{robot}/tf_static")], 1, "{r}");
        assert_eq!(
            r["frames"][format!("/{robot}/scan")],
            format!("{robot}/base_scan")
        );
        let tf = r["frames"][format!("/{robot}/tf")].to_string();
        assert!(
            tf.contains(&format!(r#"["{robot}/odom","{robot}/base_footprint"]"#)),
            "{tf}"
        );
    }
    for lone in ["/scan", "/odom", "/tb3_0/map", "/tb3_1/clock"] {
        assert!(counts.get(lone).is_none(), "{lone} in the bag: {r}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
