//! World files: a TOML description (bounds, walls, boxes, polygons, circles,
//! landmarks, start pose, magnetic sources, optionally a map_server map), or
//! a map_server `.yaml` on its own. Lengths in metres, angles in radians.
//!
//! ```toml
//! name = "apartment"          # optional, default: the file stem
//! map = "maps/lab.yaml"       # optional: a map_server map, relative to this file
//! extends = "apartment.toml"  # optional: that world, with the top-level keys
//!                             # (sections) given here replacing its own
//! [bounds]                    # optional with a map (its extent), else required
//! min = [-1.15, -3.5]
//! max = [4.85, 1.8]
//! [start]                     # optional, default (0, 0, 0)
//! x = 0.0
//! y = 0.0
//! yaw = 0.0                   # optional
//! [[walls]]                   # centre line, square caps of half the thickness
//! from = [-1.1, -3.45]
//! to = [4.8, -3.45]
//! thickness = 0.1             # optional, default 0.1
//! [[boxes]]
//! center = [1.0, 0.5]
//! size = [0.8, 0.4]
//! yaw = 0.3                   # optional
//! [[polygons]]                # convex, either winding
//! points = [[0, 0], [1, 0], [0.5, 0.8]]
//! [[circles]]
//! center = [2.0, -1.0]
//! radius = 0.15
//! [[landmarks]]
//! name = "door"
//! position = [-0.04, 0.84]
//! [[field.dipoles]]           # and [field.earth], [[field.currents]], [[field.bars]]:
//! position = [2.1, 1.75, 0.45] # see crate::sim::field::spec::FieldSpec
//! moment = [0.5, 1.8, -2.2]
//! ```
//!
//! The `[field]` section is the truth a service must not know: this loader
//! hands it, parsed as the caller's type, to the simulator's loader
//! (`crate::sim::true_world`) and keeps it out of [`World`].

use std::path::Path;

use serde::Deserialize;
use serde::de::{DeserializeOwned, IgnoredAny};

use crate::base::bounds::{self, Source};
use crate::base::error::{Error, Result, read_text};
use crate::base::pose::Pose2;
use crate::base::serde_fields::exact;
use crate::base::shapes::{Bounds, Rect, Shape, convex_ccw};
use crate::world::map_server::{self, MapServerMap};
use crate::world::{Landmark, World};

/// Wall thickness when a `[[walls]]` entry leaves it out, metres.
pub const DEFAULT_WALL_THICKNESS: f64 = 0.1;

impl World {
    /// Loads a world file (`.toml`) or a map_server map (`.yaml`); see [`load`].
    pub fn load(path: &Path) -> Result<World> {
        load(path)
    }
}

/// Loads a world: `.toml` as a world file, `.yaml`/`.yml` as a map_server map
/// alone (its extent as bounds, occupied cells as shapes, start at the origin
/// or the free cell nearest to it, no landmarks, Earth's field only).
pub fn load(path: &Path) -> Result<World> {
    load_with::<IgnoredAny>(path).map(|(world, _)| world)
}

/// Loads a world as [`load`] does, with its `[field]` section parsed as `F`
/// (none for a map_server map, or a file without one).
pub fn load_with<F: DeserializeOwned>(path: &Path) -> Result<(World, Option<F>)> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => from_toml_str_with(&read_text(path)?, path),
        Some("yaml") | Some("yml") => {
            let map = map_server::load(path)?;
            Ok((from_map(&map, &file_stem(path), path)?, None))
        }
        _ => Err(Error::invalid(
            path,
            "(file name)",
            "a world is a .toml world file or a map_server .yaml",
        )),
    }
}

/// Parses a TOML world; `path` names it in errors and anchors a relative
/// `map` (and `extends`).
pub fn from_toml_str(text: &str, path: &Path) -> Result<World> {
    from_toml_str_with::<IgnoredAny>(text, path).map(|(world, _)| world)
}

