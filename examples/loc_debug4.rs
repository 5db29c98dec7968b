use navtwin::interface::RobotInterface;
use navtwin::localize::history::OdomHistory;
use navtwin::localize::likelihood::LikelihoodField;
use navtwin::localize::scan::{ScanBeams, stamp_ns};
use navtwin::msg::{Message, Twist};
use navtwin::plan::raster::rasterize;
use navtwin::pose::Pose2;
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::world::World;
use std::path::Path;
fn main() {
    let w: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let v: f64 = std::env::args().nth(2).unwrap().parse().unwrap();
    let world = World::load(Path::new("worlds/apartment.toml")).unwrap();
    let map = rasterize(&world.bounds, &world.shapes, 0.05).unwrap();
    let robot = RobotModel::load(Path::new("robots/turtlebot3_waffle_pi.urdf")).unwrap();
    let mut sim = Simulator::new(
        &world,
        &robot,
        Pose2::default(),
        &PhysicsConfig::default(),
        &SensorConfig::default(),
        1,
    )
    .unwrap();
    let field = LikelihoodField::new(
        &map,
        std::env::var("SIGMA")
            .map(|s| s.parse().unwrap())
            .unwrap_or(0.2),
        2.0,
        true,
    );
    let mut hist = OdomHistory::new(120);
    let mut msgs = Vec::new();
    let mut pending: Option<(navtwin::msg::LaserScan, Pose2)> = None;
    let mut n = 0;
    let mut odom0: Option<Pose2> = None;
    while sim.seconds() < 6.0 {
        sim.send_command(Twist::planar(v, w));
        sim.step();
        sim.take_messages(&mut msgs);
        for m in msgs.drain(..) {
            match m {
                Message::Odom(o) => {
                    let p = o.pose.pose.to_pose2();
                    odom0.get_or_insert(p);
                    hist.push(stamp_ns(o.header.stamp), p);
                }
                Message::Scan(s) => {
                    if sim.seconds() > 2.0 {
                        pending = Some((s, sim.truth().pose));
                    }
                }
                _ => {}
            }
        }
        if let Some((s, truth)) = &pending {
            if hist.latest().unwrap().0 >= stamp_ns(s.header.stamp) {
                let odom = hist.at(stamp_ns(s.header.stamp)).unwrap();
                for deskew in [false, true] {
                    let mut b = ScanBeams::default();
                    b.load(s, 180, -1.0, 3.5);
                    b.compute_endpoints(&Pose2::new(-0.064, 0.0, 0.0), deskew.then_some(&hist));
                    let mut best = ((0.0, 0.0, 0.0), f32::MIN);
                    for k in -20..=20 {
                        for ix in -10..=10 {
                            for iy in -10..=10 {
                                let da = k as f64 * 0.004;
                                let (dx, dy) = (ix as f64 * 0.005, iy as f64 * 0.005);
                                let p = Pose2::new(truth.x + dx, truth.y + dy, truth.yaw + da);
                                let (sn, c) = p.yaw.sin_cos();
                                let mut sum = 1.0f32;
                                for (&ex, &ey) in b.x().iter().zip(b.y()) {
                                    let mx = p.x as f32 + c as f32 * ex - sn as f32 * ey;
                                    let my = p.y as f32 + sn as f32 * ex + c as f32 * ey;
                                    let pz = 0.5 * field.hit(mx, my) + 0.5 / 3.5;
                                    sum += pz * pz * pz;
                                }
                                if sum > best.1 {
                                    best = ((dx, dy, da), sum);
                                }
                            }
                        }
                    }
                    print!("deskew {deskew}: best {:.3?}  ", best.0);
                }
                println!(" odom yaw - truth yaw {:.4}", odom.yaw - truth.yaw);
                pending = None;
                n += 1;
                if n > 8 {
                    break;
                }
            }
        }
    }
}
