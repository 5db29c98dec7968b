//! The localizers driven by the real simulator in the apartment world,
//! judged against the simulator's ground truth.

mod common;

use navtwin::base::pose::{Pose2, angle_diff};
use navtwin::msg::{Message, Twist};
use navtwin::robot::interface::RobotInterface;
use navtwin::services::localize;
use navtwin::services::localize::estimate::PoseEstimate;
use navtwin::services::localize::kind::LocalizerKind;
use navtwin::services::localize::localizer::Localizer;
use navtwin::services::localize::params::AmclParams;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::grid::OccupancyGrid;
use navtwin::world::raster::rasterize;
use std::path::Path;

fn apartment() -> (TrueWorld, OccupancyGrid) {
    let world = TrueWorld::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/apartment.toml"
    )))
    .expect("the apartment loads");
    let map = rasterize(&world.bounds, &world.shapes, 0.05).expect("the map rasterises");
    (world, map)
}

/// A localizer whose initial estimate is `initial` (variances from `params`).
fn localizer(
    kind: LocalizerKind,
    map: &OccupancyGrid,
    params: AmclParams,
    initial: Pose2,
    seed: u64,
) -> Box<dyn Localizer> {
    let params = AmclParams {
        initial_pose_x: initial.x,
        initial_pose_y: initial.y,
        initial_pose_a: initial.yaw,
        ..params
    };
    localize::factory::create(kind, map, &params, seed).expect("localizer builds")
}

/// What a drive recorded.
#[derive(Default)]
struct Record {
    /// (time, position error, yaw error) of `estimate()` at 10 Hz.
    errors: Vec<(f64, f64, f64)>,
    /// Every published estimate.
    published: Vec<PoseEstimate>,
    /// Odometry messages seen.
    odometry: usize,
}

impl Record {
    fn rmse_after(&self, t0: f64) -> f64 {
        let e: Vec<f64> = self
            .errors
            .iter()
            .filter(|e| e.0 >= t0)
            .map(|e| e.1)
            .collect();
        (e.iter().map(|d| d * d).sum::<f64>() / e.len() as f64).sqrt()
    }

    fn max_after(&self, t0: f64) -> f64 {
        self.errors
            .iter()
            .filter(|e| e.0 >= t0)
            .map(|e| e.1)
            .fold(0.0, f64::max)
    }
}

/// Drives for `seconds` with the command `cmd(t)` re-sent every 0.1 s,
/// feeding every message to `loc` and sampling its error every 0.1 s.
fn drive(
    sim: &mut Simulator,
    loc: &mut dyn Localizer,
    seconds: f64,
    cmd: impl Fn(f64) -> Twist,
    rec: &mut Record,
) {
    let end = sim.seconds() + seconds;
    let mut msgs = Vec::new();
    while sim.seconds() < end - 1e-9 {
        sim.send_command(cmd(sim.seconds()));
        sim.run_until((sim.seconds() + 0.1).min(end));
        sim.take_messages(&mut msgs);
        for m in msgs.drain(..) {
            if matches!(m, Message::Odom(_)) {
                rec.odometry += 1;
            }
            if let Some(e) = loc.update(&m) {
                rec.published.push(e);
            }
        }
        let truth = sim.truth().pose;
        let est = loc.estimate().pose;
        rec.errors.push((
            sim.seconds(),
            est.distance(&truth),
            angle_diff(est.yaw, truth.yaw).abs(),
        ));
    }
}

/// A counter-clockwise circle of radius 0.5 m at 0.1 m/s from the station,
/// clear of the sofa, the wall and the coffee table.
fn circle(_t: f64) -> Twist {
    Twist::planar(0.1, 0.2)
}

const STATION: Pose2 = Pose2::new(0.0, 0.0, 0.0);

/// The station's pose off by 0.3 m and 0.3 rad, in a direction set by `k`.
fn off_by_0_3(k: u64) -> Pose2 {
    let dir = k as f64 * 2.1;
    let sign = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    Pose2::new(0.3 * dir.cos(), 0.3 * dir.sin(), sign * 0.3)
}

#[test]
fn amcl_converges_from_a_0_3_m_and_0_3_rad_error_within_10_s() {
    let (world, map) = apartment();
    for seed in [1, 2, 3] {
        let mut sim = common::simulator(&world, STATION, seed);
        let mut loc = localizer(
            LocalizerKind::Amcl,
            &map,
            AmclParams::default(),
            off_by_0_3(seed),
            seed,
        );
        let mut rec = Record::default();
        drive(&mut sim, loc.as_mut(), 10.0, circle, &mut rec);
        let (_, err, yaw) = *rec.errors.last().unwrap();
        assert!(
            rec.errors[0].1 > 0.25,
            "seed {seed}: starts off by {}",
            rec.errors[0].1
        );
        assert!(err < 0.05, "seed {seed}: error after 10 s {err:.3} m");
        assert!(yaw < 0.05, "seed {seed}: yaw error after 10 s {yaw:.3} rad");
    }
}