/// Parses a TOML world as [`from_toml_str`] does, with its `[field]` section
/// parsed as `F`.
pub fn from_toml_str_with<F: DeserializeOwned>(
    text: &str,
    path: &Path,
) -> Result<(World, Option<F>)> {
    let table: toml::Table = crate::base::error::parse_toml(path, text)?;
    if !table.contains_key("extends") {
        let spec: WorldSpec<F> = crate::base::error::parse_toml(path, text)?;
        bounds::check(Source::World, &crate::base::leaves::of(&table), &[])
            .map_err(|v| v.in_file(path))?;
        return build(spec, path);
    }
    let merged = extended(table, path, 0)?;
    let spec: WorldSpec<F> = serde_path_to_error::deserialize(toml::Value::Table(merged.clone()))
        .map_err(|e| {
        let field = e.path().to_string();
        crate::base::error::toml_error(path, &field, e.inner(), text)
    })?;
    bounds::check(Source::World, &crate::base::leaves::of(&merged), &[])
        .map_err(|v| v.in_file(path))?;
    build(spec, path)
}

/// Longest chain of `extends` followed.
const MAX_EXTENDS: usize = 8;

/// The table of a world that `extends = "base.toml"` another: the base's
/// top-level keys (its `map` made relative to this file), each replaced
/// whole by this file's, except `name`, which is never inherited.
fn extended(mut table: toml::Table, path: &Path, depth: usize) -> Result<toml::Table> {
    let Some(base) = table.remove("extends") else {
        return Ok(table);
    };
    let Some(rel) = base.as_str() else {
        return Err(Error::invalid(
            path,
            "extends",
            "must be the path of a world file",
        ));
    };
    if depth >= MAX_EXTENDS {
        return Err(Error::invalid(
            path,
            "extends",
            format!("more than {MAX_EXTENDS} worlds deep (a cycle?)"),
        ));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let base_path = dir.join(rel);
    let text = read_text(&base_path)?;
    let base: toml::Table = crate::base::error::parse_toml(&base_path, &text)?;
    let mut merged = extended(base, &base_path, depth + 1)?;
    merged.remove("name");
    if let Some(toml::Value::String(map)) = merged.get_mut("map") {
        let base_dir = base_path.parent().unwrap_or(Path::new("."));
        let joined = base_dir.join(&*map);
        let absolute = std::path::absolute(&joined).unwrap_or(joined);
        *map = absolute.to_string_lossy().into_owned();
    }
    merged.extend(table);
    Ok(merged)
}

/// A world made of a map_server map alone.
pub fn from_map(map: &MapServerMap, name: &str, path: &Path) -> Result<World> {
    let shapes: Vec<Shape> = map_server::occupied_rects(map)
        .into_iter()
        .map(Shape::Rect)
        .collect();
    let start = match map.cell_at(0.0, 0.0) {
        Some((c, r)) if map.get(c, r) != Some(map_server::OCCUPIED) => Pose2::default(),
        _ => nearest_free_cell(map, 0.0, 0.0)
            .ok_or_else(|| Error::invalid(path, "(map)", "the map has no free cell to start in"))?,
    };
    Ok(World {
        name: name.to_string(),
        bounds: map.extent(),
        shapes,
        landmarks: Vec::new(),
        start,
    })
}

/// The centre of the free cell nearest to (x, y), heading 0.
fn nearest_free_cell(map: &MapServerMap, x: f64, y: f64) -> Option<Pose2> {
    let mut best: Option<(f64, Pose2)> = None;
    for row in 0..map.height {
        for col in 0..map.width {
            if map.get(col, row) == Some(map_server::FREE) {
                let (cx, cy) = map.cell_center(col, row);
                let d = (cx - x).hypot(cy - y);
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, Pose2::new(cx, cy, 0.0)));
                }
            }
        }
    }
    best.map(|(_, p)| p)
}

fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "world".into())
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldSpec<F> {
    name: Option<String>,
    map: Option<String>,
    bounds: Option<BoundsSpec>,
    start: Option<crate::base::pose::PoseSpec>,
    #[serde(default)]
    walls: Vec<WallSpec>,
    #[serde(default)]
    boxes: Vec<BoxSpec>,
    #[serde(default)]
    polygons: Vec<PolygonSpec>,
    #[serde(default)]
    circles: Vec<CircleSpec>,
    #[serde(default)]
    landmarks: Vec<LandmarkSpec>,
    field: Option<F>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoundsSpec {
    #[serde(deserialize_with = "exact")]
    min: [f64; 2],
    #[serde(deserialize_with = "exact")]
    max: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WallSpec {
    #[serde(deserialize_with = "exact")]
    from: [f64; 2],
    #[serde(deserialize_with = "exact")]
    to: [f64; 2],
    #[serde(default = "default_thickness")]
    thickness: f64,
}

fn default_thickness() -> f64 {
    DEFAULT_WALL_THICKNESS
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxSpec {
    #[serde(deserialize_with = "exact")]
    center: [f64; 2],
    #[serde(deserialize_with = "exact")]
    size: [f64; 2],
    #[serde(default)]
    yaw: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolygonSpec {
    points: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleSpec {
    #[serde(deserialize_with = "exact")]
    center: [f64; 2],
    radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LandmarkSpec {
    name: String,
    #[serde(deserialize_with = "exact")]
    position: [f64; 2],
}

/// Checks the spec and turns it into a world.
fn build<F>(spec: WorldSpec<F>, path: &Path) -> Result<(World, Option<F>)> {
    let mut solids = spec_solids(&spec, path)?;
    let map = match &spec.map {
        Some(rel) => Some(map_solids(rel, path, &mut solids)?),
        None => None,
    };
    let bounds = world_bounds(spec.bounds.as_ref(), map.as_ref(), path)?;

    let start = match &spec.start {
        Some(s) => s.pose(),
        None => Pose2::default(),
    };
    solids.check_place(path, &bounds, "start", start.x, start.y)?;
    let landmarks = landmarks(&spec.landmarks, &solids, &bounds, path)?;
    let name = world_name(spec.name, path)?;
    let world = World {
        name,
        bounds,
        shapes: solids.shapes,
        landmarks,
        start,
    };
    Ok((world, spec.field))
}

/// A world's solids, each with the label an error names it by.
#[derive(Default)]
struct Solids {
    shapes: Vec<Shape>,
    labels: Vec<String>,
}

impl Solids {
    /// Adds a solid and its label.
    fn push(&mut self, shape: Shape, label: String) {
        self.shapes.push(shape);
        self.labels.push(label);
    }

    /// Checks that the place (x, y) given as `field` is on the map and in
    /// free space; the error says which solid is in the way.
    fn check_place(&self, path: &Path, bounds: &Bounds, field: &str, x: f64, y: f64) -> Result<()> {
        if !bounds.contains(x, y) {
            return Err(Error::invalid(
                path,
                field,
                format!(
                    "({x}, {y}) is outside the bounds x {}..{}, y {}..{}",
                    bounds.min_x, bounds.max_x, bounds.min_y, bounds.max_y
                ),
            ));
        }
        if let Some(i) = self.shapes.iter().position(|s| s.contains(x, y)) {
            return Err(Error::invalid(
                path,
                field,
                format!("({x}, {y}) is inside {}", self.labels[i]),
            ));
        }
        Ok(())
    }
}

/// The spec's walls, boxes, polygons and circles as solids, in that order,
/// each checked as it comes.
fn spec_solids<F>(spec: &WorldSpec<F>, path: &Path) -> Result<Solids> {
    let mut solids = Solids::default();
    for (i, w) in spec.walls.iter().enumerate() {
        let at = format!("walls[{i}]");
        let rect = Rect::from_segment((w.from[0], w.from[1]), (w.to[0], w.to[1]), w.thickness)
            .ok_or_else(|| Error::invalid(path, &at, "zero length: `from` equals `to`"))?;
        solids.push(Shape::Rect(rect), at);
    }
    for (i, b) in spec.boxes.iter().enumerate() {
        let at = format!("boxes[{i}]");
        let rect = Rect {
            cx: b.center[0],
            cy: b.center[1],
            half_x: 0.5 * b.size[0],
            half_y: 0.5 * b.size[1],
            yaw: b.yaw,
        };
        solids.push(Shape::Rect(rect), at);
    }
    for (i, p) in spec.polygons.iter().enumerate() {
        let at = format!("polygons[{i}]");
        let ccw = polygon_ccw(p, &at, path)?;
        solids.push(Shape::Polygon(ccw), at);
    }
    for (i, c) in spec.circles.iter().enumerate() {
        let at = format!("circles[{i}]");
        let circle = Shape::Circle {
            cx: c.center[0],
            cy: c.center[1],
            radius: c.radius,
        };
        solids.push(circle, at);
    }
    Ok(solids)
}

/// The points of the polygon spec `at`, checked to be pairs and a convex
/// polygon, counter-clockwise.
fn polygon_ccw(p: &PolygonSpec, at: &str, path: &Path) -> Result<Vec<(f64, f64)>> {
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for (j, q) in p.points.iter().enumerate() {
        let field = format!("{at}.points[{j}]");
        match q[..] {
            [x, y] => pts.push((x, y)),
            _ => {
                return Err(Error::invalid(
                    path,
                    field,
                    format!("a point is 2 numbers [x, y], got {}", q.len()),
                ));
            }
        }
    }
    convex_ccw(&pts).map_err(|m| Error::invalid(path, format!("{at}.points"), m))
}

/// Loads the world's map_server map (`rel` to the world file) and adds its
/// occupied cells to `solids`.
fn map_solids(rel: &str, path: &Path, solids: &mut Solids) -> Result<MapServerMap> {
    let yaml = path.parent().unwrap_or(Path::new(".")).join(rel);
    let map = map_server::load(&yaml)?;
    for r in map_server::occupied_rects(&map) {
        let label = format!(
            "map {rel} (occupied cells around ({:.2}, {:.2}))",
            r.cx, r.cy
        );
        solids.push(Shape::Rect(r), label);
    }
    Ok(map)
}

/// The world's bounds: `[bounds]` if given (checked), else the map's extent.
fn world_bounds(
    spec: Option<&BoundsSpec>,
    map: Option<&MapServerMap>,
    path: &Path,
) -> Result<Bounds> {
    match (spec, map) {
        (Some(b), _) => {
            if !(b.min[0] < b.max[0] && b.min[1] < b.max[1]) {
                return Err(Error::invalid(
                    path,
                    "bounds",
                    format!(
                        "min must be below max in both x and y, got min {:?}, max {:?}",
                        b.min, b.max
                    ),
                ));
            }
            Ok(Bounds {
                min_x: b.min[0],
                min_y: b.min[1],
                max_x: b.max[0],
                max_y: b.max[1],
            })
        }
        (None, Some(m)) => Ok(m.extent()),
        (None, None) => Err(Error::invalid(
            path,
            "bounds",
            "missing: give [bounds] min and max, or a `map` to take them from",
        )),
    }
}

/// The landmarks, in order, each named (uniquely) and placed in free space.
fn landmarks(
    specs: &[LandmarkSpec],
    solids: &Solids,
    bounds: &Bounds,
    path: &Path,
) -> Result<Vec<Landmark>> {
    let mut landmarks: Vec<Landmark> = Vec::new();
    for (i, l) in specs.iter().enumerate() {
        let at = format!("landmarks[{i}]");
        if l.name.trim().is_empty() {
            return Err(Error::invalid(
                path,
                format!("{at}.name"),
                "must not be empty",
            ));
        }
        if landmarks.iter().any(|o| o.name == l.name) {
            return Err(Error::invalid(
                path,
                format!("{at}.name"),
                format!("duplicate landmark name `{}`", l.name),
            ));
        }
        let field = format!("{at}.position");
        solids.check_place(path, bounds, &field, l.position[0], l.position[1])?;
        landmarks.push(Landmark {
            name: l.name.clone(),
            x: l.position[0],
            y: l.position[1],
        });
    }
    Ok(landmarks)
}

/// The world's name: the spec's (not blank), else the file stem.
fn world_name(name: Option<String>, path: &Path) -> Result<String> {
    match name {
        Some(n) if n.trim().is_empty() => Err(Error::invalid(path, "name", "must not be empty")),
        Some(n) => Ok(n),
        None => Ok(file_stem(path)),
    }
}
