//! The services against a robot over a rosbridge link: `navtwin drive`
//! against `navtwin serve` in another process, directly and through a
//! proxy that delays, reorders, drops and cuts; each bounded in time, on
//! loopback.

mod common;

use common::interop::{Served, clients, scenario_with};
use common::{navtwin, number as f, root, temp_dir};
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn report(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("report")).expect("JSON")
}

/// `navtwin drive --robot URL SCENARIO ARGS...`, bounded in time.
fn drive(url: &str, scenario: &Path, args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args(["drive", "--robot", url])
        .arg(scenario)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("drive starts");
    let end = Instant::now() + Duration::from_secs(180);
    while child.try_wait().expect("wait").is_none() {
        assert!(Instant::now() < end, "the drive hung");
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().expect("output")
}

/// The bad-network proxy in front of `upstream`; its URL, and the child.
fn proxy(
    upstream: &str,
    latency: f64,
    jitter: f64,
    drop: f64,
    cut: (f64, f64),
) -> (String, Child, Instant) {
    let mut child = Command::new(clients().join("venv/bin/python"))
        .arg(root().join("tests/interop/proxy.py"))
        .arg(upstream)
        .args([latency, jitter, drop, cut.0, cut.1].map(|v| v.to_string()))
        .arg("7")
        .stdout(Stdio::piped())
        .spawn()
        .expect("proxy starts");
    let mut line = String::new();
    BufReader::new(child.stdout.as_mut().unwrap())
        .read_line(&mut line)
        .expect("proxy speaks");
    let url = line
        .trim()
        .strip_prefix("listening ")
        .expect("a URL")
        .to_string();
    (url, child, Instant::now())
}

/// The served twin's true track: (time, x, y, forward speed, turn rate).
fn truth_track(log: &Path) -> Vec<[f64; 5]> {
    let text = std::fs::read_to_string(log.join("truth.csv")).expect("truth.csv");
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[4], v[6]]
        })
        .collect()
}

fn goal(r: &Value) -> &Value {
    &r["mission"]["goals"][0]
}

