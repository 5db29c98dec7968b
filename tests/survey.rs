//! Surveys: readings at pose ⊕ mount in the map frame, thesis mode, the
//! random walk and the lawnmower, calibration, online mapping (streaming =
//! batch), field goals on a GP map, bad sections, and the command line.

mod common;

use common::{root, temp_dir};

use nalgebra::{Vector2, Vector3};
use navtwin::base::pose::Pose2;
use navtwin::eval::map_score::{complete, score};
use navtwin::msg::{Header, MagneticField, Time, Vector3 as MsgVector3};
use navtwin::robot::calibration::{Calibration, fit_ellipse};
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;
use navtwin::run::survey::calibration_recorder::CalibrationRecorder;
use navtwin::run::survey::{self, Method};
use navtwin::services::magmap::FieldModel;
use navtwin::services::magmap::curlfree::{CurlFreeGp, CurlFreeOptions, CurlParams};
use navtwin::services::magmap::kernel::SeParams;
use navtwin::services::magmap::readings::{SurveyReading, read_readings};
use navtwin::services::magmap::reduced::{ReducedOptions, ReducedRankGp};
use navtwin::services::magmap::select::{ModelKind, ModelSpec};
use navtwin::services::magmap::thin::{DEFAULT_SPACING, thin};
use navtwin::services::plan::goal::{FieldSource, Goal};
use navtwin::services::survey::lawnmower;
use navtwin::services::survey::online;
use navtwin::services::survey::reading::ReadingFrame;
use navtwin::services::survey::spec::SurveySpec;
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::planning_grid::free_cells;
use navtwin::world::planning_grid::world_grid;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;
use std::process::Command;

/// A magnetometer message reading `b` µT in the sensor frame at `t` s.
fn message(b: Vector3<f64>, t: f64) -> MagneticField {
    MagneticField {
        header: Header::new(Time::from_nanos((t * 1e9) as u64), "mag_link"),
        magnetic_field: MsgVector3::new(b.x * 1e-6, b.y * 1e-6, b.z * 1e-6),
        magnetic_field_covariance: [0.0; 9],
    }
}

/// What a sensor yawed `yaw` in the map reads of the map-frame field `b`
/// (the inverse rotation, written out).
fn sensor_reading(b: Vector3<f64>, yaw: f64) -> Vector3<f64> {
    let (s, c) = yaw.sin_cos();
    Vector3::new(c * b.x + s * b.y, -s * b.x + c * b.y, b.z)
}

fn survey_spec(text: &str) -> SurveySpec {
    toml::from_str(text).expect("a [survey] section")
}

fn scenario(name: &str) -> Scenario {
    Scenario::load(&root().join("scenarios").join(name)).expect("the shipped scenario loads")
}

#[test]
fn sensor_positions_are_pose_plus_mount_at_every_heading() {
    let robot = common::waffle();
    assert_eq!((robot.mag_mount.x, robot.mag_mount.y), (-0.18, 0.0));
    let frame = ReadingFrame::new(robot.mag_mount, None);
    // 0.18 m behind (1, 2): behind is -x at heading 0, -y at π/2, +x at π, +y at -π/2.
    let cases = [
        (0.0, (0.82, 2.0)),
        (FRAC_PI_2, (1.0, 1.82)),
        (PI, (1.18, 2.0)),
        (-FRAC_PI_2, (1.0, 2.18)),
    ];
    for (heading, (x, y)) in cases {
        let pose = Pose2::new(1.0, 2.0, heading);
        let r = frame.reading(&pose, &message(Vector3::new(1.0, 2.0, 3.0), 1.0));
        assert!(
            (r.sensor.x - x).abs() < 1e-12 && (r.sensor.y - y).abs() < 1e-12,
            "heading {heading}: sensor at {:?}, expected ({x}, {y})",
            r.sensor
        );
        assert_eq!(r.pose, pose);
    }
}

