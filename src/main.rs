//! The `navtwin` command line: parse, call the library, print.

mod cli;

use clap::{Parser, Subcommand};
use cli::bag::BagArgs;
use cli::viewer::ViewerArgs;
use std::path::PathBuf;
use std::process::ExitCode;

use navtwin::base::error::{Error, Result};
use navtwin::robot::RobotModel;
use navtwin::run::plan::compare::{self, PlanSummary};
use navtwin::run::plan::request::{self, PlanRequest};
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;
use navtwin::run::study::planners as study;
use navtwin::services::plan::Connectivity;
use navtwin::world::World;
use navtwin::world::planning_grid::{self as world_grid, Inflation};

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
        #[command(flatten)]
        outputs: cli::outputs::RunOutputs,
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
    },
    /// Run a scenario live, paced to the wall clock, as a TurtleBot3 on a
    /// rosbridge v2 server (roslibpy, roslibjs, ROS#, Foxglove connect to it).
    /// Its report, logs and figure are of the run since its last reset.
    Serve(ServeArgs),
    /// Run a scenario's services (navigator, localizer, survey, online map)
    /// against a robot over a rosbridge link: a real TurtleBot3 or a served twin.
    Drive(DriveArgs),
    /// Feed a recorded ROS 2 bag (MCAP or SQLite, a file or a rosbag2 folder)
    /// through a scenario's services, as fast as the machine goes.
    Replay(cli::replay::ReplayArgs),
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
    /// Localize a recorded readings file by the magnetic field, scored against its truth.
    Localize(LocalizeArgs),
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
    #[arg(long, default_value_t = navtwin::edges::bridge::queue::DEFAULT_CAPACITY)]
    queue: usize,
    /// Record what clients do (JSON lines) for `navtwin run --inputs`.
    #[arg(long)]
    record_inputs: Option<PathBuf>,
    /// What stamps count from: sim (simulated time, with /clock) or wall
    /// (the wall clock, as a real robot's system time).
    #[arg(long, default_value = "sim")]
    clock: String,
    /// Seconds added to every stamp: a robot whose clock is off by this much.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    clock_offset: f64,
    /// Serve the control panel on this HTTP port (8080 when none is given; 0: any free port), on --bind.
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "8080")]
    http: Option<u16>,
    #[command(flatten)]
    outputs: cli::outputs::RunOutputs,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    bag: BagArgs,
}

impl ServeArgs {
    fn options(&self) -> Result<navtwin::edges::serve::ServeOptions> {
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
        let stamps = match self.clock.as_str() {
            "sim" => navtwin::edges::serve::Stamps::Sim,
            "wall" => navtwin::edges::serve::Stamps::Wall,
            other => {
                return Err(Error::Request(format!("--clock {other}: sim or wall")));
            }
        };
        if !(self.clock_offset.is_finite() && self.clock_offset.abs() <= 86_400.0) {
            return Err(Error::Request(format!(
                "--clock-offset {}: seconds, within a day",
                self.clock_offset
            )));
        }
        Ok(navtwin::edges::serve::ServeOptions {
            bind: std::net::SocketAddr::new(self.bind, self.port),
            speed,
            duration: self.duration,
            flavor,
            namespace: self.namespace.clone(),
            stamped_cmd_vel: self.stamped_cmd_vel,
            record_inputs: self.record_inputs.clone(),
            queue_capacity: self.queue,
            stamps,
            clock_offset: self.clock_offset,
            mcap: self.bag.mcap.clone(),
            panel: self
                .http
                .map(|port| std::net::SocketAddr::new(self.bind, port)),
        })
    }
}

