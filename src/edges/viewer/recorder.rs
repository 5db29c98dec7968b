//! The run observer that logs to Rerun, on the `sim_time` timeline: poses and
//! at 10 Hz and their trails at 2 Hz, each scan as it comes (5 Hz), the
//! magnetometer readings,
//! plans when they change, particles at filter updates, events as they
//! happen.

use rerun::RecordingStream;

use crate::base::error::Result;
use crate::base::pose::Pose2;
use crate::edges::viewer::entities as path;
use crate::edges::viewer::geometry::{
    colour_scale, covariance_ellipse, footprint_outline, heading_tip, scan_points,
};
use crate::edges::viewer::layers::{log_static, log_world, outline};
use crate::msg::{LaserScan, Message, Twist};
use crate::robot::{Footprint, Mount};
use crate::run::observe::{RunObserver, RunView};
use crate::run::report::Report;
use crate::run::scenario::{Action, Scenario};
use crate::world::World;
use crate::world::planning_grid::world_grid;

/// How often poses, errors and the target are logged, s.
const POSE_PERIOD: f64 = 0.1;
/// Trails and readings are redrawn every this many pose ticks (2 Hz).
const REDRAW_EVERY: u64 = 5;
/// At most this many particles are drawn.
const MAX_PARTICLES: usize = 500;
/// The |B| range the readings are coloured over, µT (indoor fields; see
/// `worlds/apartment.toml`).
const READING_SCALE: (f64, f64) = (30.0, 70.0);
/// The GP map images are logged at most this often, s of simulated time
/// (a prediction on every free cell costs O(cells · m²)).
const GP_IMAGE_PERIOD: f64 = 30.0;
/// The GP standard deviation range the std image is coloured over, µT.
const GP_STD_SCALE: (f64, f64) = (0.0, 5.0);
/// The names of each time series' lines.
const SERIES_NAMES: [(&str, &[&str]); 4] = [
    (path::SERIES_WHEELS, &["left (rad/s)", "right (rad/s)"]),
    (path::SERIES_COMMAND, &["linear (m/s)", "angular (rad/s)"]),
    (path::SERIES_ERROR, &["position (m)", "heading (rad)"]),
    (path::SERIES_FIELD, &["bx", "by", "bz"]),
];
/// Pose colours: truth, odometry, estimate.
const COLOURS: [[u8; 3]; 3] = [[40, 160, 60], [230, 130, 20], [40, 90, 220]];

/// A history drawn as it grows (a trail, the readings), cut into pieces of
/// `PIECE` seconds, each its own entity `<root>/<n>`, so a long run never
/// re-logs its whole history.
struct Pieces {
    root: String,
    points: Vec<[f32; 2]>,
    colours: Vec<[u8; 3]>,
    index: usize,
}

/// The length of one piece of history, s.
const PIECE: f64 = 10.0;

impl Pieces {
    fn new(root: String) -> Pieces {
        Pieces {
            root,
            points: Vec::new(),
            colours: Vec::new(),
            index: 0,
        }
    }

    /// Adds a point at `time`; a new piece of a `continuous` history starts
    /// where the last one ended, so a trail is unbroken.
    fn push(&mut self, time: f64, point: [f32; 2], colour: [u8; 3], continuous: bool) {
        let index = (time / PIECE).floor() as usize;
        if index != self.index {
            let keep = if continuous {
                self.points.len().saturating_sub(1)
            } else {
                self.points.len()
            };
            self.points.drain(..keep);
            self.colours.drain(..keep);
            self.index = index;
        }
        self.points.push(point);
        self.colours.push(colour);
    }

    fn entity(&self) -> String {
        format!("{}/{:04}", self.root, self.index)
    }

    fn log_line(&self, stream: &RecordingStream, colour: [u8; 3]) -> Result<()> {
        log(
            stream,
            &self.entity(),
            &rerun::LineStrips2D::new([self.points.clone()])
                .with_colors([colour])
                .with_radii([0.004])
                .with_draw_order(25.0),
        )
    }

    fn log_points(&self, stream: &RecordingStream) -> Result<()> {
        log(
            stream,
            &self.entity(),
            &rerun::Points2D::new(self.points.clone())
                .with_colors(self.colours.clone())
                .with_radii([0.02])
                .with_draw_order(15.0),
        )
    }
}

