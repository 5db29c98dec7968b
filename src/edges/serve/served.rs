//! What `navtwin serve` steps: a one-robot run (the twin, or services
//! driving a robot over a link) or a fleet's, whose robot `k` is served
//! under its own names. The serving loop, the replay of recorded inputs
//! and the answers to clients are written once, against [`ServedRun`].

use crate::base::error::Result;
use crate::edges::bridge::parameter::Parameter;
use crate::edges::ros::names::Names;
use crate::edges::ros::parameters;
use crate::edges::ros::topics::Capabilities;
use crate::edges::serve::input::Steerable;
use crate::msg::{Message, Time};
use crate::run::fleet::FleetRun;
use crate::run::observe::RunObserver;
use crate::run::report::Report;
use crate::run::runner::Run;

/// A run `navtwin serve` can serve, robot by robot. Its observers see the
/// first robot, and a fleet's other robots through the members they bring
/// ([`RunObserver::member`]: each robot's publisher under its names).
pub trait ServedRun {
    /// How many robots it has.
    fn robot_count(&self) -> usize;
    /// The run's clock.
    fn now(&self) -> Time;
    /// Seconds since the run started.
    fn seconds(&self) -> f64;
    /// Whether it ended by itself (a robot left the world, a recording
    /// played out).
    fn ended(&self) -> bool;
    /// Whether it is the twin's (else services driving a robot over a link).
    fn is_twin(&self) -> bool;
    /// Shows the run's start to every observer.
    fn begin(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()>;
    /// One step, shown to every observer.
    fn step(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()>;
    /// Lends robot `k` to `f` (a client's input); none for no such robot.
    fn steer<R>(&mut self, k: usize, f: impl FnOnce(&mut dyn Steerable) -> R) -> Option<R>;
    /// The messages robot `k`'s last step brought.
    fn messages(&self, k: usize) -> &[Message];
    /// The destinations robot `k`'s `go_to` knows, and where they are.
    fn destinations(&mut self, k: usize) -> Vec<(String, (f64, f64))>;
    /// Robot `k`'s parameters under `names`.
    fn parameters(&self, k: usize, names: &Names, capabilities: &Capabilities) -> Vec<Parameter>;
    /// Sends every robot zero velocity.
    fn stop_robots(&mut self);
    /// Ends the run with its report, shown to every observer.
    fn finish(self, observers: &mut [&mut dyn RunObserver]) -> Result<Report>;
}

impl ServedRun for Run<'_> {
    fn robot_count(&self) -> usize {
        1
    }

    fn now(&self) -> Time {
        Run::now(self)
    }

    fn seconds(&self) -> f64 {
        Run::seconds(self)
    }

    fn ended(&self) -> bool {
        Run::ended(self)
    }

    fn is_twin(&self) -> bool {
        self.sim().is_some()
    }

    fn begin(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        Run::begin(self, observers)
    }

    fn step(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        Run::step(self, observers)
    }

    fn steer<R>(&mut self, k: usize, f: impl FnOnce(&mut dyn Steerable) -> R) -> Option<R> {
        (k == 0).then(|| f(self))
    }

    fn messages(&self, k: usize) -> &[Message] {
        if k == 0 { Run::messages(self) } else { &[] }
    }

    fn destinations(&mut self, _k: usize) -> Vec<(String, (f64, f64))> {
        match self.services() {
            Some((mission, world)) => mission.destinations(world),
            None => self
                .world()
                .landmarks
                .iter()
                .map(|l| (l.name.clone(), (l.x, l.y)))
                .collect(),
        }
    }

    fn parameters(&self, _k: usize, names: &Names, capabilities: &Capabilities) -> Vec<Parameter> {
        parameters::of_robot(self.scenario(), self.robot(), names, capabilities)
    }

    fn stop_robots(&mut self) {
        self.stop_robot();
    }

    fn finish(self, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
        Run::finish(self, observers)
    }
}

impl ServedRun for FleetRun<'_> {
    fn robot_count(&self) -> usize {
        FleetRun::robot_count(self)
    }

    fn now(&self) -> Time {
        FleetRun::now(self)
    }

    fn seconds(&self) -> f64 {
        FleetRun::seconds(self)
    }

    fn ended(&self) -> bool {
        false
    }

    fn is_twin(&self) -> bool {
        true
    }

    fn begin(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        FleetRun::begin(self, observers)
    }

    fn step(&mut self, observers: &mut [&mut dyn RunObserver]) -> Result<()> {
        FleetRun::step(self, observers)
    }

    fn steer<R>(&mut self, k: usize, f: impl FnOnce(&mut dyn Steerable) -> R) -> Option<R> {
        self.with_member(k, |mut member| f(&mut member))
    }

    fn messages(&self, k: usize) -> &[Message] {
        FleetRun::messages(self, k)
    }

    fn destinations(&mut self, k: usize) -> Vec<(String, (f64, f64))> {
        self.with_member(k, |m| m.mission.destinations(&m.world.world))
            .unwrap_or_default()
    }

    fn parameters(&self, k: usize, names: &Names, capabilities: &Capabilities) -> Vec<Parameter> {
        parameters::of_robot(self.scenario(), self.model(k), names, capabilities)
    }

    fn stop_robots(&mut self) {
        FleetRun::stop_robots(self);
    }

    fn finish(self, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
        FleetRun::finish(self, observers)
    }
}
