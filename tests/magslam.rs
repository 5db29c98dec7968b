//! Magnetic SLAM without a prior map: tours of the apartment on the strong
//! floor with worn odometry, localized and mapped by the EKF over the pose
//! and the curl-free map's weights.

mod common;

use navtwin::run::runner;
use navtwin::run::scenario::Scenario;

#[test]
fn slam_on_a_150_m_route_with_loops_beats_dead_reckoning_by_three_quarters() {
    let dir = common::temp_dir("magslam");
    let map_out = dir.join("slam_map.csv");
    let text = format!(
        r#"
world = "../worlds/apartment_strong_floor.toml"
robot = "../robots/turtlebot3_waffle_pi.urdf"
seed = 2
duration = 1300.0
[localization]
method = "magnetic-slam"
[localization.slam]
basis = 300
sigma_f = 3.9
map_out = "{}"
[localization.slam.calibration]
offset_ut = [-1.4775, 0.8166, 0.0]
gain = [1.0021, 0.9979, 1.0]
[sensors.odometry]
wear = "worn"
[follower.rotate_then_drive]
speed = 0.2
{}"#,
        map_out.display(),
        navtwin::run::study::magnetic::scenarios::tour_goals(13)
    );
    let path = common::root().join("scenarios/slam_tour.toml");
    let scenario = Scenario::from_text(&path, &text).expect("parses");
    let r = runner::run(&scenario, None).expect("runs");
    let m = r.mission.as_ref().unwrap();
    // The twin has a truth: every evaluation figure is there.
    let odometry = m.odometry.as_ref().expect("odometry drift");
    let drift = &odometry.every_10s_m;
    let dead = (drift.iter().map(|e| e * e).sum::<f64>() / drift.len() as f64).sqrt();
    let l = &m.localization;
    let (distance, rmse) = (r.distance_m.unwrap(), l.rmse_m.unwrap());
    eprintln!(
        "{distance:.1} m: SLAM RMSE {rmse:.3} m (max {:.3}), dead reckoning RMSE {dead:.3} m (max {:.3}), {} updates at {:.2} ms",
        l.max_m.unwrap(),
        odometry.max_m,
        l.filter_updates,
        r.timing.filter_update_ms.unwrap_or(0.0)
    );
    assert!(distance >= 150.0, "{distance}");
    assert!(rmse <= 0.25, "{rmse}");
    assert!(rmse <= 0.25 * dead, "{rmse} vs {dead}");
    // It learned a map: better than the field's mean on the free cells.
    let score = m.learned_map.as_ref().expect("a learned map");
    eprintln!(
        "learned map MSE {:?} against variance {:?}",
        score.mse, score.variance
    );
    for c in 0..3 {
        assert!(
            score.mse[c].unwrap() < score.variance[c].unwrap(),
            "{score:?}"
        );
    }
    let text = std::fs::read_to_string(&map_out).expect("map written");
    assert!(text.starts_with(navtwin::services::magmap::map_file::MAP_COLUMNS));
    assert!(text.lines().count() > 1000);
}