/// One of the three poses drawn, with its trail.
struct Track {
    entity: String,
    colour: [u8; 3],
    trail: Pieces,
}

impl Track {
    fn new(entity: String, colour: [u8; 3]) -> Track {
        Track {
            trail: Pieces::new(format!("{entity}/trail")),
            entity,
            colour,
        }
    }

    /// Logs the footprint at `pose` and adds it to the trail, logging the
    /// trail when `redraw`.
    fn log(
        &mut self,
        stream: &RecordingStream,
        footprint: &Footprint,
        pose: &Pose2,
        time: f64,
        redraw: bool,
    ) -> Result<()> {
        let body = footprint_outline(footprint, pose);
        let nose = [[pose.x as f32, pose.y as f32], heading_tip(pose, 0.15)];
        log(
            stream,
            &self.entity,
            &rerun::LineStrips2D::new([body, nose.to_vec()])
                .with_colors([self.colour])
                .with_radii([0.008])
                .with_draw_order(30.0),
        )?;
        self.trail
            .push(time, [pose.x as f32, pose.y as f32], self.colour, true);
        if redraw {
            self.trail.log_line(stream, self.colour)?;
        }
        Ok(())
    }
}

/// Logs a run to a recording stream.
pub struct RerunRecorder {
    stream: RecordingStream,
    footprint: Footprint,
    scan_mount: Pose2,
    mag_mount: Pose2,
    tracks: [Track; 3],
    next_pose: f64,
    plan_signature: Option<(usize, usize, f64)>,
    filter_updates: Option<u64>,
    events_seen: usize,
    readings: Pieces,
    ticks: u64,
    next_wheels: f64,
    last_command: Option<(f64, [f64; 2])>,
    obstacles: std::collections::BTreeMap<String, crate::base::shapes::Shape>,
    survey_events_seen: usize,
    gp: GpImages,
    /// A fleet's robot's name: its entities are under it.
    name: Option<String>,
    /// Whether it draws the world (walls, obstacles, the field, the run's
    /// description and verdict): a lone robot's or a fleet's first robot's.
    world: bool,
    /// The recorders of a fleet's other robots, into the same stream.
    members: Vec<RerunRecorder>,
}

/// The online map's images: the grid they sit on, the map version last
/// shown and when.
#[derive(Default)]
struct GpImages {
    grid: Option<crate::world::grid::OccupancyGrid>,
    version: u64,
    next: f64,
}

impl GpImages {
    /// Logs mean |B| and the standard deviation of the mission's map on the
    /// grid's free cells when there is a new version and the period is up
    /// (or, with `last`, whenever there is a new version).
    fn log(&mut self, stream: &RecordingStream, run: &RunView, last: bool) -> Result<()> {
        let (Some(grid), Some((model, version))) =
            (self.grid.as_ref(), run.mission.and_then(|m| m.field_map()))
        else {
            return Ok(());
        };
        let time = run.seconds();
        if version == self.version || (!last && time + 1e-9 < self.next) {
            return Ok(());
        }
        if self.version == 0 {
            let (ox, oy) = grid.origin();
            let res = grid.resolution() as f32;
            let place = rerun::Transform3D::from_translation_scale(
                [ox as f32, oy as f32, 0.0],
                [res, res, 1.0],
            );
            for entity in [path::FIELD_GP_MEAN, path::FIELD_GP_STD] {
                crate::edges::viewer::layers::log_static(stream, entity, &place)?;
            }
        }
        self.version = version;
        self.next = time + GP_IMAGE_PERIOD;
        let cells: Vec<usize> = (0..grid.len())
            .filter(|&i| grid.cell_at(i).is_some_and(|c| grid.is_traversable(c)))
            .collect();
        let points: Vec<nalgebra::Vector2<f64>> = cells
            .iter()
            .filter_map(|&i| grid.cell_at(i))
            .map(|c| {
                let (x, y) = grid.cell_center(c);
                nalgebra::Vector2::new(x, y)
            })
            .collect();
        let pred = model.predict(&points);
        let mut mean = vec![0u8; grid.len() * 4];
        let mut std = vec![0u8; grid.len() * 4];
        let scale = |v: f64, (lo, hi): (f64, f64)| colour_scale((v - lo) / (hi - lo));
        for (k, &i) in cells.iter().enumerate() {
            let sd = (pred.variance[k].sum() / 3.0).sqrt();
            let [r, g, b] = scale(pred.mean[k].norm(), READING_SCALE);
            mean[i * 4..i * 4 + 4].copy_from_slice(&[r, g, b, 255]);
            let [r, g, b] = scale(sd, GP_STD_SCALE);
            std[i * 4..i * 4 + 4].copy_from_slice(&[r, g, b, 255]);
        }
        let size = [grid.width() as u32, grid.height() as u32];
        for (entity, rgba, order) in [
            (path::FIELD_GP_MEAN, mean, -19.0),
            (path::FIELD_GP_STD, std, -18.0),
        ] {
            log(
                stream,
                entity,
                &rerun::Image::from_rgba32(rgba, size).with_draw_order(order),
            )?;
        }
        Ok(())
    }
}

