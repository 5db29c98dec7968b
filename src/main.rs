//! The `navtwin` command line: parse, call the library, print.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

use navtwin::error::{Error, Result};
use navtwin::plan::Connectivity;
use navtwin::plan::compare::{self, PlanSummary};
use navtwin::plan::request::{self, PlanRequest};
use navtwin::plan::study;
use navtwin::plan::world_grid::{self, Inflation};
use navtwin::robot::RobotModel;
use navtwin::scenario::observe::RunObserver;
use navtwin::scenario::{Scenario, runner};
use navtwin::viewer::Destinations;
use navtwin::world::World;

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
        /// The scenario files (TOML), run one after another.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Write the JSON report here.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Write the message streams as CSV files into this directory.
        #[arg(long)]
        log: Option<PathBuf>,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Run this many scenarios at once.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Draw the run summary (map, plan, trajectories, stops, error) as PNG.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Save a Rerun recording of the run to this .rrd file.
        #[arg(long)]
        rrd: Option<PathBuf>,
        /// Start a Rerun viewer (`rerun` on PATH) and stream the run to it.
        #[arg(long)]
        spawn: bool,
        /// Stream the run to a running Rerun viewer (default address if no URL).
        #[arg(long, num_args = 0..=1, default_missing_value = navtwin::viewer::sink::DEFAULT_URL)]
        connect: Option<String>,
        /// Apply the inputs a served run recorded (serve --record-inputs) at their times.
        #[arg(long)]
        inputs: Option<PathBuf>,
        /// Override the scenario's duration, simulated seconds.
        #[arg(long)]
        duration: Option<f64>,
        /// Record every topic the twin publishes (and the truth) as a ROS 2 bag (MCAP).
        #[arg(long)]
        mcap: Option<PathBuf>,
    },
    /// Run a scenario live, paced to the wall clock, as a TurtleBot3 on a
    /// rosbridge v2 server (roslibpy, roslibjs, ROS#, Foxglove connect to it).
    Serve(ServeArgs),
    /// Plan between two places with one or all planners and compare them.
    Plan(PlanArgs),
    /// Export a world's planning grid as a ROS map_server map (.yaml + .pgm).
    Map {
        /// The world file.
        world: PathBuf,
        /// Output folder; the map is written as <world name>.yaml and .pgm.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        grid: GridArgs,
    },
    /// Run a sweep of scenario parameters (or merge shard outputs).
    Sweep(SweepArgs),
    /// Fit a magnetic field map on a survey, predict it and score it (or --study).
    Magmap(MagmapArgs),
    /// Drive a scenario's survey and write every magnetometer reading (or fit
    /// the magnetometer calibration: survey calibrate).
    Survey(SurveyArgs),
    /// Print the model derived from a robot URDF.
    Robot {
        /// The URDF file (its parameters file sits beside it).
        urdf: PathBuf,
    },
}

/// `navtwin serve`.
#[derive(clap::Args)]
struct ServeArgs {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// The rosbridge port (0: any free port, printed when ready).
    #[arg(long, default_value_t = 9090)]
    port: u16,
    /// The address to listen on (loopback by default; 0.0.0.0 exposes the twin).
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// Simulated seconds per wall second, or "max" for as fast as it goes.
    #[arg(long, default_value = "1")]
    speed: String,
    /// Stop after this many simulated seconds (default: at Ctrl-C).
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    /// ros2 (sec/nanosec, pkg/msg/Type) or ros1 (secs/nsecs, seq, pkg/Type).
    #[arg(long, default_value = "ros2")]
    ros_flavor: String,
    /// Prefix every topic, service and frame (e.g. tb3_0).
    #[arg(long)]
    namespace: Option<String>,
    /// /cmd_vel is geometry_msgs/TwistStamped (as on Jazzy and later).
    #[arg(long)]
    stamped_cmd_vel: bool,
    /// Messages a client may have waiting before its oldest are dropped.
    #[arg(long, default_value_t = navtwin::bridge::queue::DEFAULT_CAPACITY)]
    queue: usize,
    /// Record what clients do (JSON lines) for `navtwin run --inputs`.
    #[arg(long)]
    record_inputs: Option<PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Write the JSON report (of the run since its last reset) here.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write the message streams as CSV files into this directory.
    #[arg(long)]
    log: Option<PathBuf>,
    /// Draw the run summary as PNG at the end.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Save a Rerun recording of the run to this .rrd file.
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream the run to it.
    #[arg(long)]
    spawn: bool,
    /// Stream the run to a running Rerun viewer (default address if no URL).
    #[arg(long, num_args = 0..=1, default_missing_value = navtwin::viewer::sink::DEFAULT_URL)]
    connect: Option<String>,
    /// Record every message the twin publishes (and the truth) as a ROS 2 bag (MCAP).
    #[arg(long)]
    mcap: Option<PathBuf>,
}

