//! `navtwin plan`: a plan between two places with one or all planners,
//! compared (or a study over random pairs).

use std::path::{Path, PathBuf};

use navtwin::base::error::{Error, Result};
use navtwin::run::plan::compare::{self, PlanSummary};
use navtwin::run::plan::request::{self, PlanRequest};
use navtwin::run::study::planners as study;
use navtwin::services::plan::Connectivity;
use navtwin::services::plan::algorithm::Algorithm;
use navtwin::services::plan::goal::Goal;

use super::grid::GridArgs;
use super::say;

/// `navtwin plan`.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// The world file.
    #[arg(long)]
    world: PathBuf,
    /// Start: a landmark name, x,y in metres, max_field or min_field.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "study")]
    from: Option<String>,
    /// Goal: a landmark name, x,y in metres, max_field or min_field.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "study")]
    to: Option<String>,
    /// Plan between random free pairs instead and write a CSV and figures to --out.
    #[arg(long, requires = "out")]
    study: bool,
    /// Number of random pairs of the study.
    #[arg(long, default_value_t = 200)]
    pairs: usize,
    /// Seed of the study's pairs.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder of the study's outputs.
    #[arg(long)]
    out: Option<PathBuf>,
    /// bfs, dijkstra, astar-euclid, astar-manhattan, astar-octile, or all.
    #[arg(long, default_value = "all")]
    algo: String,
    /// 4 or 8.
    #[arg(long, default_value = "4")]
    connectivity: String,
    /// Searches per algorithm; the time reported is their median.
    #[arg(long, default_value_t = 15)]
    repeats: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Draw the map, expanded cells, path and corners, a panel per algorithm.
    #[arg(long)]
    png: Option<PathBuf>,
    #[command(flatten)]
    grid: GridArgs,
}

/// Plans and prints the comparison (or runs the study with `--study`).
pub fn run(args: PlanArgs) -> Result<()> {
    navtwin::base::bounds::check_flag("--pairs", args.pairs as f64, &[])?;
    navtwin::base::bounds::check_flag("--repeats", args.repeats as f64, &[])?;
    let connectivity: Connectivity = args.connectivity.parse()?;
    let algorithms = request::algorithms(&args.algo, connectivity)?;
    if let (true, Some(out)) = (args.study, &args.out) {
        return run_study(&args, connectivity, &algorithms, out);
    }
    let goal = |g: &Option<String>, flag: &str| -> Result<Goal> {
        g.as_deref()
            .ok_or_else(|| Error::Request(format!("{flag} is required")))?
            .parse()
    };
    if let Some(path) = &args.png {
        navtwin::base::error::check_writable(path)?;
    }
    let request = PlanRequest {
        world: args.world,
        robot: args.grid.robot.clone(),
        from: goal(&args.from, "--from")?,
        to: goal(&args.to, "--to")?,
        algorithms,
        connectivity,
        resolution: args.grid.resolution,
        inflation: args.grid.inflation()?,
        repeats: args.repeats,
    };
    let planned = request.run()?;
    let rows: Vec<PlanSummary> = planned.plans.iter().map(|p| p.summary.clone()).collect();
    if args.json {
        let json =
            serde_json::to_string_pretty(&rows).map_err(|e| Error::Request(e.to_string()))?;
        say(&json);
    } else {
        let ((sx, sy), (gx, gy)) = planned.endpoints;
        say(&format!(
            "{}: ({sx:.2}, {sy:.2}) → ({gx:.2}, {gy:.2}), {} × {} cells at {} m, {}-connected",
            planned.world.name,
            planned.grid.width(),
            planned.grid.height(),
            planned.grid.resolution(),
            rows.first().map_or(4, |r| r.connectivity)
        ));
        say(compare::table(&rows).trim_end());
    }
    if let Some(path) = args.png {
        navtwin::run::figures::plan_figure::draw(&path, &planned.grid, &planned.plans)?;
    }
    Ok(())
}

/// The study: random free pairs planned by every algorithm, written to
/// `out` and averaged.
fn run_study(
    args: &PlanArgs,
    connectivity: Connectivity,
    algorithms: &[Algorithm],
    out: &Path,
) -> Result<()> {
    let g = &args.grid;
    let (_, _, grid) = request::load_grid(&args.world, &g.robot, g.resolution, g.inflation()?)?;
    let rows = study::run(
        &grid,
        connectivity,
        algorithms,
        args.pairs,
        args.seed,
        args.repeats,
    )?;
    study::write(out, &rows)?;
    say(study::averages_table(&rows).trim_end());
    say(&format!(
        "wrote {}/study.csv, averages.csv, expanded.png, time.png, memory.png",
        out.display()
    ));
    Ok(())
}