fn mount_pose(m: &Mount) -> Pose2 {
    Pose2::new(m.x, m.y, m.yaw)
}

impl RerunRecorder {
    /// A recorder logging to `stream`.
    pub fn new(stream: RecordingStream) -> RerunRecorder {
        RerunRecorder::of_robot(stream, None, true)
    }

    /// A recorder of robot `name` (none: a lone robot), which draws the
    /// world when `world`.
    fn of_robot(stream: RecordingStream, name: Option<String>, world: bool) -> RerunRecorder {
        let at = |entity: &str| entity_of(name.as_deref(), entity);
        RerunRecorder {
            stream,
            footprint: Footprint {
                min_x: 0.0,
                max_x: 0.0,
                min_y: 0.0,
                max_y: 0.0,
            },
            scan_mount: Pose2::default(),
            mag_mount: Pose2::default(),
            tracks: [
                Track::new(at(path::TRUTH), COLOURS[0]),
                Track::new(at(path::ODOM), COLOURS[1]),
                Track::new(at(path::ESTIMATE), COLOURS[2]),
            ],
            next_pose: 0.0,
            plan_signature: None,
            filter_updates: None,
            events_seen: 0,
            readings: Pieces::new(at(path::FIELD_READINGS)),
            ticks: 0,
            next_wheels: 0.0,
            last_command: None,
            obstacles: Default::default(),
            survey_events_seen: 0,
            gp: GpImages::default(),
            name,
            world,
            members: Vec::new(),
        }
    }

    /// Where this robot's `entity` is logged.
    fn at(&self, entity: &str) -> String {
        entity_of(self.name.as_deref(), entity)
    }

    /// Gives the stream back (to flush it and close the file).
    pub fn into_stream(self) -> RecordingStream {
        self.stream
    }

    /// What the robot believes its pose is: the localizer's estimate, or
    /// odometry when no localizer runs.
    fn belief(run: &RunView) -> Pose2 {
        run.mission.map_or(run.odometry, |m| m.estimate())
    }

    fn scan(&self, run: &RunView, scan: &LaserScan) -> Result<()> {
        let truth = run.truth.map(|t| t.pose);
        for (entity, base, colour) in [
            (path::SCAN_TRUTH, truth, [220, 40, 40]),
            (path::SCAN_ESTIMATE, Some(Self::belief(run)), [40, 90, 220]),
        ] {
            let Some(base) = base else { continue };
            log(
                &self.stream,
                &self.at(entity),
                &rerun::Points2D::new(scan_points(scan, &base, &self.scan_mount))
                    .with_colors([colour])
                    .with_radii([0.015])
                    .with_draw_order(35.0),
            )?;
        }
        Ok(())
    }

    fn magnetometer(&mut self, run: &RunView, b: &crate::msg::MagneticField) -> Result<()> {
        let f = &b.magnetic_field;
        let ut = [f.x * 1e6, f.y * 1e6, f.z * 1e6];
        log(
            &self.stream,
            &self.at(path::SERIES_FIELD),
            &rerun::Scalars::new(ut),
        )?;
        let at = Self::belief(run).compose(&self.mag_mount);
        let magnitude = (ut[0] * ut[0] + ut[1] * ut[1] + ut[2] * ut[2]).sqrt();
        let (lo, hi) = READING_SCALE;
        self.readings.push(
            run.seconds(),
            [at.x as f32, at.y as f32],
            colour_scale((magnitude - lo) / (hi - lo)),
            false,
        );
        Ok(())
    }

