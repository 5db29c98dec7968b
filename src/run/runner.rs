//! Runs a scenario headless, as fast as it can: loads the world and the robot,
//! plays the timeline into the simulator through [`RobotInterface`], and
//! reports.

use std::path::Path;
use std::time::Instant;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::eval::coverage::Coverage;
use crate::eval::evaluation::Evaluation;
use crate::eval::report::MissionReport;
use crate::msg::{Message, Twist};
use crate::robot::RobotModel;
use crate::run::log::Logger;
use crate::run::observe::{RunObserver, RunView};
use crate::run::odometry_tally::OdometryTally;
use crate::run::report::{PoseError, Report, Timing};
use crate::run::robot::Robot;
use crate::run::scenario::{Action, Scenario};
use crate::run::track::{Recording, TrackRecorder};
use crate::services::mission::Mission;
use crate::services::plan::goal::FieldOracle;
use crate::sim::Simulator;
use crate::sim::true_world::TrueWorld;
use crate::world::World;

/// How often a held command is re-sent, s (teleop's 10 Hz keeps it well
/// inside the firmware's 0.5 s timeout).
const RESEND_PERIOD: f64 = 0.1;

/// Runs `scenario`; with `log_dir`, writes the message streams there as CSV.
pub fn run(scenario: &Scenario, log_dir: Option<&Path>) -> Result<Report> {
    let mut logger = log_dir.map(Logger::create).transpose()?;
    let mut observers: Vec<&mut dyn RunObserver> = Vec::new();
    if let Some(l) = logger.as_mut() {
        observers.push(l);
    }
    run_observed(scenario, &mut observers)
}

/// Runs `scenario` and keeps its track for figures; `others` watch too.
pub fn run_recorded(
    scenario: &Scenario,
    log_dir: Option<&Path>,
    others: &mut [&mut dyn RunObserver],
) -> Result<(Report, Recording)> {
    with_track(log_dir, others, |observers| {
        run_observed(scenario, observers)
    })
}

/// Carries out `body` (a run) watched by the figure track, the CSV logger
/// (with `log_dir`) and `others`; returns what it gave and the track.
pub fn with_track<T>(
    log_dir: Option<&Path>,
    others: &mut [&mut dyn RunObserver],
    body: impl FnOnce(&mut [&mut dyn RunObserver]) -> Result<T>,
) -> Result<(T, Recording)> {
    let mut logger = log_dir.map(Logger::create).transpose()?;
    let mut track = TrackRecorder::default();
    let mut observers: Vec<&mut dyn RunObserver> = vec![&mut track];
    if let Some(l) = logger.as_mut() {
        observers.push(l);
    }
    for o in others.iter_mut() {
        observers.push(&mut **o);
    }
    let value = body(&mut observers)?;
    drop(observers);
    Ok((value, track.recording))
}

/// Runs `scenario`, showing every step to each observer.
pub fn run_observed(scenario: &Scenario, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
    if !scenario.robots.is_empty() {
        return crate::run::fleet::run(scenario, observers);
    }
    let mut run = Run::new(scenario)?;
    run.begin(observers)?;
    if let Some(signal) = run.step_until(scenario.duration, observers)? {
        return Err(Error::Interrupted(signal));
    }
    run.finish(observers)
}

/// A scenario run in progress, one step at a time: the headless runner
/// steps the twin as fast as it can, `navtwin serve` paces it to the wall
/// clock and feeds it what clients send, `navtwin drive` runs the same
/// services against a robot over the network.
pub struct Run<'a> {
    scenario: &'a Scenario,
    world: TrueWorld,
    robot: Box<dyn Robot + 'a>,
    start: Pose2,
    t0: f64,
    mission: Option<Mission>,
    evaluation: Option<Evaluation>,
    next_clearance: f64,
    wall: Instant,
    tally: OdometryTally,
    held: Option<Twist>,
    next_send: f64,
    next_event: usize,
    inbox: Vec<Message>,
    left_world: Option<crate::eval::expect::Checked>,
}

