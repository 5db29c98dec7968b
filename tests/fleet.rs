//! Many robots in one simulated world: they collide with each other, each
//! LiDAR sees the others' bodies (and never its own), and each robot's noise
//! streams are its own.

mod common;

use navtwin::base::pose::Pose2;
use navtwin::msg::{Message, Twist};
use navtwin::robot::interface::RobotInterface;
use navtwin::sim::Simulator;
use navtwin::sim::config::SensorConfig;

/// A 6 m room with robot 0 at `a` and `tb3_1` at `b`.
fn pair(a: Pose2, b: Pose2, seed: u64) -> Simulator {
    let room = common::square_room(6.0);
    let mut sim = common::simulator(&room, a, seed);
    let index = sim
        .add_robot(
            "tb3_1",
            &common::waffle(),
            b,
            &SensorConfig::default(),
            seed,
        )
        .expect("a second robot joins");
    assert_eq!((index, sim.robot_count()), (1, 2));
    sim
}

/// Robot `i`'s messages so far.
fn messages(sim: &mut Simulator, i: usize) -> Vec<Message> {
    let mut out = Vec::new();
    sim.member(i).take_messages(&mut out);
    out
}

fn forward(speed: f64) -> Twist {
    let mut t = Twist::default();
    t.linear.x = speed;
    t
}

#[test]
fn two_robots_driven_at_each_other_collide_and_do_not_pass_through() {
    let mut sim = pair(
        Pose2::new(-1.0, 0.0, 0.0),
        Pose2::new(1.0, 0.0, std::f64::consts::PI),
        1,
    );
    for k in 0..150 {
        if k % 10 == 0 {
            // Commands at 2 Hz keep the drive's command timeout at bay.
            sim.member(0).send_command(forward(0.26));
            sim.member(1).send_command(forward(0.26));
        }
        sim.run_until((k + 1) as f64 * 0.05);
    }
    let (a, b) = (sim.rig(0).truth().pose, sim.rig(1).truth().pose);
    let footprint = &common::waffle().footprint;
    // Face to face, the fronts meet: the centres stay two front overhangs
    // apart (less the shells' small overlap the solver allows).
    assert!(a.x < b.x, "{a:?} {b:?}");
    assert!(
        b.x - a.x > 2.0 * footprint.max_x - 0.01,
        "passed into each other: {a:?} {b:?}"
    );
    for i in 0..2 {
        let c = sim.rig(i).contacts();
        assert!(
            c.collisions >= 1 && c.robot_collisions >= 1,
            "robot {i}: {c:?}"
        );
        assert!(c.max_penetration < 0.01, "robot {i}: {c:?}");
    }
}

#[test]
fn each_lidar_sees_the_other_robot_and_not_itself() {
    let mut sim = pair(Pose2::new(0.0, 0.0, 0.0), Pose2::new(1.2, 0.0, 0.0), 2);
    sim.run_until(0.5);
    let robot = common::waffle();
    let scan = |sim: &mut Simulator, i: usize| {
        messages(sim, i)
            .into_iter()
            .rev()
            .find_map(|m| match m {
                Message::Scan(s) => Some(s),
                _ => None,
            })
            .expect("a scan")
    };
    // Beam 0 looks forward: robot 0 sees tb3_1's back, 1.2 m + its rear
    // overhang from its own LiDAR.
    let ahead = scan(&mut sim, 0).ranges[0] as f64;
    let want = 1.2 + robot.footprint.min_x - robot.scan_mount.x;
    assert!((ahead - want).abs() < 0.03, "{ahead} vs {want}");
    // tb3_1 looks forward at the wall 3 m away from the origin; behind
    // it (beam 180) is robot 0's front.
    let s1 = scan(&mut sim, 1);
    let n = s1.ranges.len();
    let front = s1.ranges[0] as f64;
    let wall = 3.0 - 1.2 - robot.scan_mount.x;
    assert!((front - wall).abs() < 0.03, "{front} vs {wall}");
    let behind = s1.ranges[n / 2] as f64;
    let want = 1.2 + robot.scan_mount.x - robot.footprint.max_x;
    assert!((behind - want).abs() < 0.03, "{behind} vs {want}");
    // Alone in the room, robot 0 sees the wall 3 m ahead through where
    // tb3_1 stood: nothing of its own body is in any beam.
    let mut alone = common::simulator(&common::square_room(6.0), Pose2::new(0.0, 0.0, 0.0), 2);
    alone.run_until(0.5);
    let s = scan(&mut alone, 0);
    let ahead = s.ranges[0] as f64;
    assert!((ahead - (3.0 - robot.scan_mount.x)).abs() < 0.03, "{ahead}");
    // (A range of 0 is a beam without a return.)
    let nearest = s
        .ranges
        .iter()
        .copied()
        .filter(|r| *r > 0.0)
        .fold(f32::MAX, f32::min) as f64;
    assert!(nearest > 2.8, "a beam hit the robot itself: {nearest}");
}

