//! `--mcap FILE`, shared by the commands that run a scenario: the run as a
//! ROS 2 bag ([`navtwin::edges::record`]), beside the Rerun recording if one is
//! asked for.

use std::path::{Path, PathBuf};

use navtwin::base::error::{Error, Result, check_not_input, check_writable};
use navtwin::run::observe::RunObserver;
use navtwin::run::scenario::Scenario;

use super::viewer::ViewerArgs;

/// Where a run's bag goes.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct BagArgs {
    /// Record every topic the twin publishes (and the truth) as a ROS 2 bag (MCAP).
    #[arg(long)]
    pub mcap: Option<PathBuf>,
}

impl BagArgs {
    /// Fails before a run when the bag could not be written: its folder is
    /// missing, it is a folder, or it is one of `inputs`.
    pub fn check(&self, inputs: &[&Path]) -> Result<()> {
        let Some(path) = &self.mcap else {
            return Ok(());
        };
        check_writable(path)?;
        check_not_input(path, inputs)?;
        if path.is_dir() {
            return Err(Error::Request(format!(
                "--mcap {}: is a folder; give a file name such as run.mcap",
                path.display()
            )));
        }
        Ok(())
    }
}

/// Runs `body` on `scenario` watched by the bag recorder (with `--mcap`)
/// and the Rerun recorder (when `viewer` asks for one); each output appears
/// only if the run succeeds.
pub fn watch<T>(
    scenario: &Scenario,
    bag: &BagArgs,
    viewer: &ViewerArgs,
    body: impl FnOnce(&mut [&mut dyn RunObserver]) -> Result<T>,
) -> Result<T> {
    navtwin::edges::record::with_bag(bag.mcap.as_deref(), scenario, |recorder| {
        viewer.watch(&scenario.name, |others| {
            let mut all: Vec<&mut dyn RunObserver> = Vec::new();
            if let Some(r) = recorder {
                all.push(r);
            }
            for o in others.iter_mut() {
                all.push(&mut **o);
            }
            body(&mut all)
        })
    })
}

/// Where a run of the services writes besides its report: the CSV logs,
/// the survey readings file, the bag and the Rerun recording.
pub struct Outputs<'a> {
    /// `--log DIR`.
    pub log: Option<&'a Path>,
    /// The readings file (`--readings`, `--readings-out`).
    pub readings: Option<&'a Path>,
    /// `--mcap`.
    pub bag: &'a BagArgs,
    /// `--rrd`, `--spawn`, `--connect`.
    pub viewer: &'a ViewerArgs,
}

/// Runs `body` on `scenario` watched by the figure track and every output
/// asked for; writes the readings file when the run succeeds. Returns what
/// `body` gave and the track.
pub fn with_outputs<T>(
    scenario: &Scenario,
    outputs: &Outputs,
    body: impl FnOnce(&mut [&mut dyn RunObserver]) -> Result<T>,
) -> Result<(T, navtwin::run::track::Recording)> {
    let mut readings = navtwin::run::survey::recorder::SurveyRecorder::default();
    let done = watch(scenario, outputs.bag, outputs.viewer, |others| {
        let mut all: Vec<&mut dyn RunObserver> = vec![&mut readings];
        for o in others.iter_mut() {
            all.push(&mut **o);
        }
        navtwin::run::runner::with_track(outputs.log, &mut all, body)
    })?;
    if let Some(path) = outputs.readings {
        navtwin::services::magmap::readings::write_readings(path, &readings.readings)?;
    }
    Ok(done)
}
