//! A full run in the apartment world (robot driving, every sensor at its
//! default rate, 500 Hz physics) against a bare rapier loop with the same
//! bodies and colliders, stepping and casting the same number of rays, with
//! no sensors and no messages. Each iteration simulates two seconds, so the
//! real-time factor is 2 s divided by the reported time.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::path::Path;

use navtwin::msg::Twist;
use navtwin::robot::RobotModel;
use navtwin::robot::interface::RobotInterface;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::sim::physics::Physics;
use navtwin::sim::true_world::TrueWorld;
use rapier2d::prelude::*;

const SIMULATED_S: f64 = 2.0;

fn inputs() -> (TrueWorld, RobotModel) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = TrueWorld::load(&root.join("worlds/apartment.toml")).expect("apartment loads");
    let robot =
        RobotModel::load(&root.join("robots/turtlebot3_waffle_pi.urdf")).expect("robot loads");
    (world, robot)
}

fn full_run(c: &mut Criterion) {
    let (world, robot) = inputs();
    let physics = PhysicsConfig::default();
    let sensors = SensorConfig::default();
    let rays_per_step = sensors.lidar.rate * sensors.lidar.beams as f64 / physics.rate;
    let mut group = c.benchmark_group("apartment_2s");
    group.sample_size(30);
    group.bench_function("navtwin", |b| {
        b.iter_batched(
            || {
                Simulator::new(&world, &robot, world.start, &physics, &sensors, 1)
                    .expect("sim builds")
            },
            |mut sim| {
                let mut inbox = Vec::new();
                while sim.seconds() < SIMULATED_S {
                    sim.send_command(Twist::planar(0.1, 0.3));
                    sim.run_until(sim.seconds() + 0.1);
                    sim.take_messages(&mut inbox);
                    inbox.clear();
                }
                sim
            },
            BatchSize::LargeInput,
        )
    });
    group.bench_function("bare_rapier", |b| {
        b.iter_batched(
            || Physics::new(&world.shapes, &robot, world.start, &physics).expect("physics builds"),
            |mut p| {
                let steps = (SIMULATED_S * physics.rate) as usize;
                let mut rays = 0.0;
                let mut hits = 0.0f32;
                let own = p.robots()[0].body;
                for k in 0..steps {
                    let body = &mut p.world.bodies[own];
                    let yaw = body.rotation().angle();
                    body.set_linvel(Vector::new(0.1 * yaw.cos(), 0.1 * yaw.sin()), true);
                    body.set_angvel(0.3, true);
                    p.world.step();
                    let origin = p.world.bodies[own].translation();
                    rays += rays_per_step;
                    while rays >= 1.0 {
                        rays -= 1.0;
                        let a = (k as f32) * 0.0174;
                        let ray = Ray::new(origin, Vector::new(a.cos(), a.sin()));
                        let filter = QueryFilter::default().exclude_rigid_body(own);
                        if let Some((_, toi)) = p.world.cast_ray(&ray, 3.5, true, filter) {
                            hits += toi;
                        }
                    }
                }
                (p, hits)
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

/// The station → door scenario with AMCL: 90 simulated seconds of planning,
/// following and localizing, so its real-time factor is 90 s over the time.
fn amcl_scenario(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario =
        navtwin::run::scenario::Scenario::load(&root.join("scenarios/station_to_door_amcl.toml"))
            .expect("scenario loads");
    let mut group = c.benchmark_group("station_to_door_amcl_90s");
    group.sample_size(10);
    group.bench_function("run", |b| {
        b.iter(|| navtwin::run::runner::run(&scenario, None).expect("runs"))
    });
    #[cfg(feature = "viewer")]
    {
        let rrd = std::env::temp_dir().join("navtwin-bench-station_to_door_amcl.rrd");
        let destinations = navtwin::edges::viewer::Destinations {
            rrd: Some(rrd.clone()),
            ..Default::default()
        };
        group.bench_function("run_with_rrd", |b| {
            b.iter(|| {
                navtwin::edges::viewer::with_recorder(&scenario.name, &destinations, |recorder| {
                    navtwin::run::runner::run_recorded(&scenario, None, &mut [recorder])
                })
                .expect("runs")
            })
        });
        let _ = std::fs::remove_file(rrd);
    }
    group.finish();
}

criterion_group!(benches, full_run, amcl_scenario);
criterion_main!(benches);