#[test]
fn each_robot_draws_its_own_noise_and_the_first_is_the_lone_robots() {
    let start = Pose2::new(-1.0, 0.0, 0.0);
    let mut sim = pair(start, Pose2::new(1.0, 0.0, 0.0), 3);
    let mut alone = common::simulator(&common::square_room(6.0), start, 3);
    sim.run_until(2.0);
    alone.run_until(2.0);
    let field = |ms: &[Message]| -> Vec<f64> {
        ms.iter()
            .filter_map(|m| match m {
                Message::Mag(r) => Some(r.magnetic_field.x),
                _ => None,
            })
            .collect()
    };
    let (g0, g1) = (field(&messages(&mut sim, 0)), field(&messages(&mut sim, 1)));
    let lone = field(&messages(&mut alone, 0));
    // Both stand still, heading the same way in the Earth's field alone:
    // their magnetometers differ by their noise, each its own.
    assert_eq!(g0.len(), g1.len());
    assert!(g0.len() >= 20, "{}", g0.len());
    assert!(g0.iter().zip(&g1).filter(|(a, b)| a != b).count() > 10);
    // The first robot is the lone robot's, stream for stream.
    assert_eq!(g0, lone);
}

#[test]
fn a_robot_joins_only_before_the_world_starts_and_with_a_name() {
    let room = common::square_room(6.0);
    let mut sim = common::simulator(&room, Pose2::default(), 1);
    let robot = common::waffle();
    let sensors = SensorConfig::default();
    let err = sim
        .add_robot("", &robot, Pose2::new(1.0, 0.0, 0.0), &sensors, 1)
        .unwrap_err();
    assert!(err.to_string().contains("name"), "{err}");
    sim.step();
    let err = sim
        .add_robot("tb3_1", &robot, Pose2::new(1.0, 0.0, 0.0), &sensors, 1)
        .unwrap_err();
    assert!(err.to_string().contains("tb3_1"), "{err}");
}

/// The shipped fleet scenario `file` with `edit` applied.
fn scenario_of(file: &str, edit: impl Fn(String) -> String) -> navtwin::run::scenario::Scenario {
    let path = common::root().join("scenarios").join(file);
    let text = edit(std::fs::read_to_string(&path).expect("the fleet scenario"));
    navtwin::run::scenario::Scenario::from_text(&path, &text).expect("it parses")
}

/// The face-to-face scenario with `edit` applied.
fn fleet_scenario(edit: impl Fn(String) -> String) -> navtwin::run::scenario::Scenario {
    scenario_of("fleet_face_to_face.toml", edit)
}

fn without_timing(r: &navtwin::run::report::Report) -> serde_json::Value {
    let mut v = serde_json::to_value(r).expect("JSON");
    v.as_object_mut().expect("object").remove("timing");
    v
}