#[test]
fn a_uniform_field_reads_the_same_in_the_map_frame_at_every_heading() {
    let frame = ReadingFrame::new(common::waffle().mag_mount, None);
    let b = Vector3::new(20.0, 5.0, -45.0);
    // By hand at π/2: the sensor's x points along the map's y, its y along -x.
    assert!((sensor_reading(b, FRAC_PI_2) - Vector3::new(5.0, -20.0, -45.0)).norm() < 1e-12);
    for k in 0..12 {
        let heading = -PI + k as f64 * PI / 6.0;
        let pose = Pose2::new(0.3, -0.4, heading);
        let r = frame.reading(&pose, &message(sensor_reading(b, heading), 0.0));
        let got = r.field().expect("all components kept");
        assert!((got - b).norm() < 1e-9, "heading {heading}: {got:?}");
    }
}

#[test]
fn thesis_mode_keeps_x_and_y_only_at_heading_zero() {
    let spec = survey_spec("mode = \"random_walk\"\nthesis_mode = true\nheading_tolerance = 0.05");
    let frame = ReadingFrame::new(common::waffle().mag_mount, Some(&spec));
    let b = Vector3::new(20.0, 5.0, -45.0);
    for (heading, kept) in [
        (0.0, true),
        (0.04, true),
        (-0.04, true),
        (2.0 * PI + 0.01, true),
        (0.06, false),
        (FRAC_PI_2, false),
        (PI, false),
        (-FRAC_PI_2, false),
    ] {
        let r = frame.reading(
            &Pose2::new(0.0, 0.0, heading),
            &message(sensor_reading(b, heading), 0.0),
        );
        assert_eq!(r.bx.is_some(), kept, "heading {heading}");
        assert_eq!(r.by.is_some(), kept, "heading {heading}");
        assert!((r.bz - b.z).abs() < 1e-9, "z is kept at every heading");
    }
    // Without thesis mode every heading keeps x and y.
    let all = ReadingFrame::new(common::waffle().mag_mount, None);
    let r = all.reading(&Pose2::new(0.0, 0.0, PI), &message(b, 0.0));
    assert!(r.bx.is_some() && r.by.is_some());
}

#[test]
fn the_random_walk_never_collides_and_covers_ground() {
    let s = scenario("survey_random_walk.toml");
    let done = survey::survey(&s, &mut []).expect("runs");
    let r = &done.report;
    assert_eq!(r.collisions, Some(0), "{}", r.summary());
    let m = r.mission.as_ref().expect("a mission");
    // The walk keeps the circumscribed circle plus 5 cm free: the footprint
    // stays clear of every solid (a few mm lost to range noise and dropouts).
    assert!(
        m.min_clearance_m.unwrap() > 0.02,
        "clearance {:?}",
        m.min_clearance_m
    );
    let turns = m.survey.as_ref().and_then(|s| s.turns).expect("turns");
    assert!(turns >= 10, "{turns} turns");
    // 600 s at 0.05 m/s: about 30 m. Stuck in a 1 m square it would touch
    // 16 cells of 0.25 m; along one line at most 120. It touches at least 30.
    assert!(r.distance_m.unwrap() > 20.0, "driven {:?}", r.distance_m);
    let cells: std::collections::BTreeSet<(i64, i64)> = done
        .readings
        .iter()
        .filter_map(|r| r.truth)
        .map(|t| {
            (
                (t.pose.x / 0.25).floor() as i64,
                (t.pose.y / 0.25).floor() as i64,
            )
        })
        .collect();
    assert!(cells.len() >= 30, "{} cells", cells.len());
    assert_eq!(done.readings.len(), 6001, "10 Hz for 600 s, from t = 0");
}

#[test]
fn the_same_seed_gives_the_same_survey_file() {
    let mut s = scenario("survey_random_walk.toml");
    s.duration = 60.0;
    let dir = temp_dir("survey-seed");
    let bytes = |seed: u64| {
        let mut s = s.clone();
        s.seed = seed;
        let path = dir.join(format!("s{seed}.csv"));
        let done = survey::survey(&s, &mut []).expect("runs");
        navtwin::services::magmap::readings::write_readings(&path, &done.readings).expect("writes");
        std::fs::read(&path).expect("reads")
    };
    assert_eq!(bytes(5), bytes(5));
    assert_ne!(bytes(5), bytes(6));
}

