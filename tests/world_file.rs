//! World files: what a good one loads to, and a clear error (file and field)
//! for each kind of mistake.

use std::path::{Path, PathBuf};

use navtwin::base::error::Error;
use navtwin::base::pose::Pose2;
use navtwin::base::shapes::Shape;
use navtwin::sim::true_world::TrueWorld;

const GOOD: &str = r#"
name = "flat"
[bounds]
min = [-1.0, -1.0]
max = [5.0, 4.0]
[start]
x = 0.5
y = 0.5
[[walls]]
from = [-1.0, -1.0]
to = [5.0, -1.0]
[[walls]]
from = [2.0, 0.0]
to = [2.0, 2.0]
thickness = 0.2
[[boxes]]
center = [4.0, 3.0]
size = [0.8, 0.4]
yaw = 0.3
[[polygons]]
points = [[0.0, 2.0], [0.0, 3.0], [1.0, 2.0]]
[[circles]]
center = [3.0, 0.5]
radius = 0.15
[[landmarks]]
name = "door"
position = [1.0, 1.0]
[[landmarks]]
name = "sofa"
position = [4.0, 1.5]
[[field.dipoles]]
position = [3.0, 3.0, 0.3]
moment = [0.0, 0.0, 1.0]
"#;

fn world_path() -> PathBuf {
    Path::new("/worlds/flat.toml").to_path_buf()
}