fn serve(args: ServeArgs) -> Result<Outcome> {
    let options = args.options()?;
    args.viewer.check()?;
    for path in [&args.outputs.png, &args.outputs.report, &args.record_inputs]
        .into_iter()
        .flatten()
    {
        navtwin::base::error::check_writable(path)?;
    }
    args.bag.check(&[args.scenario.as_path()])?;
    let mut scenario = Scenario::load(&args.scenario)?;
    args.outputs.seed_into(&mut scenario);
    let ready = |r: &navtwin::edges::serve::Ready| {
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
        if let Some(panel) = &r.panel {
            say(&format!("  control panel {panel}"));
        }
        say(&format!("  publishes  {}", list(&r.published)));
        say(&format!("  subscribes {}", list(&r.subscribed)));
        say(&format!("  services   {}", list(&r.services)));
        say("  Ctrl-C to stop");
    };
    let body = |others: &mut [&mut dyn navtwin::run::observe::RunObserver]| {
        runner::with_track(args.outputs.log.as_deref(), others, |observers| {
            navtwin::edges::serve::serve(&scenario, &options, observers, ready)
        })
    };
    let (served, recording) = args.viewer.watch(&scenario.name, body)?;
    let passed = present(
        &scenario,
        &served.report,
        &recording,
        args.outputs.png.as_deref(),
        &args.viewer,
        args.outputs.report.as_deref(),
    )?;
    Ok(if served.signal.is_some() || passed {
        Outcome::Passed
    } else {
        Outcome::Failed
    })
}

/// Prints a run's summary and verdict and writes its figure, recording
/// summary and report; returns whether its expectations held.
fn present(
    scenario: &Scenario,
    outcome: &navtwin::run::report::Report,
    recording: &navtwin::run::track::Recording,
    png: Option<&std::path::Path>,
    viewer: &ViewerArgs,
    report: Option<&std::path::Path>,
) -> Result<bool> {
    if let Some(path) = png {
        let world = World::load(&scenario.world)?;
        let grid = navtwin::world::raster::rasterize(
            &world.bounds,
            &world.shapes,
            navtwin::world::raster::DEFAULT_RESOLUTION,
        )?;
        navtwin::run::figures::run_figure::draw(path, &grid, outcome, recording)?;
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

/// `navtwin drive`.
#[derive(clap::Args)]
struct DriveArgs {
    /// The scenario file (TOML): its world's map, the robot, the goals.
    scenario: PathBuf,
    /// The robot's rosbridge server, ws://HOST:PORT/.
    #[arg(long)]
    robot: String,
    /// ros2 (sec/nanosec, pkg/msg/Type) or ros1 (secs/nsecs, seq, pkg/Type).
    #[arg(long, default_value = "ros2")]
    ros_flavor: String,
    /// The robot's namespace (e.g. tb3_0).
    #[arg(long)]
    namespace: Option<String>,
    /// /cmd_vel is geometry_msgs/TwistStamped (as on Jazzy and later).
    #[arg(long)]
    stamped_cmd_vel: bool,
    /// Hold the robot when odometry is older than this, s.
    #[arg(long, default_value_t = 0.5)]
    odom_stale: f64,
    /// Hold the robot when scans are older than this, s.
    #[arg(long, default_value_t = 0.6)]
    scan_stale: f64,
    /// Give up after odometry or scans are missing this long, s.
    #[arg(long, default_value_t = 10.0)]
    give_up: f64,
    /// A topic of true poses (nav_msgs/Odometry in map) to evaluate by:
    /// /navtwin/truth of a served twin.
    #[arg(long)]
    truth: Option<String>,
    /// Drive this many seconds (default: the scenario's duration).
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    #[command(flatten)]
    outputs: cli::outputs::RunOutputs,
    /// Write every magnetometer reading (the survey readings CSV) here.
    #[arg(long)]
    readings: Option<PathBuf>,
    /// Serve the control panel on this HTTP port of 127.0.0.1 (8080 when none
    /// is given; 0: any free port): the robot and the services in a browser.
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "8080")]
    http: Option<u16>,
    /// Be a rosbridge v2 server on this port of 127.0.0.1 too (the panel's;
    /// any free port when --http is given without it): the robot's messages
    /// and the services' outputs, goals, modes and teleop for any client.
    #[arg(long)]
    port: Option<u16>,
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    bag: BagArgs,
}

