//! `navtwin localize`: a recorded readings file localized by the magnetic
//! field and scored against its truth ([`navtwin::run::localize`]), or the
//! magnetic-localization studies.

use std::path::{Path, PathBuf};

use navtwin::base::error::{Error, Result};
use navtwin::run::initial_pose::InitialPose;
use navtwin::run::localize::{self as replay, PoseSource, ReplayReport, ReplayRequest, TrackRow};
use navtwin::run::localize_config::{LocalizeFlags, MagneticFlags};
use navtwin::services::localize::kind::LocalizerKind;
use navtwin::services::localize::magnetic::field_grid::FieldGrid;
use navtwin::world::grid::OccupancyGrid;
use navtwin::world::raster::DEFAULT_RESOLUTION;

use super::say;

/// `navtwin localize`.
#[derive(clap::Args)]
pub struct LocalizeArgs {
    /// The readings file (CSV, the survey format; odom_x, odom_y, odom_heading for the
    /// dead reckoning).
    #[arg(required_unless_present = "study")]
    readings: Option<PathBuf>,
    /// Run the magnetic-localization studies instead (tracking, kidnapped, fusion, SLAM on
    /// three fields, 20-minute tours with the real magnetometer preset; run from the
    /// repository) and write CSV and figures to --out.
    #[arg(long, requires = "out")]
    study: bool,
    /// The study's seeds: tracking, kidnapped, fusion, SLAM, real (comma-separated; a
    /// missing fifth is 0).
    #[arg(long, value_delimiter = ',', default_values_t = [10, 50, 8, 20, 20])]
    study_seeds: Vec<u64>,
    /// Runs of the study at once.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// The field map (CSV from navtwin magmap --out): what magnetic localizes on; for
    /// magnetic-slam, the box its map covers and the points it is written at.
    #[arg(long)]
    map: Option<PathBuf>,
    /// magnetic: the floor plan (a world file), as a run has it: particles inside its
    /// walls and furniture are all but ruled out.
    #[arg(long)]
    world: Option<PathBuf>,
    /// magnetic (the particle filter on the map) or magnetic-slam (EKF SLAM, no prior map).
    #[arg(long, default_value = "magnetic")]
    method: String,
    /// magnetic-slam: write the learned map here (CSV, as magmap --out).
    #[arg(long)]
    map_out: Option<PathBuf>,
    /// magnetic-slam: basis functions of its map.
    #[arg(long)]
    basis: Option<usize>,
    /// magnetic-slam: length-scale of its map, m.
    #[arg(long)]
    length: Option<f64>,
    /// magnetic-slam: σ_f of its map's potential, µT·m.
    #[arg(long)]
    sigma_f: Option<f64>,
    /// Start with particles over the map's surveyed cells, any heading (a kidnapped robot).
    #[arg(long)]
    global: bool,
    /// Where the dead reckoning is: estimate (x, y, heading are an estimate; odom_* the
    /// odometry) or odometry (x, y, heading are the odometry).
    #[arg(long, value_enum, default_value = "estimate")]
    pose: PoseSource,
    /// The start in the map, x,y,yaw (m, m, rad); default: the first row's x, y, heading.
    #[arg(long, allow_hyphen_values = true)]
    initial: Option<String>,
    /// Most particles (the global start draws this many).
    #[arg(long, default_value_t = 5000)]
    particles: usize,
    /// Fewest particles KLD sampling keeps.
    #[arg(long, default_value_t = 500)]
    min_particles: usize,
    /// The field's extra per-axis σ, µT (see [localization.magnetic] sigma_ut).
    #[arg(long)]
    sigma: Option<f64>,
    /// Match |B| alone.
    #[arg(long)]
    magnitude_only: bool,
    /// The lost test's threshold: mean NIS per axis over --lost-window field updates of a
    /// claimed lock (0: never lost; see [localization.magnetic] lost_nis).
    #[arg(long, allow_hyphen_values = true)]
    lost_nis: Option<f64>,
    /// Field updates the lost test averages over (and the fewest a fresh cloud runs before
    /// it may replace the held one).
    #[arg(long)]
    lost_window: Option<usize>,
    /// The largest factor the lost test inflates the field's σ² by before a fresh cloud
    /// challenges the held one (1: never inflated).
    #[arg(long, allow_hyphen_values = true)]
    max_inflation: Option<f64>,
    /// The log Bayes factor a fresh cloud needs over the held one to replace it.
    #[arg(long, allow_hyphen_values = true)]
    challenge_log_ratio: Option<f64>,
    /// Field updates after which a challenge with no decisive winner ends, the held cloud
    /// kept.
    #[arg(long)]
    challenge_window: Option<usize>,
    /// The weight of each axis's outlier component (0: a Gaussian alone).
    #[arg(long, allow_hyphen_values = true)]
    outlier_fraction: Option<f64>,
    /// The outlier component's σ beyond the inlier's, µT.
    #[arg(long, allow_hyphen_values = true)]
    outlier_sigma: Option<f64>,
    /// Path over which the reading's residual offset is estimated online, m (0: not
    /// estimated).
    #[arg(long, allow_hyphen_values = true)]
    bias_length: Option<f64>,
    /// The mount's known misalignment, roll,pitch,yaw in degrees (corrected on every reading).
    #[arg(long, allow_hyphen_values = true, value_parser = roll_pitch_yaw)]
    misalignment: Option<[f64; 3]>,
    /// The mount's unknown misalignment per axis, degrees (its variance added).
    #[arg(long, allow_hyphen_values = true)]
    misalignment_std: Option<f64>,
    /// Path over which the map's error stays correlated, m (0: readings independent).
    #[arg(long, allow_hyphen_values = true)]
    error_length: Option<f64>,
    /// Odometry translation between field updates, m.
    #[arg(long, allow_hyphen_values = true)]
    update_min_d: Option<f64>,
    /// Odometry rotation between field updates, rad.
    #[arg(long, allow_hyphen_values = true)]
    update_min_a: Option<f64>,
    /// Cells of the map at most this RMS σ (µT) are surveyed: a global start draws from them,
    /// and so does a restart (default: half the largest on the map).
    #[arg(long, allow_hyphen_values = true)]
    surveyed_std: Option<f64>,
    /// The filter's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The magnetometer's x in base_link, m (the Waffle Pi's mag_link: −0.18).
    #[arg(long, default_value_t = -0.18, allow_hyphen_values = true)]
    mount_x: f64,
    /// Write the track here (CSV); with --study, the folder of the study's outputs.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw truth, dead reckoning and estimate over the map (PNG).
    #[arg(long)]
    png: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// `roll,pitch,yaw`: three numbers (their range is checked with the rest).
fn roll_pitch_yaw(s: &str) -> std::result::Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("expected roll,pitch,yaw in degrees, got {s}"))?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("expected three numbers, got {s}"))
}

