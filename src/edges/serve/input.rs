//! What clients do to a live run, as inputs stamped with the simulated
//! time they take effect: a served run applies each at the start of the
//! next physics step and can record them (`--record-inputs`, JSON lines),
//! and `navtwin run --inputs` replays such a file into the same scenario
//! headless — same seed, same inputs, same run.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::msg::{Time, Twist};
use crate::robot::RobotModel;
use crate::run::fleet::Member;
use crate::run::observe::RunObserver;
use crate::run::runner::Run;
use crate::run::scenario::Scenario;
use crate::services::control::mode::Mode;
use crate::services::control::tuning::Tuning;
use crate::services::mission::Mission;
use crate::services::mission::outcome::GoToAnswer;
use crate::services::plan::goal::Goal;
use crate::sim::true_world::TrueWorld;
use crate::world::World;

/// One thing a client did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Input {
    /// A `/cmd_vel`: forward speed (m/s) and turn rate (rad/s).
    CmdVel {
        /// m/s.
        linear: f64,
        /// rad/s.
        angular: f64,
    },
    /// Go to a destination (a `/goal_pose`, or the go-to service).
    GoTo {
        /// As `go_to` takes it: landmark, `x,y`, `max_field`, ...
        destination: String,
    },
    /// The manual/auto switch.
    SetMode {
        /// True for auto.
        auto: bool,
    },
    /// `/initialpose`: restart the localizer here.
    InitialPose {
        /// m, map frame.
        x: f64,
        /// m.
        y: f64,
        /// rad.
        yaw: f64,
        /// Variances of x, y (m²) and yaw (rad²).
        variance: [f64; 3],
    },
    /// The "read field" button (recorded in the report).
    ReadField,
    /// Drop the current goal.
    Cancel,
    /// Change a running navigator's setting (a client's `set_param`).
    Tune {
        /// What, to what.
        tuning: Tuning,
    },
    /// Start the run again from its beginning.
    Reset,
    /// The served run ended here (the last line of a recording).
    End,
}

/// What a client's input acts on: a one-robot run, or one robot of a
/// fleet's.
pub trait Steerable {
    /// The run's clock.
    fn now(&self) -> Time;
    /// The world, with its truth.
    fn world(&self) -> &TrueWorld;
    /// The robot's model.
    fn model(&self) -> &RobotModel;
    /// The scenario being run.
    fn scenario(&self) -> &Scenario;
    /// The robot's services, when it drives by them.
    fn mission_mut(&mut self) -> Option<&mut Mission>;
    /// The robot's services with the world they plan in.
    fn services(&mut self) -> Option<(&mut Mission, &World)>;
    /// A velocity command straight to a robot without services.
    fn command(&mut self, cmd: Twist, observers: &mut [&mut dyn RunObserver]) -> Result<()>;
}

impl Steerable for Run<'_> {
    fn now(&self) -> Time {
        Run::now(self)
    }
    fn world(&self) -> &TrueWorld {
        Run::world(self)
    }
    fn model(&self) -> &RobotModel {
        self.robot()
    }
    fn scenario(&self) -> &Scenario {
        Run::scenario(self)
    }
    fn mission_mut(&mut self) -> Option<&mut Mission> {
        Run::mission_mut(self)
    }
    fn services(&mut self) -> Option<(&mut Mission, &World)> {
        Run::services(self)
    }
    fn command(&mut self, cmd: Twist, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        Run::command(self, cmd, observers)
    }
}

impl Steerable for Member<'_> {
    fn now(&self) -> Time {
        self.now
    }
    fn world(&self) -> &TrueWorld {
        self.world
    }
    fn model(&self) -> &RobotModel {
        self.model
    }
    fn scenario(&self) -> &Scenario {
        self.scenario
    }
    fn mission_mut(&mut self) -> Option<&mut Mission> {
        Some(self.mission)
    }
    fn services(&mut self) -> Option<(&mut Mission, &World)> {
        Some((self.mission, &self.world.world))
    }
    fn command(&mut self, cmd: Twist, _observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        // A fleet's robots all have services: a command goes through them.
        self.mission.drive(cmd, self.now);
        Ok(())
    }
}

