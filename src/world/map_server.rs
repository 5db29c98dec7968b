//! ROS map_server maps: a `.yaml` description beside a greyscale image
//! (`.pgm`, `.png`), read and written with the trinary semantics of ROS
//! map_server and map_saver, and turned into a few rectangles for colliders.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::base::bounds;
use crate::base::error::{Error, Result, read_text, write_atomic};
use crate::base::pose::Pose2;
use crate::base::shapes::{Bounds, Rect};

/// A cell value: unknown.
pub const UNKNOWN: i8 = -1;
/// A cell value: free.
pub const FREE: i8 = 0;
/// A cell value: occupied.
pub const OCCUPIED: i8 = 100;

/// `occupied_thresh` when the yaml leaves it out (the value map_saver writes).
pub const DEFAULT_OCCUPIED_THRESH: f64 = 0.65;
/// `free_thresh` when the yaml leaves it out (the value ROS 1 map_saver writes;
/// just below (255 − 205)/255, so map_saver's unknown grey stays unknown).
pub const DEFAULT_FREE_THRESH: f64 = 0.196;

/// An occupancy grid as nav_msgs/OccupancyGrid holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct MapServerMap {
    /// Cell edge length, metres.
    pub resolution: f64,
    /// Pose of the lower-left corner of cell (0, 0) in the map frame.
    pub origin: Pose2,
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Row-major from the bottom row (row 0 at `origin`): −1 unknown, 0 free, 100 occupied.
    pub cells: Vec<i8>,
}

impl MapServerMap {
    /// The value of the cell at column `col`, row `row` (row 0 at the bottom).
    pub fn get(&self, col: usize, row: usize) -> Option<i8> {
        if col < self.width && row < self.height {
            self.cells.get(row * self.width + col).copied()
        } else {
            None
        }
    }

    /// The centre of a cell in the map frame.
    pub fn cell_center(&self, col: usize, row: usize) -> (f64, f64) {
        let r = self.resolution;
        self.origin
            .transform_point((col as f64 + 0.5) * r, (row as f64 + 0.5) * r)
    }

    /// The cell (column, row) holding a map-frame point, if it is on the map.
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let (lx, ly) = self.origin.inverse().transform_point(x, y);
        let (c, r) = (
            (lx / self.resolution).floor(),
            (ly / self.resolution).floor(),
        );
        if c >= 0.0 && r >= 0.0 && c < self.width as f64 && r < self.height as f64 {
            Some((c as usize, r as usize))
        } else {
            None
        }
    }

    /// The axis-aligned extent of the whole map in the map frame.
    pub fn extent(&self) -> Bounds {
        let (w, h) = (
            self.width as f64 * self.resolution,
            self.height as f64 * self.resolution,
        );
        let corners = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
            .map(|(x, y)| self.origin.transform_point(x, y));
        Bounds::around(corners).unwrap_or(Bounds {
            min_x: self.origin.x,
            min_y: self.origin.y,
            max_x: self.origin.x,
            max_y: self.origin.y,
        })
    }
}

/// The yaml as written; everything optional so that a missing key gets a
/// clear message of its own.
#[derive(Debug, Deserialize, Serialize)]
struct MapYaml {
    image: Option<String>,
    resolution: Option<f64>,
    origin: Option<Vec<f64>>,
    negate: Option<Negate>,
    occupied_thresh: Option<f64>,
    free_thresh: Option<f64>,
    mode: Option<String>,
}

/// `negate` is `0`/`1` in files map_saver writes, a bool in some hand-made ones.
#[derive(Debug, Deserialize, Serialize)]
#[serde(untagged)]
enum Negate {
    Int(i64),
    Bool(bool),
}

/// Reads a map_server map: the yaml at `yaml` and the image it names
/// (relative to the yaml's folder). Errors name the yaml and the field.
pub fn load(yaml: &Path) -> Result<MapServerMap> {
    let spec = read_yaml(yaml)?;
    let occ = spec.occupied_thresh.unwrap_or(DEFAULT_OCCUPIED_THRESH);
    let free = spec.free_thresh.unwrap_or(DEFAULT_FREE_THRESH);
    let context = [("occupied_thresh", occ)];
    bounds::check(
        bounds::Source::MapYaml,
        &crate::base::leaves::of(&spec),
        &context,
    )
    .map_err(|v| v.in_file(yaml))?;
    let resolution = spec.resolution.ok_or_else(|| missing(yaml, "resolution"))?;
    let origin = origin_pose(spec.origin, yaml)?;
    let negate = negate_flag(spec.negate, yaml)?;
    check_mode(spec.mode.as_deref(), yaml)?;
    let image = spec.image.ok_or_else(|| missing(yaml, "image"))?;
    let image_path = yaml.parent().unwrap_or(Path::new(".")).join(&image);
    let img = read_image(yaml, &image_path)?;
    let (width, height) = (img.width() as usize, img.height() as usize);
    check_image_size(yaml, &image_path, width, height)?;
    let cells = trinary_cells(&shades(&img), width, height, negate, occ, free);
    Ok(MapServerMap {
        resolution,
        origin,
        width,
        height,
        cells,
    })
}