/// A 3 m room, walls at ±1.5, and its planning grid: 5 cm cells, the walls
/// inflated by the robot's circumscribed radius.
fn square_room_grid() -> (TrueWorld, navtwin::world::grid::OccupancyGrid) {
    let world = common::square_room(3.0);
    let radius = common::waffle().footprint.circumscribed_radius();
    let grid = world_grid(&world, 0.05, radius).expect("grid");
    (world, grid)
}

#[test]
fn lanes_cover_a_square_room_boustrophedon() {
    let (world, grid) = square_room_grid();
    let runs = lawnmower::lanes(&grid, &world.bounds, 0.5, 0.1, false);
    // Lanes at y = -1.6 + 0.25 + 0.5 k; free (with 0.1 m either side) where
    // the cells at y ± 0.1 are: a cell is free when its centre is farther
    // than the radius 0.238 from a wall face at ±1.5, i.e. |centre| ≤ 1.262.
    // y = -1.35 and 1.15 fail (y ± 0.1 = ∓1.45, 1.25 fall in the cells
    // centred at ∓1.475, 1.275); -0.85, -0.35, 0.15, 0.65 remain.
    let ys: Vec<f64> = runs.iter().map(|r| r.from.1).collect();
    let expected = [-0.85, -0.35, 0.15, 0.65];
    assert_eq!(ys.len(), expected.len(), "{ys:?}");
    for (k, (run, y)) in runs.iter().zip(expected).enumerate() {
        assert!((run.from.1 - y).abs() < 1e-9 && (run.to.1 - y).abs() < 1e-9);
        // Each spans the free width less the margin: |x| ≤ 1.26 - 0.1, within a cell.
        let (lo, hi) = (run.from.0.min(run.to.0), run.from.0.max(run.to.0));
        assert!(
            (lo + 1.16).abs() < 0.06 && (hi - 1.16).abs() < 0.06,
            "{run:?}"
        );
        // Alternating direction by lane; lane 0 (y = -1.35) has no run, so
        // the first kept lane, lane 1, runs leftwards.
        assert_eq!(run.to.0 > run.from.0, k % 2 == 1, "lane {k}: {run:?}");
    }
    // Ordered from a start at the room's top right, the nearest lane end is
    // the top lane's right end: the order reverses and starts there.
    let ordered = lawnmower::order(&grid, (1.1, 1.1), runs.clone());
    assert!((ordered[0].from.1 - 0.65).abs() < 1e-9 && ordered[0].from.0 > 1.0);
    assert!((ordered[1].from.1 - 0.15).abs() < 1e-9 && ordered[1].from.0 < -1.0);
    assert_eq!(ordered.len(), runs.len());
}

#[test]
fn cross_hatched_lanes_add_the_same_lanes_along_y() {
    // The square room is the same turned a quarter: the lanes along y are
    // those along x with x and y swapped, after them.
    let (world, grid) = square_room_grid();
    let along_x = lawnmower::lanes(&grid, &world.bounds, 0.5, 0.1, false);
    let both = lawnmower::lanes(&grid, &world.bounds, 0.5, 0.1, true);
    assert_eq!(both.len(), 2 * along_x.len());
    assert_eq!(&both[..along_x.len()], &along_x[..]);
    let swap = |p: (f64, f64)| (p.1, p.0);
    for (x, y) in along_x.iter().zip(&both[along_x.len()..]) {
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9;
        assert!(
            close(swap(x.from), y.from) && close(swap(x.to), y.to),
            "{x:?} vs {y:?}"
        );
        // Lanes along y hold x fixed.
        assert!((y.from.0 - y.to.0).abs() < 1e-12, "{y:?}");
    }
}