    fn poses(&mut self, run: &RunView) -> Result<()> {
        let time = run.seconds();
        let truth = run.truth.map(|t| t.pose);
        let belief = Self::belief(run);
        let poses = [truth, Some(run.odometry), Some(belief)];
        let redraw = self.ticks.is_multiple_of(REDRAW_EVERY);
        self.ticks += 1;
        for (k, (track, pose)) in self.tracks.iter_mut().zip(poses).enumerate() {
            let Some(pose) = pose else { continue };
            // The third track is the estimate, which needs a localizer.
            if k == 2 && run.mission.is_none() {
                continue;
            }
            track.log(&self.stream, &self.footprint, &pose, time, redraw)?;
        }
        if redraw && !self.readings.points.is_empty() {
            self.readings.log_points(&self.stream)?;
        }
        let Some(mission) = run.mission else {
            return Ok(());
        };
        if let Some(truth) = truth {
            let position_error = belief.distance(&truth);
            let heading_error = crate::base::pose::angle_diff(belief.yaw, truth.yaw).abs();
            log(
                &self.stream,
                &self.at(path::SERIES_ERROR),
                &rerun::Scalars::new([position_error, heading_error]),
            )?;
        }
        let c = mission.localizer().estimate().covariance;
        log(
            &self.stream,
            &self.at(path::COVARIANCE),
            &rerun::LineStrips2D::new([covariance_ellipse(
                (belief.x, belief.y),
                [[c[0][0], c[0][1]], [c[1][0], c[1][1]]],
                2.0,
                48,
            )])
            .with_colors([COLOURS[2]])
            .with_radii([0.005]),
        )?;
        let target: Vec<[f32; 2]> = mission
            .driving_navigator()
            .target()
            .map(|(x, y)| [x as f32, y as f32])
            .into_iter()
            .collect();
        log(
            &self.stream,
            &self.at(path::PLAN_TARGET),
            &rerun::Points2D::new(target)
                .with_colors([[240, 200, 0]])
                .with_radii([0.05])
                .with_draw_order(45.0),
        )
    }

    fn plan(&mut self, run: &RunView) -> Result<()> {
        let Some(nav) = run.mission.map(|m| m.driving_navigator()) else {
            return Ok(());
        };
        let Some(plan) = nav.last_plan() else {
            return Ok(());
        };
        let signature = (plan.cells.len(), plan.expanded, plan.length_m);
        if self.plan_signature == Some(signature) {
            return Ok(());
        }
        self.plan_signature = Some(signature);
        let grid = nav.grid();
        let points = |v: &[(f64, f64)]| -> Vec<[f32; 2]> {
            v.iter().map(|&(x, y)| [x as f32, y as f32]).collect()
        };
        log(
            &self.stream,
            &self.at(path::PLAN_PATH),
            &rerun::LineStrips2D::new([points(&plan.points)])
                .with_colors([[250, 120, 0]])
                .with_radii([0.01])
                .with_draw_order(28.0),
        )?;
        log(
            &self.stream,
            &self.at(path::PLAN_CORNERS),
            &rerun::Points2D::new(points(&plan.corner_points()))
                .with_colors([[250, 120, 0]])
                .with_radii([0.03])
                .with_draw_order(29.0),
        )?;
        let expanded: Vec<(f64, f64)> = nav
            .expanded_cells()
            .into_iter()
            .map(|c| grid.cell_center(c))
            .collect();
        log(
            &self.stream,
            &self.at(path::PLAN_EXPANDED),
            &rerun::Points2D::new(points(&expanded))
                .with_colors([[150, 200, 255]])
                .with_radii([(grid.resolution() * 0.5) as f32])
                .with_draw_order(-5.0),
        )
    }

    fn particles(&mut self, run: &RunView) -> Result<()> {
        let Some(localizer) = run.mission.map(|m| m.localizer()) else {
            return Ok(());
        };
        let updates = localizer.filter_updates();
        if self.filter_updates == Some(updates) {
            return Ok(());
        }
        self.filter_updates = Some(updates);
        let all = localizer.particles();
        let stride = all.len().div_ceil(MAX_PARTICLES).max(1);
        let shown: Vec<[f32; 2]> = all
            .iter()
            .step_by(stride)
            .map(|p| [p.x as f32, p.y as f32])
            .collect();
        log(
            &self.stream,
            &self.at(path::PARTICLES),
            &rerun::Points2D::new(shown)
                .with_colors([[120, 60, 200]])
                .with_radii([0.01])
                .with_draw_order(32.0),
        )
    }

