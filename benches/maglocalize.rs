//! Magnetic localization costs on the strong-floor apartment: field-map
//! queries (mean and variance) from the precomputed grid against the
//! curl-free model itself (m = 1000, one batch); one magnetic filter update
//! (motion, field likelihood, cluster estimate, KLD resampling) at 1,000,
//! 5,000 and 20,000 particles (pinned); and one SLAM update (EKF predict
//! and correct) at m = 300, 400 and 600 basis functions.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Vector2, Vector3};
use navtwin::base::noise::NoiseStream;
use navtwin::base::pose::Pose2;
use navtwin::msg::{Header, MagneticField, Message, Odometry, Time, Vector3 as MsgVector3};
use navtwin::robot::Mount;
use navtwin::robot::calibration::Calibration;
use navtwin::services::localize::amcl::{Amcl, Step};
use navtwin::services::localize::factory::challenge_rule;
use navtwin::services::localize::magnetic::MagneticParams;
use navtwin::services::localize::magnetic::field_grid::{
    FieldAt, FieldGrid, FieldLookup, ModelLookup,
};
use navtwin::services::localize::magnetic::likelihood::FieldLikelihood;
use navtwin::services::localize::magnetic::lost::LostDetector;
use navtwin::services::localize::magnetic::sensor::FieldSensor;
use navtwin::services::localize::params::AmclParams;
use navtwin::services::localize::slam::ekf::FieldSlam;
use navtwin::services::magmap::Sample;
use navtwin::services::magmap::basis::LaplaceBasis;
use navtwin::services::magmap::curlfree::{CurlFreeGp, CurlFreeOptions, CurlParams};
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::planning_grid::world_grid;

const MOUNT: Mount = Mount {
    x: -0.18,
    y: 0.0,
    z: 0.2,
    yaw: 0.0,
};

/// The strong-floor field sampled along passes 0.25 m apart every 2 cm,
/// a curl-free model on it (fixed hyperparameters, m = 1000) and its grid.
fn map() -> (TrueWorld, CurlFreeGp, FieldGrid) {
    let root = env!("CARGO_MANIFEST_DIR");
    let world = TrueWorld::load(&Path::new(root).join("worlds/apartment_strong_floor.toml"))
        .expect("world");
    let b = world.bounds;
    let mut samples = Vec::new();
    let mut y = b.min_y + 0.15;
    while y < b.max_y - 0.1 {
        let mut x = b.min_x + 0.15;
        while x < b.max_x - 0.1 {
            if world.is_free(x, y) {
                let f = world.field.at(Vector3::new(x, y, MOUNT.z)) * 1e6;
                samples.push(Sample {
                    position: Vector2::new(x, y),
                    field: f,
                });
            }
            x += 0.02;
        }
        y += 0.25;
    }
    let opt = CurlFreeOptions {
        fixed: Some(CurlParams {
            sigma_lin: 1.0,
            sigma_f: 3.9,
            length: 0.3,
            sigma_noise: 0.2,
        }),
        ..CurlFreeOptions::default()
    };
    let model = CurlFreeGp::fit(
        &samples,
        Vector2::new(b.min_x, b.min_y),
        Vector2::new(b.max_x, b.max_y),
        &opt,
    )
    .expect("fit");
    let grid = world_grid(&world, 0.05, 0.0).expect("grid");
    let field = FieldGrid::from_model(&model, &grid, 1);
    (world, model, field)
}

fn random_points(world: &TrueWorld, n: usize) -> Vec<Vector2<f64>> {
    let mut rng = NoiseStream::new(3, "bench-points");
    let b = world.bounds;
    (0..n)
        .map(|_| {
            Vector2::new(
                b.min_x + rng.uniform() * (b.max_x - b.min_x),
                b.min_y + rng.uniform() * (b.max_y - b.min_y),
            )
        })
        .collect()
}

fn queries(c: &mut Criterion, world: &TrueWorld, model: &CurlFreeGp, field: &FieldGrid) {
    let mut group = c.benchmark_group("field_map_query");
    group.measurement_time(Duration::from_secs(4));
    group.warm_up_time(Duration::from_secs(1));
    for n in [1000usize, 20_000] {
        let points = random_points(world, n);
        let mut out: Vec<FieldAt> = Vec::new();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(format!("grid_{n}"), |b| {
            b.iter(|| {
                field.lookup(black_box(&points), &mut out);
                black_box(out.len())
            })
        });
        if n <= 1000 {
            let exact = ModelLookup {
                model,
                prior: field.prior(),
            };
            group.bench_function(format!("exact_{n}"), |b| {
                b.iter(|| {
                    exact.lookup(black_box(&points), &mut out);
                    black_box(out.len())
                })
            });
        }
    }
    group.finish();
}

fn odometry(t: Time, pose: &Pose2) -> Message {
    Message::Odom(Box::new(Odometry::planar(t, pose, 0.0, 0.0)))
}

