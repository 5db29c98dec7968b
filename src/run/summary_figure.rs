//! A run's `--png`: the summary figure drawn on its scenario's world,
//! rasterized at the default resolution.

use std::path::Path;

use crate::base::error::Result;
use crate::run::report::Report;
use crate::run::scenario::Scenario;
use crate::run::track::Recording;
use crate::world::World;
use crate::world::raster::{DEFAULT_RESOLUTION, rasterize};

/// Loads `scenario`'s world, rasterizes it and draws the run's summary
/// (map, plan, trajectories, stops, error) from `report` and `recording`
/// to the PNG `path`.
pub fn draw(
    path: &Path,
    scenario: &Scenario,
    report: &Report,
    recording: &Recording,
) -> Result<()> {
    let world = World::load(&scenario.world)?;
    let grid = rasterize(&world.bounds, &world.shapes, DEFAULT_RESOLUTION)?;
    crate::run::figures::run_figure::draw(path, &grid, report, recording)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-second run of a scenario, its report and an empty track.
    fn short_run() -> (Scenario, Report) {
        let mut scenario = Scenario::load("scenarios/station_to_kitchen.toml".as_ref()).unwrap();
        scenario.duration = 1.0;
        let report = crate::run::runner::run(&scenario, None).unwrap();
        (scenario, report)
    }

    #[test]
    fn draws_a_png_on_the_world() {
        let (scenario, report) = short_run();
        let path = std::env::temp_dir().join(format!("navtwin-summary-{}.png", std::process::id()));
        draw(&path, &scenario, &report, &Recording::default()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }

    #[test]
    fn a_missing_world_is_an_error_naming_it() {
        let (mut scenario, report) = short_run();
        scenario.world = "worlds/no_such_world.toml".into();
        let path = std::env::temp_dir().join("navtwin-never-written.png");
        let e = draw(&path, &scenario, &report, &Recording::default()).unwrap_err();
        assert!(e.to_string().contains("no_such_world.toml"), "{e}");
        assert!(!path.exists());
    }
}