#[test]
fn amcl_position_rmse_over_60_s_at_0_1_m_s_is_within_3_cm() {
    let (world, map) = apartment();
    for seed in [11, 12, 13] {
        let mut sim = common::simulator(&world, STATION, seed);
        let mut loc = localizer(
            LocalizerKind::Amcl,
            &map,
            AmclParams::default(),
            off_by_0_3(seed),
            seed,
        );
        let mut rec = Record::default();
        drive(&mut sim, loc.as_mut(), 60.0, circle, &mut rec);
        let rmse = rec.rmse_after(10.0);
        let max = rec.max_after(10.0);
        eprintln!(
            "seed {seed}: RMSE {rmse:.4} m, max {max:.4} m, {} updates",
            loc.filter_updates()
        );
        assert!(rmse <= 0.03, "seed {seed}: RMSE {rmse:.4} m");
        assert_eq!(
            sim.contacts().collisions,
            0,
            "the circle stays in free space"
        );
    }
}

#[test]
fn amcl_update_rate_is_speed_over_update_min_d_when_driving_straight() {
    let (world, map) = apartment();
    let start = Pose2::new(-0.7, -0.2, 0.0);
    let mut sim = common::simulator(&world, start, 5);
    let params = AmclParams::default();
    let mut loc = localizer(LocalizerKind::Amcl, &map, params.clone(), start, 5);
    let mut rec = Record::default();
    drive(
        &mut sim,
        loc.as_mut(),
        40.0,
        |_| Twist::planar(0.1, 0.0),
        &mut rec,
    );
    let stamps: Vec<f64> = rec
        .published
        .iter()
        .map(|e| e.stamp.seconds())
        .filter(|t| (5.0..=35.0).contains(t))
        .collect();
    let rate = (stamps.len() - 1) as f64 / (stamps[stamps.len() - 1] - stamps[0]);
    let expected = 0.1 / params.update_min_d;
    eprintln!("update rate {rate:.3} Hz, expected {expected:.3} Hz");
    assert!(
        (rate - expected).abs() <= 0.1 * expected,
        "rate {rate:.3} Hz"
    );
    assert!(rec.max_after(5.0) < 0.05, "error {}", rec.max_after(5.0));
}

#[test]
fn fused_publishes_at_odometry_rate_and_stays_bounded_where_odometry_drifts() {
    let (world, map) = apartment();
    let mut sensors = SensorConfig::default();
    sensors.imu.gyro_bias_sigma = 0.01;
    let seed = 21;
    let new_sim = || {
        Simulator::new(
            &world,
            &common::waffle(),
            STATION,
            &PhysicsConfig::default(),
            &sensors,
            seed,
        )
        .expect("simulator builds")
    };
    let mut sim = new_sim();
    assert!(
        sim.gyro_bias().abs() > 0.004,
        "a noticeable bias: {}",
        sim.gyro_bias()
    );
    let mut odom = localizer(
        LocalizerKind::Odom,
        &map,
        AmclParams::default(),
        STATION,
        seed,
    );
    let mut odom_rec = Record::default();
    drive(&mut sim, odom.as_mut(), 60.0, circle, &mut odom_rec);

    let mut sim = new_sim();
    let mut fused = localizer(
        LocalizerKind::Fused,
        &map,
        AmclParams::default(),
        STATION,
        seed,
    );
    let mut rec = Record::default();
    drive(&mut sim, fused.as_mut(), 60.0, circle, &mut rec);
    let drift = odom_rec.errors.last().unwrap().1;
    let bound = rec.max_after(5.0);
    eprintln!(
        "odometry drifts {drift:.3} m; fused max error {bound:.3} m, RMSE {:.4}",
        rec.rmse_after(5.0)
    );
    assert!(drift > 0.15, "odometry alone drifts: {drift:.3} m");
    assert!(bound < 0.04, "fused stays bounded: {bound:.3} m");
    // One estimate per odometry message.
    assert_eq!(rec.published.len(), rec.odometry);
    let gaps = rec
        .published
        .windows(2)
        .map(|w| w[1].stamp.seconds() - w[0].stamp.seconds());
    assert!(gaps.fold(0.0, f64::max) < 0.05, "high rate");
    assert!(rec.published.last().unwrap().last_update.unwrap().seconds() > 58.0);
}