/// Reads and parses the yaml at `yaml`; a parse error names the field.
fn read_yaml(yaml: &Path) -> Result<MapYaml> {
    let text = read_text(yaml)?;
    serde_path_to_error::deserialize(serde_yaml_ng::Deserializer::from_str(&text)).map_err(|e| {
        let field = e.path().to_string();
        let field = if field == "." { "(map)".into() } else { field };
        Error::invalid(yaml, field, e.inner().to_string())
    })
}

/// The error of a key map_server requires and the yaml leaves out.
fn missing(yaml: &Path, field: &str) -> Error {
    Error::invalid(yaml, field, "missing (required by map_server)")
}

/// The map's origin pose from the yaml's `origin: [x, y, yaw]`.
fn origin_pose(origin: Option<Vec<f64>>, yaml: &Path) -> Result<Pose2> {
    let origin = origin.ok_or_else(|| missing(yaml, "origin"))?;
    if origin.len() != 3 {
        return Err(Error::invalid(
            yaml,
            "origin",
            format!("must be three numbers [x, y, yaw], got {origin:?}"),
        ));
    }
    Ok(Pose2::new(origin[0], origin[1], origin[2]))
}

/// Whether the yaml's `negate` asks for inverted shades (absent: no).
fn negate_flag(negate: Option<Negate>, yaml: &Path) -> Result<bool> {
    match negate {
        None | Some(Negate::Int(0)) | Some(Negate::Bool(false)) => Ok(false),
        Some(Negate::Int(1)) | Some(Negate::Bool(true)) => Ok(true),
        Some(Negate::Int(n)) => Err(Error::invalid(
            yaml,
            "negate",
            format!("must be 0 or 1, got {n}"),
        )),
    }
}

/// Checks that the yaml's `mode` is absent or `trinary`, the one supported.
fn check_mode(mode: Option<&str>, yaml: &Path) -> Result<()> {
    match mode {
        None | Some("trinary") => Ok(()),
        Some(other) => Err(Error::invalid(
            yaml,
            "mode",
            format!("`{other}` is not supported; only `trinary` is"),
        )),
    }
}

/// Reads and decodes the map image at `image_path`; errors name the yaml's
/// `image`.
fn read_image(yaml: &Path, image_path: &Path) -> Result<image::DynamicImage> {
    let bytes = std::fs::read(image_path).map_err(|e| {
        Error::invalid(
            yaml,
            "image",
            format!("cannot read {}: {e}", image_path.display()),
        )
    })?;
    image::load_from_memory(&bytes).map_err(|e| {
        Error::invalid(
            yaml,
            "image",
            format!("cannot decode {}: {e}", image_path.display()),
        )
    })
}

/// Checks the image's cell count against the bounds of a map.
fn check_image_size(yaml: &Path, image_path: &Path, width: usize, height: usize) -> Result<()> {
    let cells = [(
        "cells".to_string(),
        crate::base::leaves::Leaf::Int((width * height) as i128),
    )];
    bounds::check(bounds::Source::MapYaml, &cells, &[]).map_err(|v| {
        Error::invalid(
            yaml,
            "image",
            format!(
                "{} is {width} × {height} pixels: {}",
                image_path.display(),
                v.message
            ),
        )
    })
}

