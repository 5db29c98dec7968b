//! `navtwin map`: a world's planning grid as a ROS map_server map.

use std::path::PathBuf;

use navtwin::base::error::{Error, Result};
use navtwin::run::plan::request;
use navtwin::world::planning_grid as world_grid;

use super::grid::GridArgs;
use super::say;

/// `navtwin map`.
#[derive(clap::Args)]
pub struct MapArgs {
    /// The world file.
    world: PathBuf,
    /// Output folder; the map is written as <world name>.yaml and .pgm.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    grid: GridArgs,
}

/// Writes `<world name>.yaml` and `.pgm` into `--out`.
pub fn run(args: MapArgs) -> Result<()> {
    let MapArgs {
        world: input,
        out,
        grid,
    } = args;
    let (world, _, cells) =
        request::load_grid(&input, &grid.robot, grid.resolution, grid.inflation()?)?;
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let yaml = out.join(format!("{}.yaml", world.name));
    for written in [&yaml, &yaml.with_extension("pgm")] {
        navtwin::base::error::check_not_input(written, &[&input, &grid.robot])?;
    }
    world_grid::export(&cells, &yaml)?;
    say(&format!(
        "wrote {} ({} × {} cells at {} m)",
        yaml.display(),
        cells.width(),
        cells.height(),
        cells.resolution()
    ));
    Ok(())
}