/// Whether every number `input` carries is within its bound of the
/// registry ([`crate::base::bounds`], the `Wire` rows): positions on the
/// world's map, speeds and variances finite and plausible; why not. A
/// goal's point is checked once the goal is read ([`goal_within_bounds`]).
fn within_bounds(run: &dyn Steerable, input: &Input) -> std::result::Result<(), String> {
    let numbers: Vec<(&str, f64)> = match input {
        Input::CmdVel { linear, angular } => {
            vec![("/cmd_vel.linear", *linear), ("/cmd_vel.angular", *angular)]
        }
        Input::InitialPose {
            x,
            y,
            yaw,
            variance,
        } => vec![
            ("/initialpose.x", *x),
            ("/initialpose.y", *y),
            ("/initialpose.yaw", *yaw),
            ("/initialpose.variance_x", variance[0]),
            ("/initialpose.variance_y", variance[1]),
            ("/initialpose.variance_yaw", variance[2]),
        ],
        _ => Vec::new(),
    };
    check_wire(run, &numbers)
}

/// Whether a goal's point is on the world's map (`/goal_pose`, `go_to x,y`).
fn goal_within_bounds(run: &dyn Steerable, goal: &Goal) -> std::result::Result<(), String> {
    match goal {
        Goal::Point(x, y) => check_wire(run, &[("goal.x", *x), ("goal.y", *y)]),
        _ => Ok(()),
    }
}

/// Each `(Wire row, value)` against the registry, map limits from `run`'s world.
fn check_wire(run: &dyn Steerable, numbers: &[(&str, f64)]) -> std::result::Result<(), String> {
    let b = &run.world().bounds;
    let map = [
        ("world.min_x", b.min_x),
        ("world.max_x", b.max_x),
        ("world.min_y", b.min_y),
        ("world.max_y", b.max_y),
    ];
    numbers
        .iter()
        .try_for_each(|(path, v)| crate::base::bounds::check_wire(path, *v, &map))
}

/// The limits a tuning is held to: the robot's top speed (m/s) and the
/// LiDAR's longest range (m).
pub fn tuning_limits(run: &dyn Steerable) -> (f64, f64) {
    (
        run.model().params.drive.max_linear,
        run.scenario().sensors.lidar.range_max,
    )
}

/// Refuses an input: an event (and `/rosout`) when there are services,
/// and the error.
fn refuse(run: &mut dyn Steerable, why: String) -> Error {
    let now = run.now();
    if let Some(mission) = run.mission_mut() {
        mission.refuse_input(now, why.clone());
    }
    Error::Request(why)
}

/// An input and when it took effect.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputRecord {
    /// Simulated time, ns.
    pub at_ns: u64,
    /// Which of a fleet's robots it was for (a lone robot's name none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// What.
    pub input: Input,
}

/// What applying an input did.
#[derive(Debug, Clone, PartialEq)]
pub enum Applied {
    /// Carried out.
    Done,
    /// A command or cancel: whether it was taken.
    Taken(bool),
    /// A go-to: the navigator's answer.
    GoTo(GoToAnswer),
    /// The run must start again (the caller rebuilds it).
    Restart,
}

/// Applies `input` to `run` now. Inputs a scenario without services cannot
/// take (a goal without a navigator) are errors; the run goes on.
pub fn apply(
    run: &mut dyn Steerable,
    input: &Input,
    observers: &mut [&mut dyn RunObserver],
) -> Result<Applied> {
    let now = run.now();
    let no_services =
        || Error::Request("this scenario has no services (navigator, localizer) to take it".into());
    if let Err(why) = within_bounds(run, input) {
        return Err(refuse(run, why));
    }
    Ok(match input {
        Input::CmdVel { linear, angular } => {
            let drive = &run.model().params.drive;
            let (max_v, max_w) = (drive.max_linear, drive.max_angular);
            let (v, w) = (linear.clamp(-max_v, max_v), angular.clamp(-max_w, max_w));
            if (v, w) != (*linear, *angular)
                && let Some(mission) = run.mission_mut()
            {
                mission.note_clamped(now, v, w);
            }
            let cmd = Twist::planar(v, w);
            match run.mission_mut() {
                Some(m) => Applied::Taken(m.drive(cmd, now)),
                None => {
                    run.command(cmd, observers)?;
                    Applied::Taken(true)
                }
            }
        }
        Input::GoTo { destination } => {
            let goal: Goal = destination.parse()?;
            if let Err(why) = goal_within_bounds(run, &goal) {
                return Err(refuse(run, why));
            }
            let (mission, world) = run.services().ok_or_else(no_services)?;
            Applied::GoTo(mission.go_to(&goal, now, world)?)
        }
        Input::SetMode { auto } => {
            let mode = if *auto { Mode::Auto } else { Mode::Manual };
            run.mission_mut()
                .ok_or_else(no_services)?
                .set_mode(mode, now);
            Applied::Done
        }
        Input::InitialPose {
            x,
            y,
            yaw,
            variance,
        } => {
            let mission = run.mission_mut().ok_or_else(no_services)?;
            mission.set_initial_pose(Pose2::new(*x, *y, *yaw), *variance);
            Applied::Done
        }
        Input::ReadField => {
            if let Some(mission) = run.mission_mut() {
                mission.read_field(now);
            }
            Applied::Done
        }
        Input::Cancel => Applied::Taken(run.mission_mut().ok_or_else(no_services)?.cancel(now)),
        Input::Tune { tuning } => {
            let (max_speed, max_range) = tuning_limits(run);
            if let Err(why) = tuning.check(max_speed, max_range) {
                return Err(refuse(run, why));
            }
            run.mission_mut()
                .ok_or_else(no_services)?
                .tune(*tuning, now);
            Applied::Done
        }
        Input::Reset => Applied::Restart,
        Input::End => Applied::Done,
    })
}