fn err_of(text: &str) -> (String, String) {
    match TrueWorld::from_toml_str(text, &world_path()) {
        Err(Error::Invalid {
            path,
            field,
            message,
        }) => {
            assert_eq!(path, world_path());
            (field, message)
        }
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

/// `GOOD` with one line replaced.
fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn a_good_world_loads() {
    let w = TrueWorld::from_toml_str(GOOD, &world_path()).unwrap();
    assert_eq!(w.name, "flat");
    assert_eq!(w.start, Pose2::new(0.5, 0.5, 0.0));
    assert_eq!((w.bounds.min_x, w.bounds.max_y), (-1.0, 4.0));
    assert_eq!(w.shapes.len(), 5);
    // A wall is its centre line, thickened, with half-thickness caps.
    match &w.shapes[1] {
        Shape::Rect(r) => {
            assert!((r.cx - 2.0).abs() < 1e-12 && (r.cy - 1.0).abs() < 1e-12);
            assert!((r.half_x - 1.1).abs() < 1e-12 && (r.half_y - 0.1).abs() < 1e-12);
        }
        s => panic!("{s:?}"),
    }
    // The clockwise triangle came back counter-clockwise.
    assert_eq!(
        w.shapes[3],
        Shape::Polygon(vec![(1.0, 2.0), (0.0, 3.0), (0.0, 2.0)])
    );
    assert_eq!(w.landmarks.len(), 2);
    assert_eq!(w.landmark("sofa").map(|l| (l.x, l.y)), Some((4.0, 1.5)));
    assert_eq!(w.field.dipoles.len(), 1);
}

#[test]
fn name_defaults_to_the_file_stem_and_start_to_the_origin() {
    let text = "[bounds]\nmin = [-1.0, -1.0]\nmax = [1.0, 1.0]\n";
    let w = TrueWorld::from_toml_str(text, &world_path()).unwrap();
    assert_eq!(w.name, "flat");
    assert_eq!(w.start, Pose2::default());
    assert_eq!(w.field, navtwin::sim::field::MagneticField::default());
}

#[test]
fn unknown_keys_are_named() {
    let (field, message) = err_of(&with("radius = 0.15", "radius = 0.15\nradious = 0.2"));
    assert!(field.starts_with("circles[0]"), "{field}");
    assert!(message.contains("radious"), "{message}");
    let (_, message) = err_of(&format!("colour = \"red\"\n{GOOD}"));
    assert!(
        message.contains("colour") && message.contains("line 1"),
        "{message}"
    );
}

#[test]
fn wrong_types_are_named() {
    let (field, message) = err_of(&with("radius = 0.15", "radius = \"big\""));
    assert_eq!(field, "circles[0].radius");
    assert!(message.contains("line"), "{message}");
}

#[test]
fn non_finite_numbers_are_named() {
    let (field, _) = err_of(&with("center = [4.0, 3.0]", "center = [nan, 3.0]"));
    assert_eq!(field, "boxes[0].center[0]");
    let (field, _) = err_of(&with(
        "moment = [0.0, 0.0, 1.0]",
        "moment = [0.0, inf, 1.0]",
    ));
    assert_eq!(field, "field.dipoles[0].moment[1]");
}

#[test]
fn bounds_must_have_min_below_max() {
    let (field, message) = err_of(&with("max = [5.0, 4.0]", "max = [5.0, -1.0]"));
    assert_eq!(field, "bounds");
    assert!(message.contains("min must be below max"), "{message}");
}

#[test]
fn zero_length_wall_is_named() {
    let (field, message) = err_of(&with("to = [2.0, 2.0]", "to = [2.0, 0.0]"));
    assert_eq!(field, "walls[1]");
    assert!(message.contains("zero length"), "{message}");
}

#[test]
fn non_positive_sizes_are_named() {
    let (field, _) = err_of(&with("size = [0.8, 0.4]", "size = [0.8, 0.0]"));
    assert_eq!(field, "boxes[0].size[1]");
    let (field, _) = err_of(&with("radius = 0.15", "radius = -0.15"));
    assert_eq!(field, "circles[0].radius");
    let (field, _) = err_of(&with("thickness = 0.2", "thickness = 0.0"));
    assert_eq!(field, "walls[1].thickness");
}

#[test]
fn bad_polygons_are_named() {
    let (field, message) = err_of(&with(
        "points = [[0.0, 2.0], [0.0, 3.0], [1.0, 2.0]]",
        "points = [[0.0, 2.0], [0.0, 3.0]]",
    ));
    assert_eq!(field, "polygons[0].points");
    assert!(message.contains("at least 3"), "{message}");
    let (_, message) = err_of(&with(
        "points = [[0.0, 2.0], [0.0, 3.0], [1.0, 2.0]]",
        "points = [[0.0, 2.0], [1.0, 2.0], [0.5, 2.2], [0.5, 3.0]]",
    ));
    assert!(message.contains("not convex"), "{message}");
}

#[test]
fn duplicate_landmarks_are_named() {
    let (field, message) = err_of(&with("name = \"sofa\"", "name = \"door\""));
    assert_eq!(field, "landmarks[1].name");
    assert!(
        message.contains("duplicate") && message.contains("door"),
        "{message}"
    );
}

#[test]
fn places_outside_the_bounds_or_inside_a_solid_are_named() {
    let (field, message) = err_of(&with("position = [4.0, 1.5]", "position = [6.0, 1.5]"));
    assert_eq!(field, "landmarks[1].position");
    assert!(message.contains("outside the bounds"), "{message}");
    let (field, message) = err_of(&with("position = [4.0, 1.5]", "position = [4.1, 3.0]"));
    assert_eq!(field, "landmarks[1].position");
    assert!(message.contains("inside boxes[0]"), "{message}");
    let (field, message) = err_of(&with("x = 0.5\ny = 0.5", "x = 2.05\ny = 1.0"));
    assert_eq!(field, "start");
    assert!(message.contains("inside walls[1]"), "{message}");
    let (_, message) = err_of(&with("x = 0.5\ny = 0.5", "x = 3.1\ny = 0.5"));
    assert!(message.contains("inside circles[0]"), "{message}");
    let (_, message) = err_of(&with("x = 0.5\ny = 0.5", "x = 0.2\ny = 2.2"));
    assert!(message.contains("inside polygons[0]"), "{message}");
}

#[test]
fn missing_bounds_without_a_map_is_an_error() {
    let (field, _) = err_of("name = \"x\"\n");
    assert_eq!(field, "bounds");
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn a_world_can_import_a_map() {
    let w = TrueWorld::load(&data("with_map.toml")).unwrap();
    assert_eq!(w.name, "with_map");
    // The box plus the map's occupied cells, merged.
    assert!(
        w.shapes.len() > 1 && w.shapes.len() < 12,
        "{}",
        w.shapes.len()
    );
    // The dark grey cell (image row 1, column 4) is solid now: its centre is (1.25, 0.75).
    assert!(w.shapes.iter().any(|s| s.contains(1.25, 0.75)));
    assert!(!w.shapes.iter().any(|s| s.contains(0.25, 0.25)));
    assert_eq!(
        w.landmark("inside").map(|l| (l.x, l.y)),
        Some((-0.25, 0.25))
    );
}

#[test]
fn a_map_yaml_loads_as_a_world() {
    let w = TrueWorld::load(&data("maps/small.yaml")).unwrap();
    assert_eq!(w.name, "small");
    assert_eq!(
        (
            w.bounds.min_x,
            w.bounds.min_y,
            w.bounds.max_x,
            w.bounds.max_y
        ),
        (-1.0, -0.5, 1.5, 1.5)
    );
    assert_eq!(w.start, Pose2::default());
    assert!(w.landmarks.is_empty());
    // 13 occupied cells merge into 5 rectangles.
    assert_eq!(w.shapes.len(), 5);
}

#[test]
fn a_map_with_its_origin_occupied_starts_in_the_nearest_free_cell() {
    let w = TrueWorld::load(&data("maps/small_origin_occupied.yaml")).unwrap();
    // Free cells nearest (0, 0): column 1, row 1, centre (0.75, 0.75).
    assert_eq!(w.start, Pose2::new(0.75, 0.75, 0.0));
}

#[test]
fn map_errors_pass_through_naming_the_yaml() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("world_file_tests");
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("bad_map.toml");
    let yaml = data("maps/bad_no_resolution.yaml");
    std::fs::write(&toml, format!("map = {:?}\n", yaml.to_string_lossy())).unwrap();
    let err = TrueWorld::load(&toml).unwrap_err().to_string();
    assert!(
        err.contains("bad_no_resolution.yaml") && err.contains("resolution"),
        "{err}"
    );
}

#[test]
fn unknown_extension_is_refused() {
    let err = TrueWorld::load(Path::new("world.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains(".toml"), "{err}");
}

#[test]
fn wrong_counts_of_numbers_are_named() {
    let (field, message) = err_of(&with("max = [5.0, 4.0]", "max = [5.0, 4.0, 1.0]"));
    assert_eq!(field, "[bounds] max");
    assert!(message.contains("2 numbers"), "{message}");
    let (field, _) = err_of(&with("moment = [0.0, 0.0, 1.0]", "moment = [0.0, 1.0]"));
    assert_eq!(field, "field.dipoles[0].moment");
    let (field, message) = err_of(&with("[1.0, 2.0]]", "[1.0, 2.0, 0.0]]"));
    assert_eq!(field, "polygons[0].points[2]");
    assert!(message.contains("2 numbers"), "{message}");
}

#[test]
fn clearance_and_free_space_queries() {
    let w = TrueWorld::from_toml_str(GOOD, &world_path()).unwrap();
    // (1, 1): nearest solid is the inner wall at x = 2 − 0.1.
    assert!((w.clearance(1.0, 1.0) - 0.9).abs() < 1e-12);
    assert!(w.is_free(1.0, 1.0));
    assert!(!w.is_free(2.0, 1.0));
    assert!(!w.is_free(6.0, 1.0));
}

#[test]
fn an_extending_world_replaces_whole_sections_and_refuses_cycles() {
    let dir = std::env::temp_dir().join(format!("navtwin-extends-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), GOOD).unwrap();
    let child = dir.join("child.toml");
    let text = "extends = \"base.toml\"\n[start]\nx = 3.0\ny = 3.0\n";
    let w = TrueWorld::from_toml_str(text, &child).expect("extends loads");
    assert_eq!(w.name, "child", "the name is not inherited");
    assert_eq!(w.landmarks.len(), 2);
    assert_eq!(w.field.dipoles.len(), 1);
    assert_eq!((w.start.x, w.start.y), (3.0, 3.0));
    // A section given replaces the base's whole: no walls left.
    let w = TrueWorld::from_toml_str("extends = \"base.toml\"\nwalls = []\n", &child).unwrap();
    assert_eq!(w.shapes.len(), 3, "a box, a polygon, a circle");
    std::fs::write(dir.join("loop.toml"), "extends = \"loop.toml\"\n").unwrap();
    let err = TrueWorld::from_toml_str("extends = \"loop.toml\"\n", &child).unwrap_err();
    assert!(
        err.to_string().contains("extends") && err.to_string().contains("deep"),
        "{err}"
    );
    let err = TrueWorld::from_toml_str("extends = \"missing.toml\"\n", &child).unwrap_err();
    assert!(err.to_string().contains("missing.toml"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