    fn obstacle(&self, name: &str, pose: &Pose2) -> Result<()> {
        let Some(shape) = self.obstacles.get(name) else {
            return Ok(());
        };
        let placed: Vec<[f32; 2]> = outline(shape)
            .iter()
            .map(|p| {
                let (x, y) = pose.transform_point(f64::from(p[0]), f64::from(p[1]));
                [x as f32, y as f32]
            })
            .collect();
        log(
            &self.stream,
            &format!("{}/{name}", path::OBSTACLES),
            &rerun::LineStrips2D::new([placed])
                .with_colors([[180, 30, 30]])
                .with_radii([0.01])
                .with_draw_order(21.0),
        )
    }

    fn events(&mut self, run: &RunView) -> Result<()> {
        let Some(mission) = run.mission else {
            return Ok(());
        };
        if let Some(nav) = mission.survey_navigator() {
            self.log_events(&nav.events()[self.survey_events_seen..])?;
            self.survey_events_seen = nav.events().len();
        }
        let nav = mission.navigator();
        self.log_events(&nav.events()[self.events_seen..])?;
        self.events_seen = nav.events().len();
        Ok(())
    }

    fn log_events(&self, events: &[crate::services::control::event::NavEvent]) -> Result<()> {
        for event in events {
            self.stream.set_duration_secs("sim_time", event.time);
            let level = match event.kind.severity() {
                crate::services::control::event::Severity::Warn => rerun::TextLogLevel::WARN,
                crate::services::control::event::Severity::Info => rerun::TextLogLevel::INFO,
            };
            log(
                &self.stream,
                &self.at(path::EVENTS),
                &rerun::TextLog::new(event.what()).with_level(level),
            )?;
        }
        Ok(())
    }
}

