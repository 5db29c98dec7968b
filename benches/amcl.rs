//! AMCL update time: one full filter update (motion model, laser model,
//! cluster estimate, KLD systematic resampling) with 500 and 2000 particles
//! at 60 and 180 beams, on a real scan taken by the simulated LDS-01 at the
//! apartment's station. The particle count is pinned (`min_particles =
//! max_particles`); odometry alternates ±0.2 m so every update moves the
//! particles and the cloud stays on the scan.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use navtwin::base::pose::Pose2;
use navtwin::msg::{LaserScan, Message, Odometry, Pose, Time};
use navtwin::robot::RobotModel;
use navtwin::robot::interface::RobotInterface;
use navtwin::services::localize::amcl::{Amcl, Step};
use navtwin::services::localize::params::AmclParams;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::raster::rasterize;

/// The apartment map, a scan at the station and an odometry message after it.
fn recorded() -> (navtwin::world::grid::OccupancyGrid, LaserScan, Odometry) {
    let root = env!("CARGO_MANIFEST_DIR");
    let world = TrueWorld::load(&Path::new(root).join("worlds/apartment.toml")).expect("world");
    let map = rasterize(&world.bounds, &world.shapes, 0.05).expect("map");
    let robot =
        RobotModel::load(&Path::new(root).join("robots/turtlebot3_waffle_pi.urdf")).expect("robot");
    let mut sim = Simulator::new(
        &world,
        &robot,
        world.start,
        &PhysicsConfig::default(),
        &SensorConfig::default(),
        1,
    )
    .expect("simulator");
    sim.run_until(1.05);
    let mut msgs = Vec::new();
    sim.take_messages(&mut msgs);
    let scan = msgs
        .iter()
        .rev()
        .find_map(|m| match m {
            Message::Scan(s) => Some(s.clone()),
            _ => None,
        })
        .expect("a scan");
    let odom = msgs
        .iter()
        .rev()
        .find_map(|m| match m {
            Message::Odom(o) => Some((**o).clone()),
            _ => None,
        })
        .expect("odometry");
    (map, scan, odom)
}

fn updates(c: &mut Criterion) {
    let (map, scan, odom) = recorded();
    let mut group = c.benchmark_group("amcl_update");
    group.measurement_time(Duration::from_secs(4));
    group.warm_up_time(Duration::from_secs(1));
    for particles in [500, 2000] {
        for beams in [60, 180] {
            let params = AmclParams {
                min_particles: particles,
                max_particles: particles,
                laser_max_beams: beams,
                initial_cov_xx: 0.05 * 0.05,
                initial_cov_yy: 0.05 * 0.05,
                initial_cov_aa: 0.05 * 0.05,
                ..AmclParams::default()
            };
            let mut amcl = Amcl::new(&map, &params, 7).expect("amcl");
            let mut k: u64 = 0;
            let mut scan = scan.clone();
            let mut odom = odom.clone();
            group.bench_function(format!("{particles}p_{beams}b"), |b| {
                b.iter(|| {
                    k += 1;
                    let t = Time::from_nanos(2_000_000_000 + k * 1_000_000);
                    let x = if k.is_multiple_of(2) { 0.0 } else { 0.2 };
                    odom.header.stamp = t;
                    odom.pose.pose = Pose::planar(&Pose2::new(x, 0.0, 0.0));
                    scan.header.stamp = t;
                    amcl.update(&Message::Odom(Box::new(odom.clone())));
                    let step = amcl.update(&Message::Scan(scan.clone()));
                    assert_eq!(step, Step::Updated);
                    black_box(amcl.filter_estimate())
                })
            });
            assert_eq!(amcl.particle_count(), particles);
        }
    }
    group.finish();
}

criterion_group!(benches, updates);
criterion_main!(benches);