impl DriveArgs {
    /// The drive's own rosbridge server and panel, when asked for.
    fn served(&self) -> Option<navtwin::edges::serve::ServeOptions> {
        let loopback = std::net::IpAddr::from([127, 0, 0, 1]);
        if self.http.is_none() && self.port.is_none() {
            return None;
        }
        Some(navtwin::edges::serve::ServeOptions {
            bind: std::net::SocketAddr::new(loopback, self.port.unwrap_or(0)),
            speed: None,
            duration: None,
            flavor: navtwin::rosmsg::Flavor::Ros2,
            namespace: None,
            stamped_cmd_vel: false,
            record_inputs: None,
            queue_capacity: navtwin::edges::bridge::queue::DEFAULT_CAPACITY,
            mcap: None,
            stamps: navtwin::edges::serve::Stamps::Sim,
            clock_offset: 0.0,
            panel: self
                .http
                .map(|port| std::net::SocketAddr::new(loopback, port)),
        })
    }
}

fn drive(args: DriveArgs) -> Result<Outcome> {
    use navtwin::edges::drive::robot::LinkOptions;
    let flavor = navtwin::rosmsg::Flavor::parse(&args.ros_flavor)
        .ok_or_else(|| Error::Request(format!("--ros-flavor {}: ros1 or ros2", args.ros_flavor)))?;
    for (flag, v) in [
        ("--odom-stale", args.odom_stale),
        ("--scan-stale", args.scan_stale),
        ("--give-up", args.give_up),
        ("--duration", args.duration.unwrap_or(1.0)),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::Request(format!("{flag} {v}: seconds, more than 0")));
        }
    }
    if !(args.robot.starts_with("ws://") || args.robot.starts_with("wss://")) {
        return Err(Error::Request(format!(
            "--robot {}: a rosbridge URL, ws://HOST:PORT/",
            args.robot
        )));
    }
    let names = navtwin::edges::ros::names::Names::new(args.namespace.as_deref())
        .map_err(Error::Request)?;
    args.viewer.check()?;
    for path in [&args.outputs.png, &args.outputs.report, &args.readings]
        .into_iter()
        .flatten()
    {
        navtwin::base::error::check_writable(path)?;
        navtwin::base::error::check_not_input(path, &[args.scenario.as_path()])?;
    }
    args.bag.check(&[args.scenario.as_path()])?;
    let mut scenario = Scenario::load(&args.scenario)?;
    args.outputs.seed_into(&mut scenario);
    let link = LinkOptions {
        url: args.robot.clone(),
        flavor,
        names,
        stamped_cmd_vel: args.stamped_cmd_vel,
        odom_stale: args.odom_stale,
        scan_stale: args.scan_stale,
        give_up: args.give_up,
        truth_topic: args.truth.clone(),
    };
    let served = args.served();
    let outputs = cli::bag::Outputs {
        log: args.outputs.log.as_deref(),
        readings: args.readings.as_deref(),
        bag: &args.bag,
        viewer: &args.viewer,
    };
    let (driven, recording) = cli::bag::with_outputs(&scenario, &outputs, |observers| {
        navtwin::edges::drive::drive(
            &scenario,
            link.clone(),
            args.duration,
            served.as_ref(),
            observers,
            |r| {
                say(&format!("navtwin drive: the services on {} too", r.url));
                if let Some(panel) = &r.panel {
                    say(&format!("  control panel {panel}"));
                }
            },
        )
    })?;
    let passed = present(
        &scenario,
        &driven.report,
        &recording,
        args.outputs.png.as_deref(),
        &args.viewer,
        args.outputs.report.as_deref(),
    )?;
    if let Some(l) = &driven.report.link {
        say(&format!(
            "  link {}: {} commands sent, {} messages late, {} missing, {} outages, {} reconnects, robot clock {}",
            l.url,
            l.commands,
            l.dropped_late.values().sum::<u64>(),
            l.missing.values().sum::<u64>(),
            l.outages.len(),
            l.reconnects,
            l.clock_summary()
        ));
    }
    if let Some(signal) = driven.signal {
        return Err(Error::Interrupted(signal));
    }
    Ok(if passed {
        Outcome::Passed
    } else {
        Outcome::Failed
    })
}

