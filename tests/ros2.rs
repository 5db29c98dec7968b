//! The twin on a ROS 2 graph (`navtwin serve --ros2`), read, driven and
//! called by Eclipse Cyclone DDS (`cyclonedds` from PyPI, the DDS under
//! rmw_cyclonedds_cpp) acting as ROS 2 nodes would, with IDL types built
//! from the vendored `.msg` text (tests/interop/dds_checks.py); and a drive
//! over DDS. Every test runs inside a private network namespace of its own
//! (tests/interop/netns.sh), so no DDS packet leaves the machine.

mod common;

use common::interop::{dds_check, in_netns};
use common::{navtwin, number as f, report_without_timing, root, temp_dir};
use serde_json::Value;
use std::path::Path;
use std::time::Duration;

const LIMIT: Duration = Duration::from_secs(150);

#[test]
fn a_late_reliable_transient_local_reader_gets_map_and_tf_static_at_once() {
    let r = dds_check(&["latched"], LIMIT);
    assert_eq!(r["ok"], true, "{r}");
    // Readers made 3 s after the twin is up: the samples are history.
    assert!(
        f(&r["map_after_s"]) < 2.0 && f(&r["tf_static_after_s"]) < 2.0,
        "{r}"
    );
    assert_eq!(
        (r["map_width"].as_u64(), r["map_height"].as_u64()),
        (Some(120), Some(106))
    );
    assert_eq!(r["tf_static_transforms"], 7, "{r}");
}

#[test]
fn a_best_effort_reader_gets_360_beam_scans_at_5_hz_and_clock_advances() {
    let r = dds_check(&["scan"], LIMIT);
    assert_eq!(r["ok"], true, "{r}");
    assert!(r["scans"].as_u64().unwrap() >= 10, "{r}");
    assert_eq!(r["ranges_per_scan"], serde_json::json!([360]));
    assert!((f(&r["rate_hz"]) - 5.0).abs() < 0.3, "{r}");
    assert!(
        r["zero_ranges"].as_u64().unwrap() > 0,
        "0.0 is no return: {r}"
    );
    let c = dds_check(&["clock"], LIMIT);
    assert_eq!(c["ok"], true, "{c}");
    assert!(
        f(&c["clock_span_s"]) >= 1.9 && c["clock_not_increasing"] == 0,
        "{c}"
    );
}

#[test]
fn an_initialpose_as_rviz2_sends_it_starts_amcl_over_there() {
    let r = dds_check(&["initialpose"], LIMIT);
    assert_eq!(r["ok"], true, "{r}");
    assert!(f(&r["moved_m"]) >= 0.15 && f(&r["off_m"]) <= 0.25, "{r}");
}

#[test]
fn cmd_vel_in_manual_mode_moves_odom_half_a_metre_as_twist_and_stamped() {
    for stamped in [false, true] {
        let args: &[&str] = if stamped {
            &["cmd_vel", "--stamped"]
        } else {
            &["cmd_vel"]
        };
        let r = dds_check(args, LIMIT);
        assert_eq!(r["ok"], true, "{r}");
        assert!((f(&r["moved_m"]) - 0.5).abs() <= 0.025, "0.5 m ± 5 %: {r}");
        let ty = if stamped { "TwistStamped" } else { "Twist" };
        assert_eq!(r["cmd_vel_type"], format!("geometry_msgs/msg/{ty}"));
    }
}

#[test]
fn a_goal_pose_in_auto_mode_brings_the_robot_to_the_table() {
    let r = dds_check(&["goal_pose", "--speed", "6"], LIMIT);
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(
        r["states"].as_array().unwrap().last().unwrap(),
        "arrived",
        "{r}"
    );
    assert!(f(&r["off_m"]) <= 0.1, "{r}");
}

#[test]
fn go_to_and_cancel_over_rq_rr_with_cyclones_request_header() {
    let r = dds_check(&["service"], LIMIT);
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(r["go_to_accepted"], true, "{r}");
    assert_eq!(r["reply_client_guid"], r["client_guid"]);
    assert_eq!(r["reply_sequence_number"], r["sequence_number"]);
    assert_eq!(r["cancel_success"], true, "{r}");
}

#[test]
fn ros_discovery_info_names_the_bringup_nodes_in_humble_and_jazzy_layouts() {
    for args in [
        vec!["discovery"],
        vec![
            "discovery",
            "--gid-size",
            "16",
            "--serve-arg=--ros2-distro=jazzy",
        ],
    ] {
        let r = dds_check(&args, LIMIT);
        assert_eq!(r["ok"], true, "{r}");
        let nodes = r["nodes"].as_object().expect("nodes");
        for name in [
            "turtlebot3_node",
            "robot_state_publisher",
            "map_server",
            "amcl",
            "navtwin",
            "hlds_laser_publisher",
        ] {
            assert!(nodes.contains_key(name), "{name}: {r}");
        }
        // turtlebot3_node takes /cmd_vel and writes odom, imu, magnetic
        // field, joint states and tf.
        assert_eq!(nodes["turtlebot3_node"]["readers"], 1, "{r}");
        assert_eq!(nodes["turtlebot3_node"]["writers"], 5, "{r}");
    }
}

