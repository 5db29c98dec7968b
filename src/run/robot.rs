//! The robot a run drives, behind one face (DESIGN §5): the simulator, a
//! robot over a rosbridge link, or a recording. The services see only
//! [`RobotInterface`] — messages, commands, the clock; the runner also asks
//! for the truth, which only some robots have, for evaluation alone.

use crate::base::error::Result;
use crate::eval::ground_truth::GroundTruth;
use crate::robot::RobotModel;
use crate::robot::interface::RobotInterface;
use crate::sim::Simulator;

/// What a run drives.
pub trait Robot: RobotInterface {
    /// Moves on: the twin steps its physics once; a robot over the network
    /// waits, briefly, for what it sends next. An error ends the run.
    fn advance(&mut self) -> Result<()>;

    /// The robot's model: mounts, footprint, limits.
    fn model(&self) -> &RobotModel;

    /// The true state, where one exists (the twin, a served twin's truth
    /// topic, a recording's): for evaluation and display only.
    fn truth(&self) -> Option<GroundTruth>;

    /// Stops the robot (zero velocity, and time for it to leave).
    fn stop(&mut self) {
        self.send_command(crate::msg::Twist::default());
    }

    /// Whether the robot has nothing more to send: a recording played to
    /// its end. A live robot never has.
    fn played_out(&self) -> bool {
        false
    }

    /// What the link to the robot did, when there is one.
    fn link(&self) -> Option<crate::run::link::LinkReport> {
        None
    }

    /// The simulator, when this is the twin (obstacles, contacts, clearance).
    fn simulator(&self) -> Option<&Simulator> {
        None
    }

    /// The simulator, to act on.
    fn simulator_mut(&mut self) -> Option<&mut Simulator> {
        None
    }
}

impl Robot for Simulator {
    fn advance(&mut self) -> Result<()> {
        self.step();
        Ok(())
    }

    fn model(&self) -> &RobotModel {
        self.robot()
    }

    fn truth(&self) -> Option<GroundTruth> {
        Some(Simulator::truth(self).into())
    }

    fn simulator(&self) -> Option<&Simulator> {
        Some(self)
    }

    fn simulator_mut(&mut self) -> Option<&mut Simulator> {
        Some(self)
    }
}
