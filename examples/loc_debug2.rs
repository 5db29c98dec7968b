use navtwin::interface::RobotInterface;
use navtwin::localize::{self, AmclParams, LocalizerKind};
use navtwin::msg::{Message, Twist};
use navtwin::plan::raster::rasterize;
use navtwin::pose::Pose2;
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::world::World;
use std::path::Path;
fn main() {
    let deskew = std::env::args().nth(1).as_deref() == Some("1");
    let w: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.0);
    let world = World::load(Path::new("worlds/apartment.toml")).unwrap();
    let map = rasterize(&world.bounds, &world.shapes, 0.05).unwrap();
    let robot = RobotModel::load(Path::new("robots/turtlebot3_waffle_pi.urdf")).unwrap();
    let start = Pose2::new(-0.7, -0.2, 0.0);
    let mut sim = Simulator::new(
        &world,
        &robot,
        start,
        &PhysicsConfig::default(),
        &SensorConfig::default(),
        1,
    )
    .unwrap();
    let p = AmclParams {
        initial_pose_x: -0.7,
        initial_pose_y: -0.2,
        deskew,
        ..AmclParams::default()
    };
    let mut loc = localize::create(LocalizerKind::Amcl, &map, &p, 1).unwrap();
    let mut msgs = Vec::new();
    let mut truth_log: Vec<(f64, Pose2)> = vec![];
    while sim.seconds() < 20.0 {
        sim.send_command(Twist::planar(0.1, w));
        sim.run_until(sim.seconds() + 0.1);
        truth_log.push((sim.seconds(), sim.truth().pose));
        sim.take_messages(&mut msgs);
        for m in msgs.drain(..) {
            if let Message::Odom(o) = &m {
                if (o.header.stamp.seconds() * 10.0).round() % 20.0 == 0.0 && false {
                    println!("odom {:?}", o.pose.pose.to_pose2());
                }
            }
            if let Some(e) = loc.update(&m) {
                let t = e.stamp.seconds();
                let tr = truth_log
                    .iter()
                    .min_by(|a, b| (a.0 - t).abs().partial_cmp(&(b.0 - t).abs()).unwrap())
                    .unwrap();
                println!(
                    "t {t:.2} est ({:.3},{:.3},{:.3}) truth@{:.2} ({:.3},{:.3},{:.3}) sig {:.3}",
                    e.pose.x,
                    e.pose.y,
                    e.pose.yaw,
                    tr.0,
                    tr.1.x,
                    tr.1.y,
                    tr.1.yaw,
                    e.position_sigma()
                );
            }
        }
    }
}
