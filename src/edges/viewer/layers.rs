//! The static layers logged once at the start: walls, the occupancy grid,
//! landmarks and the true field magnitude.

use rerun::RecordingStream;

use crate::base::error::Result;
use crate::base::shapes::Shape;
use crate::edges::viewer::entities as path;
use crate::edges::viewer::geometry::colour_scale;
use crate::sim::true_world::TrueWorld;
use crate::world::grid::OCCUPIED_THRESHOLD;
use crate::world::grid::OccupancyGrid;

/// Outline colour of solids.
const WALL_COLOUR: [u8; 3] = [60, 60, 60];

/// The closed outline of a shape, map frame.
pub fn outline(shape: &Shape) -> Vec<[f32; 2]> {
    let points: Vec<(f64, f64)> = match shape {
        Shape::Rect(r) => r.corners().to_vec(),
        Shape::Polygon(p) => p.clone(),
        Shape::Circle { cx, cy, radius } => (0..32)
            .map(|i| {
                let t = std::f64::consts::TAU * f64::from(i) / 32.0;
                (cx + radius * t.cos(), cy + radius * t.sin())
            })
            .collect(),
    };
    let mut strip: Vec<[f32; 2]> = points.iter().map(|&(x, y)| [x as f32, y as f32]).collect();
    if let Some(&first) = strip.first() {
        strip.push(first);
    }
    strip
}

/// Logs the map-frame flips, the walls, the grid, the landmarks and the
/// field magnitude, all static.
pub fn log_world(
    stream: &RecordingStream,
    world: &TrueWorld,
    grid: &OccupancyGrid,
    sensor_height: f64,
) -> Result<()> {
    for root in path::MAP_ROOTS {
        log_static(
            stream,
            root,
            &rerun::Transform3D::from_scale([1.0, -1.0, 1.0]),
        )?;
    }
    let walls: Vec<Vec<[f32; 2]>> = world.shapes.iter().map(outline).collect();
    log_static(
        stream,
        path::WALLS,
        &rerun::LineStrips2D::new(walls)
            .with_colors([WALL_COLOUR])
            .with_radii([0.01])
            .with_draw_order(20.0),
    )?;
    log_grid(stream, grid)?;
    log_field(stream, world, grid, sensor_height)?;
    let marks: Vec<[f32; 2]> = world
        .landmarks
        .iter()
        .map(|l| [l.x as f32, l.y as f32])
        .collect();
    log_static(
        stream,
        path::LANDMARKS,
        &rerun::Points2D::new(marks)
            .with_labels(world.landmarks.iter().map(|l| l.name.clone()))
            .with_radii([0.04])
            .with_colors([[200, 40, 160]])
            .with_draw_order(40.0),
    )
}

/// The grid as an RGBA image placed on its cells: solid black, unknown grey,
/// free see-through (so the field layer shows beneath).
fn log_grid(stream: &RecordingStream, grid: &OccupancyGrid) -> Result<()> {
    let rgba: Vec<u8> = grid
        .cells()
        .iter()
        .flat_map(|&v| match v {
            v if v < 0 => [128, 128, 128, 160],
            v if v >= OCCUPIED_THRESHOLD => [0, 0, 0, 255],
            _ => [255, 255, 255, 0],
        })
        .collect();
    log_image(
        stream,
        path::GRID,
        grid,
        rerun::Image::from_rgba32(rgba, image_size(grid)).with_draw_order(-10.0),
    )
}

/// The true |B| at the magnetometer height on the grid's cells, µT, coloured
/// from the map's minimum to its maximum.
fn log_field(
    stream: &RecordingStream,
    world: &TrueWorld,
    grid: &OccupancyGrid,
    sensor_height: f64,
) -> Result<()> {
    let magnitudes: Vec<f64> = (0..grid.len())
        .filter_map(|i| grid.cell_at(i))
        .map(|c| {
            let (x, y) = grid.cell_center(c);
            world
                .field
                .at(nalgebra::Vector3::new(x, y, sensor_height))
                .norm()
                * 1e6
        })
        .collect();
    let (lo, hi) = magnitudes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &m| {
            (lo.min(m), hi.max(m))
        });
    let span = (hi - lo).max(1e-9);
    let rgb: Vec<u8> = magnitudes
        .iter()
        .flat_map(|&m| colour_scale((m - lo) / span))
        .collect();
    log_image(
        stream,
        path::FIELD_MAGNITUDE,
        grid,
        rerun::Image::from_rgb24(rgb, image_size(grid)).with_draw_order(-20.0),
    )
}

fn image_size(grid: &OccupancyGrid) -> [u32; 2] {
    [grid.width() as u32, grid.height() as u32]
}

/// Logs an image whose pixel (column, row) is the grid's cell (x, y).
fn log_image(
    stream: &RecordingStream,
    entity: &str,
    grid: &OccupancyGrid,
    image: rerun::Image,
) -> Result<()> {
    let (ox, oy) = grid.origin();
    let res = grid.resolution() as f32;
    log_static(
        stream,
        entity,
        &rerun::Transform3D::from_translation_scale([ox as f32, oy as f32, 0.0], [res, res, 1.0]),
    )?;
    log_static(stream, entity, &image)
}

/// Logs a static archetype, mapping Rerun's error to ours.
pub fn log_static(
    stream: &RecordingStream,
    entity: &str,
    archetype: &impl rerun::AsComponents,
) -> Result<()> {
    stream
        .log_static(entity, archetype)
        .map_err(crate::edges::viewer::rerun_error::rerun_error)
}