impl<'a> Run<'a> {
    /// Loads the world and robot of `scenario` and places the twin at its start.
    pub fn new(scenario: &'a Scenario) -> Result<Run<'a>> {
        let world = TrueWorld::load(&scenario.world)?;
        let robot = RobotModel::load(&scenario.robot)?;
        let start = crate::run::preflight::check(scenario, &world, &robot)?;
        let sim = Simulator::new(
            &world,
            &robot,
            start,
            &scenario.physics,
            &scenario.sensors,
            scenario.seed,
        )
        .map_err(|e| Error::invalid(&scenario.path, "physics/sensors", e.to_string()))?;
        Run::with_robot(scenario, world, Box::new(sim), start)
    }

    /// A run of `scenario`'s services against `robot`, which starts at
    /// `start` in `world`; evaluated when the robot has a truth.
    pub fn with_robot(
        scenario: &'a Scenario,
        world: TrueWorld,
        robot: Box<dyn Robot + 'a>,
        start: Pose2,
    ) -> Result<Run<'a>> {
        let mission = if scenario.drives() {
            let oracle = world
                .true_field()
                .map(|f| Box::new(f.clone()) as Box<dyn FieldOracle>);
            Some(Mission::new(
                &scenario.mission,
                &world,
                robot.model(),
                start,
                scenario.seed,
                oracle,
            )?)
        } else {
            None
        };
        let evaluation = match (&mission, robot.truth()) {
            (Some(m), Some(_)) => Some(Evaluation::new(
                start,
                m.estimate(),
                m.grid().clone(),
                robot.model().mag_mount.z,
                Coverage::of_survey(&scenario.mission, &world, robot.model())?,
            )),
            _ => None,
        };
        Ok(Run {
            scenario,
            world,
            t0: robot.now().seconds(),
            robot,
            start,
            mission,
            evaluation,
            next_clearance: 0.0,
            wall: Instant::now(),
            tally: OdometryTally::default(),
            held: None,
            next_send: 0.0,
            next_event: 0,
            inbox: Vec::new(),
            left_world: None,
        })
    }

