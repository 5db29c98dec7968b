use navtwin::interface::RobotInterface;
use navtwin::localize::likelihood::LikelihoodField;
use navtwin::localize::scan::ScanBeams;
use navtwin::msg::Message;
use navtwin::plan::raster::rasterize;
use navtwin::pose::Pose2;
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::world::World;
use std::path::Path;
fn main() {
    let world = World::load(Path::new("worlds/apartment.toml")).unwrap();
    let map = rasterize(&world.bounds, &world.shapes, 0.05).unwrap();
    let robot = RobotModel::load(Path::new("robots/turtlebot3_waffle_pi.urdf")).unwrap();
    let start = Pose2::new(0.0, 0.0, 0.0);
    let mut sim = Simulator::new(
        &world,
        &robot,
        start,
        &PhysicsConfig::default(),
        &SensorConfig::default(),
        1,
    )
    .unwrap();
    sim.run_until(0.5);
    let mut msgs = Vec::new();
    sim.take_messages(&mut msgs);
    let scan = msgs
        .iter()
        .rev()
        .find_map(|m| {
            if let Message::Scan(s) = m {
                Some(s.clone())
            } else {
                None
            }
        })
        .unwrap();
    println!(
        "truth {:?} scan stamp {:?} n {}",
        sim.truth().pose,
        scan.header.stamp,
        scan.ranges.len()
    );
    let field = LikelihoodField::new(&map, 0.2, 2.0, true);
    let mut b = ScanBeams::default();
    b.load(&scan, 180, -1.0, 3.5);
    b.compute_endpoints(&Pose2::new(-0.064, 0.0, 0.0), None);
    let score = |p: Pose2| {
        let (s, c) = p.yaw.sin_cos();
        let mut sum = 1.0f32;
        let mut dsum = 0.0;
        for (&ex, &ey) in b.x().iter().zip(b.y()) {
            let mx = p.x as f32 + c as f32 * ex - s as f32 * ey;
            let my = p.y as f32 + s as f32 * ex + c as f32 * ey;
            let pz = 0.5 * field.hit(mx, my) + 0.5 / 3.5;
            sum += pz * pz * pz;
            dsum += field.distance(mx as f64, my as f64).unwrap_or(2.0);
        }
        (sum, dsum / b.len() as f64)
    };
    for dx in [-0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2] {
        let line: Vec<String> = [-0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2]
            .iter()
            .map(|&dy| {
                let (s, d) = score(Pose2::new(dx, dy, 0.0));
                format!("{s:6.2}/{d:.3}")
            })
            .collect();
        println!("dx {dx:5}: {}", line.join(" "));
    }
    for da in [-0.1, -0.05, 0.0, 0.05, 0.1] {
        println!("da {da}: {:?}", score(Pose2::new(0.0, 0.0, da)));
    }
}
