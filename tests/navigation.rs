//! Go to destination: the follower, the obstacle stop, the modes, and the
//! shipped scenarios with their expectations.

mod common;

use common::{root, temp_dir};

use navtwin::base::pose::{Pose2, angle_diff};
use navtwin::msg::Message;
use navtwin::robot::interface::RobotInterface;
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;
use navtwin::services::control::event::EventKind;
use navtwin::services::control::rotate_then_drive::{
    FollowState, RotateThenDrive, RotateThenDriveConfig,
};
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn every_shipped_scenario_meets_its_expectations() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "{} scenarios", files.len());
    for file in files {
        let scenario = Scenario::load(&file).expect("loads");
        let report = runner::run(&scenario, None).expect("runs");
        assert!(report.passed(), "{}", report.verdict_line());
    }
}

/// Drives the follower on the simulator with odometry as the pose, recording
/// (target index, state, true yaw) at every odometry message.
fn follow(corners: Vec<(f64, f64)>, seconds: f64) -> (Vec<(usize, FollowState, f64)>, Pose2) {
    let world = common::square_room(6.0);
    let mut sim = common::simulator(&world, Pose2::default(), 21);
    let mut follower = RotateThenDrive::new(RotateThenDriveConfig::default());
    follower.set_path(corners);
    let mut trace = Vec::new();
    let mut inbox = Vec::new();
    while sim.seconds() < seconds {
        sim.step();
        sim.take_messages(&mut inbox);
        for m in inbox.drain(..) {
            if let Message::Odom(o) = m {
                let cmd = follower.update(&o.pose.pose.to_pose2());
                sim.send_command(cmd);
                trace.push((
                    follower.target_index(),
                    follower.state(),
                    sim.truth().pose.yaw,
                ));
            }
        }
    }
    (trace, sim.truth().pose)
}

#[test]
fn the_follower_reaches_every_corner_without_overshoot_or_dithering() {
    let corners = vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)];
    let (trace, end) = follow(corners.clone(), 80.0);
    assert_eq!(trace.last().expect("trace").1, FollowState::Arrived);
    assert!(end.x.hypot(end.y) < 0.05, "ended at {end:?}");
    for target in 1..corners.len() {
        let states: Vec<FollowState> = trace
            .iter()
            .filter(|t| t.0 == target)
            .map(|t| t.1)
            .collect();
        let mut changes: Vec<FollowState> = states.clone();
        changes.dedup();
        // Rotate once, then drive: never back and forth.
        let expected: &[FollowState] = if target + 1 == corners.len() {
            &[
                FollowState::Rotating,
                FollowState::Driving,
                FollowState::Arrived,
            ]
        } else {
            &[FollowState::Rotating, FollowState::Driving]
        };
        // A corner already straight ahead needs no rotation at all.
        assert!(
            changes == expected || changes == expected[1..],
            "corner {target}: {changes:?}"
        );
        // The heading the rotation aimed at, and how far past it the robot turned.
        let from = corners[target - 1];
        let to = corners[target];
        let aim = (to.1 - from.1).atan2(to.0 - from.0);
        let rotating: Vec<f64> = trace
            .iter()
            .filter(|t| t.0 == target && t.1 == FollowState::Rotating)
            .map(|t| t.2)
            .collect();
        let Some(&first) = rotating.first() else {
            continue;
        };
        let sign = angle_diff(aim, first).signum();
        let overshoot = trace
            .iter()
            .filter(|t| t.0 == target)
            .take_while(|t| t.1 != FollowState::Arrived)
            .map(|t| -sign * angle_diff(aim, t.2))
            .fold(0.0f64, f64::max);
        assert!(
            overshoot < 2f64.to_radians(),
            "corner {target}: overshoot {:.2}°",
            overshoot.to_degrees()
        );
    }
}

fn scenario_file(dir: &Path, body: &str) -> PathBuf {
    let path = dir.join("s.toml");
    let head = format!(
        "world = \"{}\"\nrobot = \"{}\"\n",
        root().join("worlds/empty_6x6.toml").display(),
        root().join("robots/turtlebot3_waffle_pi.urdf").display()
    );
    std::fs::write(&path, head + body).expect("write");
    path
}