#[test]
fn two_robots_sent_at_each_other_down_an_aisle_both_stop_short_of_contact() {
    let scenario = fleet_scenario(|t| t);
    let r = navtwin::run::runner::run(&scenario, None).expect("runs");
    let f = r.fleet.as_ref().expect("a fleet report");
    assert_eq!(f.robots.len(), 2);
    assert_eq!(f.robot_contacts, 0, "{f:?}");
    let gap = f.min_separation_m.expect("a separation");
    assert!(gap > 0.1, "closest {gap} m");
    for m in &f.robots {
        // Each drove towards the other, saw it, stopped and waits.
        assert!(m.distance_m > 1.5, "{}: {} m", m.name, m.distance_m);
        assert!(m.mission.stop_events >= 1, "{}", m.name);
        assert_eq!(m.collisions, 0, "{}", m.name);
        assert!(!m.mission.goals[0].outcome.reached, "{}", m.name);
    }
    let (a, b) = (f.robots[0].final_truth, f.robots[1].final_truth);
    assert!(a.y < b.y, "they passed through each other: {a:?} {b:?}");
    assert!(r.passed(), "{}", r.summary());
    let names: Vec<&str> = r.expectations.iter().map(|e| e.name.as_str()).collect();
    for want in [
        "tb3_0: no_collision",
        "tb3_1: no_collision",
        "no_robot_contact",
        "min_robot_separation_m",
    ] {
        assert!(names.contains(&want), "{names:?}");
    }
    // Asked of a lone robot, the fleet's expectations are not checked.
    let lone = navtwin::eval::expect::evaluate_fleet(&scenario.expect, None, None);
    assert!(lone.iter().all(|e| e.unavailable && e.passed), "{lone:?}");
    // A separation the stop cannot keep fails.
    let mut strict = scenario.expect.clone();
    strict.min_robot_separation_m = Some(1.0);
    let f0 = r.fleet.as_ref().unwrap();
    let checked = navtwin::eval::expect::evaluate_fleet(&strict, Some(0), f0.min_separation_m);
    assert!(
        checked
            .iter()
            .any(|e| e.name == "min_robot_separation_m" && !e.passed)
    );
    assert!(r.summary().contains("fleet of 2"), "{}", r.summary());
    // The same seed, the same run.
    let again = navtwin::run::runner::run(&scenario, None).expect("runs");
    assert_eq!(without_timing(&r), without_timing(&again));
}

/// Why the scenario `text` (as if at `path`) is refused when read, or
/// when its run starts.
fn refusal(path: &std::path::Path, text: &str) -> String {
    navtwin::run::scenario::Scenario::from_text(path, text)
        .and_then(|s| navtwin::run::runner::run(&s, None).map(|_| ()))
        .unwrap_err()
        .to_string()
}

