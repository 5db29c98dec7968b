//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod interop;

use navtwin::base::pose::Pose2;
use navtwin::base::shapes::{Bounds, Rect, Shape};
use navtwin::robot::RobotModel;
use navtwin::sim::Simulator;
use navtwin::sim::config::{PhysicsConfig, SensorConfig};
use navtwin::sim::field::MagneticField;
use navtwin::sim::true_world::TrueWorld;
use navtwin::world::World;
use std::path::Path;

/// The Waffle Pi from the shipped URDF.
pub fn waffle() -> RobotModel {
    RobotModel::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/turtlebot3_waffle_pi.urdf"
    )))
    .expect("the shipped robot loads")
}

/// A square room of inner side `side` centred on the origin, walls 0.1 m
/// thick, its true field the Earth's alone.
pub fn square_room(side: f64) -> TrueWorld {
    let h = side / 2.0;
    let t = 0.05;
    let wall = |cx, cy, hx, hy| {
        Shape::Rect(Rect {
            cx,
            cy,
            half_x: hx,
            half_y: hy,
            yaw: 0.0,
        })
    };
    let world = World {
        name: "square".into(),
        bounds: Bounds {
            min_x: -h - 2.0 * t,
            min_y: -h - 2.0 * t,
            max_x: h + 2.0 * t,
            max_y: h + 2.0 * t,
        },
        shapes: vec![
            wall(h + t, 0.0, t, h + 2.0 * t),
            wall(-h - t, 0.0, t, h + 2.0 * t),
            wall(0.0, h + t, h + 2.0 * t, t),
            wall(0.0, -h - t, h + 2.0 * t, t),
        ],
        landmarks: vec![],
        start: Pose2::default(),
    };
    TrueWorld {
        world,
        field: MagneticField::default(),
        field_known: true,
    }
}

/// A simulator with default physics and sensors.
pub fn simulator(world: &TrueWorld, start: Pose2, seed: u64) -> Simulator {
    Simulator::new(
        world,
        &waffle(),
        start,
        &PhysicsConfig::default(),
        &SensorConfig::default(),
        seed,
    )
    .expect("simulator builds")
}

/// The crate's folder.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty temporary folder for one test.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("navtwin-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Runs the `navtwin` binary from the repository root with `args`.
pub fn navtwin(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("navtwin runs")
}

/// Drives the strong floor's lawnmower survey
/// (`scenarios/survey_lawnmower_strong_floor.toml`: a reading every
/// centimetre, poses from AMCL) and writes its readings to `path`.
pub fn strong_floor_survey(path: &Path) {
    navtwin_ok(&[
        "survey",
        "scenarios/survey_lawnmower_strong_floor.toml",
        "--out",
        path.to_str().expect("a UTF-8 path"),
    ]);
}

/// The strong floor's lawnmower survey scenario as text, its world and
/// robot paths made absolute so it parses from any folder.
pub fn strong_floor_survey_text() -> String {
    let at = |folder: &str| format!("\"{}/{folder}/", root().display());
    std::fs::read_to_string(root().join("scenarios/survey_lawnmower_strong_floor.toml"))
        .expect("the survey scenario")
        .replace("\"../worlds/", &at("worlds"))
        .replace("\"../robots/", &at("robots"))
}

/// Runs the `navtwin` binary with `args` and asserts it succeeded (its
/// stderr as the message if not).
pub fn navtwin_ok(args: &[&str]) -> std::process::Output {
    let out = navtwin(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A report file's JSON without its wall-clock part (`timing`).
pub fn report_without_timing(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("report")).expect("JSON");
    v.as_object_mut().expect("object").remove("timing");
    v
}

/// A JSON number, or a panic naming what it was.
pub fn number(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number, got {v}"))
}
