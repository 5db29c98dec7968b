//! The worn-odometry preset drifts as the issue asks (≥ 1 m over 200 m),
//! where the twin's new robot hardly does.

mod common;

use navtwin::run::runner;
use navtwin::run::scenario::Scenario;

/// Twenty tours of the apartment's landmarks (about 200 m) at 0.2 m/s,
/// driven on AMCL so the route is the same whatever the odometry does.
fn drive(wear: &str, seed: u64) -> navtwin::run::report::Report {
    let text = format!(
        r#"
world = "../worlds/apartment.toml"
robot = "../robots/turtlebot3_waffle_pi.urdf"
seed = {seed}
duration = 2000.0
[localization]
method = "fused"
[sensors.odometry]
wear = "{wear}"
[follower.rotate_then_drive]
speed = 0.2
{}"#,
        navtwin::run::study::magnetic::scenarios::tour_goals(20)
    );
    let path = common::root().join("scenarios/worn_tour.toml");
    let scenario = Scenario::from_text(&path, &text).expect("scenario parses");
    runner::run(&scenario, None).expect("runs")
}

#[test]
fn worn_odometry_drifts_a_metre_over_200_m() {
    for seed in [1, 2] {
        let worn = drive("worn", seed);
        let new = drive("new", seed);
        // The twin has a truth: its drift figures are there.
        let max = |r: &navtwin::run::report::Report| {
            let m = r.mission.as_ref().expect("a mission");
            m.odometry.as_ref().expect("odometry drift").max_m
        };
        let last = |r: &navtwin::run::report::Report| {
            r.odometry_error
                .as_ref()
                .expect("odometry error")
                .position_m
        };
        let (w, n) = (max(&worn), max(&new));
        let driven = worn.distance_m.expect("distance driven");
        eprintln!(
            "seed {seed}: {driven:.1} m driven; largest drift worn {w:.2} m, new {n:.2} m (final {:.2} / {:.2})",
            last(&worn),
            last(&new)
        );
        assert!(driven >= 200.0, "{driven}");
        assert!(w >= 1.0 && w > 2.0 * n, "worn {w} m, new {n} m");
    }
}
