//! Watching a run without steering it: the runner shows each observer the
//! simulator, the services and the messages after every physics step. The
//! CSV logger, the figure track and the Rerun recorder are observers; a run
//! with none pays nothing for them.

use crate::base::error::Result;
use crate::base::pose::Pose2;
use crate::eval::ground_truth::GroundTruth;
use crate::msg::{Message, Time, Twist};
use crate::robot::RobotModel;
use crate::run::report::Report;
use crate::run::scenario::{Action, Scenario};
use crate::services::mission::Mission;
use crate::sim::Simulator;
use crate::sim::true_world::TrueWorld;

/// What an observer may look at, read-only.
pub struct RunView<'a> {
    /// The scenario being run.
    pub scenario: &'a Scenario,
    /// Its world.
    pub world: &'a TrueWorld,
    /// The run's clock.
    pub now: Time,
    /// The robot's model.
    pub robot: &'a RobotModel,
    /// The true state, when the robot has one (for evaluation and display only).
    pub truth: Option<GroundTruth>,
    /// The simulator, when the run is the twin's.
    pub sim: Option<&'a Simulator>,
    /// The navigation services, when the scenario drives by them.
    pub mission: Option<&'a Mission>,
    /// The firmware odometry pose, put in the map through the start pose.
    pub odometry: Pose2,
}

impl RunView<'_> {
    /// The run's clock in seconds.
    pub fn seconds(&self) -> f64 {
        self.now.seconds()
    }
}

/// Something that watches a run. Every hook but `step` does nothing unless
/// the observer says otherwise.
pub trait RunObserver {
    /// Before the first step.
    fn begin(&mut self, _run: &RunView) -> Result<()> {
        Ok(())
    }
    /// After a timeline action was carried out.
    fn action(&mut self, _run: &RunView, _action: &Action) -> Result<()> {
        Ok(())
    }
    /// A velocity command sent to the robot at `time`, s.
    fn command(&mut self, _time: f64, _cmd: &Twist) -> Result<()> {
        Ok(())
    }
    /// After each physics step, with the messages the step published.
    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()>;
    /// After the last step, before the mission closes: the online map has
    /// had its final solve.
    fn last_step(&mut self, _run: &RunView) -> Result<()> {
        Ok(())
    }
    /// After the last step, with the run's report (the mission is closed:
    /// `run.mission` is `None`).
    fn finish(&mut self, _run: &RunView, _report: &Report) -> Result<()> {
        Ok(())
    }
    /// In a fleet's run, the observer of robot `k` (from 1) that this one
    /// brings along when it watches every robot (a publisher or a bag of
    /// all of them): it is shown robot `k` as this one is the first robot.
    fn member(&mut self, _k: usize) -> Option<&mut dyn RunObserver> {
        None
    }
}
