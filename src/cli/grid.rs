//! The planning-grid flags of the commands that plan (plan, map).

use std::path::PathBuf;

use navtwin::base::error::Result;
use navtwin::world::planning_grid::Inflation;

/// How the planning grid is made.
#[derive(clap::Args)]
pub struct GridArgs {
    /// Cell size, m (the thesis used 0.05).
    #[arg(long, default_value_t = navtwin::world::raster::DEFAULT_RESOLUTION)]
    pub resolution: f64,
    /// Inflation radius in metres, or "robot" for the robot's radius plus --margin
    /// (0 plans on the raw grid, as the thesis did).
    #[arg(long, default_value = "robot", allow_hyphen_values = true)]
    pub inflation: String,
    /// Clearance added to the robot's radius, m.
    #[arg(long, default_value_t = 0.0)]
    pub margin: f64,
    /// The robot URDF whose radius inflates the grid.
    #[arg(long, default_value = "robots/turtlebot3_waffle_pi.urdf")]
    pub robot: PathBuf,
}

impl GridArgs {
    /// The inflation `--inflation` and `--margin` ask for.
    pub fn inflation(&self) -> Result<Inflation> {
        navtwin::run::inflation_flag::parse_inflation(&self.inflation, self.margin)
    }
}
