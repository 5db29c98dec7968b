//! The flags every command that runs a scenario shares: its seed, and the
//! report, message logs and summary figure a run writes.

use std::path::PathBuf;

use navtwin::run::scenario::Scenario;

/// A run's seed and output files.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RunOutputs {
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write the JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Write the message streams as CSV files into this directory.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Draw the run summary (map, plan, trajectories, stops, error) as PNG at the end.
    #[arg(long)]
    pub png: Option<PathBuf>,
}

impl RunOutputs {
    /// Puts `--seed`, when given, into `scenario`.
    pub fn seed_into(&self, scenario: &mut Scenario) {
        if let Some(seed) = self.seed {
            scenario.seed = seed;
        }
    }
}
