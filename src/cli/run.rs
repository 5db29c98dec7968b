//! `navtwin run`: scenarios headless, one after another or `--jobs` at
//! once ([`navtwin::run::batch`]), a summary of each.

use std::path::{Path, PathBuf};

use navtwin::base::error::{Result, check_not_input, check_writable};
use navtwin::edges::serve::input::InputRecord;
use navtwin::run::batch::{self, Overrides};
use navtwin::run::observe::RunObserver;
use navtwin::run::report::Report;
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;
use navtwin::run::track::Recording;

use super::bag::BagArgs;
use super::outputs::RunOutputs;
use super::viewer::ViewerArgs;
use super::{Outcome, present, say};

/// `navtwin run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// The scenario files (TOML), run one after another.
    #[arg(required = true)]
    scenarios: Vec<PathBuf>,
    #[command(flatten)]
    outputs: RunOutputs,
    /// Run this many scenarios at once.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    bag: BagArgs,
    /// Apply the inputs a served run recorded (serve --record-inputs) at their times.
    #[arg(long)]
    inputs: Option<PathBuf>,
    /// Override the scenario's duration, simulated seconds.
    #[arg(long)]
    duration: Option<f64>,
}

impl RunArgs {
    /// Fails before any run on a flag that cannot work: outputs of one
    /// run for several, an unusable viewer, too many jobs, an output over
    /// an input or where it cannot be written.
    fn check(&self) -> Result<()> {
        let RunOutputs {
            report, log, png, ..
        } = &self.outputs;
        let single = report.is_some()
            || log.is_some()
            || png.is_some()
            || self.viewer.any()
            || self.inputs.is_some()
            || self.bag.mcap.is_some();
        batch::check_single_outputs(self.scenarios.len(), single)?;
        self.viewer.check()?;
        navtwin::base::bounds::check_flag(
            "--jobs",
            self.jobs as f64,
            &[("runs", self.scenarios.len() as f64)],
        )?;
        let sources: Vec<&Path> = self
            .scenarios
            .iter()
            .map(|p| p.as_path())
            .chain(self.inputs.as_deref())
            .collect();
        let rrd = self.viewer.rrd().map(Path::to_path_buf);
        for out in [png, report, &rrd].into_iter().flatten() {
            check_not_input(out, &sources)?;
        }
        for path in [png, report].into_iter().flatten() {
            check_writable(path)?;
        }
        self.bag.check(&sources)
    }

    /// Runs one scenario watched by the bag, the viewer and the track,
    /// applying the recorded inputs if there are any.
    fn run_one(
        &self,
        scenario: &Scenario,
        recorded: Option<&[InputRecord]>,
    ) -> Result<(Report, Recording)> {
        let body = |others: &mut [&mut dyn RunObserver]| {
            runner::with_track(
                self.outputs.log.as_deref(),
                others,
                |observers| match recorded {
                    Some(records) => {
                        navtwin::edges::serve::run_with_inputs(scenario, records, observers)
                    }
                    None => runner::run_observed(scenario, observers),
                },
            )
        };
        super::bag::watch(scenario, &self.bag, &self.viewer, body)
    }
}

/// Runs every scenario and presents it: the whole summary for one, the
/// verdict line of each for several.
pub fn run(args: RunArgs) -> Result<Outcome> {
    args.check()?;
    let overrides = Overrides {
        seed: args.outputs.seed,
        duration: args.duration,
    };
    let loaded = batch::load(&args.scenarios, &overrides)?;
    let recorded = args
        .inputs
        .as_deref()
        .map(navtwin::edges::serve::input::read_inputs)
        .transpose()?;
    navtwin::base::interrupt::install()?;
    let outcomes = batch::run_all(&loaded, args.jobs, |s| args.run_one(s, recorded.as_deref()))?;
    let mut all_passed = true;
    for (outcome, scenario) in outcomes.into_iter().zip(&loaded) {
        let (outcome, recording) = outcome?;
        if loaded.len() == 1 {
            all_passed &= present(
                scenario,
                &outcome,
                &recording,
                args.outputs.png.as_deref(),
                &args.viewer,
                args.outputs.report.as_deref(),
            )?;
        } else {
            say(&outcome.verdict_line());
            all_passed &= outcome.passed();
        }
    }
    Ok(Outcome::of(all_passed))
}
