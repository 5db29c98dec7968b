//! `navtwin survey`: a scenario's survey driven, every magnetometer
//! reading written (or the magnetometer's calibration fitted: `survey
//! calibrate`), by [`navtwin::run::survey`].

use std::path::{Path, PathBuf};

use clap::Subcommand;
use navtwin::base::error::{Error, Result, check_not_input, check_writable};
use navtwin::run::scenario::Scenario;
use navtwin::run::survey::{self as survey_run, Method};

use super::bag::BagArgs;
use super::viewer::ViewerArgs;
use super::{Outcome, say};

/// `navtwin survey`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SurveyArgs {
    #[command(subcommand)]
    command: Option<SurveyCommand>,
    /// The scenario file (TOML), with a [survey] section or goals.
    scenario: Option<PathBuf>,
    /// The survey readings file to write (CSV).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Apply this calibration file (from survey calibrate) instead of [survey.calibration].
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Write the JSON report here.
    #[arg(long)]
    report: Option<PathBuf>,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    bag: BagArgs,
}

#[derive(Subcommand)]
enum SurveyCommand {
    /// Run a fleet's cooperative survey with its first 1, 2, … robots over
    /// several seeds: map MSE, coverage and survey time against fleet size.
    Study {
        /// The fleet scenario: [[robots]], a lawnmower [survey] and [mapping].
        scenario: PathBuf,
        /// How many of its robots each run takes (comma-separated).
        #[arg(long, value_delimiter = ',', default_values_t = [1, 2, 4])]
        robots: Vec<usize>,
        /// The seeds (comma-separated).
        #[arg(long, value_delimiter = ',', default_values_t = [1, 2, 3, 4, 5])]
        seeds: Vec<u64>,
        /// Runs at once.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// The folder for runs.csv, means.csv, map_mse.png and survey_time.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run a scenario and fit the magnetometer's offset and gain.
    Calibrate {
        /// The scenario file: a rotation in place (ellipse) or a drive over varied field (reference).
        scenario: PathBuf,
        /// ellipse (bx, by of a rotation) or reference (against the true field, all axes).
        #[arg(long, value_enum, default_value = "ellipse")]
        method: Method,
        /// The calibration file to write (TOML: offset_ut, gain).
        #[arg(long)]
        out: PathBuf,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
    },
}

/// Drives the survey and writes its readings (or fits the calibration).
pub fn run(args: SurveyArgs) -> Result<Outcome> {
    match args.command {
        Some(SurveyCommand::Calibrate {
            scenario,
            method,
            out,
            seed,
        }) => return calibrate(&scenario, method, &out, seed).map(|()| Outcome::Passed),
        Some(SurveyCommand::Study {
            scenario,
            robots,
            seeds,
            jobs,
            out,
        }) => return study(&scenario, &robots, &seeds, jobs, &out).map(|()| Outcome::Passed),
        None => {}
    }
    let (Some(path), Some(out)) = (args.scenario, args.out) else {
        return Err(Error::Request(
            "navtwin survey SCENARIO --out FILE.csv (or: navtwin survey calibrate ...)".into(),
        ));
    };
    for output in [
        Some(&out),
        args.report.as_ref(),
        args.viewer.rrd().map(|p| p.to_path_buf()).as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        check_writable(output)?;
        check_not_input(output, &[&path])?;
    }
    let mut scenario = Scenario::load(&path)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    if let Some(file) = &args.calibration {
        let cal = navtwin::robot::calibration::Calibration::load(file)?;
        let Some(spec) = scenario.mission.survey.as_mut() else {
            return Err(Error::invalid(
                &path,
                "survey",
                "--calibration needs a [survey] section to apply it to",
            ));
        };
        spec.calibration = cal;
    }
    args.viewer.check()?;
    args.bag.check(&[&path])?;
    navtwin::base::interrupt::install()?;
    let done = super::bag::watch(&scenario, &args.bag, &args.viewer, |others| {
        survey_run::survey(&scenario, others)
    })?;
    navtwin::services::magmap::readings::write_readings(&out, &done.readings)?;
    if let Some(report) = &args.report {
        done.report.write(report)?;
    }
    say(&done.summary());
    say(&format!("wrote {}", out.display()));
    say(&done.report.verdict_line());
    Ok(Outcome::of(done.report.passed()))
}

/// `navtwin survey study`: the cooperative survey against fleet size.
fn study(scenario: &Path, robots: &[usize], seeds: &[u64], jobs: usize, out: &Path) -> Result<()> {
    check_not_input(out, &[scenario])?;
    let s = Scenario::load(scenario)?;
    navtwin::base::interrupt::install()?;
    let rows = navtwin::run::study::fleet_survey::run(&s, robots, seeds, jobs)?;
    navtwin::run::study::fleet_survey::write(out, &rows)?;
    say(&navtwin::run::study::fleet_survey::means_table(&rows));
    say(&format!("wrote {}", out.display()));
    Ok(())
}

/// `navtwin survey calibrate`: runs the scenario, fits the calibration
/// and writes it with a comment saying how it was made.
fn calibrate(scenario: &Path, method: Method, out: &Path, seed: Option<u64>) -> Result<()> {
    check_writable(out)?;
    check_not_input(out, &[scenario])?;
    let mut s = Scenario::load(scenario)?;
    if let Some(seed) = seed {
        s.seed = seed;
    }
    let fit = survey_run::calibrate(&s, method)?;
    let comment = format!(
        "Magnetometer calibration: value = raw * gain + offset_ut (µT, sensor frame).\n{:?} fit on {} readings of {} (seed {}).",
        fit.method,
        fit.readings,
        scenario.display(),
        s.seed
    );
    fit.calibration.write(out, &comment)?;
    say(&fit.summary());
    say(&format!("wrote {}", out.display()));
    Ok(())
}