#[test]
fn the_lawnmower_drives_every_lane() {
    let s = scenario("survey_lawnmower.toml");
    let done = survey::survey(&s, &mut []).expect("runs");
    let r = &done.report;
    assert!(r.passed(), "{}", r.verdict_line());
    let sv = r
        .mission
        .as_ref()
        .and_then(|m| m.survey.clone())
        .expect("survey");
    assert_eq!(sv.runs_skipped, Some(0));
    assert_eq!(sv.runs_done, sv.runs);
    assert!(sv.runs.unwrap_or(0) >= 15, "{sv:?}");
    // Every point of every lane, each 0.1 m, was driven within 0.1 m (the
    // follower's corner tolerance plus AMCL's error).
    let world = TrueWorld::load(&s.world).expect("world");
    let radius = common::waffle().footprint.circumscribed_radius();
    let grid = world_grid(&world, 0.05, radius).expect("grid");
    let spec = s.mission.survey.as_ref().expect("[survey]");
    let runs = lawnmower::lanes(
        &grid,
        &world.bounds,
        spec.lane_spacing,
        spec.margin,
        spec.crosshatch,
    );
    assert_eq!(Some(runs.len()), sv.runs);
    let track: Vec<(f64, f64)> = done
        .readings
        .iter()
        .filter_map(|r| r.truth)
        .map(|t| (t.pose.x, t.pose.y))
        .collect();
    for run in &runs {
        let length = (run.to.0 - run.from.0).abs();
        let steps = (length / 0.1).ceil() as usize;
        for k in 0..=steps {
            let f = k as f64 / steps.max(1) as f64;
            let p = (
                run.from.0 + f * (run.to.0 - run.from.0),
                run.from.1 + f * (run.to.1 - run.from.1),
            );
            let near = track
                .iter()
                .map(|q| (q.0 - p.0).hypot(q.1 - p.1))
                .fold(f64::INFINITY, f64::min);
            assert!(near < 0.1, "lane point {p:?} missed by {near:.3} m");
        }
    }
}

/// The configured sensor's hard iron (µT) and x/y gain ratio.
fn configured(s: &Scenario) -> ([f64; 3], f64) {
    let m = &s.sensors.magnetometer;
    (m.hard_iron.map(|h| h * 1e6), m.gain[0] / m.gain[1])
}

#[test]
fn the_ellipse_recovers_the_configured_offset_and_gain_ratio() {
    let s = scenario("survey_calibration_rotate.toml");
    let (hard_iron, ratio) = configured(&s);
    let mut rec = CalibrationRecorder::default();
    runner::run_observed(&s, &mut [&mut rec]).expect("runs");
    let fit = fit_ellipse(&rec.raw).expect("fits").calibration();
    // The same fit on noise-free readings of the same run (the true field at
    // the sensor with the configured gain and offset): what remains is the
    // field's own change over the sensor's circle, which no rotation in place
    // can tell from hard iron. It must be small at this spot...
    let m = &s.sensors.magnetometer;
    let ideal: Vec<Vector3<f64>> = rec
        .reference
        .iter()
        .map(|b| Vector3::from_fn(|c, _| b[c] * m.gain[c] + m.hard_iron[c] * 1e6))
        .collect();
    let ideal = fit_ellipse(&ideal).expect("fits").calibration();
    let (h_ideal, g_ideal) = ideal.sensor_model();
    let bias = [h_ideal[0] - hard_iron[0], h_ideal[1] - hard_iron[1]];
    assert!(bias[0].hypot(bias[1]) < 0.05, "field bias {bias:?} µT");
    // ...and the noisy fit is that plus noise: 15 nT over 651 readings moves
    // the centre by ~1 nT and the ratio by ~1e-4; allow 10 nT and 1e-3.
    let (h, g) = fit.sensor_model();
    for c in 0..2 {
        assert!(
            (h[c] - hard_iron[c]).abs() <= bias[c].abs() + 0.01,
            "axis {c}: hard iron {} against {}",
            h[c],
            hard_iron[c]
        );
    }
    let ratio_ideal = g_ideal[0] / g_ideal[1];
    assert!(
        ((g[0] / g[1]) - ratio).abs() <= (ratio_ideal - ratio).abs() + 1e-3,
        "gain ratio {} against {ratio}",
        g[0] / g[1]
    );
    // The gain ratio is 1.04 / 0.97 here; an identity fit would miss it by 0.07.
    assert!((g[0] / g[1] - 1.0).abs() > 0.05);
    assert_eq!(fit.gain[2], 1.0, "z is left alone");
}

