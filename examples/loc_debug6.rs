use navtwin::interface::RobotInterface;
use navtwin::localize::{Amcl, AmclParams};
use navtwin::msg::Message;
use navtwin::plan::raster::rasterize;
use navtwin::pose::Pose2;
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::world::World;
use std::path::Path;
fn main() {
    let sigma: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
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
        initial_pose_x: 0.1,
        initial_cov_xx: 0.01,
        initial_cov_yy: 0.01,
        initial_cov_aa: 0.01,
        ..AmclParams::default()
    };
    let mut amcl = Amcl::new(&map, &p, 11).unwrap();
    let mut msgs = Vec::new();
    while sim.seconds() < 6.0 {
        sim.run_until(sim.seconds() + 0.1);
        sim.take_messages(&mut msgs);
        for m in msgs.drain(..) {
            if matches!(m, Message::Scan(_)) {
                amcl.request_nomotion_update();
            }
            if amcl.update(&m) == navtwin::localize::amcl::Step::Updated {
                let g = amcl.filter_estimate();
                println!(
                    "{:.1} n {} mean ({:.3},{:.3},{:.3}) sd ({:.3},{:.3},{:.3})",
                    sim.seconds(),
                    amcl.particle_count(),
                    g.mean.x,
                    g.mean.y,
                    g.mean.yaw,
                    g.cov[0][0].sqrt(),
                    g.cov[1][1].sqrt(),
                    g.cov[2][2].sqrt()
                );
            }
        }
    }
}
