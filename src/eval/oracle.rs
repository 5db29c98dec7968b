//! The truth's answer to the field goals on it (`max_field`, `min_field`):
//! the services ask a [`FieldOracle`]; the evaluation answers from the
//! world's true field.

use nalgebra::Vector3;

use crate::services::plan::goal::{FieldOracle, extreme, traversable};
use crate::sim::field::MagneticField;
use crate::world::grid::OccupancyGrid;

impl FieldOracle for MagneticField {
    fn extreme(&self, grid: &OccupancyGrid, height: f64, max: bool) -> Option<(f64, f64)> {
        let values = traversable(grid).map(|(x, y)| {
            let b = self.at(Vector3::new(x, y, height)).norm();
            ((x, y), b)
        });
        extreme(values, max)
    }
}