/// How the planning grid is made.
#[derive(clap::Args)]
struct GridArgs {
    /// Cell size, m (the thesis used 0.05).
    #[arg(long, default_value_t = navtwin::world::raster::DEFAULT_RESOLUTION)]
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
    #[arg(long, default_value_t = navtwin::services::magmap::thin::DEFAULT_SPACING, allow_hyphen_values = true)]
    spacing: f64,
    /// σ of the readings' positions, m (the localizer's error): the noise σ is kept at or
    /// above what it makes of the data's gradient (0: no floor; see the README).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pose_sigma: f64,
    /// Also score the map on held-out readings: a random 20 % and unseen path segments
    /// (two more fits).
    #[arg(long)]
    score: bool,
    /// Training sizes of the study, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = navtwin::run::study::magmap::DEFAULT_SIZES)]
    sizes: Vec<usize>,
}

/// The `magmap` flags against the bounds registry, and its outputs apart from its inputs.
fn check_magmap_flags(args: &MagmapArgs) -> Result<()> {
    use navtwin::base::bounds::{check_flag, memory_context};
    check_flag("--spacing", args.spacing, &[])?;
    check_flag("--mount-x", args.mount_x, &[])?;
    check_flag("--pose-sigma", args.pose_sigma, &[])?;
    if let Some(basis) = args.basis {
        check_flag("--basis", basis as f64, &memory_context())?;
    }
    for size in &args.sizes {
        check_flag("--sizes", *size as f64, &[])?;
    }
    let inputs: Vec<&std::path::Path> = [Some(&args.survey), args.world.as_ref(), args.at.as_ref()]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect();
    for out in [&args.png, &args.out].into_iter().flatten() {
        navtwin::base::error::check_not_input(out, &inputs)?;
    }
    Ok(())
}

fn magmap(args: MagmapArgs) -> Result<()> {
    use navtwin::run::magmap::{self as evaluate, MapRequest, Target};
    use navtwin::run::study::magmap as study;
    use navtwin::services::magmap::select::ModelKind;
    use navtwin::services::magmap::{map_file, readings};
    let model: Option<ModelKind> = args.model.as_deref().map(str::parse).transpose()?;
    for path in [&args.png, &args.out].into_iter().flatten() {
        if !args.study {
            navtwin::base::error::check_writable(path)?;
        }
    }
    check_magmap_flags(&args)?;
    let spacing = args.spacing;
    let mount = nalgebra::Vector2::new(args.mount_x, 0.0);
    let survey = readings::read_readings(&args.survey, mount)?;
    let world = args
        .world
        .as_deref()
        .map(navtwin::sim::true_world::TrueWorld::load)
        .transpose()?;
    if let Some(w) = &world {
        readings::check_inside(&args.survey, &survey, &w.bounds)?;
    }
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
        navtwin::base::interrupt::install()?;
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
        score: args.score,
        pose_sigma: args.pose_sigma,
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
        navtwin::run::figures::field_figure::draw(path, kind.name(), &shown, &map)?;
    }
    if args.json {
        say(&serde_json::to_string_pretty(&report).map_err(|e| Error::Request(e.to_string()))?);
    } else {
        say(report.table().trim_end());
    }
    Ok(())
}

