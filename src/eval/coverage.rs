//! A survey's coverage against the truth: the share of the world's free
//! cells (0.05 m, the cells a map is scored on) that a magnetometer reading
//! was truly taken near. A fleet's coverage is the union of its robots'.

use crate::base::error::Result;
use crate::base::pose::Pose2;
use crate::robot::RobotModel;
use crate::services::mission::spec::MissionSpec;
use crate::world::World;
use crate::world::grid::{Cell, OccupancyGrid};
use crate::world::planning_grid::free_cells;

/// How near a reading a cell counts as covered, m: the lawnmower's lane
/// spacing on the strong floor (0.25 m, well inside its field's 0.35 m
/// correlation length), so its lanes cover the floor between them.
pub const COVERAGE_RADIUS: f64 = 0.25;

/// The free cells and which of them a reading came near.
#[derive(Debug, Clone)]
pub struct Coverage {
    grid: OccupancyGrid,
    covered: Vec<bool>,
    free: usize,
    mount: (f64, f64),
}

impl Coverage {
    /// No cell covered yet on `world`, the magnetometer at `mount` (forward,
    /// left, m) on the robot.
    pub fn new(world: &World, mount: (f64, f64)) -> Result<Coverage> {
        let (cells, grid) = free_cells(world)?;
        Ok(Coverage {
            covered: vec![false; grid.len()],
            free: cells.len(),
            grid,
            mount,
        })
    }

    /// The coverage to keep of a run of `spec` on `world` by `robot`: none
    /// without a survey.
    pub fn of_survey(
        spec: &MissionSpec,
        world: &World,
        robot: &RobotModel,
    ) -> Result<Option<Coverage>> {
        let m = &robot.mag_mount;
        spec.survey
            .is_some()
            .then(|| Coverage::new(world, (m.x, m.y)))
            .transpose()
    }

    /// A reading taken with the robot truly at `pose`: the free cells
    /// within [`COVERAGE_RADIUS`] of its sensor are covered.
    pub fn mark(&mut self, pose: &Pose2) {
        let at = pose.compose(&Pose2::new(self.mount.0, self.mount.1, 0.0));
        let res = self.grid.resolution();
        let reach = (COVERAGE_RADIUS / res).ceil() as usize;
        let Some(centre) = self.grid.world_to_cell(at.x, at.y) else {
            return;
        };
        for y in centre.y.saturating_sub(reach)..=centre.y + reach {
            for x in centre.x.saturating_sub(reach)..=centre.x + reach {
                let c = Cell { x, y };
                let (cx, cy) = self.grid.cell_center(c);
                if (cx - at.x).hypot(cy - at.y) > COVERAGE_RADIUS || !self.grid.is_traversable(c) {
                    continue;
                }
                if let Some(i) = self.grid.index(c) {
                    self.covered[i] = true;
                }
            }
        }
    }

    /// Adds the cells `other` covered (the same world).
    pub fn add(&mut self, other: &Coverage) {
        for (c, o) in self.covered.iter_mut().zip(&other.covered) {
            *c |= o;
        }
    }

    /// The share of the free cells covered, 0–1.
    pub fn fraction(&self) -> f64 {
        let n = self.covered.iter().filter(|&&c| c).count();
        n as f64 / self.free.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> World {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/empty_6x6.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        crate::world::file::from_toml_str(&text, &path).unwrap()
    }

    #[test]
    fn a_reading_covers_the_free_cells_within_its_radius_of_the_sensor() {
        let world = room();
        let mut c = Coverage::new(&world, (-0.18, 0.0)).unwrap();
        assert_eq!(c.fraction(), 0.0);
        // Facing +x at the origin: the sensor is at (-0.18, 0).
        c.mark(&Pose2::new(0.0, 0.0, 0.0));
        let free = c.free as f64;
        let disc = std::f64::consts::PI * COVERAGE_RADIUS * COVERAGE_RADIUS / (0.05 * 0.05);
        let n = c.fraction() * free;
        assert!((n - disc).abs() < 0.1 * disc, "{n} cells against {disc:.0}");
        let cell = |x: f64, y: f64| c.grid.index(c.grid.world_to_cell(x, y).unwrap()).unwrap();
        assert!(c.covered[cell(-0.18 - 0.2, 0.0)] && !c.covered[cell(0.2, 0.0)]);
        // The same reading again adds nothing; another robot's adds its own.
        let once = c.fraction();
        c.mark(&Pose2::new(0.0, 0.0, 0.0));
        assert_eq!(c.fraction(), once);
        let mut other = Coverage::new(&world, (-0.18, 0.0)).unwrap();
        other.mark(&Pose2::new(2.0, 2.0, std::f64::consts::PI));
        c.add(&other);
        assert!((c.fraction() - 2.0 * once).abs() < 1e-12);
    }
}