#[test]
fn the_reference_fit_recovers_offset_and_gain_on_every_axis() {
    let mut s = scenario("survey_random_walk.toml");
    s.duration = 300.0;
    s.sensors.magnetometer.gain = [1.04, 0.97, 1.02];
    s.sensors.magnetometer.hard_iron = [2.0e-6, -1.2e-6, 0.9e-6];
    let fit = survey::calibrate(&s, Method::Reference).expect("fits");
    let (h, g) = fit.calibration.sensor_model();
    let want_h = [2.0, -1.2, 0.9];
    let want_g = [1.04, 0.97, 1.02];
    // Per axis σ_gain ≈ σ_noise / (std(raw) √n) = 0.0155 / (3 · 55) ≈ 1e-4
    // and σ_offset ≈ σ_gain · |mean| ≈ 1e-4 · 50 = 5e-3 µT: allow 10×.
    for c in 0..3 {
        assert!((g[c] - want_g[c]).abs() < 1e-3, "axis {c}: gain {}", g[c]);
        assert!(
            (h[c] - want_h[c]).abs() < 0.05,
            "axis {c}: hard iron {}",
            h[c]
        );
    }
    assert!(fit.rms_ut.iter().all(|r| *r < 0.03), "{:?}", fit.rms_ut);
    // The fitted correction undoes the sensor: inverse_of is its exact form.
    let exact = Calibration::inverse_of(s.sensors.magnetometer.hard_iron, want_g);
    let raw = Vector3::new(21.0, -3.0, -44.0);
    assert!((fit.calibration.apply(raw) - exact.apply(raw)).norm() < 0.05);
    assert!(
        (exact.apply(Vector3::new(
            1.04 * 10.0 + 2.0,
            0.97 * 20.0 - 1.2,
            1.02 * 30.0 + 0.9
        )) - Vector3::new(10.0, 20.0, 30.0))
        .norm()
            < 1e-12
    );
}

/// The online map's final MSE and the same model fitted offline on the
/// same readings with the same hyperparameters, scored the same way.
fn offline_mse(s: &Scenario, readings: &[SurveyReading]) -> [f64; 3] {
    let world = TrueWorld::load(&s.world).expect("world");
    let spec = s.mission.mapping.as_ref().expect("[mapping]");
    let samples: Vec<_> = thin(readings, spec.spacing)
        .iter()
        .filter_map(|r| r.sample())
        .collect();
    let b = &world.bounds;
    let (lo, hi) = (
        Vector2::new(b.min_x, b.min_y),
        Vector2::new(b.max_x, b.max_y),
    );
    let length = spec.length.unwrap_or(online::DEFAULT_LENGTH);
    let noise = spec.sigma_noise.unwrap_or(online::DEFAULT_SIGMA_NOISE);
    let model: Box<dyn FieldModel> = match spec.model {
        navtwin::services::survey::spec::OnlineModel::ReducedRank => {
            let p = SeParams {
                sigma_se: spec.sigma_se.unwrap_or(online::DEFAULT_SIGMA_SE),
                length,
                sigma_const: spec.sigma_const.unwrap_or(online::DEFAULT_SIGMA_CONST),
                sigma_noise: noise,
            };
            let opt = ReducedOptions {
                basis: spec.basis,
                fixed: Some([p; 3]),
                ..ReducedOptions::default()
            };
            Box::new(ReducedRankGp::fit(&samples, lo, hi, &opt).expect("fits"))
        }
        navtwin::services::survey::spec::OnlineModel::CurlFree => {
            let opt = CurlFreeOptions {
                basis: spec.basis,
                fixed: Some(CurlParams {
                    sigma_lin: spec.sigma_lin.unwrap_or(online::DEFAULT_SIGMA_LIN),
                    sigma_f: spec.sigma_f.unwrap_or(online::DEFAULT_SIGMA_F),
                    length,
                    sigma_noise: noise,
                }),
                ..CurlFreeOptions::default()
            };
            Box::new(CurlFreeGp::fit(&samples, lo, hi, &opt).expect("fits"))
        }
    };
    let (cells, _) = free_cells(&world).expect("cells");
    let truth = world.field_at(&cells, common::waffle().mag_mount.z);
    score("truth", &model.predict(&cells).mean, &complete(&truth))
        .mse
        .map(|v| v.expect("scored"))
}