#[test]
fn a_drive_over_the_link_reaches_the_table_stops_for_the_box_and_agrees_with_the_twin_run() {
    let dir = temp_dir("drive-link");
    let (served_report, driven_report, twin_report) = (
        dir.join("served.json"),
        dir.join("driven.json"),
        dir.join("twin.json"),
    );
    let served = Served::start(
        &root().join("scenarios/robot_with_a_box.toml"),
        &["--speed", "2", "--report", served_report.to_str().unwrap()],
    );
    let scenario = root().join("scenarios/drive_station_to_table.toml");
    let out = drive(
        &served.url,
        &scenario,
        &[
            "--truth",
            "/navtwin/truth",
            "--report",
            driven_report.to_str().unwrap(),
        ],
    );
    let (status, log) = served.stop();
    assert!(status.success(), "{log}");
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let d = report(&driven_report);
    assert_eq!(goal(&d)["reached"], true, "{d}");
    assert!(f(&goal(&d)["final_error_m"]) <= 0.1, "{}", goal(&d));
    let events: Vec<&str> = d["mission"]["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap())
        .collect();
    assert!(
        events.contains(&"obstacle_stop") && events.contains(&"obstacle_cleared"),
        "{events:?}"
    );
    assert!(
        f(&d["mission"]["localization"]["max_m"]) <= 0.1,
        "AMCL converges: {}",
        d["mission"]["localization"]
    );
    assert_eq!(
        report(&served_report)["collisions"],
        0,
        "the served twin hit nothing"
    );
    assert_eq!(d["link"]["mounts_from_tf_static"], true);

    // The same services in-process, the box in their own timeline.
    let twin = scenario_with(
        &dir,
        "drive_station_to_table.toml",
        "[[timeline]]\nat = 0.0\nobstacle = \"box\"\nshape = \"box\"\nsize = [0.2, 0.2]\nx = 1.5\ny = -0.22\n\
         [[timeline]]\nat = 30.0\nobstacle = \"box\"\nremove = true",
    );
    let out = navtwin(&[
        "run",
        twin.to_str().unwrap(),
        "--report",
        twin_report.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let t = report(&twin_report);
    assert_eq!(goal(&t)["reached"], true);
    // A link has no common clock with the served run: the drive starts a
    // moment after it (so waits less at the box), and its commands take
    // effect a few milliseconds later. Plans come from slightly different
    // estimates. Tolerances for that: 5 cm of final error, 10 cm of plan
    // length, 5 s of arrival.
    let (fd, ft) = (f(&goal(&d)["final_error_m"]), f(&goal(&t)["final_error_m"]));
    assert!((fd - ft).abs() <= 0.05, "final errors {fd} vs {ft}");
    let (ld, lt) = (
        f(&goal(&d)["planned_length_m"]),
        f(&goal(&t)["planned_length_m"]),
    );
    assert!((ld - lt).abs() <= 0.10, "plans {ld} vs {lt} m");
    let (ad, at) = (f(&goal(&d)["time_s"]), f(&goal(&t)["time_s"]));
    assert!((ad - at).abs() <= 5.0, "arrivals {ad} vs {at} s");
    let _ = std::fs::remove_dir_all(dir);
}

/// A drive to the door through the proxy, returning its report, the served
/// twin's truth log folder and the proxy's cut times (Unix seconds).
fn through_proxy(
    name: &str,
    latency: f64,
    jitter: f64,
    drop: f64,
    cut: (f64, f64),
    expect_ok: bool,
) -> (Value, PathBuf, Vec<f64>, String) {
    let dir = temp_dir(name);
    let log = dir.join("served-log");
    let served = Served::start(
        &root().join("scenarios/robot_with_a_box.toml"),
        &["--log", log.to_str().unwrap(), "--duration", "60"],
    );
    let ready = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    let (url, mut proxy, _) = proxy(&served.url, latency, jitter, drop, cut);
    let scenario = scenario_with(&dir, "drive_station_to_table.toml", "");
    let text = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("to = \"table\"", "to = \"door\"");
    std::fs::write(&scenario, text).unwrap();
    let driven = dir.join("driven.json");
    let out = drive(
        &url,
        &scenario,
        &[
            "--truth",
            "/navtwin/truth",
            "--duration",
            "40",
            "--report",
            driven.to_str().unwrap(),
        ],
    );
    let _ = proxy.kill();
    let mut cuts = Vec::new();
    for line in BufReader::new(proxy.stdout.take().unwrap())
        .lines()
        .map_while(Result::ok)
    {
        if let Some(t) = line
            .split_whitespace()
            .last()
            .and_then(|t| t.parse::<f64>().ok())
        {
            cuts.push(t - ready);
        }
    }
    let _ = proxy.wait();
    let (status, served_log) = served.stop();
    assert!(status.success(), "{served_log}");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(
        out.status.success(),
        expect_ok,
        "{}\n{stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    let r = if expect_ok {
        report(&driven)
    } else {
        Value::Null
    };
    (r, log, cuts, stderr)
}

#[test]
fn through_a_slow_lossy_link_every_goal_is_still_reached_and_the_losses_are_counted() {
    let (r, log, _, _) = through_proxy("drive-lossy", 0.05, 0.02, 0.05, (0.0, 0.0), true);
    assert_eq!(goal(&r)["reached"], true, "{r}");
    assert!(f(&goal(&r)["final_error_m"]) <= 0.1, "{}", goal(&r));
    let link = &r["link"];
    let missing = f(&link["missing"]["/odom"]);
    let received = f(&link["received"]["/odom"]);
    let share = missing / (missing + received);
    assert!(
        (0.02..=0.09).contains(&share),
        "about 5 % of /odom missing, got {share:.3}: {link}"
    );
    assert!(
        f(&link["dropped_late"]["/imu"]) > 0.0,
        "jitter reorders /imu: {link}"
    );
    let track = truth_track(&log);
    assert!(track.iter().all(|s| s[1].is_finite()), "a truth log");
    let _ = std::fs::remove_dir_all(log.parent().unwrap());
}

#[test]
fn a_two_second_cut_holds_the_robot_and_the_drive_goes_on() {
    let (r, log, cuts, stderr) = through_proxy("drive-cut2", 0.0, 0.0, 0.0, (6.0, 2.0), true);
    assert_eq!(goal(&r)["reached"], true, "{r}");
    let outages = r["link"]["outages"].as_array().unwrap();
    assert_eq!(outages.len(), 1, "{outages:?}\n{stderr}");
    assert!(
        (1.2..=2.5).contains(&f(&outages[0]["duration_s"])),
        "{outages:?}"
    );
    // The cut, on the served twin's clock (speed 1 from its start).
    let (from, until) = (cuts[0], cuts[1]);
    let track = truth_track(&log);
    let at = |t: f64| track.iter().find(|s| s[0] >= t).copied().unwrap();
    let (p0, p1) = (at(from), at(from + 1.2));
    let coasted = (p1[1] - p0[1]).hypot(p1[2] - p0[2]);
    // The firmware's 0.5 s command timeout, braking from 0.1 m/s, and the
    // time the last command took to arrive: at most 7 cm.
    assert!(coasted <= 0.07, "moved {coasted:.3} m after the cut");
    let still = at(until - 0.2);
    assert!(
        still[3].abs() < 0.005 && still[4].abs() < 0.02,
        "standing before the link returns: {still:?}"
    );
    let _ = std::fs::remove_dir_all(log.parent().unwrap());
}

#[test]
fn a_thirty_second_cut_ends_the_drive_with_an_error_and_the_robot_stopped() {
    let (_, log, cuts, stderr) = through_proxy("drive-cut30", 0.0, 0.0, 0.0, (4.0, 30.0), false);
    assert!(
        stderr.contains("gave up") && stderr.contains("zero velocity"),
        "{stderr}"
    );
    let track = truth_track(&log);
    let last = track.last().unwrap();
    assert!(last[0] > cuts[0] + 5.0, "the served twin ran on");
    assert!(
        last[3].abs() < 0.005 && last[4].abs() < 0.02,
        "the robot stands: {last:?}"
    );
    let _ = std::fs::remove_dir_all(log.parent().unwrap());
}

#[test]
fn a_robot_clock_ahead_by_three_point_seven_seconds_is_estimated_within_fifty_ms() {
    let dir = temp_dir("drive-clock");
    let served = Served::start(
        &root().join("scenarios/robot_with_a_box.toml"),
        &["--clock", "wall", "--clock-offset", "3.7"],
    );
    let driven = dir.join("driven.json");
    let scenario = scenario_with(&dir, "drive_station_to_table.toml", "");
    let out = drive(
        &served.url,
        &scenario,
        &["--duration", "12", "--report", driven.to_str().unwrap()],
    );
    assert!(out.status.code().is_some_and(|c| c <= 1), "{out:?}");
    let r = report(&driven);
    let offset = f(&r["link"]["clock_offset_s"]);
    assert!((offset - 3.7).abs() <= 0.05, "estimated {offset} s");
    // Handled: the drive set off for the table on the robot's clock.
    assert!(f(&r["odometry_distance_m"]) > 0.2, "{r}");
    assert!(
        r["mission"]["events"][0]["what"]
            .as_str()
            .unwrap()
            .starts_with("planned"),
        "{r}"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_drive_input_is_named_and_an_absent_robot_is_a_clear_error() {
    let scenario = root().join("scenarios/drive_station_to_table.toml");
    let s = scenario.to_str().unwrap();
    for (args, says) in [
        (vec!["drive", "--robot", "http://x", s], "ws://"),
        (
            vec!["drive", "--robot", "ws://127.0.0.1:9/", s, "--give-up", "0"],
            "--give-up",
        ),
        (
            vec![
                "drive",
                "--robot",
                "ws://127.0.0.1:9/",
                s,
                "--ros-flavor",
                "ros9",
            ],
            "ros1 or ros2",
        ),
        (
            vec!["drive", "--robot", "ws://127.0.0.1:9/", s],
            "cannot reach the robot",
        ),
        (
            vec![
                "drive",
                "--robot",
                "ws://127.0.0.1:9/",
                "scenarios/brake_for_a_box.toml",
            ],
            "obstacles exist only in the twin",
        ),
    ] {
        let out = navtwin(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `navtwin magmap READINGS --world apartment --model reduced-rank --basis
/// 200 --at POINTS --json`: the map's MSE against the true field at the
/// points, summed over the three axes, µT².
fn map_mse(readings: &Path, points: &Path) -> f64 {
    let out = navtwin(&[
        "magmap",
        readings.to_str().unwrap(),
        "--world",
        "worlds/apartment.toml",
        "--model",
        "reduced-rank",
        "--basis",
        "200",
        "--at",
        points.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{out:?}");
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    v["truth"]["mse"].as_array().unwrap().iter().map(f).sum()
}

#[test]
fn a_survey_over_the_link_maps_as_well_as_the_in_process_survey() {
    let dir = temp_dir("drive-survey");
    let abs = |rel: &str| root().join(rel).display().to_string();
    let head = format!(
        "world = \"{}\"\nrobot = \"{}\"\nseed = 3\n",
        abs("worlds/apartment.toml"),
        abs("robots/turtlebot3_waffle_pi.urdf")
    );
    // The robot alone on the served side, with the survey's seed (so the
    // same sensor noise); the survey and its AMCL on the drive side.
    let robot = dir.join("robot.toml");
    std::fs::write(&robot, format!("{head}duration = 600.0\n")).unwrap();
    let area = [[-0.5, -0.8], [1.5, 0.6]];
    let survey = dir.join("survey.toml");
    std::fs::write(
        &survey,
        format!(
            "{head}duration = 60.0\n[localization]\nmethod = \"amcl\"\n\
             [survey]\nmode = \"lawnmower\"\nspeed = 0.1\nlane_spacing = 0.3\narea = {area:?}\n\
             [survey.calibration]\noffset_ut = [-1.4775, 0.8166, 0.0]\ngain = [1.0021, 0.9979, 1.0]\n"
        ),
    )
    .unwrap();
    let (link, local) = (dir.join("link.csv"), dir.join("local.csv"));
    let served = Served::start(&robot, &["--speed", "4"]);
    let out = drive(
        &served.url,
        &survey,
        &[
            "--truth",
            "/navtwin/truth",
            "--readings",
            link.to_str().unwrap(),
        ],
    );
    let (status, log) = served.stop();
    assert!(status.success(), "{log}");
    assert!(out.status.success(), "{out:?}");
    let out = navtwin(&[
        "survey",
        survey.to_str().unwrap(),
        "--out",
        local.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let rows = |p: &Path| std::fs::read_to_string(p).unwrap().lines().count() - 1;
    assert!(
        rows(&link) >= 550 && rows(&local) >= 550,
        "{} {}",
        rows(&link),
        rows(&local)
    );
    // Scored over the surveyed area, on a 0.1 m grid.
    let points = dir.join("area.csv");
    let mut text = String::from("x,y\n");
    for i in 0..=20 {
        for j in 0..=14 {
            let (x, y) = (area[0][0] + 0.1 * i as f64, area[0][1] + 0.1 * j as f64);
            text += &format!("{x:.2},{y:.2}\n");
        }
    }
    std::fs::write(&points, text).unwrap();
    let (over_link, in_process) = (map_mse(&link, &points), map_mse(&local, &points));
    // Over the link the poses the readings are taken at depend on the link's
    // timing (seen 27–38 µT² against 34.4 in process on this machine under
    // load), so the bound is one-sided: no worse than in process by a third.
    assert!(
        over_link <= 1.35 * in_process,
        "map MSE over the link {over_link:.3} µT² vs in process {in_process:.3} µT²"
    );
    let _ = std::fs::remove_dir_all(dir);
}