#[test]
fn a_fleet_scenario_is_checked_robot_by_robot() {
    let path = common::root().join("scenarios/fleet_face_to_face.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    // Refused when read, or when the run places the robots.
    let err = |text: String| refusal(&path, &text);
    let e = err(text.replace("[expect]", "[[goals]]\nto = \"north\"\n[expect]"));
    assert!(
        e.contains("fleet_face_to_face.toml") && e.contains("goals"),
        "{e}"
    );
    let e = err(text.replace("name = \"tb3_1\"", "name = \"tb3_0\""));
    assert!(
        e.contains("robots[1].name") && e.contains("two robots"),
        "{e}"
    );
    let e = err(text.replace("name = \"tb3_1\"", "name = \"tb3/1\""));
    assert!(e.contains("namespace"), "{e}");
    // The second robot on the first one's start: its footprint overlaps.
    let e = err(text.replace("x = 5.5, y = 13.0", "x = 5.5, y = 7.1"));
    assert!(
        e.contains("robots[1].start") && e.contains("overlaps"),
        "{e}"
    );
    let e = err(text.replace("x = 5.5, y = 13.0", "x = 4.0, y = 10.0"));
    assert!(e.contains("robots[1].start") && e.contains("solid"), "{e}");
}

/// Every robot of `r` reached its goals, touched nothing, and kept apart.
fn assert_all_arrived_untouched(r: &navtwin::run::report::Report) {
    let f = r.fleet.as_ref().expect("a fleet report");
    assert_eq!(f.robot_contacts, 0, "{}", r.summary());
    assert!(
        f.min_separation_m.expect("a separation") > 0.1,
        "{}",
        r.summary()
    );
    for m in &f.robots {
        assert_eq!(m.collisions, 0, "{}", m.name);
        assert!(
            m.mission.goals.iter().all(|g| g.outcome.reached),
            "{}: {}",
            m.name,
            r.summary()
        );
    }
    assert!(r.passed(), "{}", r.summary());
}

#[test]
fn two_robots_swap_places_through_a_door_when_planned_in_time() {
    let scenario = scenario_of("fleet_door_swap.toml", |t| t);
    let r = navtwin::run::runner::run(&scenario, None).expect("runs");
    assert_all_arrived_untouched(&r);
    let f = r.fleet.as_ref().unwrap();
    // The kitchen is too narrow to pass tb3_0 parked at tb3_1's start, so
    // tb3_0 first fails and the turned order gives tb3_1 the doorway first.
    assert_eq!(
        f.priority.as_deref(),
        Some(&["tb3_1".to_string(), "tb3_0".to_string()][..])
    );
    // Each ends where the other began.
    for (m, other) in f.robots.iter().zip(scenario.robots.iter().rev()) {
        let d = (m.final_truth.x - other.start.x).hypot(m.final_truth.y - other.start.y);
        assert!(d < 0.15, "{} is {d} m from its goal", m.name);
    }
    // Someone waited for someone: the precedence held a robot back.
    assert!(f.robots.iter().map(|m| m.holds.unwrap()).sum::<u32>() >= 1);
    // Planned alone, they meet in the doorway, stop, and stay there.
    let alone = scenario_of("fleet_door_swap.toml", |t| {
        t.replace("coordination = \"prioritised\"", "coordination = \"none\"")
    });
    let r = navtwin::run::runner::run(&alone, None).expect("runs");
    let f = r.fleet.as_ref().unwrap();
    assert!(f.priority.is_none() && f.robots[0].holds.is_none());
    for m in &f.robots {
        assert!(!m.mission.goals[0].outcome.reached, "{}", m.name);
        assert!(m.mission.stop_events >= 1, "{}", m.name);
    }
}

#[test]
fn four_robots_sent_across_the_apartment_at_once_all_arrive_untouched() {
    let scenario = scenario_of("fleet_apartment_four.toml", |t| t);
    let r = navtwin::run::runner::run(&scenario, None).expect("runs");
    assert_all_arrived_untouched(&r);
    let f = r.fleet.as_ref().unwrap();
    assert_eq!(f.robots.len(), 4);
    let order = f.priority.as_ref().expect("a priority order");
    assert_eq!(order.len(), 4);
    // The same seed, the same run.
    let again = navtwin::run::runner::run(&scenario, None).expect("runs");
    assert_eq!(without_timing(&r), without_timing(&again));
    // Without the coordination the same four run into each other or stall.
    let alone = scenario_of("fleet_apartment_four.toml", |t| {
        t.replace("coordination = \"prioritised\"", "coordination = \"none\"")
    });
    let r = navtwin::run::runner::run(&alone, None).expect("runs");
    assert!(!r.passed(), "{}", r.summary());
}

#[test]
fn a_coordinated_fleet_names_what_it_cannot_plan() {
    let path = common::root().join("scenarios/fleet_door_swap.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let err = |text: String| refusal(&path, &text);
    // A goal inside the kitchen units.
    let e = err(text.replace("to = \"0.05,0.5\"", "to = \"-0.75,-2.0\""));
    assert!(
        e.contains("fleet.coordination")
            && e.contains("tb3_1's goal 0 at (-0.75, -2) is in a solid"),
        "{e}"
    );
    let e = err(text.replace("\"prioritised\"", "\"by_luck\""));
    assert!(e.contains("coordination"), "{e}");
    let e = err(text.replace("coordination = \"prioritised\"", "separation_m = 0.0"));
    assert!(e.contains("[fleet] separation_m"), "{e}");
    // [fleet] asks for a fleet.
    let lone = std::fs::read_to_string(common::root().join("scenarios/station_to_kitchen.toml"))
        .unwrap()
        + "\n[fleet]\ncoordination = \"prioritised\"\n";
    let e = err(lone);
    assert!(e.contains("[[robots]]"), "{e}");
}

#[test]
fn a_fleets_timeline_speaks_to_the_robot_it_names() {
    // At 1 s tb3_1 is switched to manual and stays put; tb3_0 drives on
    // up the aisle until its LiDAR sees tb3_1 standing there.
    let timeline = "[[timeline]]\nat = 1.0\nrobot = \"tb3_1\"\nmode = \"manual\"\n\n[expect]";
    let scenario = fleet_scenario(|t| t.replace("[expect]", timeline));
    let r = navtwin::run::runner::run(&scenario, None).expect("runs");
    let f = r.fleet.as_ref().unwrap();
    let (a, b) = (&f.robots[0], &f.robots[1]);
    assert!(b.distance_m < 0.3, "tb3_1 drove {} m", b.distance_m);
    assert!(a.distance_m > 4.0, "tb3_0 drove {} m", a.distance_m);
    assert!(a.mission.stop_events >= 1);
    assert!(
        b.mission
            .states
            .iter()
            .any(|s| format!("{s:?}") == "Manual"),
        "{:?}",
        b.mission.states
    );
    assert!(
        !a.mission
            .states
            .iter()
            .any(|s| format!("{s:?}") == "Manual")
    );
    // Named, and named right.
    let path = common::root().join("scenarios/fleet_face_to_face.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let err = |event: &str| {
        navtwin::run::scenario::Scenario::from_text(
            &path,
            &text.replace(
                "[expect]",
                &format!("[[timeline]]\nat = 1.0\n{event}\n[expect]"),
            ),
        )
        .unwrap_err()
        .to_string()
    };
    let e = err("mode = \"manual\"");
    assert!(
        e.contains("timeline[0]") && e.contains("which robot"),
        "{e}"
    );
    let e = err("robot = \"tb3_7\"\nmode = \"manual\"");
    assert!(e.contains("tb3_7 is not one of"), "{e}");
    let e = err(
        "robot = \"tb3_1\"\nobstacle = \"box\"\nshape = \"box\"\nsize = [0.2, 0.2]\nx = 1.0\ny = 1.0",
    );
    assert!(e.contains("names no robot"), "{e}");
    let e = err("robot = \"tb3_1\"\nlinear = 0.1");
    assert!(e.contains("drive by their services"), "{e}");
    // Without a fleet, no event names a robot.
    let lone =
        std::fs::read_to_string(common::root().join("scenarios/manual_mode_refuses_goals.toml"))
            .unwrap()
            .replacen("[[timeline]]\n", "[[timeline]]\nrobot = \"tb3_0\"\n", 1);
    let e = navtwin::run::scenario::Scenario::from_text(&path, &lone)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no [[robots]] fleet"), "{e}");
}

#[test]
fn a_cooperative_survey_makes_one_map_that_another_robot_then_drives_by() {
    let scenario = scenario_of("fleet_survey_strong_floor.toml", |t| t);
    let r = navtwin::run::runner::run(&scenario, None).expect("runs");
    assert!(r.passed(), "{}", r.summary());
    let f = r.fleet.as_ref().expect("a fleet report");
    assert_eq!(f.robot_contacts, 0);
    for m in &f.robots {
        let survey = m.mission.survey.as_ref().expect("each robot surveys");
        assert!(survey.finished_at_s.is_some(), "{}: {survey:?}", m.name);
        assert!(m.mission.readings > 1000, "{}", m.name);
    }
    // One map, held with the first robot's services, fed by every robot:
    // more thinned readings (one per 0.05 m of a robot's path) than the
    // first robot's path alone gives.
    let map = f.robots[0]
        .mission
        .mapping
        .as_ref()
        .expect("the fleet's map");
    assert!(f.robots[1..].iter().all(|m| m.mission.mapping.is_none()));
    let first_alone = f.robots[0].distance_m / 0.05;
    assert!(
        map.readings as f64 > 2.5 * first_alone,
        "{} readings, the first robot's path gives {first_alone:.0}",
        map.readings
    );
    // Together they cover more than any one of them.
    let together = f.survey_coverage.expect("a coverage");
    for m in &f.robots {
        assert!(together > m.mission.survey_coverage.expect("its coverage") + 0.3);
    }
    // tb3_1, done with its part, drives to the strongest field of the map
    // all four made: it is the true field's strongest point.
    let goal = &f.robots[1].mission.goals[0];
    assert!(goal.outcome.reached, "{goal:?}");
    let field = goal.field.as_ref().expect("a field goal");
    assert!(field.distance_m < 0.3, "{field:?}");
    // The same seed, the same run.
    let again = navtwin::run::runner::run(&scenario, None).expect("runs");
    assert_eq!(without_timing(&r), without_timing(&again));
}

#[test]
fn four_robots_survey_the_strong_floor_as_well_as_one_in_about_a_quarter_of_the_time() {
    let dir = common::temp_dir("fleet-survey-study");
    let out = common::navtwin_ok(&[
        "survey",
        "study",
        "scenarios/fleet_survey_strong_floor.toml",
        "--robots",
        "1,4",
        "--seeds",
        "1,2",
        "--jobs",
        "2",
        "--out",
        dir.to_str().expect("a UTF-8 path"),
    ]);
    let table = String::from_utf8_lossy(&out.stdout);
    let means = std::fs::read_to_string(dir.join("means.csv")).expect("means.csv");
    let row = |robots: &str| -> Vec<f64> {
        means
            .lines()
            .find(|l| l.split(',').next() == Some(robots))
            .unwrap_or_else(|| panic!("no row for {robots}: {means}"))
            .split(',')
            .map(|v| v.parse().expect("a number"))
            .collect()
    };
    // robots, mse mean, std, ratio, survey s, time ratio, coverage, contacts, unfinished
    let (one, four) = (row("1"), row("4"));
    assert_eq!((one[3], one[5]), (1.0, 1.0), "{means}");
    assert!(
        four[3] <= 1.1,
        "map MSE {:.3}× one robot's\n{table}",
        four[3]
    );
    assert!(
        (0.2..=0.32).contains(&four[5]),
        "survey time {:.3}× one robot's\n{table}",
        four[5]
    );
    assert_eq!((four[7], four[8]), (0.0, 0.0), "{means}");
    assert!((one[6] - four[6]).abs() < 0.03, "coverage {means}");
    for file in ["runs.csv", "map_mse.png", "survey_time.png"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    // A scenario with no fleet, or more robots than it has, is refused.
    let refused = |scenario: &str, robots: &str| {
        let out = common::navtwin(&[
            "survey",
            "study",
            scenario,
            "--robots",
            robots,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let why = refused("scenarios/survey_lawnmower_strong_floor.toml", "1");
    assert!(why.contains("robots"), "{why}");
    let why = refused("scenarios/fleet_survey_strong_floor.toml", "8");
    assert!(why.contains("--robots 8"), "{why}");
    // Coordinated routes are planned from the starts: no survey with them.
    let path = common::root().join("scenarios/fleet_survey_strong_floor.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let why = refusal(
        &path,
        &text.replacen(
            "[[robots]]",
            "[fleet]\ncoordination = \"prioritised\"\n[[robots]]",
            1,
        ),
    );
    assert!(
        why.contains("[fleet] coordination") && why.contains("survey"),
        "{why}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