/// `navtwin localize`.
#[derive(clap::Args)]
struct LocalizeArgs {
    /// The readings file (CSV, the survey format; odom_x, odom_y, odom_heading for the
    /// dead reckoning).
    #[arg(required_unless_present = "study")]
    readings: Option<PathBuf>,
    /// Run the magnetic-localization studies instead (tracking, kidnapped, fusion, SLAM on
    /// three fields; run from the repository) and write CSV and figures to --out.
    #[arg(long, requires = "out")]
    study: bool,
    /// The study's seeds: tracking, kidnapped, fusion, SLAM (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [10, 50, 8, 20])]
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
    pose: navtwin::run::localize::PoseSource,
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

/// The `localize` flags against the bounds registry, and its outputs apart from its inputs.
fn check_localize_flags(args: &LocalizeArgs) -> Result<()> {
    use navtwin::base::bounds::{check_flag, memory_context};
    check_flag("--mount-x", args.mount_x, &[])?;
    check_flag("--particles", args.particles as f64, &[])?;
    check_flag("--min-particles", args.min_particles as f64, &[])?;
    if args.study {
        check_flag("--jobs", args.jobs as f64, &[("runs", f64::INFINITY)])?;
    }
    if let Some(basis) = args.basis {
        check_flag("--basis", basis as f64, &memory_context())?;
    }
    for (flag, value) in [
        ("--length", args.length),
        ("--sigma-f", args.sigma_f),
        ("--sigma", args.sigma),
    ] {
        if let Some(v) = value {
            check_flag(flag, v, &[])?;
        }
    }
    let inputs: Vec<&std::path::Path> = [args.readings.as_ref(), args.map.as_ref()]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect();
    for out in [&args.out, &args.png, &args.map_out].into_iter().flatten() {
        navtwin::base::error::check_not_input(out, &inputs)?;
    }
    Ok(())
}

fn localize(args: LocalizeArgs) -> Result<()> {
    use navtwin::run::localize::{self as replay, ReplayRequest};
    use navtwin::services::localize::config::LocalizationConfig;
    use navtwin::services::localize::kind::LocalizerKind;
    use navtwin::services::localize::magnetic::MagneticParams;
    check_localize_flags(&args)?;
    if args.study {
        let (Some(out), [tracking, kidnapped, fusion, slam]) = (&args.out, &args.study_seeds[..])
        else {
            return Err(Error::Request(
                "--study needs --out and --study-seeds TRACKING,KIDNAPPED,FUSION,SLAM".into(),
            ));
        };
        let seeds = navtwin::run::study::magnetic::Seeds {
            tracking: *tracking,
            kidnapped: *kidnapped,
            fusion: *fusion,
            slam: *slam,
        };
        // Each run stops at SIGINT/SIGTERM (Error::Interrupted): exit 130/143.
        navtwin::base::interrupt::install()?;
        let rows =
            navtwin::run::study::magnetic::run(std::path::Path::new("."), out, seeds, args.jobs)?;
        say(navtwin::run::study::magnetic::table(&rows).trim_end());
        say(&format!(
            "wrote {}/runs.csv, tracking.png, kidnapped.png, fusion.png, slam.png, maps/",
            out.display()
        ));
        return Ok(());
    }
    let Some(readings_path) = args.readings.clone() else {
        return Err(Error::Request("give a readings file (or --study)".into()));
    };
    for path in [&args.out, &args.png, &args.map_out].into_iter().flatten() {
        navtwin::base::error::check_writable(path)?;
    }
    let method = LocalizerKind::from_name(&args.method)?;
    let slam = match method {
        LocalizerKind::Magnetic if args.map.is_none() => {
            return Err(Error::Request(
                "--method magnetic localizes on a map: give --map MAP.csv".into(),
            ));
        }
        LocalizerKind::Magnetic => false,
        LocalizerKind::MagneticSlam => true,
        _ => {
            return Err(Error::Request(format!(
                "--method {}: navtwin localize replays magnetic or magnetic-slam",
                args.method
            )));
        }
    };
    let initial = args
        .initial
        .as_deref()
        .map(|s| {
            let v: Vec<f64> = s
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| Error::Request(format!("--initial {s}: expected x,y,yaw")))?;
            match v[..] {
                [x, y, yaw] if v.iter().all(|c| c.is_finite()) => {
                    Ok(navtwin::base::pose::Pose2::new(x, y, yaw))
                }
                _ => Err(Error::Request(format!("--initial {s}: expected x,y,yaw"))),
            }
        })
        .transpose()?;
    let mut config = LocalizationConfig {
        method,
        ..LocalizationConfig::default()
    };
    config.amcl.max_particles = args.particles;
    config.amcl.min_particles = args.min_particles.min(args.particles);
    config.amcl.global_localization = args.global;
    let map = args
        .map
        .as_deref()
        .map(navtwin::services::localize::magnetic::field_grid::FieldGrid::load)
        .transpose()?;
    if slam {
        let mut s = navtwin::services::localize::slam::SlamParams::default();
        if let Some(m) = args.basis {
            s.basis = m;
        }
        if let Some(l) = args.length {
            s.length = l;
        }
        if let Some(f) = args.sigma_f {
            s.sigma_f = f;
        }
        if let Some(n) = args.sigma {
            s.sigma_noise = n;
        }
        config.slam = Some(s);
    } else {
        let mut magnetic = MagneticParams {
            map: args
                .map
                .as_deref()
                .unwrap_or(std::path::Path::new(""))
                .to_string_lossy()
                .into_owned(),
            magnitude_only: args.magnitude_only,
            ..MagneticParams::default()
        };
        if let Some(s) = args.sigma {
            magnetic.sigma_ut = s;
        }
        config.magnetic = Some(magnetic);
    }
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
    let floor_plan = match &args.world {
        Some(path) => {
            let world = navtwin::world::World::load(path)?;
            Some(navtwin::world::planning_grid::world_grid(
                &world,
                navtwin::world::raster::DEFAULT_RESOLUTION,
                0.0,
            )?)
        }
        None => None,
    };
    let req = ReplayRequest {
        config,
        floor_plan: floor_plan.as_ref(),
        base: std::path::Path::new("."),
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
            None => replay::grid_points(&report.domain, navtwin::world::raster::DEFAULT_RESOLUTION),
        };
        if let Some(pred) = localizer.learned_map(&points) {
            navtwin::services::magmap::map_file::write_map(path, &points, &pred)?;
        }
    }
    if let Some(path) = &args.png {
        let (cells, step) = match (&args.map, &map) {
            (Some(p), Some(m)) => (
                navtwin::services::magmap::map_file::read_norms(p)?,
                m.step(),
            ),
            _ => (Vec::new(), navtwin::world::raster::DEFAULT_RESOLUTION),
        };
        let title = readings_path
            .file_stem()
            .map_or("track".into(), |s| s.to_string_lossy().into_owned());
        navtwin::run::figures::track_figure::draw(path, &title, &cells, step, &rows)?;
    }
    if args.json {
        say(&serde_json::to_string_pretty(&report).map_err(|e| Error::Request(e.to_string()))?);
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
    #[command(flatten)]
    viewer: ViewerArgs,
    #[command(flatten)]
    bag: BagArgs,
}