/// Streaming = batch: the same readings fitted in one call with the same
/// hyperparameters give the same map, to rounding (the sums run in another
/// order, one reading at a time against blocks, and the solve amplifies that
/// by Z's condition number, ~1e8: so 1e-6 relative; one reading fewer moves
/// the MSE by ~1e-4).
fn assert_streaming_equals_batch(s: &Scenario, readings: &[SurveyReading], online: &[f64; 3]) {
    let batch = offline_mse(s, readings);
    for (c, (b, o)) in batch.iter().zip(online).enumerate() {
        assert!(
            (b - o).abs() <= 1e-6 * b,
            "axis {c}: online {o} offline {b}"
        );
    }
}

#[test]
fn survey_then_visit_finds_the_strongest_field_and_streaming_equals_batch() {
    let s = scenario("survey_then_visit_strongest_field.toml");
    let done = survey::survey(&s, &mut []).expect("runs");
    let r = &done.report;
    assert!(r.passed(), "{}", r.verdict_line());
    let m = r.mission.as_ref().expect("mission");
    let map = m.mapping.as_ref().expect("online map");
    assert_eq!(map.readings + map.thinned_out, done.readings.len());
    assert!(map.thinned_out > 0, "readings 5 mm apart are thinned");
    assert!(map.solves >= 30, "{} solves", map.solves);
    // Better than half the field's own variance on every axis: a map that
    // knew only the mean would score the variance itself.
    for c in 0..3 {
        assert!(
            map.mse_ut2[c] < 0.5 * map.field_variance_ut2[c],
            "axis {c}: MSE {} against variance {}",
            map.mse_ut2[c],
            map.field_variance_ut2[c]
        );
    }
    assert_streaming_equals_batch(&s, &done.readings, &map.mse_ut2);
    let goal = &m.goals[0];
    assert!(goal.outcome.reached);
    let check = goal.field.as_ref().expect("a field goal is checked");
    assert!(check.distance_m <= 0.3, "{check:?}");
}

/// Grid MSE per axis and the field's variance of a reduced-rank map of `readings`.
fn reduced_rank_grid_mse(world: &TrueWorld, readings: &[SurveyReading]) -> ([f64; 3], [f64; 3]) {
    let b = &world.bounds;
    let spec = ModelSpec {
        kind: ModelKind::ReducedRank,
        basis: None,
        noise_floor: None,
        domain: (
            Vector2::new(b.min_x, b.min_y),
            Vector2::new(b.max_x, b.max_y),
        ),
    };
    let model = spec.fit(readings).expect("fits");
    let (cells, _) = free_cells(world).expect("cells");
    let truth = world.field_at(&cells, common::waffle().mag_mount.z);
    let s = score("truth", &model.predict(&cells).mean, &complete(&truth));
    (
        s.mse.map(|v| v.expect("scored")),
        s.variance.map(|v| v.expect("scored")),
    )
}

#[test]
fn thinning_the_path_keeps_the_map_from_fitting_the_pose_error() {
    // Readings 5 mm apart share one AMCL pose error; given all of them,
    // maximum likelihood takes the error for field detail. The same
    // readings at their true positions need no thinning.
    let s = scenario("survey_lawnmower.toml");
    let done = survey::survey(&s, &mut []).expect("runs");
    let world = TrueWorld::load(&s.world).expect("world");
    let thinned = thin(&done.readings, DEFAULT_SPACING);
    assert!(thinned.len() * 8 < done.readings.len(), "{}", thinned.len());
    let at_truth: Vec<SurveyReading> = done
        .readings
        .iter()
        .map(|r| {
            let t = r.truth.expect("the twin knows the truth");
            let turn = t.pose.yaw - r.pose.yaw;
            let (bx, by) = (r.bx.expect("x"), r.by.expect("y"));
            SurveyReading {
                sensor: t.sensor,
                bx: Some(bx * turn.cos() - by * turn.sin()),
                by: Some(bx * turn.sin() + by * turn.cos()),
                ..*r
            }
        })
        .collect();
    let (good, var) = reduced_rank_grid_mse(&world, &thinned);
    let (all, _) = reduced_rank_grid_mse(&world, &done.readings);
    let (truth, _) = reduced_rank_grid_mse(&world, &at_truth);
    for c in 0..3 {
        assert!(
            good[c] < 0.25 * var[c],
            "thinned, axis {c}: {good:?} vs {var:?}"
        );
        assert!(truth[c] < 0.25 * var[c], "true poses, axis {c}: {truth:?}");
    }
    assert!(
        all[0] > 2.0 * good[0],
        "every reading at the estimated pose: x {} against thinned {}",
        all[0],
        good[0]
    );
}

