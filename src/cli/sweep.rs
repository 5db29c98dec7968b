//! `navtwin sweep`: a sweep of scenario parameters, or a merge of shard
//! outputs ([`navtwin::run::sweep`]).

use std::path::{Path, PathBuf};

use clap::Subcommand;
use navtwin::base::error::{Error, Result};
use navtwin::run::sweep::{Sweep, run as sweep_run, shard::Shard};

use super::say;

/// `navtwin sweep`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// The sweep file (TOML).
    file: Option<PathBuf>,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Output folder.
    #[arg(long, default_value = "sweep-out")]
    out: PathBuf,
    /// Run only slice K of N (default: from SLURM_ARRAY_* or JOB_COMPLETION_INDEX).
    #[arg(long)]
    shard: Option<String>,
    /// The number of shards of a Kubernetes Indexed Job (with JOB_COMPLETION_INDEX).
    #[arg(long)]
    shards: Option<usize>,
    /// Keep the runs already in OUT/runs.csv and run only the rest.
    #[arg(long, conflicts_with = "force")]
    resume: bool,
    /// Replace the files of an earlier sweep in OUT.
    #[arg(long)]
    force: bool,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join shard outputs into one set of files.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where the merged files go.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs the sweep's slice (or merges the shards) and says what it wrote.
pub fn run(args: SweepArgs) -> Result<()> {
    if let Some(SweepCommand::Merge { dirs, out }) = args.merge {
        let dirs: Vec<&Path> = dirs.iter().map(|d| d.as_path()).collect();
        let (n, figures) = sweep_run::merge(&dirs, &out)?;
        say(&format!(
            "merged {n} runs into {}: runs.csv, summary.csv{}",
            out.display(),
            figure_list(&figures)
        ));
        return Ok(());
    }
    let file = args.file.ok_or_else(|| {
        Error::Request("navtwin sweep: give a sweep file, or merge DIR...".into())
    })?;
    let sweep = Sweep::load(&file)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_env(|k| std::env::var(k).ok(), args.shards)?.unwrap_or(Shard::ALL),
    };
    let existing = match (args.resume, args.force) {
        (true, _) => sweep_run::Existing::Resume,
        (_, true) => sweep_run::Existing::Replace,
        _ => sweep_run::Existing::Refuse,
    };
    navtwin::base::interrupt::install()?;
    let outcome = sweep_run::run(&sweep, &args.out, args.jobs, shard, existing)?;
    say(&format!(
        "{} runs ({} kept from before), {} failed: {}/runs.csv, summary.csv{}",
        outcome.ran + outcome.skipped,
        outcome.skipped,
        outcome.failed,
        args.out.display(),
        figure_list(&outcome.figures)
    ));
    Ok(())
}

/// `, a.png, b.png` for the figures a sweep wrote.
fn figure_list(figures: &[String]) -> String {
    figures.iter().map(|f| format!(", {f}")).collect()
}