fn reading(world: &TrueWorld, t: Time, pose: &Pose2) -> Message {
    let (x, y) = pose.transform_point(MOUNT.x, MOUNT.y);
    let b = world.field.at(Vector3::new(x, y, MOUNT.z));
    let (s, c) = pose.yaw.sin_cos();
    Message::Mag(MagneticField {
        header: Header::new(t, "mag_link"),
        magnetic_field: MsgVector3::new(c * b.x + s * b.y, -s * b.x + c * b.y, b.z),
        magnetic_field_covariance: [0.0; 9],
    })
}

fn filter_updates(c: &mut Criterion, world: &TrueWorld, field: &FieldGrid) {
    let mut group = c.benchmark_group("magnetic_update");
    group.measurement_time(Duration::from_secs(5));
    group.warm_up_time(Duration::from_secs(1));
    let max_std = field.known_cells().map(|(_, s)| s).fold(0.0, f64::max);
    let free = field.surveyed(0.5 * max_std).expect("surveyed");
    // As a run has it: the floor plan and the lost test (which, the cloud
    // claiming a position, takes a weighted median at every update).
    let plan = world_grid(world, 0.05, 0.0).expect("floor plan");
    let defaults = MagneticParams::default();
    let start = Pose2::new(0.5, 0.0, 0.0);
    for particles in [1000usize, 5000, 20_000] {
        let params = AmclParams {
            min_particles: particles,
            max_particles: particles,
            initial_pose_x: start.x,
            initial_pose_y: start.y,
            initial_cov_xx: 0.05 * 0.05,
            initial_cov_yy: 0.05 * 0.05,
            initial_cov_aa: 0.05 * 0.05,
            ..AmclParams::default()
        };
        let sensor = FieldSensor::new(
            Some(field.clone()),
            FieldLikelihood::new(MOUNT, 3.0, false).with_error_length(defaults.error_length),
            Calibration::default(),
        );
        let mut amcl = Amcl::magnetic(sensor, &free, &params, (0.05, 0.1), 7)
            .expect("filter")
            .with_floor_plan(&plan)
            .with_lost_detector(
                LostDetector::new(
                    defaults.lost_nis,
                    defaults.lost_window,
                    defaults.max_inflation,
                ),
                challenge_rule(&defaults),
            );
        let mut k: u64 = 0;
        group.bench_function(format!("{particles}p"), |b| {
            b.iter(|| {
                k += 1;
                let t = Time::from_nanos(1_000_000_000 + k * 100_000_000);
                let odom = Pose2::new(if k.is_multiple_of(2) { 0.0 } else { 0.1 }, 0.0, 0.0);
                amcl.update(&odometry(t, &odom));
                let truth = start.compose(&odom);
                let step = amcl.update(&reading(world, t, &truth));
                assert_eq!(step, Step::Updated);
                black_box(amcl.filter_estimate())
            })
        });
        assert_eq!(amcl.particle_count(), particles);
        assert!(
            amcl.challenges().is_empty(),
            "the bench's robot is never lost"
        );
    }
    group.finish();
}

fn slam_updates(c: &mut Criterion, world: &TrueWorld) {
    let mut group = c.benchmark_group("slam_update");
    group.measurement_time(Duration::from_secs(5));
    group.warm_up_time(Duration::from_secs(1));
    let b = world.bounds;
    let params = CurlParams {
        sigma_lin: 50.0,
        sigma_f: 3.9,
        length: 0.3,
        sigma_noise: 1.0,
    };
    for m in [300usize, 400, 600] {
        let basis = LaplaceBasis::new(
            Vector2::new(b.min_x, b.min_y),
            Vector2::new(b.max_x, b.max_y),
            0.3,
            None,
            m,
        )
        .expect("basis");
        let start = Pose2::new(0.5, 0.0, 0.0);
        let mut slam = FieldSlam::new(basis, &params, MOUNT, start, [0.0; 3]);
        let mut k: u64 = 0;
        group.bench_function(format!("m{m}"), |bch| {
            bch.iter(|| {
                k += 1;
                let forward = if k.is_multiple_of(2) { 0.05 } else { -0.05 };
                slam.predict(&Pose2::new(forward, 0.0, 0.0), [1e-5, 1e-5, 1e-6]);
                let pose = slam.pose();
                let Message::Mag(m) = reading(world, Time::default(), &pose) else {
                    unreachable!()
                };
                let f = &m.magnetic_field;
                black_box(slam.update(Vector3::new(f.x, f.y, f.z) * 1e6))
            })
        });
    }
    group.finish();
}

fn all(c: &mut Criterion) {
    let (world, model, field) = map();
    queries(c, &world, &model, &field);
    filter_updates(c, &world, &field);
    slam_updates(c, &world);
}

criterion_group!(benches, all);
criterion_main!(benches);