impl ServeArgs {
    fn options(&self) -> Result<navtwin::live::ServeOptions> {
        let speed = match self.speed.as_str() {
            "max" => None,
            s => Some(
                s.parse::<f64>()
                    .ok()
                    .filter(|k| k.is_finite() && *k > 0.0 && *k <= 10_000.0)
                    .ok_or_else(|| {
                        Error::Request(format!("--speed {s}: a factor in (0, 10000] or \"max\""))
                    })?,
            ),
        };
        if let Some(d) = self.duration
            && !(d.is_finite() && d > 0.0)
        {
            return Err(Error::Request(format!(
                "--duration {d}: simulated seconds, more than 0"
            )));
        }
        let flavor = navtwin::rosmsg::Flavor::parse(&self.ros_flavor).ok_or_else(|| {
            Error::Request(format!("--ros-flavor {}: ros1 or ros2", self.ros_flavor))
        })?;
        if self.queue == 0 {
            return Err(Error::Request("--queue 0: at least one message".into()));
        }
        Ok(navtwin::live::ServeOptions {
            bind: std::net::SocketAddr::new(self.bind, self.port),
            speed,
            duration: self.duration,
            flavor,
            namespace: self.namespace.clone(),
            stamped_cmd_vel: self.stamped_cmd_vel,
            record_inputs: self.record_inputs.clone(),
            queue_capacity: self.queue,
            mcap: self.mcap.clone(),
        })
    }
}