#[test]
fn a_box_sliding_in_stops_the_robot_short_and_removing_it_releases_it() {
    let dir = temp_dir("box");
    // Where is the robot at 12 s on its way east? Run once without a box.
    let free = scenario_file(&dir, "duration = 12.0\n[[goals]]\nto = \"2.5,0\"\n");
    let at_12 = runner::run(&Scenario::load(&free).expect("loads"), None)
        .expect("runs")
        .final_truth
        .expect("the twin has a truth");
    let front = at_12.x + 0.069;
    let face = front + 0.6;
    let body = format!(
        "duration = 60.0\n[[goals]]\nto = \"2.5,0\"\n\
         [[timeline]]\nat = 12.0\nobstacle = \"box\"\nshape = \"box\"\nsize = [0.3, 0.3]\nx = {}\ny = 0.0\n\
         [[timeline]]\nat = 20.0\nobstacle = \"box\"\nremove = true\n",
        face + 0.15
    );
    let path = scenario_file(&dir, &body);
    let report = runner::run(&Scenario::load(&path).expect("loads"), None).expect("runs");
    let mission = report.mission.as_ref().expect("a mission");
    let stop = mission
        .events
        .iter()
        .find(|e| matches!(e.kind, EventKind::ObstacleStop { .. }))
        .expect("a stop");
    let clear = mission
        .events
        .iter()
        .find(|e| e.kind == EventKind::ObstacleCleared)
        .expect("released");
    assert!(
        stop.time > 12.0 && stop.time < 20.0,
        "stopped at {}",
        stop.time
    );
    assert!(
        clear.time >= 20.0 && clear.time < 20.5,
        "released at {}",
        clear.time
    );
    assert!(
        mission.min_clearance_m.unwrap() >= 0.3,
        "came within {:?} m",
        mission.min_clearance_m
    );
    assert!(mission.goals[0].outcome.reached, "{:?}", mission.goals[0]);
    assert_eq!(report.collisions, Some(0));
}

#[test]
fn a_goal_in_manual_mode_is_refused_and_the_robot_stays_still() {
    let dir = temp_dir("manual");
    let path = scenario_file(
        &dir,
        "duration = 6.0\nmode = \"manual\"\n[[timeline]]\nat = 1.0\ngo_to = \"corner_ne\"\n",
    );
    let report = runner::run(&Scenario::load(&path).expect("loads"), None).expect("runs");
    let mission = report.mission.as_ref().expect("a mission");
    assert!(
        mission
            .events
            .iter()
            .any(|e| e.kind == EventKind::ManualControlActive)
    );
    assert!(
        report.distance_m.unwrap() < 0.001,
        "moved {:?}",
        report.distance_m
    );
    assert_eq!(
        mission.states,
        vec![navtwin::services::control::navigator::NavState::Manual]
    );
}

#[test]
fn expectations_fail_when_they_should_and_say_why() {
    let dir = temp_dir("fail");
    let bin = env!("CARGO_BIN_EXE_navtwin");
    // Inside the wall: no path can end there, which is bad input (exit 2).
    let path = scenario_file(
        &dir,
        "duration = 5.0\n[[goals]]\nto = \"3.05,0\"\n[expect]\nreach_all_goals = true\n",
    );
    let out = Command::new(bin)
        .arg("run")
        .arg(&path)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("goals[0].to"));
    let cases = [
        (
            "duration = 2.0\n[[goals]]\nto = \"corner_ne\"\n[expect]\nreach_all_goals = true\ngoal_tolerance_m = 0.01\nmax_time_s = 1.0\n",
            "max_time_s",
        ),
        (
            "duration = 2.0\n[expect]\nexpect_event = [\"goal reached\"]\n[[timeline]]\nat = 0.5\nkey = \"stop\"\n",
            "never happened",
        ),
    ];
    for (body, needle) in cases {
        let path = scenario_file(&dir, body);
        let out = Command::new(bin)
            .arg("run")
            .arg(&path)
            .output()
            .expect("runs");
        let text = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{body}: {text} {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            text.contains("FAIL") && text.contains(needle),
            "{body}: {text}"
        );
    }
}

#[test]
fn several_scenarios_run_in_parallel_with_the_same_verdicts() {
    let bin = env!("CARGO_BIN_EXE_navtwin");
    let files = [
        "scenarios/manual_mode_refuses_goals.toml",
        "scenarios/station_to_door_bfs.toml",
    ];
    let run = |jobs: &str| {
        let out = Command::new(bin)
            .current_dir(root())
            .arg("run")
            .args(files)
            .args(["--jobs", jobs])
            .output()
            .expect("runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let one = run("1");
    assert_eq!(
        one.lines().filter(|l| l.starts_with("PASS")).count(),
        2,
        "{one}"
    );
    assert_eq!(one, run("2"));
}

#[test]
fn switching_to_manual_during_a_goal_stops_it() {
    let dir = temp_dir("switch");
    let path = scenario_file(
        &dir,
        "duration = 12.0\n[[goals]]\nto = \"2.5,0\"\n[[timeline]]\nat = 5.0\nmode = \"manual\"\n",
    );
    let report = runner::run(&Scenario::load(&path).expect("loads"), None).expect("runs");
    let mission = report.mission.as_ref().expect("a mission");
    assert!(
        mission
            .events
            .iter()
            .any(|e| e.kind == EventKind::GoalCancelled { by_manual: true }),
        "{:?}",
        mission.events
    );
    assert!(!mission.goals[0].outcome.reached);
    // Stopped well short of the goal: 5 s at most 0.1 m/s, less the turn-up.
    let x = report.final_truth.unwrap().x;
    assert!(x < 0.55, "x {x}");
    use navtwin::services::control::navigator::NavState;
    assert_eq!(mission.states.last(), Some(&NavState::Manual));
}