/// Writes inputs as they happen, one JSON line each, under `FILE.partial`
/// (flushed line by line) until [`InputLog::finish`] renames it.
pub struct InputLog {
    path: PathBuf,
    partial: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

impl InputLog {
    /// Starts a recording at `path`.
    pub fn create(path: &Path) -> Result<InputLog> {
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = std::fs::File::create(&partial).map_err(|e| Error::io(path, e))?;
        Ok(InputLog {
            path: path.to_path_buf(),
            partial,
            file: std::io::BufWriter::new(file),
        })
    }

    /// Records `record` and returns it as a reader of the file will see
    /// it: the served run applies exactly what a replay will.
    pub fn write(&mut self, record: &InputRecord) -> Result<InputRecord> {
        let line = line_of(record);
        writeln!(self.file, "{line}")
            .and_then(|_| self.file.flush())
            .map_err(|e| Error::io(&self.path, e))?;
        serde_json::from_str(&line).map_err(|e| Error::invalid(&self.path, "input", e.to_string()))
    }

    /// Ends the recording: the file gets its name.
    pub fn finish(mut self) -> Result<()> {
        self.file.flush().map_err(|e| Error::io(&self.path, e))?;
        std::fs::rename(&self.partial, &self.path).map_err(|e| Error::io(&self.path, e))
    }

    /// Drops an unfinished recording.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.partial);
    }
}

/// One record as a line of JSON.
pub fn line_of(record: &InputRecord) -> String {
    // Inputs are plain numbers and strings: serialisation cannot fail.
    serde_json::to_string(record).unwrap_or_default()
}

/// Reads a recording: one record a line, in time order.
pub fn read_inputs(path: &Path) -> Result<Vec<InputRecord>> {
    let text = crate::base::error::read_text(path)?;
    let mut records: Vec<InputRecord> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let at = format!("line {}", i + 1);
        let record: InputRecord =
            serde_json::from_str(line).map_err(|e| Error::invalid(path, &at, e.to_string()))?;
        if records
            .last()
            .is_some_and(|r| r.at_ns > record.at_ns && r.input != Input::Reset)
        {
            return Err(Error::invalid(
                path,
                at,
                "inputs must be in time order (or follow a reset)",
            ));
        }
        records.push(record);
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_round_trip_through_their_line() {
        let r = InputRecord {
            at_ns: 1_234_000_000,
            robot: None,
            input: Input::CmdVel {
                linear: 0.1 + 0.2,
                angular: -1.0 / 3.0,
            },
        };
        let back: InputRecord = serde_json::from_str(&line_of(&r)).unwrap();
        assert_eq!(back, r);
        assert!(line_of(&r).contains("\"cmd_vel\""));
    }

    #[test]
    fn an_out_of_order_file_is_refused_by_line() {
        let dir = std::env::temp_dir().join(format!("navtwin-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("in.jsonl");
        std::fs::write(
            &path,
            "{\"at_ns\":5,\"input\":\"cancel\"}\n{\"at_ns\":2,\"input\":\"cancel\"}\n",
        )
        .unwrap();
        let e = read_inputs(&path).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
        std::fs::write(
            &path,
            "{\"at_ns\":5,\"input\":\"reset\"}\n{\"at_ns\":2,\"input\":\"cancel\"}\n",
        )
        .unwrap();
        assert_eq!(
            read_inputs(&path).unwrap().len(),
            2,
            "a reset restarts the clock"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