/// Seconds until the error falls below 5 cm for good (never above 10 cm
/// again), if it does.
fn settled(rec: &Record) -> Option<f64> {
    let mut at = None;
    for &(t, d, _) in &rec.errors {
        if d < 0.05 {
            at.get_or_insert(t);
        } else if d > 0.1 {
            at = None;
        }
    }
    at
}

/// Global initialisation (particles uniform over the free cells): the robot
/// is at the station but the filter is told nothing. With 10 000 particles it
/// settles within 15 s in every seed tried. With the TurtleBot3's 3000 it
/// settles in about half the seeds; the others lock onto a look-alike pose
/// about 2.9 m away, which the recovery (alpha_slow/fast) does not undo
/// because the likelihood there does not drop.
#[test]
fn global_initialisation_finds_a_kidnapped_robot() {
    let (world, map) = apartment();
    let params = AmclParams {
        global_localization: true,
        max_particles: 10_000,
        ..AmclParams::default()
    };
    for seed in [31, 32, 33, 34] {
        let mut sim = common::simulator(&world, STATION, seed);
        let mut loc = localizer(
            LocalizerKind::Amcl,
            &map,
            params.clone(),
            Pose2::new(3.0, -2.0, 2.0),
            seed,
        );
        let mut rec = Record::default();
        drive(&mut sim, loc.as_mut(), 30.0, circle, &mut rec);
        let at = settled(&rec);
        eprintln!(
            "global, seed {seed}: settled at {at:?} s, final {:.3} m",
            rec.errors.last().unwrap().1
        );
        assert!(
            at.is_some_and(|t| t <= 15.0),
            "seed {seed}: settled at {at:?}"
        );
    }
}

#[test]
fn bad_parameters_are_named_errors() {
    let (_, map) = apartment();
    let cases: [(&str, AmclParams); 4] = [
        (
            "min_particles",
            AmclParams {
                min_particles: 0,
                ..AmclParams::default()
            },
        ),
        (
            "max_particles",
            AmclParams {
                max_particles: 100,
                ..AmclParams::default()
            },
        ),
        (
            "sigma_hit",
            AmclParams {
                sigma_hit: -0.2,
                ..AmclParams::default()
            },
        ),
        (
            "recovery_alpha_fast",
            AmclParams {
                recovery_alpha_slow: 0.1,
                recovery_alpha_fast: 0.01,
                ..AmclParams::default()
            },
        ),
    ];
    for (field, params) in cases {
        let err = localize::factory::create(LocalizerKind::Amcl, &map, &params, 1)
            .err()
            .expect("rejected");
        assert!(err.to_string().contains(field), "{field}: {err}");
    }
    let unknown: Result<AmclParams, _> = toml::from_str("min_particels = 10");
    assert!(unknown.unwrap_err().to_string().contains("min_particels"));
    let parsed: AmclParams = toml::from_str("max_particles = 2000\nkld_err = 0.05").unwrap();
    assert_eq!(parsed.max_particles, 2000);
    assert_eq!(parsed.min_particles, 500);
    assert!(
        LocalizerKind::from_name("ekf")
            .unwrap_err()
            .to_string()
            .contains("odom, amcl, fused")
    );
    assert_eq!(
        LocalizerKind::from_name("fused").unwrap(),
        LocalizerKind::Fused
    );
}

#[test]
fn same_seed_gives_identical_estimates() {
    let (world, map) = apartment();
    let run = |seed: u64| {
        let mut sim = common::simulator(&world, STATION, 7);
        let mut loc = localizer(
            LocalizerKind::Fused,
            &map,
            AmclParams::default(),
            off_by_0_3(1),
            seed,
        );
        let mut rec = Record::default();
        drive(&mut sim, loc.as_mut(), 8.0, circle, &mut rec);
        rec.published
    };
    let a = run(3);
    assert!(!a.is_empty());
    assert_eq!(a, run(3));
    assert_ne!(a, run(4), "the seed matters");
}

#[test]
fn amcl_cube_sum_model_localises_but_more_loosely() {
    let (world, map) = apartment();
    let params = AmclParams {
        laser_model_type: localize::likelihood::LaserModel::LikelihoodField,
        ..AmclParams::default()
    };
    let seed = 41;
    let mut sim = common::simulator(&world, STATION, seed);
    let mut loc = localizer(LocalizerKind::Amcl, &map, params, off_by_0_3(seed), seed);
    let mut rec = Record::default();
    drive(&mut sim, loc.as_mut(), 60.0, circle, &mut rec);
    let rmse = rec.rmse_after(10.0);
    eprintln!("amcl's 1 + Σ pz³: RMSE {rmse:.4} m after 10 s");
    assert!(rmse < 0.1, "RMSE {rmse:.4} m");
    assert!(
        rec.errors[0].1 > 2.0 * rmse,
        "it still improves on the 0.3 m start"
    );
}