impl LocalizeArgs {
    /// The flags the library's rules and config read.
    fn flags(&self) -> LocalizeFlags {
        LocalizeFlags {
            readings: self.readings.clone(),
            map: self.map.clone(),
            out: self.out.clone(),
            png: self.png.clone(),
            map_out: self.map_out.clone(),
            study: self.study,
            jobs: self.jobs,
            method: self.method.clone(),
            basis: self.basis,
            length: self.length,
            sigma_f: self.sigma_f,
            sigma: self.sigma,
            particles: self.particles,
            min_particles: self.min_particles,
            global: self.global,
            magnitude_only: self.magnitude_only,
            mount_x: self.mount_x,
            magnetic: MagneticFlags {
                lost_nis: self.lost_nis,
                lost_window: self.lost_window,
                max_inflation: self.max_inflation,
                challenge_log_ratio: self.challenge_log_ratio,
                challenge_window: self.challenge_window,
                outlier_fraction: self.outlier_fraction,
                outlier_sigma: self.outlier_sigma,
                bias_length: self.bias_length,
                misalignment: self.misalignment,
                misalignment_std: self.misalignment_std,
                error_length: self.error_length,
                update_min_d: self.update_min_d,
                update_min_a: self.update_min_a,
                surveyed_std: self.surveyed_std,
            },
        }
    }
}