#[test]
fn the_reduced_rank_online_map_equals_its_offline_fit() {
    let mut s = scenario("survey_lawnmower.toml");
    s.duration = 200.0;
    s.mission.mapping = Some(
        toml::from_str("model = \"reduced-rank\"\nbasis = 300\nsolve_every = 25.0")
            .expect("[mapping]"),
    );
    let done = survey::survey(&s, &mut []).expect("runs");
    let map = done.online_map().expect("online map");
    // Every 25 s up to the last tick before 200 s, then once at the end.
    assert_eq!(map.solves, 8, "7 periodic solves and the last");
    assert_streaming_equals_batch(&s, &done.readings, &map.mse_ut2);
}

#[test]
fn in_thesis_mode_the_reduced_rank_online_map_learns_z_from_every_heading() {
    let mut s = scenario("survey_lawnmower.toml");
    s.duration = 300.0;
    s.mission.survey.as_mut().expect("[survey]").thesis_mode = true;
    s.mission.mapping = Some(
        toml::from_str("model = \"reduced-rank\"\nbasis = 400\nsolve_every = 50.0")
            .expect("[mapping]"),
    );
    let done = survey::survey(&s, &mut []).expect("runs");
    let map = done.online_map().expect("online map");
    let z = map.z_readings.expect("a z model in thesis mode");
    assert!(
        z > 3 * map.readings,
        "z from {z}, x/y from {}",
        map.readings
    );
    // Better z than the same map fitted on the complete readings alone.
    let complete_only = offline_mse(&s, &done.readings);
    assert!(
        map.mse_ut2[2] < complete_only[2],
        "z MSE {} against {} from the complete readings",
        map.mse_ut2[2],
        complete_only[2]
    );
    for (online, offline) in map.mse_ut2.iter().zip(&complete_only).take(2) {
        assert!(
            (online - offline).abs() <= 1e-6 * offline,
            "x, y: {online} vs {offline}"
        );
    }
}

#[test]
fn field_goals_parse_and_resolve_on_a_map_file() {
    let g: Goal = "max_field@online".parse().expect("parses");
    assert_eq!(
        g,
        Goal::MapField {
            max: true,
            source: FieldSource::Online
        }
    );
    assert_eq!(g.to_string(), "max_field@online");
    assert!(g.needs_online_map());
    assert!("bed@online".parse::<Goal>().is_err());
    assert!("max_field@".parse::<Goal>().is_err());
    let world = common::square_room(3.0);
    let grid = world_grid(&world, 0.05, 0.2).expect("grid");
    // No online map: a named error, not a panic.
    let e = g.resolve(&world, &grid, 0.2, None).expect_err("no map");
    assert!(e.to_string().contains("online map"), "{e}");
    let dir = temp_dir("field-goal-map");
    let file = dir.join("map.csv");
    // The strongest row (2.0, 2.0) is inside the wall; the next is free.
    std::fs::write(
        &file,
        "x,y,bx,by,bz,bx_std,by_std,bz_std,b_norm\n\
         0.0,0.0,0,0,0,0,0,0,40.0\n\
         0.525,-0.325,0,0,0,0,0,0,55.5\n\
         2.0,2.0,0,0,0,0,0,0,90.0\n\
         -0.5,0.5,0,0,0,0,0,0,20.0\n",
    )
    .expect("writes");
    let max: Goal = "max_field@map.csv"
        .parse::<Goal>()
        .expect("parses")
        .relative_to(&dir);
    assert_eq!(
        max.resolve(&world, &grid, 0.2, None).expect("resolves"),
        (0.525, -0.325)
    );
    let min = Goal::MapField {
        max: false,
        source: FieldSource::File(file.clone()),
    };
    assert_eq!(
        min.resolve(&world, &grid, 0.2, None).expect("resolves"),
        (-0.5, 0.5)
    );
    std::fs::write(&file, "x,y,b_norm\n0.0,0.0,abc\n").expect("writes");
    let e = max
        .resolve(&world, &grid, 0.2, None)
        .expect_err("bad number");
    assert!(e.to_string().contains("line 2, column b_norm"), "{e}");
}