#[test]
fn a_dds_served_session_replayed_headless_gives_the_same_report() {
    let dir = temp_dir("ros2-replay");
    let (inputs, served, replayed) = (
        dir.join("inputs.jsonl"),
        dir.join("served.json"),
        dir.join("replayed.json"),
    );
    let record = format!("--serve-arg=--record-inputs={}", inputs.display());
    let report = format!("--serve-arg=--report={}", served.display());
    let r = dds_check(&["cmd_vel", "--duration", "14", &record, &report], LIMIT);
    assert_eq!(r["ok"], true, "{r}");
    let recorded = std::fs::read_to_string(&inputs).expect("inputs recorded");
    for kind in ["set_mode", "cmd_vel", "end"] {
        assert!(recorded.contains(kind), "{kind} recorded:\n{recorded}");
    }
    let out = navtwin(&[
        "run",
        "scenarios/live_apartment.toml",
        "--inputs",
        inputs.to_str().unwrap(),
        "--report",
        replayed.to_str().unwrap(),
    ]);
    assert!(out.status.code().is_some_and(|c| c <= 1), "{out:?}");
    assert_eq!(
        report_without_timing(&served),
        report_without_timing(&replayed),
        "the DDS-served run and its headless replay differ"
    );
}

#[test]
fn a_drive_over_dds_reaches_the_table_against_a_twin_served_on_dds_alone() {
    let dir = temp_dir("ros2-drive");
    let (served, driven) = (dir.join("served.json"), dir.join("driven.json"));
    let bin = env!("CARGO_BIN_EXE_navtwin");
    // Both in one namespace: the twin on DDS alone, the drive found it there.
    let script = format!(
        "{bin} serve scenarios/robot_with_a_box.toml --ros2 --no-rosbridge --speed 2 \
         --report {served} > {dir}/serve.log 2>&1 & S=$!; \
         {bin} drive --ros2 scenarios/drive_station_to_table.toml --truth /navtwin/truth \
         --report {driven} > {dir}/drive.log 2>&1; R=$?; \
         kill -INT $S; wait $S; T=$?; cat {dir}/drive.log; echo serve=$T drive=$R; \
         [ $R -eq 0 ] && [ $T -eq 0 ]",
        served = served.display(),
        driven = driven.display(),
        dir = dir.display(),
    );
    let out = in_netns(Path::new("sh"), &["-c", &script], Duration::from_secs(240));
    let log = String::from_utf8_lossy(&out.stdout);
    let d: Value =
        serde_json::from_str(&std::fs::read_to_string(&driven).expect("report")).expect("JSON");
    let goal = &d["mission"]["goals"][0];
    assert_eq!(goal["reached"], true, "{log}");
    assert!(f(&goal["final_error_m"]) <= 0.1, "{goal}");
    assert!(
        f(&d["mission"]["localization"]["max_m"]) <= 0.1,
        "AMCL converges: {log}"
    );
    let received = &d["link"]["received"];
    for topic in [
        "/scan",
        "/odom",
        "/imu",
        "/tf_static",
        "/clock",
        "/navtwin/truth",
    ] {
        assert!(
            received[topic].as_u64().unwrap_or(0) > 0,
            "{topic}: {received}"
        );
    }
    assert_eq!(d["link"]["url"], "ros2: domain 0");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(&served).expect("report")).expect("JSON");
    assert_eq!(s["collisions"], 0, "the served twin hit nothing");
}

#[test]
fn bad_ros2_flags_and_variables_are_named() {
    let live = "scenarios/live_apartment.toml";
    for (args, env, says) in [
        (
            vec!["serve", live, "--domain", "3"],
            None,
            "--domain: only with --ros2",
        ),
        (
            vec!["serve", live, "--no-rosbridge"],
            None,
            "--no-rosbridge: only with --ros2",
        ),
        (
            vec!["serve", live, "--ros2", "--domain", "300"],
            None,
            "domain 300",
        ),
        (
            vec!["serve", live, "--ros2", "--ros2-distro", "foxy"],
            None,
            "--ros2-distro foxy",
        ),
        (
            vec!["serve", live, "--ros2", "--no-rosbridge", "--http"],
            None,
            "--http",
        ),
        (
            vec!["serve", live, "--ros2"],
            Some(("ROS_DOMAIN_ID", "abc")),
            "ROS_DOMAIN_ID=abc",
        ),
        (
            vec!["serve", live, "--ros2"],
            Some(("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")),
            "ROS_AUTOMATIC_DISCOVERY_RANGE=OFF",
        ),
        (vec!["drive", live], None, "--robot"),
        (
            vec!["drive", live, "--ros2", "--robot", "ws://127.0.0.1:9/"],
            None,
            "not with --ros2",
        ),
    ] {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_navtwin"));
        cmd.current_dir(root()).args(&args);
        if let Some((k, v)) = env {
            cmd.env(k, v);
        }
        let out = cmd.output().expect("runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
