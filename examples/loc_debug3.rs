use navtwin::interface::RobotInterface;
use navtwin::localize::{self, AmclParams, LocalizerKind};
use navtwin::msg::Twist;
use navtwin::plan::raster::rasterize;
use navtwin::pose::{Pose2, angle_diff};
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::world::World;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let alpha: f64 = a[1].parse().unwrap();
    let cov: f64 = a[2].parse().unwrap();
    let deskew = a[3] == "1";
    let edge = a[4] == "1";
    let world = World::load(Path::new("worlds/apartment.toml")).unwrap();
    let map = rasterize(&world.bounds, &world.shapes, 0.05).unwrap();
    let robot = RobotModel::load(Path::new("robots/turtlebot3_waffle_pi.urdf")).unwrap();
    for seed in [11u64, 12, 13] {
        let start = Pose2::new(0.0, 0.0, 0.0);
        let mut sim = Simulator::new(
            &world,
            &robot,
            start,
            &PhysicsConfig::default(),
            &SensorConfig::default(),
            seed,
        )
        .unwrap();
        let dir = seed as f64 * 2.1;
        let p = AmclParams {
            initial_pose_x: if cov < 1e-3 { 0.0 } else { 0.3 * dir.cos() },
            initial_pose_y: if cov < 1e-3 { 0.0 } else { 0.3 * dir.sin() },
            initial_pose_a: if cov < 1e-3 { 0.0 } else { 0.3 },
            odom_alpha1: alpha,
            odom_alpha2: alpha,
            odom_alpha3: alpha,
            odom_alpha4: alpha,
            initial_cov_xx: cov,
            initial_cov_yy: cov,
            initial_cov_aa: if cov < 1e-3 { 1e-6 } else { 0.068 },
            sigma_hit: std::env::var("SIGMA")
                .map(|s| s.parse().unwrap())
                .unwrap_or(0.2),
            z_rand: std::env::var("ZRAND")
                .map(|s| s.parse().unwrap())
                .unwrap_or(0.5),
            laser_model_type: if std::env::var("PROD").is_ok() {
                navtwin::localize::likelihood::LaserModel::LikelihoodFieldProduct
            } else {
                navtwin::localize::likelihood::LaserModel::LikelihoodField
            },
            laser_max_beams: std::env::var("BEAMS")
                .map(|s| s.parse().unwrap())
                .unwrap_or(180),
            z_hit: std::env::var("ZHIT")
                .map(|s| s.parse().unwrap())
                .unwrap_or(0.5),
            deskew,
            map_surface_at_cell_edge: edge,
            ..AmclParams::default()
        };
        let mut loc = localize::create(LocalizerKind::Amcl, &map, &p, seed).unwrap();
        let mut msgs = Vec::new();
        let mut errs = vec![];
        let mut line = String::new();
        while sim.seconds() < 60.0 {
            sim.send_command(Twist::planar(0.1, 0.2));
            sim.run_until(sim.seconds() + 0.1);
            sim.take_messages(&mut msgs);
            for m in msgs.drain(..) {
                loc.update(&m);
            }
            let e = loc.estimate().pose;
            let t = sim.truth().pose;
            let d = e.distance(&t);
            if sim.seconds() >= 10.0 {
                errs.push(d);
            }
            let k = (sim.seconds() * 10.0).round() as i64;
            if k % 50 == 0 {
                line += &format!(" {:.3}/{:.3}", d, angle_diff(e.yaw, t.yaw));
            }
        }
        let rmse = (errs.iter().map(|d| d * d).sum::<f64>() / errs.len() as f64).sqrt();
        println!("seed {seed} rmse {rmse:.4} |{line}");
    }
}