#[derive(Subcommand)]
enum SurveyCommand {
    /// Run a scenario and fit the magnetometer's offset and gain.
    Calibrate {
        /// The scenario file: a rotation in place (ellipse) or a drive over varied field (reference).
        scenario: PathBuf,
        /// ellipse (bx, by of a rotation) or reference (against the true field, all axes).
        #[arg(long, value_enum, default_value = "ellipse")]
        method: navtwin::run::survey::Method,
        /// The calibration file to write (TOML: offset_ut, gain).
        #[arg(long)]
        out: PathBuf,
        /// Override the scenario's seed.
        #[arg(long)]
        seed: Option<u64>,
    },
}

fn survey(args: SurveyArgs) -> Result<Outcome> {
    use navtwin::run::survey as run;
    if let Some(SurveyCommand::Calibrate {
        scenario,
        method,
        out,
        seed,
    }) = args.calibrate
    {
        navtwin::base::error::check_writable(&out)?;
        navtwin::base::error::check_not_input(&out, &[&scenario])?;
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
    for output in [
        Some(&out),
        args.report.as_ref(),
        args.viewer.rrd().map(|p| p.to_path_buf()).as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        navtwin::base::error::check_writable(output)?;
        navtwin::base::error::check_not_input(output, &[&path])?;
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
    let done = cli::bag::watch(&scenario, &args.bag, &args.viewer, |others| {
        run::survey(&scenario, others)
    })?;
    navtwin::services::magmap::readings::write_readings(&out, &done.readings)?;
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
    use navtwin::run::sweep::{Sweep, run, shard::Shard};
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
    let existing = match (args.resume, args.force) {
        (true, _) => run::Existing::Resume,
        (_, true) => run::Existing::Replace,
        _ => run::Existing::Refuse,
    };
    navtwin::base::interrupt::install()?;
    let outcome = run::run(&sweep, &args.out, args.jobs, shard, existing)?;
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
            match e {
                Error::Interrupted(signal) => ExitCode::from(signal.exit_code()),
                _ => ExitCode::from(2),
            }
        }
    }
}