    /// What observers may look at now.
    pub fn view(&self) -> RunView<'_> {
        RunView {
            scenario: self.scenario,
            world: &self.world,
            now: self.robot.now(),
            robot: self.robot.model(),
            truth: self.robot.truth(),
            sim: self.robot.simulator(),
            mission: self.mission.as_ref(),
            odometry: self.start.compose(&self.tally.last_odom),
        }
    }

    /// The robot's clock.
    pub fn now(&self) -> crate::msg::Time {
        self.robot.now()
    }

    /// Seconds since the run started (the timeline's clock).
    pub fn seconds(&self) -> f64 {
        self.robot.now().seconds() - self.t0
    }

    /// The simulator, when the run is the twin's.
    pub fn sim(&self) -> Option<&Simulator> {
        self.robot.simulator()
    }

    /// The navigation services, when the scenario drives by them.
    pub fn mission(&self) -> Option<&Mission> {
        self.mission.as_ref()
    }

    /// The navigation services, to act on.
    pub fn mission_mut(&mut self) -> Option<&mut Mission> {
        self.mission.as_mut()
    }

    /// The navigation services with the world they plan in, to act on.
    pub fn services(&mut self) -> Option<(&mut Mission, &World)> {
        self.mission.as_mut().map(|m| (m, &self.world.world))
    }

    /// The world, with its truth.
    pub fn world(&self) -> &TrueWorld {
        &self.world
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    /// The robot's model.
    pub fn robot(&self) -> &RobotModel {
        self.robot.model()
    }

    /// The messages the last step brought.
    pub fn messages(&self) -> &[Message] {
        &self.inbox
    }

    /// Sends the robot zero velocity (a drive's end, an interrupt, an error).
    pub fn stop_robot(&mut self) {
        self.robot.stop();
    }

    /// Whether the run has ended by itself: the robot left the world, or a
    /// recording played out.
    pub fn ended(&self) -> bool {
        self.left_world.is_some() || self.robot.played_out()
    }

    /// Shows the run's start to each observer.
    pub fn begin(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        for o in observers.iter_mut() {
            o.begin(&self.view())?;
        }
        Ok(())
    }

    /// Sends a velocity command from outside the scenario (a client's
    /// `/cmd_vel`) straight to the robot, once: the firmware's timeout
    /// stops the robot unless more follow. It replaces a held timeline command.
    pub fn command(&mut self, cmd: Twist, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        self.held = None;
        self.robot.send_command(cmd);
        let t = self.seconds();
        for o in observers.iter_mut() {
            o.command(t, &cmd)?;
        }
        Ok(())
    }

    /// Steps as fast as it can until `limit` seconds of the run or the
    /// mission's end; a SIGINT or SIGTERM before then stops it and is
    /// returned.
    pub fn step_until(
        &mut self,
        limit: f64,
        observers: &mut [&mut dyn RunObserver],
    ) -> Result<Option<crate::base::signal::Signal>> {
        while self.seconds() < limit - 1e-9 && !self.ended() {
            if let Some(signal) = crate::base::interrupt::requested() {
                return Ok(Some(signal));
            }
            self.step(observers)?;
        }
        Ok(None)
    }

    /// One step: due timeline events, the held command, the robot's step
    /// (the twin's physics, or what a remote robot sent), the services'
    /// control tick and the evaluation; then every observer sees it.
    pub fn step(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        let now = self.seconds();
        self.fire_due_events(now, observers)?;
        if let Some(cmd) = self.held.filter(|_| now >= self.next_send - 1e-9) {
            self.robot.send_command(cmd);
            for o in observers.iter_mut() {
                o.command(now, &cmd)?;
            }
            self.next_send = now + RESEND_PERIOD;
        }
        self.inbox.clear();
        self.robot.advance()?;
        if let Some(at) = self.robot.truth().map(|t| t.pose)
            && !self.world.bounds.contains(at.x, at.y)
        {
            self.left_world = Some(crate::eval::expect::left_world(self.seconds(), at.x, at.y));
            return Ok(());
        }
        self.robot.take_messages(&mut self.inbox);
        if let Some(mission) = self.mission.as_mut() {
            let mut tick = false;
            for m in &self.inbox {
                tick |= mission.on_message(m)?;
                if let Some(e) = self.evaluation.as_mut() {
                    e.on_message(m, mission.just_published());
                }
            }
            if tick {
                let cmd = mission.tick(self.robot.now(), &self.world)?;
                self.robot.send_command(cmd);
                let t = self.robot.now().seconds() - self.t0;
                for o in observers.iter_mut() {
                    o.command(t, &cmd)?;
                }
                if let (Some(e), Some(truth)) = (self.evaluation.as_mut(), self.robot.truth()) {
                    e.on_tick(t, mission, &truth, &self.world);
                }
            }
            if let (Some(e), Some(sim)) = (self.evaluation.as_mut(), self.robot.simulator())
                && sim.seconds() >= self.next_clearance
            {
                e.on_clearance(sim.physics().clearance(0, 1.0));
                self.next_clearance += 0.1;
            }
        }
        self.tally.take(&self.inbox);
        for o in observers.iter_mut() {
            o.step(&self.view(), &self.inbox)?;
        }
        Ok(())
    }

    /// Carries out the timeline events due at `now`: on the services, on
    /// the robot, and shown to each observer.
    fn fire_due_events(&mut self, now: f64, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        let scenario = self.scenario;
        while let Some(event) = scenario
            .timeline
            .get(self.next_event)
            .filter(|e| e.at <= now + 1e-9)
        {
            let in_timeline = |e: Error| {
                Error::invalid(
                    &scenario.path,
                    format!("timeline[{}]", self.next_event),
                    e.to_string(),
                )
            };
            if let Some(m) = self.mission.as_mut() {
                crate::run::timeline::apply_to_mission(
                    m,
                    &event.action,
                    self.robot.now(),
                    &self.world,
                )
                .map_err(in_timeline)?;
            }
            apply(self.robot.as_mut(), &event.action, &mut self.held).map_err(in_timeline)?;
            for o in observers.iter_mut() {
                o.action(&self.view(), &event.action)?;
            }
            self.next_send = now;
            self.next_event += 1;
        }
        Ok(())
    }

    /// Ends the run: the last map solve, the mission's close and its
    /// evaluation, the expectations and the report, shown to each observer.
    pub fn finish(mut self, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
        if let Some(m) = self.mission.as_mut() {
            m.solve_map()?;
        }
        for o in observers.iter_mut() {
            o.last_step(&self.view())?;
        }
        let wall_s = self.wall.elapsed().as_secs_f64();
        let truth = self.robot.truth();
        let odometry = self.start.compose(&self.tally.last_odom);
        let contacts = self.robot.simulator().map(Simulator::contacts);
        let filter_update_ms = self.mission.as_ref().and_then(Mission::filter_update_ms);
        let map_solves = self
            .mission
            .as_ref()
            .map_or(&[][..], |m| m.map_solve_seconds())
            .to_vec();
        let height = self.robot.model().mag_mount.z;
        let mut mission = match self.mission.take() {
            Some(m) => Some(MissionReport::new(
                m.finish(&self.world)?,
                &self.world,
                height,
            )),
            None => None,
        };
        if let (Some(report), Some(e), Some(t)) = (mission.as_mut(), self.evaluation.take(), &truth)
        {
            e.fill(report, t);
        }
        let expect = &self.scenario.expect;
        let mut expectations =
            crate::eval::expect::evaluate(expect, mission.as_ref(), contacts.map(|c| c.collisions));
        expectations.extend(crate::eval::survey_expect::evaluate(
            expect,
            mission.as_ref(),
        ));
        expectations.extend(crate::eval::expect::evaluate_fleet(expect, None, None));
        expectations.extend(self.left_world.take());
        let verdict = crate::run::report::Verdict::of(&expectations);
        let simulated_s = self.seconds();
        let report = Report {
            scenario: self.scenario.name.clone(),
            world: self.world.name.clone(),
            robot: self.robot.model().name.clone(),
            seed: self.scenario.seed,
            simulated_s,
            final_truth: truth.map(|t| t.pose.into()),
            final_odometry: odometry.into(),
            odometry_error: truth.map(|t| PoseError::between(&odometry, &t.pose)),
            distance_m: truth.map(|t| t.distance),
            odometry_distance_m: self.tally.distance,
            collisions: contacts.map(|c| c.collisions),
            max_penetration_m: contacts.map(|c| c.max_penetration),
            messages: self.tally.counts,
            link: self.robot.link(),
            mission,
            expectations,
            verdict,
            fleet: None,
            timing: Timing {
                wall_s,
                real_time_factor: simulated_s / wall_s.max(1e-9),
                map_solve_mean_s: (!map_solves.is_empty())
                    .then(|| map_solves.iter().sum::<f64>() / map_solves.len() as f64),
                map_solve_max_s: map_solves.iter().copied().reduce(f64::max),
                filter_update_ms,
            },
        };
        for o in observers.iter_mut() {
            o.finish(&self.view(), &report)?;
        }
        Ok(report)
    }
}

/// Carries out what a timeline action asks of the robot: a held command,
/// or an obstacle (which only the twin has).
fn apply(robot: &mut dyn Robot, action: &Action, held: &mut Option<Twist>) -> Result<()> {
    match action {
        Action::Command { linear, angular } => *held = Some(Twist::planar(*linear, *angular)),
        Action::PlaceObstacle { .. }
        | Action::MoveObstacle { .. }
        | Action::RemoveObstacle { .. } => {
            let sim = robot.simulator_mut().ok_or_else(|| {
                Error::Request("obstacles exist only in the twin, not on a real robot".into())
            })?;
            crate::run::timeline::apply_to_world(sim, action)?;
        }
        Action::SetMode(_) | Action::Key(_) | Action::GoTo(_) | Action::ReadField => {}
    }
    Ok(())
}
