//! `navtwin drive --robot ws://HOST:9090 SCENARIO` (or `--ros2`): the
//! scenario's services — navigator, localizer, survey, online map — against
//! a robot over a rosbridge link or on its ROS 2 graph
//! ([`transport::Transport`]), in real time, with the same report, logs, readings,
//! recording and figure as a twin run, minus what needs the truth (marked
//! unavailable) unless the robot offers one (a served twin's
//! `/navtwin/truth`). The robot is a [`robot::RemoteRobot`]; `crate::run::link`
//! accounts for what the link did.

pub mod robot;
pub mod transport;

use crate::base::error::{Error, Result};
use crate::base::interrupt;
use crate::base::signal::Signal;
use crate::edges::serve::{Ready, ServeOptions};
use crate::robot::RobotModel;
use crate::run::observe::RunObserver;
use crate::run::report::Report;
use crate::run::runner::Run;
use crate::run::scenario::{Action, Scenario};
use crate::sim::true_world::TrueWorld;
use robot::{LinkOptions, RemoteRobot};

/// How a drive ended.
#[derive(Debug)]
pub struct Driven {
    /// The report.
    pub report: Report,
    /// The signal that ended it, if one did.
    pub signal: Option<Signal>,
}

/// Drives `scenario` on the robot at `link.url` for `duration` seconds of
/// its clock (the scenario's own by default), or until Ctrl-C; `observers`
/// watch. With `serve`, the drive is itself a rosbridge server (and the
/// control panel's, with `serve.panel`): clients see the robot's messages
/// and the services' outputs, switch modes, send goals and teleop through
/// it; `ready` hears where it listens. The robot is sent zero velocity at
/// the end, at an interrupt and before an error ends the drive.
pub fn drive(
    scenario: &Scenario,
    link: LinkOptions,
    duration: Option<f64>,
    serve: Option<&ServeOptions>,
    observers: &mut [&mut dyn RunObserver],
    ready: impl FnOnce(&Ready),
) -> Result<Driven> {
    for (i, e) in scenario.timeline.iter().enumerate() {
        if matches!(
            e.action,
            Action::PlaceObstacle { .. }
                | Action::MoveObstacle { .. }
                | Action::RemoveObstacle { .. }
        ) {
            return Err(Error::invalid(
                &scenario.path,
                format!("timeline[{i}]"),
                "obstacles exist only in the twin: a drive cannot place them",
            ));
        }
    }
    let world = TrueWorld::load(&scenario.world)?;
    let model = RobotModel::load(&scenario.robot)?;
    let start = scenario.start.unwrap_or(world.start);
    let robot = RemoteRobot::connect(link, model)?;
    interrupt::install()?;
    let mut run = Run::with_robot(scenario, world, Box::new(robot), start)?;
    let limit = duration.unwrap_or(scenario.duration);
    if let Some(options) = serve {
        let options = ServeOptions {
            duration: Some(limit),
            ..options.clone()
        };
        let served =
            crate::edges::serve::serve_run(scenario, run, &options, None, observers, ready)?;
        return Ok(Driven {
            report: served.report,
            signal: served.signal,
        });
    }
    let ended = run
        .begin(observers)
        .and_then(|()| run.step_until(limit, observers));
    run.stop_robot();
    let signal = ended?;
    Ok(Driven {
        report: run.finish(observers)?,
        signal,
    })
}