fn serve(args: ServeArgs) -> Result<Outcome> {
    let options = args.options()?;
    let viewer = Destinations {
        rrd: args.rrd.clone(),
        spawn: args.spawn,
        connect: args.connect.clone(),
    };
    viewer.check()?;
    for path in [&args.png, &args.report, &args.record_inputs]
        .into_iter()
        .flatten()
    {
        navtwin::error::check_writable(path)?;
    }
    check_bag_path(args.mcap.as_deref())?;
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let ready = |r: &navtwin::live::Ready| {
        let list = |items: &[(String, String)]| {
            items
                .iter()
                .map(|(n, t)| format!("{n} ({t})"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        say(&format!(
            "navtwin serve: {} on {} (rosbridge v2, {}, speed {})",
            scenario.name, r.url, args.ros_flavor, args.speed
        ));
        say(&format!("  publishes  {}", list(&r.published)));
        say(&format!("  subscribes {}", list(&r.subscribed)));
        say(&format!("  services   {}", list(&r.services)));
        say("  Ctrl-C to stop");
    };
    // The served run's bag is a tee of what the network sees (ServeOptions::mcap).
    let (served, recording) = watched(&scenario, &viewer, None, |others| {
        runner::with_track(args.log.as_deref(), others, |observers| {
            navtwin::live::serve(&scenario, &options, observers, ready)
        })
    })?;
    let passed = present(
        &scenario,
        &served.report,
        &recording,
        args.png.as_deref(),
        viewer.rrd.as_deref(),
        args.report.as_deref(),
    )?;
    Ok(if served.signal.is_some() || passed {
        Outcome::Passed
    } else {
        Outcome::Failed
    })
}

/// Lets `body` run `scenario` watched by the bag recorder (with `mcap`) and
/// the Rerun recorder (when `viewer` asks for a destination); each output
/// appears only if the run succeeds.
fn watched<T>(
    scenario: &Scenario,
    viewer: &Destinations,
    mcap: Option<&std::path::Path>,
    body: impl FnOnce(&mut [&mut dyn RunObserver]) -> Result<T>,
) -> Result<T> {
    navtwin::record::with_bag(mcap, scenario, |bag| {
        let go = |rerun: Option<&mut dyn RunObserver>| {
            let mut observers: Vec<&mut dyn RunObserver> = Vec::new();
            if let Some(b) = bag {
                observers.push(b);
            }
            if let Some(r) = rerun {
                observers.push(r);
            }
            body(&mut observers)
        };
        if viewer.any() {
            navtwin::viewer::with_recorder(&scenario.name, viewer, |r| go(Some(r)))
        } else {
            go(None)
        }
    })
}

/// Fails early when `--mcap` could not be written.
fn check_bag_path(path: Option<&std::path::Path>) -> Result<()> {
    let Some(path) = path else { return Ok(()) };
    navtwin::error::check_writable(path)?;
    if path.is_dir() {
        return Err(Error::Request(format!(
            "--mcap {}: is a folder; give a file name such as run.mcap",
            path.display()
        )));
    }
    Ok(())
}

/// Prints a run's summary and verdict and writes its figure, recording
/// summary and report; returns whether its expectations held.
fn present(
    scenario: &Scenario,
    outcome: &navtwin::scenario::report::Report,
    recording: &navtwin::scenario::track::Recording,
    png: Option<&std::path::Path>,
    rrd: Option<&std::path::Path>,
    report: Option<&std::path::Path>,
) -> Result<bool> {
    if let Some(path) = png {
        let world = World::load(&scenario.world)?;
        let grid = navtwin::plan::rasterize(
            &world.bounds,
            &world.shapes,
            navtwin::plan::DEFAULT_RESOLUTION,
        )?;
        navtwin::viz::run_figure::draw(path, &grid, outcome, recording)?;
    }
    say(&outcome.summary());
    if let Some(path) = rrd {
        let found = navtwin::viewer::contents::read(path)?;
        say(&format!(
            "  recording {}: {} entities, {} rows on sim_time",
            path.display(),
            found.rows.len() + found.statics.len(),
            found.rows.values().sum::<usize>()
        ));
    }
    say(&outcome.verdict_line());
    if let Some(path) = report {
        outcome.write(path)?;
    }
    Ok(outcome.passed())
}

/// How the planning grid is made.
#[derive(clap::Args)]
struct GridArgs {
    /// Cell size, m (the thesis used 0.05).
    #[arg(long, default_value_t = navtwin::plan::DEFAULT_RESOLUTION)]
    resolution: f64,
    /// Inflation radius in metres, or "robot" for the robot's radius plus --margin
    /// (0 plans on the raw grid, as the thesis did).
    #[arg(long, default_value = "robot", allow_hyphen_values = true)]
    inflation: String,
    /// Clearance added to the robot's radius, m.
    #[arg(long, default_value_t = 0.0)]
    margin: f64,
    /// The robot URDF whose radius inflates the grid.
    #[arg(long, default_value = "robots/turtlebot3_waffle_pi.urdf")]
    robot: PathBuf,
}

impl GridArgs {
    fn inflation(&self) -> Result<Inflation> {
        if self.inflation == "robot" {
            return Ok(Inflation::Robot {
                margin: self.margin,
            });
        }
        self.inflation
            .parse::<f64>()
            .ok()
            .filter(|r| r.is_finite() && *r >= 0.0)
            .map(Inflation::Radius)
            .ok_or_else(|| {
                Error::Request(format!(
                    "--inflation {}: expected \"robot\" or a radius ≥ 0 in metres",
                    self.inflation
                ))
            })
    }
}

/// `navtwin plan`.
#[derive(clap::Args)]
struct PlanArgs {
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

/// `navtwin magmap`.
#[derive(clap::Args)]
struct MagmapArgs {
    /// The survey readings file (CSV; columns in the README).
    survey: PathBuf,
    /// The world: its box bounds the readings, its free cells are the map and
    /// its field is the truth.
    #[arg(long, required_unless_present = "at")]
    world: Option<PathBuf>,
    /// individual, joint, reduced-rank or curl-free (--study: all four unless given).
    #[arg(long, required_unless_present = "study")]
    model: Option<String>,
    /// Basis functions m of the reduced-rank models.
    #[arg(long)]
    basis: Option<usize>,
    /// Write the map (CSV) here; with --study, the folder of the study's outputs.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw data, extrapolated field and predictive std per axis and |B| (PNG).
    #[arg(long)]
    png: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Predict at the points of this CSV (columns x, y) instead of the world's grid.
    #[arg(long)]
    at: Option<PathBuf>,
    /// Seed of the random hold-out (and of the study's subsamples).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The magnetometer's x in base_link, m, for readings without sensor_x/sensor_y
    /// (the Waffle Pi's mag_link is 0.18 m behind base_link).
    #[arg(long, default_value_t = -0.18, allow_hyphen_values = true)]
    mount_x: f64,
    /// The robot URDF whose magnetometer height the true field is taken at.
    #[arg(long, default_value = "robots/turtlebot3_waffle_pi.urdf")]
    robot: PathBuf,
    /// Fit each model on growing subsamples and write study.csv and figures to --out.
    #[arg(long, requires_all = ["out", "world"])]
    study: bool,
    /// Keep one reading per this many metres of sensor path, 0 for all (readings a few
    /// millimetres apart share one pose error; see the README).
    #[arg(long, default_value_t = navtwin::magmap::thin::DEFAULT_SPACING, allow_hyphen_values = true)]
    spacing: f64,
    /// Training sizes of the study, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = navtwin::magmap::study::DEFAULT_SIZES)]
    sizes: Vec<usize>,
}

fn magmap(args: MagmapArgs) -> Result<()> {
    use navtwin::magmap::evaluate::{self, MapRequest, Target};
    use navtwin::magmap::select::ModelKind;
    use navtwin::magmap::{map_file, readings, study};
    let model: Option<ModelKind> = args.model.as_deref().map(str::parse).transpose()?;
    for path in [&args.png, &args.out].into_iter().flatten() {
        if !args.study {
            navtwin::error::check_writable(path)?;
        }
    }
    if !(args.spacing.is_finite() && args.spacing >= 0.0) {
        return Err(Error::Request(format!(
            "--spacing {}: must be a distance of 0 m or more",
            args.spacing
        )));
    }
    let spacing = args.spacing;
    let mount = nalgebra::Vector2::new(args.mount_x, 0.0);
    let survey = readings::read_readings(&args.survey, mount)?;
    let world = args.world.as_deref().map(World::load).transpose()?;
    let height = match &world {
        Some(_) => RobotModel::load(&args.robot)?.mag_mount.z,
        None => 0.0,
    };
    if args.study {
        let (Some(world), Some(out)) = (&world, &args.out) else {
            return Err(Error::Request("--study needs --world and --out".into()));
        };
        let req = study::StudyRequest {
            world,
            sensor_height: height,
            models: model.map_or(ModelKind::ALL.to_vec(), |m| vec![m]),
            sizes: args.sizes.clone(),
            seed: args.seed,
            basis: args.basis,
            spacing,
        };
        let result = study::run(&args.survey, &survey, &req)?;
        study::write(out, &result)?;
        if args.json {
            say(&serde_json::to_string_pretty(&result)
                .map_err(|e| Error::Request(e.to_string()))?);
        } else {
            say(study::table(&result).trim_end());
            say(&format!(
                "{} readings outside the world's box dropped, {} within {spacing} m of path of the last kept one ({} left to draw from); wrote {}/study.csv, mse_x.png, mse_y.png, mse_z.png, memory.png, time.png",
                result.dropped_outside,
                result.thinned_out,
                result.pool,
                out.display()
            ));
        }
        return Ok(());
    }
    let kind = model.ok_or_else(|| Error::Request("--model is required".into()))?;
    let at = args.at.as_deref().map(map_file::read_points).transpose()?;
    let target = match (&at, &world) {
        (Some(points), w) => Target::Points(points, w.as_ref()),
        (None, Some(w)) => Target::Grid(w),
        (None, None) => return Err(Error::Request("give --world or --at".into())),
    };
    let req = MapRequest {
        kind,
        basis: args.basis,
        seed: args.seed,
        sensor_height: height,
        spacing,
        target,
    };
    let (report, map) = evaluate::evaluate(&args.survey, &survey, &req)?;
    if let Some(path) = &args.out {
        map_file::write_map(path, &map.points, &map.prediction)?;
    }
    if let Some(path) = &args.png {
        let shown = match &world {
            Some(w) => evaluate::inside_world(w, &survey).0,
            None => survey,
        };
        navtwin::viz::field_figure::draw(path, kind.name(), &shown, &map)?;
    }
    if args.json {
        say(&serde_json::to_string_pretty(&report).map_err(|e| Error::Request(e.to_string()))?);
    } else {
        say(report.table().trim_end());
    }
    Ok(())
}

/// `navtwin sweep`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
struct SweepArgs {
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
    #[arg(long)]
    resume: bool,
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

/// `navtwin survey`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
struct SurveyArgs {
    #[command(subcommand)]
    calibrate: Option<SurveyCommand>,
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
    /// Save a Rerun recording of the run to this .rrd file.
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Record every topic the twin publishes (and the truth) as a ROS 2 bag (MCAP).
    #[arg(long)]
    mcap: Option<PathBuf>,
}

#[derive(Subcommand)]
enum SurveyCommand {
    /// Run a scenario and fit the magnetometer's offset and gain.
    Calibrate {
        /// The scenario file: a rotation in place (ellipse) or a drive over varied field (reference).
        scenario: PathBuf,
        /// ellipse (bx, by of a rotation) or reference (against the true field, all axes).
        #[arg(long, value_enum, default_value = "ellipse")]
        method: navtwin::survey::run::Method,
        /// The calibration file to write (TOML: offset_ut, gain).
        #[arg(long)]
        out: PathBuf,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
    },
}

fn survey(args: SurveyArgs) -> Result<Outcome> {
    use navtwin::survey::run;
    if let Some(SurveyCommand::Calibrate {
        scenario,
        method,
        out,
        seed,
    }) = args.calibrate
    {
        navtwin::error::check_writable(&out)?;
        let mut s = Scenario::load(&scenario)?;
        if let Some(seed) = seed {
            s.seed = seed;
        }
        let fit = run::calibrate(&s, method)?;
        let comment = format!(
            "Magnetometer calibration: value = raw * gain + offset_ut (µT, sensor frame).\n{:?} fit on {} readings of {} (seed {}).",
            fit.method,
            fit.readings,
            scenario.display(),
            s.seed
        );
        fit.calibration.write(&out, &comment)?;
        say(&fit.summary());
        say(&format!("wrote {}", out.display()));
        return Ok(Outcome::Passed);
    }
    let (Some(path), Some(out)) = (args.scenario, args.out) else {
        return Err(Error::Request(
            "navtwin survey SCENARIO --out FILE.csv (or: navtwin survey calibrate ...)".into(),
        ));
    };
    navtwin::error::check_writable(&out)?;
    if let Some(report) = &args.report {
        navtwin::error::check_writable(report)?;
    }
    check_bag_path(args.mcap.as_deref())?;
    let mut scenario = Scenario::load(&path)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    if let Some(file) = &args.calibration {
        let cal = navtwin::survey::calibration::Calibration::load(file)?;
        let Some(spec) = scenario.survey.as_mut() else {
            return Err(Error::invalid(
                &path,
                "survey",
                "--calibration needs a [survey] section to apply it to",
            ));
        };
        spec.calibration = cal;
    }
    let viewer = Destinations {
        rrd: args.rrd,
        spawn: false,
        connect: None,
    };
    viewer.check()?;
    let done = watched(&scenario, &viewer, args.mcap.as_deref(), |observers| {
        run::survey(&scenario, observers)
    })?;
    navtwin::magmap::readings::write_readings(&out, &done.readings)?;
    if let Some(report) = &args.report {
        done.report.write(report)?;
    }
    say(&done.summary());
    say(&format!("wrote {}", out.display()));
    say(&done.report.verdict_line());
    Ok(if done.report.passed() {
        Outcome::Passed
    } else {
        Outcome::Failed
    })
}

fn sweep(args: SweepArgs) -> Result<Outcome> {
    use navtwin::sweep::{Sweep, run, shard::Shard};
    if let Some(SweepCommand::Merge { dirs, out }) = args.merge {
        let dirs: Vec<&std::path::Path> = dirs.iter().map(|d| d.as_path()).collect();
        let (n, figures) = run::merge(&dirs, &out)?;
        say(&format!(
            "merged {n} runs into {}: runs.csv, summary.csv{}",
            out.display(),
            figure_list(&figures)
        ));
        return Ok(Outcome::Passed);
    }
    let file = args.file.ok_or_else(|| {
        Error::Request("navtwin sweep: give a sweep file, or merge DIR...".into())
    })?;
    let sweep = Sweep::load(&file)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::from_env(|k| std::env::var(k).ok(), args.shards)?.unwrap_or(Shard::ALL),
    };
    let outcome = run::run(&sweep, &args.out, args.jobs, shard, args.resume)?;
    say(&format!(
        "{} runs ({} kept from before), {} failed: {}/runs.csv, summary.csv{}",
        outcome.ran + outcome.skipped,
        outcome.skipped,
        outcome.failed,
        args.out.display(),
        figure_list(&outcome.figures)
    ));
    Ok(Outcome::Passed)
}

/// `, a.png, b.png` for the figures a sweep wrote.
fn figure_list(figures: &[String]) -> String {
    figures.iter().map(|f| format!(", {f}")).collect()
}

/// How a successful command ended.
enum Outcome {
    /// Everything held.
    Passed,
    /// A scenario's expectations failed.
    Failed,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(Outcome::Passed) => ExitCode::SUCCESS,
        Ok(Outcome::Failed) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<Outcome> {
    match cli.command {
        Command::Run {
            scenarios,
            report,
            log,
            seed,
            jobs,
            png,
            rrd,
            spawn,
            connect,
            inputs,
            duration,
            mcap,
        } => {
            let viewer = Destinations {
                rrd,
                spawn,
                connect,
            };
            if scenarios.len() > 1
                && (report.is_some()
                    || log.is_some()
                    || png.is_some()
                    || viewer.any()
                    || inputs.is_some()
                    || mcap.is_some())
            {
                return Err(Error::Request(
                    "--report, --log, --png, --rrd, --spawn, --connect, --inputs and --mcap take one scenario at a time"
                        .into(),
                ));
            }
            viewer.check()?;
            check_bag_path(mcap.as_deref())?;
            for path in [&png, &report].into_iter().flatten() {
                navtwin::error::check_writable(path)?;
            }
            let mut loaded = scenarios
                .iter()
                .map(|p| Scenario::load(p))
                .collect::<Result<Vec<_>>>()?;
            for s in loaded.iter_mut() {
                if let Some(seed) = seed {
                    s.seed = seed;
                }
                if let Some(d) = duration {
                    if !(d.is_finite() && d > 0.0) {
                        return Err(Error::Request(format!(
                            "--duration {d}: simulated seconds, more than 0"
                        )));
                    }
                    s.duration = d;
                }
            }
            let recorded = inputs
                .as_deref()
                .map(navtwin::live::input::read_inputs)
                .transpose()?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(jobs.max(1))
                .build()
                .map_err(|e| Error::Request(format!("--jobs {jobs}: {e}")))?;
            let outcomes: Vec<Result<_>> =
                pool.install(|| {
                    use rayon::prelude::*;
                    loaded
                        .par_iter()
                        .map(|s| {
                            watched(s, &viewer, mcap.as_deref(), |others| {
                                runner::with_track(log.as_deref(), others, |observers| {
                                    match &recorded {
                                        Some(records) => {
                                            navtwin::live::run_with_inputs(s, records, observers)
                                        }
                                        None => runner::run_observed(s, observers),
                                    }
                                })
                            })
                        })
                        .collect()
                });
            let mut all_passed = true;
            for (outcome, scenario) in outcomes.into_iter().zip(&loaded) {
                let (outcome, recording) = outcome?;
                if loaded.len() == 1 {
                    all_passed &= present(
                        scenario,
                        &outcome,
                        &recording,
                        png.as_deref(),
                        viewer.rrd.as_deref(),
                        report.as_deref(),
                    )?;
                } else {
                    say(&outcome.verdict_line());
                    all_passed &= outcome.passed();
                }
            }
            Ok(if all_passed {
                Outcome::Passed
            } else {
                Outcome::Failed
            })
        }
        Command::Serve(args) => serve(args),
        Command::Plan(args) => plan(args).map(|()| Outcome::Passed),
        Command::Sweep(args) => sweep(args),
        Command::Survey(args) => survey(args),
        Command::Magmap(args) => magmap(args).map(|()| Outcome::Passed),
        Command::Map { world, out, grid } => {
            let (world, _, cells) =
                request::load_grid(&world, &grid.robot, grid.resolution, grid.inflation()?)?;
            std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
            let yaml = out.join(format!("{}.yaml", world.name));
            world_grid::export(&cells, &yaml)?;
            say(&format!(
                "wrote {} ({} × {} cells at {} m)",
                yaml.display(),
                cells.width(),
                cells.height(),
                cells.resolution()
            ));
            Ok(Outcome::Passed)
        }
        Command::Robot { urdf } => {
            let m = RobotModel::load(&urdf)?;
            say(&m.describe());
            Ok(Outcome::Passed)
        }
    }
}

fn plan(args: PlanArgs) -> Result<()> {
    let connectivity: Connectivity = args.connectivity.parse()?;
    let algorithms = request::algorithms(&args.algo, connectivity)?;
    if let (true, Some(out)) = (args.study, &args.out) {
        let g = &args.grid;
        let (_, _, grid) = request::load_grid(&args.world, &g.robot, g.resolution, g.inflation()?)?;
        let rows = study::run(
            &grid,
            connectivity,
            &algorithms,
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
        return Ok(());
    }
    let goal = |g: &Option<String>, flag: &str| -> Result<navtwin::plan::goal::Goal> {
        g.as_deref()
            .ok_or_else(|| Error::Request(format!("{flag} is required")))?
            .parse()
    };
    if let Some(path) = &args.png {
        navtwin::error::check_writable(path)?;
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
        navtwin::viz::plan_figure::draw(&path, &planned.grid, &planned.plans)?;
    }
    Ok(())
}

/// Prints a line to stdout; a closed pipe (`| head`) is not an error.
fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{text}");
}
