//! The `navtwin` command line: parse, call the library, print.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

use navtwin::error::Result;
use navtwin::robot::RobotModel;
use navtwin::scenario::{Scenario, runner};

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
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Write the JSON report here.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Write the message streams as CSV files into this directory.
        #[arg(long)]
        log: Option<PathBuf>,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
    },
    /// Print the model derived from a robot URDF.
    Robot {
        /// The URDF file (its parameters file sits beside it).
        urdf: PathBuf,
    },
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            report,
            log,
            seed,
        } => {
            let mut scenario = Scenario::load(&scenario)?;
            if let Some(seed) = seed {
                scenario.seed = seed;
            }
            if let Some(path) = &report {
                navtwin::error::check_writable(path)?;
            }
            let outcome = runner::run(&scenario, log.as_deref())?;
            say(&outcome.summary());
            if let Some(path) = report {
                outcome.write(&path)?;
            }
            Ok(())
        }
        Command::Robot { urdf } => {
            let m = RobotModel::load(&urdf)?;
            say(&m.describe());
            Ok(())
        }
    }
}

/// Prints a line to stdout; a closed pipe (`| head`) is not an error.
fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{text}");
}
