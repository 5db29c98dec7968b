//! The command line: one module per command (its flags and what it does),
//! the flag groups several commands share, and how a command ends.

pub mod bag;
pub mod drive;
pub mod grid;
pub mod localize;
pub mod magmap;
pub mod map;
pub mod outputs;
pub mod plan;
pub mod replay;
pub mod robot;
pub mod ros;
pub mod run;
pub mod serve;
pub mod survey;
pub mod sweep;
pub mod viewer;

use std::path::Path;

use navtwin::base::error::Result;
use navtwin::run::report::Report;
use navtwin::run::scenario::Scenario;
use navtwin::run::track::Recording;

use viewer::ViewerArgs;

/// How a successful command ended.
pub enum Outcome {
    /// Everything held.
    Passed,
    /// A scenario's expectations failed.
    Failed,
}

impl Outcome {
    /// `Passed` when `passed`, else `Failed`.
    pub fn of(passed: bool) -> Outcome {
        if passed {
            Outcome::Passed
        } else {
            Outcome::Failed
        }
    }
}

/// Prints a line to stdout; a closed pipe (`| head`) is not an error.
pub fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{text}");
}

/// Prints a run's summary and verdict and writes its figure, recording
/// summary and report; returns whether its expectations held.
pub fn present(
    scenario: &Scenario,
    outcome: &Report,
    recording: &Recording,
    png: Option<&Path>,
    viewer: &ViewerArgs,
    report: Option<&Path>,
) -> Result<bool> {
    if let Some(path) = png {
        navtwin::run::summary_figure::draw(path, scenario, outcome, recording)?;
    }
    say(&outcome.summary());
    if let Some(line) = viewer.describe()? {
        say(&line);
    }
    say(&outcome.verdict_line());
    if let Some(path) = report {
        outcome.write(path)?;
    }
    Ok(outcome.passed())
}
