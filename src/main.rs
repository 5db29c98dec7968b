//! The `navtwin` command line: parse, call the library, print.

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

use cli::Outcome;
use navtwin::base::error::{Error, Result};

/// A physics-simulated digital twin of a TurtleBot3 for indoor navigation and
/// geomagnetic mapping.
#[derive(Parser)]
#[command(name = "navtwin", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario headless and print a summary.
    Run(cli::run::RunArgs),
    /// Run a scenario live, paced to the wall clock, as a TurtleBot3 on a
    /// rosbridge v2 server (roslibpy, roslibjs, ROS#, Foxglove connect to it)
    /// and, with --ros2, on the ROS 2 graph over DDS (ros2, rviz2, Nav2).
    /// Its report, logs and figure are of the run since its last reset.
    Serve(cli::serve::ServeArgs),
    /// Run a scenario's services (navigator, localizer, survey, online map)
    /// against a robot over a rosbridge link or on its ROS 2 graph (--ros2): a
    /// real TurtleBot3 or a served twin.
    Drive(cli::drive::DriveArgs),
    /// Feed a recorded ROS 2 bag (MCAP or SQLite, a file or a rosbag2 folder)
    /// through a scenario's services, as fast as the machine goes.
    Replay(cli::replay::ReplayArgs),
    /// Plan between two places with one or all planners and compare them.
    Plan(cli::plan::PlanArgs),
    /// Export a world's planning grid as a ROS map_server map (.yaml + .pgm).
    Map(cli::map::MapArgs),
    /// Run a sweep of scenario parameters (or merge shard outputs).
    Sweep(cli::sweep::SweepArgs),
    /// Fit a magnetic field map on a survey, predict it and score it (or --study).
    Magmap(cli::magmap::MagmapArgs),
    /// Drive a scenario's survey and write every magnetometer reading (or fit
    /// the magnetometer calibration: survey calibrate).
    Survey(cli::survey::SurveyArgs),
    /// Localize a recorded readings file by the magnetic field, scored against its truth.
    Localize(cli::localize::LocalizeArgs),
    /// Print the model derived from a robot URDF.
    Robot(cli::robot::RobotArgs),
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(Outcome::Passed) => ExitCode::SUCCESS,
        Ok(Outcome::Failed) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                Error::Interrupted(signal) => ExitCode::from(signal.exit_code()),
                _ => ExitCode::from(2),
            }
        }
    }
}

/// Runs the command; those without a verdict pass when they succeed.
fn run(cli: Cli) -> Result<Outcome> {
    let passed = |()| Outcome::Passed;
    match cli.command {
        Command::Run(args) => cli::run::run(args),
        Command::Serve(args) => cli::serve::run(args),
        Command::Drive(args) => cli::drive::run(args),
        Command::Replay(args) => cli::replay::run(args),
        Command::Plan(args) => cli::plan::run(args).map(passed),
        Command::Map(args) => cli::map::run(args).map(passed),
        Command::Sweep(args) => cli::sweep::run(args).map(passed),
        Command::Magmap(args) => cli::magmap::run(args).map(passed),
        Command::Survey(args) => cli::survey::run(args),
        Command::Localize(args) => cli::localize::run(args).map(passed),
        Command::Robot(args) => cli::robot::run(args).map(passed),
    }
}