/// Each pixel's shade, 0..=255, in image order.
fn shades(img: &image::DynamicImage) -> Vec<f64> {
    // map_server averages the colour channels (alpha left out) of 8-bit pixels.
    if img.color().has_color() {
        img.to_rgb8()
            .pixels()
            .map(|p| (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0)
            .collect()
    } else {
        img.to_luma8().pixels().map(|p| f64::from(p[0])).collect()
    }
}

/// The grid's cells from the image's shades with map_server's trinary
/// thresholds `occ` and `free`, bottom row first.
fn trinary_cells(
    shades: &[f64],
    width: usize,
    height: usize,
    negate: bool,
    occ: f64,
    free: f64,
) -> Vec<i8> {
    let mut cells = vec![UNKNOWN; width * height];
    for (i, v) in shades.iter().enumerate() {
        let p = if negate {
            v / 255.0
        } else {
            (255.0 - v) / 255.0
        };
        let value = if p > occ {
            OCCUPIED
        } else if p < free {
            FREE
        } else {
            UNKNOWN
        };
        // Image row 0 is the top of the map; grid row 0 is the bottom.
        let (col, img_row) = (i % width, i / width);
        cells[(height - 1 - img_row) * width + col] = value;
    }
    cells
}

/// The image written beside `yaml_path`: same folder and stem, `.pgm`.
fn image_path_for(yaml_path: &Path) -> PathBuf {
    yaml_path.with_extension("pgm")
}

/// Writes `map` as map_saver does: a binary `.pgm` (P5) beside `yaml_path`
/// with free 254, occupied 0, unknown 205 (a value in 0..=25 counts as free,
/// ≥ 65 as occupied, the rest unknown), and the yaml naming it. Both files are
/// written whole or not at all.
pub fn save(map: &MapServerMap, yaml_path: &Path) -> Result<()> {
    if map.width == 0 || map.height == 0 || map.cells.len() != map.width * map.height {
        return Err(Error::invalid(
            yaml_path,
            "cells",
            format!(
                "expected width × height = {} × {} cells (at least one), got {}",
                map.width,
                map.height,
                map.cells.len()
            ),
        ));
    }
    let o = &map.origin;
    let finite = [map.resolution, o.x, o.y, o.yaw]
        .iter()
        .all(|v| v.is_finite());
    if !finite || map.resolution <= 0.0 {
        return Err(Error::invalid(
            yaml_path,
            "resolution",
            "resolution must be positive and origin finite",
        ));
    }
    let image_path = image_path_for(yaml_path);
    let mut pgm = format!(
        "P5\n# CREATOR: navtwin {:.3} m/pix\n{} {}\n255\n",
        map.resolution, map.width, map.height
    )
    .into_bytes();
    for img_row in 0..map.height {
        let row = map.height - 1 - img_row;
        pgm.extend(
            map.cells[row * map.width..(row + 1) * map.width]
                .iter()
                .map(|&v| match v {
                    0..=25 => 254u8,
                    65..=i8::MAX => 0,
                    _ => 205,
                }),
        );
    }
    let image_name = image_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "map.pgm".into());
    let yaml = format!(
        "image: {image_name}\nmode: trinary\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\noccupied_thresh: {DEFAULT_OCCUPIED_THRESH}\nfree_thresh: {DEFAULT_FREE_THRESH}\n",
        map.resolution, o.x, o.y, o.yaw
    );
    write_atomic(&image_path, &pgm)?;
    write_atomic(yaml_path, yaml.as_bytes())
}

/// Occupied cells merged into axis-aligned (in the grid) rectangles, placed in
/// the map frame. Greedy: from each free-to-take occupied cell, bottom row
/// first, grow right as far as possible, then up while the whole run is
/// occupied. Every occupied cell lies in exactly one rectangle.
pub fn occupied_rects(map: &MapServerMap) -> Vec<Rect> {
    let (w, h) = (map.width, map.height);
    let occupied = |c: usize, r: usize| map.get(c, r) == Some(OCCUPIED);
    let mut taken = vec![false; w * h];
    let mut rects = Vec::new();
    for row in 0..h {
        for col in 0..w {
            if taken[row * w + col] || !occupied(col, row) {
                continue;
            }
            let free_to_take = |c: usize, r: usize| occupied(c, r) && !taken[r * w + c];
            let mut run = 1;
            while col + run < w && free_to_take(col + run, row) {
                run += 1;
            }
            let mut rows = 1;
            while row + rows < h && (col..col + run).all(|c| free_to_take(c, row + rows)) {
                rows += 1;
            }
            for r in row..row + rows {
                taken[r * w + col..r * w + col + run].fill(true);
            }
            let res = map.resolution;
            let (cx, cy) = map.origin.transform_point(
                (col as f64 + 0.5 * run as f64) * res,
                (row as f64 + 0.5 * rows as f64) * res,
            );
            rects.push(Rect {
                cx,
                cy,
                half_x: 0.5 * run as f64 * res,
                half_y: 0.5 * rows as f64 * res,
                yaw: map.origin.yaw,
            });
        }
    }
    rects
}
