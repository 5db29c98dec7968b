//! The online GP map's |B| as a `navtwin_msgs/FieldMap` on the world's
//! grid (the `/map` grid, so the two overlay cell for cell): predicted at
//! the free cells, NaN on the others.

use nalgebra::Vector2;

use crate::magmap::FieldModel;
use crate::msg::nav::{FieldMap, MapMetaData};
use crate::msg::{Header, Pose, Time};
use crate::plan::grid::OccupancyGrid;
use crate::pose::Pose2;

/// The placement of `grid`'s cells, as `/map` and the field map carry it.
pub fn grid_info(grid: &OccupancyGrid, stamp: Time) -> MapMetaData {
    let (ox, oy) = grid.origin();
    MapMetaData {
        map_load_time: stamp,
        resolution: grid.resolution() as f32,
        width: grid.width() as u32,
        height: grid.height() as u32,
        origin: Pose::planar(&Pose2::new(ox, oy, 0.0)),
    }
}

/// `model`'s |B| and its standard deviation at `grid`'s free cells, µT.
pub fn field_map(model: &dyn FieldModel, grid: &OccupancyGrid, header: Header) -> FieldMap {
    let free: Vec<(usize, Vector2<f64>)> = (0..grid.len())
        .filter_map(|i| Some((i, grid.cell_at(i)?)))
        .filter(|(_, c)| grid.is_traversable(*c))
        .map(|(i, c)| {
            let (x, y) = grid.cell_center(c);
            (i, Vector2::new(x, y))
        })
        .collect();
    let points: Vec<Vector2<f64>> = free.iter().map(|(_, p)| *p).collect();
    let prediction = model.predict(&points);
    let mut magnitude_ut = vec![f32::NAN; grid.len()];
    let mut std_ut = vec![f32::NAN; grid.len()];
    for (k, (i, _)) in free.iter().enumerate() {
        let (m, s) = prediction.magnitude(k);
        magnitude_ut[*i] = m as f32;
        std_ut[*i] = s as f32;
    }
    FieldMap {
        info: grid_info(grid, header.stamp),
        header,
        magnitude_ut,
        std_ut,
    }
}
