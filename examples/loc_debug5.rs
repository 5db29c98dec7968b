use navtwin::interface::RobotInterface;
use navtwin::localize::{self, AmclParams, LocalizerKind};
use navtwin::msg::{Message, Twist};
use navtwin::plan::raster::rasterize;
use navtwin::pose::{Pose2, angle_diff};
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::world::World;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let sigma: f64 = a[1].parse().unwrap();
    let alpha: f64 = a[2].parse().unwrap();
    let world = World::load(Path::new("worlds/apartment.toml")).unwrap();
    let map = rasterize(&world.bounds, &world.shapes, 0.05).unwrap();
    let robot = RobotModel::load(Path::new("robots/turtlebot3_waffle_pi.urdf")).unwrap();
    let mut sim = Simulator::new(
        &world,
        &robot,
        Pose2::default(),
        &PhysicsConfig::default(),
        &SensorConfig::default(),
        11,
    )
    .unwrap();
    let p = AmclParams {
        sigma_hit: sigma,
        odom_alpha1: alpha,
        odom_alpha2: alpha,
        odom_alpha3: alpha,
        odom_alpha4: alpha,
        initial_cov_xx: 1e-4,
        initial_cov_yy: 1e-4,
        initial_cov_aa: 1e-4,
        ..AmclParams::default()
    };
    let mut loc = localize::create(LocalizerKind::Amcl, &map, &p, 11).unwrap();
    let mut msgs = Vec::new();
    let mut truth: Vec<(u64, Pose2)> = vec![];
    let mut k = 0u64;
    while sim.seconds() < 30.0 {
        if k % 50 == 0 {
            sim.send_command(Twist::planar(0.1, 0.2));
        }
        k += 1;
        sim.step();
        truth.push(((sim.seconds() * 1e9).round() as u64, sim.truth().pose));
        sim.take_messages(&mut msgs);
        for m in msgs.drain(..) {
            if let Some(e) = loc.update(&m) {
                let t = (e.stamp.seconds() * 1e9).round() as u64;
                let tr = truth.iter().min_by_key(|x| x.0.abs_diff(t)).unwrap().1;
                // error in the robot frame
                let d = tr.inverse().compose(&e.pose);
                println!(
                    "t {:.2} err robot-frame ({:+.3}, {:+.3}, {:+.3}) sig {:.3}",
                    e.stamp.seconds(),
                    d.x,
                    d.y,
                    angle_diff(e.pose.yaw, tr.yaw),
                    e.position_sigma()
                );
            }
        }
    }
}