impl RunObserver for RerunRecorder {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        if self.world
            && let Some((first, others)) = run.scenario.robots.split_first()
        {
            // A fleet: every robot under its name, the others' own recorders.
            *self = RerunRecorder::of_robot(self.stream.clone(), Some(first.name.clone()), true);
            self.members = others
                .iter()
                .map(|r| RerunRecorder::of_robot(self.stream.clone(), Some(r.name.clone()), false))
                .collect();
        }
        let robot = run.robot;
        self.footprint = robot.footprint;
        self.scan_mount = mount_pose(&robot.scan_mount);
        self.mag_mount = mount_pose(&robot.mag_mount);
        for (entity, names) in SERIES_NAMES {
            let names = names.iter().map(|n| match &self.name {
                Some(robot) => format!("{robot} {n}"),
                None => n.to_string(),
            });
            log_static(
                &self.stream,
                &self.at(entity),
                &rerun::SeriesLines::new().with_names(names),
            )?;
        }
        if !self.world {
            return Ok(());
        }
        self.stream
            .send_blueprint_opts(&crate::edges::viewer::blueprint::layout())
            .map_err(crate::edges::viewer::rerun_error::rerun_error)?;
        let grid = world_grid(run.world, crate::world::raster::DEFAULT_RESOLUTION, 0.0)?;
        log_world(&self.stream, run.world, &grid, robot.mag_mount.z)?;
        self.gp.grid = Some(grid);
        self.stream.set_duration_secs("sim_time", 0.0);
        log(
            &self.stream,
            path::EVENTS,
            &rerun::TextLog::new(describe(run.scenario, run.world)),
        )
    }

    fn action(&mut self, run: &RunView, action: &Action) -> Result<()> {
        if !self.world {
            return Ok(());
        }
        self.stream.set_duration_secs("sim_time", run.seconds());
        match action {
            Action::PlaceObstacle { name, shape, pose } => {
                self.obstacles.insert(name.clone(), shape.clone());
                self.obstacle(name, pose)
            }
            Action::MoveObstacle { name, pose } => self.obstacle(name, pose),
            Action::RemoveObstacle { name } => {
                self.obstacles.remove(name);
                self.stream
                    .log(
                        format!("{}/{name}", path::OBSTACLES),
                        &rerun::Clear::recursive(),
                    )
                    .map_err(crate::edges::viewer::rerun_error::rerun_error)
            }
            _ => Ok(()),
        }
    }

    /// Logs a command when it changes, and at most at 10 Hz while it holds.
    fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        let value = [cmd.linear.x, cmd.angular.z];
        if self
            .last_command
            .is_some_and(|(at, last)| last == value && time < at + POSE_PERIOD)
        {
            return Ok(());
        }
        self.last_command = Some((time, value));
        self.stream.set_duration_secs("sim_time", time);
        log(
            &self.stream,
            &self.at(path::SERIES_COMMAND),
            &rerun::Scalars::new(value),
        )
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        let time = run.seconds();
        let pose_due = time + 1e-9 >= self.next_pose;
        let wheels_due = time + 1e-9 >= self.next_wheels;
        // Most physics steps log nothing: set the clock only for those that do.
        if pose_due
            || messages.iter().any(|m| match m {
                Message::Scan(_) | Message::Mag(_) => true,
                Message::Joints(_) => wheels_due,
                _ => false,
            })
        {
            self.stream.set_duration_secs("sim_time", time);
        }
        for m in messages {
            match m {
                Message::Scan(s) => self.scan(run, s)?,
                Message::Mag(b) => self.magnetometer(run, b)?,
                Message::Joints(j) if time + 1e-9 >= self.next_wheels => {
                    self.next_wheels += POSE_PERIOD;
                    log(
                        &self.stream,
                        &self.at(path::SERIES_WHEELS),
                        &rerun::Scalars::new(j.velocity.iter().copied()),
                    )?;
                }
                _ => {}
            }
        }
        if pose_due {
            self.poses(run)?;
            self.plan(run)?;
            self.particles(run)?;
            self.gp.log(&self.stream, run, false)?;
            self.next_pose += POSE_PERIOD;
        }
        self.events(run)
    }

    fn last_step(&mut self, run: &RunView) -> Result<()> {
        self.stream.set_duration_secs("sim_time", run.seconds());
        self.gp.log(&self.stream, run, true)
    }

    fn finish(&mut self, run: &RunView, report: &Report) -> Result<()> {
        self.stream.set_duration_secs("sim_time", run.seconds());
        for track in &self.tracks {
            if !track.trail.points.is_empty() {
                track.trail.log_line(&self.stream, track.colour)?;
            }
        }
        if !self.readings.points.is_empty() {
            self.readings.log_points(&self.stream)?;
        }
        if !self.world {
            return Ok(());
        }
        for e in &report.expectations {
            let (level, word) = if e.passed {
                (rerun::TextLogLevel::INFO, "passed")
            } else {
                (rerun::TextLogLevel::ERROR, "FAILED")
            };
            log(
                &self.stream,
                path::EVENTS,
                &rerun::TextLog::new(format!("expectation {word}: {} ({})", e.name, e.detail))
                    .with_level(level),
            )?;
        }
        log(
            &self.stream,
            path::EVENTS,
            &rerun::TextLog::new(report.verdict_line()),
        )
    }

    fn member(&mut self, k: usize) -> Option<&mut dyn RunObserver> {
        let member = self.members.get_mut(k.checked_sub(1)?)?;
        Some(member)
    }
}

/// Where robot `name`'s `entity` is logged: a lone robot's where
/// [`path`] says; a fleet robot's map entities under its name after the
/// root (`robot/tb3_1/truth`), its series and events beneath theirs
/// (`series/error/tb3_1`, so that one view plots every robot).
fn entity_of(name: Option<&str>, entity: &str) -> String {
    let Some(name) = name else {
        return entity.to_string();
    };
    match entity.split_once('/') {
        Some((root, rest)) if root != path::SERIES_ROOT => format!("{root}/{name}/{rest}"),
        _ => format!("{entity}/{name}"),
    }
}

/// The first event: what is being run.
fn describe(scenario: &Scenario, world: &World) -> String {
    format!(
        "scenario {} in {} (seed {})",
        scenario.name, world.name, scenario.seed
    )
}

/// Logs an archetype at the current time, mapping Rerun's error to ours.
fn log(stream: &RecordingStream, entity: &str, archetype: &impl rerun::AsComponents) -> Result<()> {
    stream
        .log(entity, archetype)
        .map_err(crate::edges::viewer::rerun_error::rerun_error)
}
