//! A recording as a [`Robot`]: the bag's sensor messages come out in stamp
//! order as the run's clock passes them, the mounts come from its
//! `/tf_static`, the truth (when the bag has a truth topic) from its true
//! poses; commands go nowhere. The clock steps as the scenario's physics
//! would, so a twin run's own bag gives the services the very batches of
//! messages, at the very instants, that the run gave them.

use crate::base::error::Result;
use crate::edges::bag::{Contents, Recorded, Stamped};
use crate::eval::ground_truth::GroundTruth;
use crate::msg::{Message, Time, Twist};
use crate::robot::interface::RobotInterface;
use crate::robot::{RobotModel, tf_mounts};
use crate::run::robot::Robot;

const SECOND_NS: u64 = 1_000_000_000;

/// The bag being played.
pub struct BagRobot {
    messages: Vec<Stamped>,
    next: usize,
    model: RobotModel,
    step_ns: u64,
    /// The bag's stamp of the run's zero: the whole second at or before its
    /// first stamp (0 for a twin's bag, whose clock starts there).
    t0_ns: u64,
    now_ns: u64,
    outbox: Vec<Message>,
    truth: Option<GroundTruth>,
    /// When the truth was last given, on the run's clock, ns.
    truth_ns: Option<u64>,
    mounts_from_bag: bool,
    commands: u64,
}

impl BagRobot {
    /// Plays `contents` on a clock that steps `step_ns`; `model` gives the
    /// mounts the bag's `/tf_static` does not.
    pub fn new(contents: Contents, mut model: RobotModel, step_ns: u64) -> BagRobot {
        let messages = contents.messages;
        let t0_ns = messages
            .first()
            .map_or(0, |m| m.stamp.nanos() / SECOND_NS * SECOND_NS);
        let mut mounts_from_bag = false;
        let mut truth = None;
        for m in &messages {
            match &m.item {
                Recorded::Mounts(tf) => mounts_from_bag |= tf_mounts::apply(&mut model, tf),
                // The start's truth, so that the run is evaluated from its first step.
                Recorded::Truth(p) if truth.is_none() => {
                    truth = Some(GroundTruth::after(None, p.pose.to_pose2(), [0.0; 3]))
                }
                _ => {}
            }
        }
        BagRobot {
            messages,
            next: 0,
            model,
            step_ns,
            t0_ns,
            now_ns: 0,
            outbox: Vec::new(),
            truth,
            truth_ns: None,
            mounts_from_bag,
            commands: 0,
        }
    }

    /// Whether the mounts came from the bag's `/tf_static`.
    pub fn mounts_from_bag(&self) -> bool {
        self.mounts_from_bag
    }

    /// How many velocity commands the services gave (and the bag ignored).
    pub fn commands(&self) -> u64 {
        self.commands
    }

    /// The bag's stamp of the run's zero, s.
    pub fn t0(&self) -> f64 {
        self.t0_ns as f64 * 1e-9
    }

    fn on_run_clock(&self, stamp: Time) -> u64 {
        stamp.nanos().saturating_sub(self.t0_ns)
    }
}

impl RobotInterface for BagRobot {
    fn now(&self) -> Time {
        Time::from_nanos(self.now_ns)
    }

    fn send_command(&mut self, _cmd: Twist) {
        self.commands += 1;
    }

    fn take_messages(&mut self, out: &mut Vec<Message>) {
        out.append(&mut self.outbox);
    }
}

impl Robot for BagRobot {
    fn advance(&mut self) -> Result<()> {
        self.now_ns += self.step_ns;
        while let Some(m) = self.messages.get(self.next) {
            let at = self.on_run_clock(m.stamp);
            if at > self.now_ns {
                break;
            }
            match &m.item {
                Recorded::Sensor(message) => {
                    let mut message = (**message).clone();
                    message.header_mut().stamp = Time::from_nanos(at);
                    self.outbox.push(message);
                }
                Recorded::Truth(p) => {
                    let pose = p.pose.to_pose2();
                    // A pose has no twist: the speeds since the last truth.
                    let speeds = match (self.truth, self.truth_ns) {
                        (Some(last), Some(t)) if at > t => {
                            let dt = (at - t) as f64 * 1e-9;
                            let step = last.pose.inverse().compose(&pose);
                            [step.x / dt, step.y / dt, step.yaw / dt]
                        }
                        _ => [0.0; 3],
                    };
                    self.truth = Some(GroundTruth::after(self.truth, pose, speeds));
                    self.truth_ns = Some(at);
                }
                Recorded::Mounts(_) => {}
            }
            self.next += 1;
        }
        Ok(())
    }

    fn model(&self) -> &RobotModel {
        &self.model
    }

    fn truth(&self) -> Option<GroundTruth> {
        self.truth
    }

    fn stop(&mut self) {}

    fn played_out(&self) -> bool {
        self.next >= self.messages.len()
    }
}