fn run(cli: Cli) -> Result<Outcome> {
    match cli.command {
        Command::Run {
            scenarios,
            outputs,
            jobs,
            viewer,
            bag,
            inputs,
            duration,
        } => {
            let cli::outputs::RunOutputs {
                seed,
                report,
                log,
                png,
            } = outputs;
            if scenarios.len() > 1
                && (report.is_some()
                    || log.is_some()
                    || png.is_some()
                    || viewer.any()
                    || inputs.is_some()
                    || bag.mcap.is_some())
            {
                return Err(Error::Request(
                    "--report, --log, --png, --rrd, --spawn, --connect, --inputs and --mcap take one scenario at a time"
                        .into(),
                ));
            }
            viewer.check()?;
            navtwin::base::bounds::check_flag(
                "--jobs",
                jobs as f64,
                &[("runs", scenarios.len() as f64)],
            )?;
            let sources: Vec<&std::path::Path> = scenarios
                .iter()
                .map(|p| p.as_path())
                .chain(inputs.as_deref())
                .collect();
            let rrd = viewer.rrd().map(std::path::Path::to_path_buf);
            for out in [&png, &report, &rrd].into_iter().flatten() {
                navtwin::base::error::check_not_input(out, &sources)?;
            }
            for path in [&png, &report].into_iter().flatten() {
                navtwin::base::error::check_writable(path)?;
            }
            bag.check(&sources)?;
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
                .map(navtwin::edges::serve::input::read_inputs)
                .transpose()?;
            navtwin::base::interrupt::install()?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(jobs)
                .build()
                .map_err(|e| Error::Request(format!("--jobs {jobs}: {e}")))?;
            let outcomes: Vec<Result<_>> = pool.install(|| {
                use rayon::prelude::*;
                loaded
                    .par_iter()
                    .map(|s| {
                        let body =
                            |others: &mut [&mut dyn navtwin::run::observe::RunObserver]| {
                                runner::with_track(log.as_deref(), others, |observers| {
                                    match &recorded {
                                        Some(records) => navtwin::edges::serve::run_with_inputs(
                                            s, records, observers,
                                        ),
                                        None => runner::run_observed(s, observers),
                                    }
                                })
                            };
                        cli::bag::watch(s, &bag, &viewer, body)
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
                        &viewer,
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
        Command::Drive(args) => drive(args),
        Command::Replay(args) => cli::replay::replay(args),
        Command::Plan(args) => plan(args).map(|()| Outcome::Passed),
        Command::Sweep(args) => sweep(args),
        Command::Survey(args) => survey(args),
        Command::Localize(args) => localize(args).map(|()| Outcome::Passed),
        Command::Magmap(args) => magmap(args).map(|()| Outcome::Passed),
        Command::Map { world, out, grid } => {
            let input = world;
            let (world, _, cells) =
                request::load_grid(&input, &grid.robot, grid.resolution, grid.inflation()?)?;
            std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
            let yaml = out.join(format!("{}.yaml", world.name));
            for written in [&yaml, &yaml.with_extension("pgm")] {
                navtwin::base::error::check_not_input(written, &[&input, &grid.robot])?;
            }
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
    navtwin::base::bounds::check_flag("--pairs", args.pairs as f64, &[])?;
    navtwin::base::bounds::check_flag("--repeats", args.repeats as f64, &[])?;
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
    let goal = |g: &Option<String>, flag: &str| -> Result<navtwin::services::plan::goal::Goal> {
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

/// Prints a line to stdout; a closed pipe (`| head`) is not an error.
fn say(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{text}");
}
