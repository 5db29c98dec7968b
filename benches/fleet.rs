//! A fleet in the warehouse: the cost of one simulated second against the
//! robot count (1, 2, 4, 8, 16, 32), every robot driving a slow circle with
//! every sensor at its default rate and 500 Hz physics, all in one rapier
//! world where each LiDAR sees the others. The real-time factor is 1 s over
//! the reported time; the cost per robot is the time over the count.
//!
//! `fleet_services_10s` adds each robot's services: a fleet scenario of n
//! robots in the warehouse, each localizing with AMCL on its own LiDAR and
//! driving rotate-then-drive to a goal 3 m ahead, run for 10 simulated
//! seconds by the fleet runner (the world built in the timing).

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use std::path::Path;

use navtwin::base::pose::Pose2;
use navtwin::msg::Twist;
use navtwin::robot::RobotModel;
use navtwin::robot::interface::RobotInterface;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::sim::true_world::TrueWorld;

const SIMULATED_S: f64 = 1.0;

/// The first `n` starts on a 1 m lattice over the warehouse with 0.6 m of
/// clearance along `lane` metres ahead of each (0: at the start alone),
/// each robot facing +x and the next start past its lane.
fn lattice(world: &TrueWorld, n: usize, lane: f64) -> Vec<Pose2> {
    let b = world.bounds;
    let mut out = Vec::new();
    let mut y = b.min_y + 1.0;
    while y < b.max_y && out.len() < n {
        let mut x = b.min_x + 1.0;
        while x + lane < b.max_x && out.len() < n {
            let samples = (lane / 0.1).round() as usize;
            if (0..=samples).all(|k| world.clearance(x + 0.1 * k as f64, y) >= 0.6) {
                out.push(Pose2::new(x, y, 0.0));
                x += (lane + 0.4).max(1.0);
            } else {
                x += 1.0;
            }
        }
        y += 1.0;
    }
    assert_eq!(out.len(), n, "the warehouse holds {n} robots so");
    out
}

fn fleet(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = TrueWorld::load(&root.join("worlds/warehouse.toml")).expect("warehouse loads");
    let robot =
        RobotModel::load(&root.join("robots/turtlebot3_waffle_pi.urdf")).expect("robot loads");
    let (physics, sensors) = (PhysicsConfig::default(), SensorConfig::default());
    let mut group = c.benchmark_group("fleet_1s");
    group.sample_size(10);
    for n in [1usize, 2, 4, 8, 16, 32] {
        let at = lattice(&world, n, 0.0);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            b.iter_batched(
                || {
                    let mut sim = Simulator::new(&world, &robot, at[0], &physics, &sensors, 1)
                        .expect("sim builds");
                    for (k, start) in at.iter().enumerate().skip(1) {
                        sim.add_robot(&format!("tb3_{k}"), &robot, *start, &sensors, 1)
                            .expect("a robot joins");
                    }
                    sim
                },
                |mut sim| {
                    let mut inbox = Vec::new();
                    while sim.seconds() < SIMULATED_S {
                        for i in 0..n {
                            let mut member = sim.member(i);
                            member.send_command(Twist::planar(0.1, 0.3));
                        }
                        sim.run_until(sim.seconds() + 0.1);
                        for i in 0..n {
                            sim.member(i).take_messages(&mut inbox);
                        }
                        inbox.clear();
                    }
                    sim
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// A fleet scenario: `starts.len()` robots, each with AMCL and a goal 3 m
/// ahead of its start.
fn services_scenario(root: &Path, starts: &[Pose2]) -> navtwin::run::scenario::Scenario {
    let mut text = String::from(
        "world = \"../worlds/warehouse.toml\"\nrobot = \"../robots/turtlebot3_waffle_pi.urdf\"\n\
         seed = 1\nduration = 10.0\n[localization]\nmethod = \"amcl\"\n\
         [follower.rotate_then_drive]\nspeed = 0.2\n",
    );
    for (k, p) in starts.iter().enumerate() {
        text.push_str(&format!(
            "[[robots]]\nname = \"tb3_{k}\"\nstart = {{ x = {}, y = {}, yaw = 0.0 }}\n\
             goals = [{{ to = \"{},{}\" }}]\n",
            p.x,
            p.y,
            p.x + 3.0,
            p.y
        ));
    }
    let path = root.join("scenarios/bench_fleet.toml");
    navtwin::run::scenario::Scenario::from_text(&path, &text).expect("the bench's scenario")
}

fn fleet_services(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let world = TrueWorld::load(&root.join("worlds/warehouse.toml")).expect("warehouse loads");
    let mut group = c.benchmark_group("fleet_services_10s");
    group.sample_size(10);
    for n in [1usize, 4, 16] {
        let scenario = services_scenario(root, &lattice(&world, n, 3.6));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| navtwin::run::runner::run(&scenario, None).expect("the fleet runs"))
        });
    }
    group.finish();
}

criterion_group!(benches, fleet, fleet_services);
criterion_main!(benches);
