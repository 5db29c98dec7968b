//! `navtwin robot`: the model derived from a robot URDF.

use std::path::PathBuf;

use navtwin::base::error::Result;
use navtwin::robot::RobotModel;

use super::say;

/// `navtwin robot`.
#[derive(clap::Args)]
pub struct RobotArgs {
    /// The URDF file (its parameters file sits beside it).
    urdf: PathBuf,
}

/// Prints the model.
pub fn run(args: RobotArgs) -> Result<()> {
    let m = RobotModel::load(&args.urdf)?;
    say(&m.describe());
    Ok(())
}
