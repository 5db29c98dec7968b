//! `nav_msgs` maps and paths, and the twin's field map.

use serde::{Deserialize, Serialize};

use crate::msg::geometry::PoseStamped;
use crate::msg::{Header, Pose, Time};

/// `nav_msgs/MapMetaData`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Cell size, m.
    pub resolution: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// The corner of cell (0, 0) in the map frame.
    pub origin: Pose,
}

/// `nav_msgs/OccupancyGrid` on `/map`: row-major from the origin, 0 free,
/// 100 occupied, -1 unknown.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Stamp and frame `map`.
    pub header: Header,
    /// Size and placement.
    pub info: MapMetaData,
    /// Occupancy per cell.
    pub data: Vec<i8>,
}

/// `nav_msgs/Path` on `/plan`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and frame `map`.
    pub header: Header,
    /// The poses, start to goal.
    pub poses: Vec<PoseStamped>,
}

/// `navtwin_msgs/FieldMap`: |B| and its predictive std on a grid, µT
/// (NaN where not mapped).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FieldMap {
    /// Stamp and frame `map`.
    pub header: Header,
    /// Size and placement, as an occupancy grid's.
    pub info: MapMetaData,
    /// |B| per cell, µT.
    pub magnitude_ut: Vec<f32>,
    /// Its predictive standard deviation, µT.
    pub std_ut: Vec<f32>,
}