fn bad(text: &str) -> String {
    let path = root().join("scenarios/bad.toml");
    let head = "world = \"../worlds/apartment.toml\"\nrobot = \"../robots/turtlebot3_waffle_pi.urdf\"\nduration = 10.0\n";
    Scenario::from_text(&path, &format!("{head}{text}"))
        .expect_err("a bad section")
        .to_string()
}

#[test]
fn malformed_survey_and_mapping_sections_are_named_errors() {
    let cases = [
        (
            "[survey]\nmode = \"random_walk\"\nspeed = -0.1\n",
            "[survey] speed",
        ),
        ("[survey]\nmode = \"spiral\"\n", "spiral"),
        (
            "[survey]\nmode = \"lawnmower\"\nlane_spacing = 0.0\n",
            "[survey] lane_spacing",
        ),
        (
            "[survey]\nmode = \"lawnmower\"\narea = [[1.0, 0.0], [0.0, 1.0]]\n",
            "[survey] area",
        ),
        (
            "[survey]\nmode = \"random_walk\"\n[survey.calibration]\noffset_ut = [0.0, 0.0, 0.0]\ngain = [1.0, 0.0, 1.0]\n",
            "[survey.calibration] gain",
        ),
        ("[survey]\nmode = \"random_walk\"\ncolour = 3\n", "colour"),
        (
            "[mapping]\nmodel = \"reduced-rank\"\nbasis = 3\n",
            "[mapping] basis",
        ),
        (
            "[mapping]\nmodel = \"reduced-rank\"\nsigma_lin = 1.0\n",
            "[mapping] sigma_lin",
        ),
        (
            "[mapping]\nmodel = \"curl-free\"\nlength = -0.3\n",
            "[mapping] length",
        ),
        (
            "[mapping]\nmodel = \"curl-free\"\nspacing = -0.05\n",
            "[mapping] spacing",
        ),
        ("[mapping]\nmodel = \"exact\"\n", "exact"),
        ("[[goals]]\nto = \"max_field@online\"\n", "goals[0].to"),
    ];
    for (text, named) in cases {
        let e = bad(text);
        assert!(e.contains("bad.toml") && e.contains(named), "{text}: {e}");
    }
}

#[test]
fn the_command_line_surveys_and_calibrates() {
    let dir = temp_dir("survey-cli");
    let exe = env!("CARGO_BIN_EXE_navtwin");
    let short = dir.join("short.toml");
    let text = std::fs::read_to_string(root().join("scenarios/survey_random_walk.toml"))
        .expect("reads")
        .replace("duration = 600.0", "duration = 30.0")
        .replace("min_readings = 5900", "min_readings = 301")
        .replace("\"../", &format!("\"{}/", root().display()));
    std::fs::write(&short, text).expect("writes");
    let cal = dir.join("cal.toml");
    let out = Command::new(exe)
        .args(["survey", "calibrate"])
        .arg(root().join("scenarios/survey_calibration_rotate.toml"))
        .arg("--out")
        .arg(&cal)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fitted = Calibration::load(&cal).expect("the written file reads back");
    assert!((fitted.offset_ut[0] + 1.5 / 1.04).abs() < 0.1, "{fitted:?}");
    let csv = dir.join("survey.csv");
    let out = Command::new(exe)
        .arg("survey")
        .arg(&short)
        .arg("--out")
        .arg(&csv)
        .arg("--calibration")
        .arg(&cal)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("301 readings"), "{stdout}");
    let readings = read_readings(&csv, Vector2::new(-0.18, 0.0)).expect("reads back");
    assert_eq!(readings.len(), 301);
    assert!(readings.iter().all(|r| r.truth.is_some()));
    // A scenario without services to place the readings: exit 2, named.
    let out = Command::new(exe)
        .arg("survey")
        .arg(root().join("scenarios/station_to_kitchen.toml"))
        .arg("--out")
        .arg(dir.join("x.csv"))
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("station_to_kitchen.toml: survey"),
        "{stderr}"
    );
    assert!(!Path::new(&dir.join("x.csv")).exists());
}