/// Localizes the readings file and prints the scores (or runs the studies
/// with `--study`).
pub fn run(args: LocalizeArgs) -> Result<()> {
    let flags = args.flags();
    flags.check()?;
    if args.study {
        return run_study(&args);
    }
    let Some(readings_path) = args.readings.clone() else {
        return Err(Error::Request("give a readings file (or --study)".into()));
    };
    for path in [&args.out, &args.png, &args.map_out].into_iter().flatten() {
        navtwin::base::error::check_writable(path)?;
    }
    let method = flags.localizer()?;
    let initial = args
        .initial
        .as_deref()
        .map(str::parse::<InitialPose>)
        .transpose()?
        .map(|p| p.0);
    let map = args.map.as_deref().map(FieldGrid::load).transpose()?;
    let config = flags.config(method);
    let slam = method == LocalizerKind::MagneticSlam;
    let mount = navtwin::robot::Mount {
        x: args.mount_x,
        y: 0.0,
        z: 0.0,
        yaw: 0.0,
    };
    let readings = navtwin::services::magmap::readings::read_readings(
        &readings_path,
        nalgebra::Vector2::new(mount.x, 0.0),
    )?;
    let floor_plan = args.world.as_deref().map(floor_plan).transpose()?;
    let req = ReplayRequest {
        config,
        floor_plan: floor_plan.as_ref(),
        base: Path::new("."),
        pose: args.pose,
        initial,
        mount,
        seed: args.seed,
        domain: map.as_ref().map(|m| m.extent()),
    };
    let (report, rows, localizer) = replay::replay(&readings_path, &readings, &req)?;
    if let Some(path) = &args.out {
        replay::write_track(path, &rows)?;
    }
    if let (Some(path), true) = (&args.map_out, slam) {
        let points = match &map {
            Some(m) => m.known_cells().map(|(p, _)| p).collect(),
            None => replay::grid_points(&report.domain, DEFAULT_RESOLUTION),
        };
        if let Some(pred) = localizer.learned_map(&points) {
            navtwin::services::magmap::map_file::write_map(path, &points, &pred)?;
        }
    }
    present(&args, &readings_path, map.as_ref(), &report, &rows)
}

/// The floor plan of the world file `path`: its raw occupancy grid, as a
/// run has it.
fn floor_plan(path: &Path) -> Result<OccupancyGrid> {
    let world = navtwin::sim::true_world::TrueWorld::load(path)?;
    navtwin::world::planning_grid::world_grid(&world, DEFAULT_RESOLUTION, 0.0)
}

/// Draws the figure (`--png`) and prints the report, as JSON or as its
/// summary and the files written.
fn present(
    args: &LocalizeArgs,
    readings_path: &Path,
    map: Option<&FieldGrid>,
    report: &ReplayReport,
    rows: &[TrackRow],
) -> Result<()> {
    if let Some(path) = &args.png {
        let (cells, step) = match (&args.map, map) {
            (Some(p), Some(m)) => (
                navtwin::services::magmap::map_file::read_norms(p)?,
                m.step(),
            ),
            _ => (Vec::new(), DEFAULT_RESOLUTION),
        };
        let title = readings_path
            .file_stem()
            .map_or("track".into(), |s| s.to_string_lossy().into_owned());
        navtwin::run::figures::track_figure::draw(path, &title, &cells, step, rows)?;
    }
    if args.json {
        say(&serde_json::to_string_pretty(report).map_err(|e| Error::Request(e.to_string()))?);
    } else {
        say(&report.summary());
        for (what, path) in [
            ("track", &args.out),
            ("figure", &args.png),
            ("map", &args.map_out),
        ] {
            if let Some(p) = path {
                say(&format!("wrote {what} {}", p.display()));
            }
        }
    }
    Ok(())
}

/// The magnetic-localization studies, their seeds from `--study-seeds`,
/// written to `--out`.
fn run_study(args: &LocalizeArgs) -> Result<()> {
    use navtwin::run::study::magnetic as study;
    let (Some(out), [tracking, kidnapped, fusion, slam, real @ ..]) =
        (&args.out, &args.study_seeds[..])
    else {
        return Err(Error::Request(
            "--study needs --out and --study-seeds TRACKING,KIDNAPPED,FUSION,SLAM[,REAL]".into(),
        ));
    };
    let real = match real {
        [] => 0,
        [n] => *n,
        _ => {
            return Err(Error::Request(
                "--study-seeds: at most five counts, TRACKING,KIDNAPPED,FUSION,SLAM,REAL".into(),
            ));
        }
    };
    let seeds = study::Seeds {
        tracking: *tracking,
        kidnapped: *kidnapped,
        fusion: *fusion,
        slam: *slam,
        real,
    };
    // Each run stops at SIGINT/SIGTERM (Error::Interrupted): exit 130/143.
    navtwin::base::interrupt::install()?;
    let rows = study::run(Path::new("."), out, seeds, args.jobs)?;
    say(study::table(&rows).trim_end());
    say(&format!(
        "wrote {}/runs.csv, tracking.png, kidnapped.png, fusion.png, slam.png, real.png, maps/",
        out.display()
    ));
    Ok(())
}
