//! The online GP map's |B| as a `navtwin_msgs/FieldMap`, on a grid three
//! times coarser than `/map` and aligned with it (0.15 m cells for a 0.3 m
//! length-scale): predicted at the cells whose centre is free, NaN on the
//! others. Each cell's variance costs O(m²): at `/map`'s own 0.05 m the
//! apartment's 12 720 cells took 3.4 s a solve (m = 800, curl-free), so the
//! map is also predicted only while someone subscribes.

use nalgebra::Vector2;

use crate::base::pose::Pose2;
use crate::msg::nav::{FieldMap, MapMetaData};
use crate::msg::{Header, Pose, Time};
use crate::services::magmap::FieldModel;
use crate::world::grid::{Cell, OccupancyGrid};

/// `/map` cells a side of one field-map cell (odd: its centre is a cell's).
pub const CELLS_PER_SIDE: usize = 3;

/// How often the last map is sent again while subscribed, ns of sim time
/// (so a later subscriber needs no new solve).
const REPEAT_NS: u64 = 5_000_000_000;

/// The placement of `grid`'s cells, as `/map` carries it.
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

/// `model`'s |B| and its standard deviation over `grid`, µT.
pub fn field_map(model: &dyn FieldModel, grid: &OccupancyGrid, header: Header) -> FieldMap {
    let n = CELLS_PER_SIDE;
    let (width, height) = (grid.width().div_ceil(n), grid.height().div_ceil(n));
    let centre = |i: usize| Cell::new((i % width) * n + n / 2, (i / width) * n + n / 2);
    let free: Vec<usize> = (0..width * height)
        .filter(|&i| {
            let c = centre(i);
            c.x < grid.width() && c.y < grid.height() && grid.is_traversable(c)
        })
        .collect();
    let points: Vec<Vector2<f64>> = free
        .iter()
        .map(|&i| {
            let (x, y) = grid.cell_center(centre(i));
            Vector2::new(x, y)
        })
        .collect();
    let prediction = model.predict(&points);
    let mut magnitude_ut = vec![f32::NAN; width * height];
    let mut std_ut = vec![f32::NAN; width * height];
    for (k, &i) in free.iter().enumerate() {
        let (m, s) = prediction.magnitude(k);
        magnitude_ut[i] = m as f32;
        std_ut[i] = s as f32;
    }
    FieldMap {
        info: MapMetaData {
            resolution: (grid.resolution() * n as f64) as f32,
            width: width as u32,
            height: height as u32,
            ..grid_info(grid, header.stamp)
        },
        header,
        magnitude_ut,
        std_ut,
    }
}

/// When the field map is sent: once per solve, and again every few seconds.
pub struct FieldMapTopic {
    grid: OccupancyGrid,
    last: Option<(u64, FieldMap)>,
    next_ns: u64,
}

impl FieldMapTopic {
    /// Maps over `grid` (the world's, as on `/map`).
    pub fn new(grid: OccupancyGrid) -> FieldMapTopic {
        FieldMapTopic {
            grid,
            last: None,
            next_ns: 0,
        }
    }

    /// The message to send now, if one is due: `model` at solve `version`.
    pub fn due(
        &mut self,
        model: &dyn FieldModel,
        version: u64,
        header: Header,
    ) -> Option<FieldMap> {
        let now = header.stamp.nanos();
        let fresh = self.last.as_ref().is_none_or(|(v, _)| *v != version);
        if !fresh && now < self.next_ns {
            return None;
        }
        self.next_ns = now + REPEAT_NS;
        if fresh {
            self.last = Some((version, field_map(model, &self.grid, header)));
        }
        self.last.as_ref().map(|(_, m)| m.clone())
    }
}
