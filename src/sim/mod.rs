//! The sim layer, the virtual entity: a rapier2d world with the robots in
//! it (one, or a fleet), each with its drive train and sensors ([`rig`]),
//! stepped at a fixed rate on one simulated clock, and the truth — the
//! world's true magnetic field ([`field`], [`true_world::TrueWorld`]) and
//! each robot's true state ([`TrueState`]). Services talk to it only through
//! [`RobotInterface`] (each robot of a fleet through its [`Member`]):
//! commands in, messages out. The services layer is its peer and neither
//! names the other; ground truth is for evaluation and never flows to them.

pub mod config;
pub mod drive;
pub mod field;
pub mod imu;
pub mod lidar;
pub mod magnetometer;
pub mod odometry;
pub mod physics;
pub mod rig;
pub mod schedule;
pub mod state;
pub mod true_world;

use config::{PhysicsConfig, SensorConfig};
use physics::Physics;
use rig::Rig;
pub use state::{ContactStats, TrueState};

use crate::base::bounds;
use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::base::shapes::Shape;
use crate::msg::{Message, Time, Twist};
use crate::robot::RobotModel;
use crate::robot::interface::RobotInterface;
use crate::sim::field::MagneticField;
use crate::sim::true_world::TrueWorld;

/// Checks physics and sensor `settings` against the bounds registry; a
/// value out of bounds is named after `prefix`.
fn check_settings(settings: &[(String, crate::base::leaves::Leaf)], prefix: &str) -> Result<()> {
    bounds::check(bounds::Source::Scenario, settings, &[]).map_err(|v| {
        Error::Request(format!(
            "{prefix}{}: {}",
            crate::base::error::display_field(&v.field),
            v.message
        ))
    })
}

/// A running simulation: the world's physics and field, and each robot in
/// it (robot 0 first).
pub struct Simulator {
    field: MagneticField,
    physics: Physics,
    rigs: Vec<Rig>,
    step_ns: u64,
    now_ns: u64,
}

impl Simulator {
    /// A robot at `start` in `world`, every noise stream seeded from `seed`.
    pub fn new(
        world: &TrueWorld,
        robot: &RobotModel,
        start: Pose2,
        physics_config: &PhysicsConfig,
        sensors: &SensorConfig,
        seed: u64,
    ) -> Result<Simulator> {
        let mut settings = crate::base::leaves::under("physics", physics_config);
        settings.extend(crate::base::leaves::under("sensors", sensors));
        check_settings(&settings, "")?;
        let step_ns = physics_config.step_ns().map_err(Error::Request)?;
        let physics = Physics::new(&world.shapes, robot, start, physics_config)?;
        let mut sim = Simulator {
            field: world.field.clone(),
            physics,
            rigs: Vec::new(),
            step_ns,
            now_ns: 0,
        };
        sim.rigs.push(Rig::new(robot, start, sensors, seed, ""));
        sim.sense(0);
        Ok(sim)
    }

    /// Adds another robot of a fleet at `start`, its sensors `sensors`, its
    /// noise streams seeded from `seed` apart from every other robot's by
    /// its `name` (its namespace, e.g. `tb3_1`); returns its index. The
    /// robots collide with each other and each one's LiDAR sees the others.
    pub fn add_robot(
        &mut self,
        name: &str,
        robot: &RobotModel,
        start: Pose2,
        sensors: &SensorConfig,
        seed: u64,
    ) -> Result<usize> {
        if name.is_empty() {
            return Err(Error::Request("a fleet's robot needs a name".into()));
        }
        if self.now_ns > 0 {
            return Err(Error::Request(format!(
                "robot {name}: a fleet's robots join before the first step"
            )));
        }
        let settings = crate::base::leaves::under("sensors", sensors);
        check_settings(&settings, &format!("robot {name}: "))?;
        let index = self.physics.add_robot(robot, start);
        self.rigs.push(Rig::new(robot, start, sensors, seed, name));
        self.sense(index);
        Ok(index)
    }

    /// How many robots the world holds.
    pub fn robot_count(&self) -> usize {
        self.rigs.len()
    }

    /// Advances the world by one physics step and lets every sensor sample.
    pub fn step(&mut self) {
        let dt = self.step_ns as f64 * 1e-9;
        let now = Time::from_nanos(self.now_ns);
        for (i, rig) in self.rigs.iter_mut().enumerate() {
            if rig.control.take_due(self.now_ns).is_some() {
                rig.drive.control_tick(now, &rig.robot);
            }
            rig.drive.advance_motors(dt, &rig.robot);
            let friction = rig.robot.params.contact.friction;
            let body = self.physics.robots()[i].body;
            rig.drive
                .apply_traction(&mut self.physics.world.bodies[body], dt, friction);
        }
        self.physics.world.step();
        self.now_ns += self.step_ns;
        for i in 0..self.rigs.len() {
            let pose = self.physics.robot_pose(i);
            let body = &self.physics.world.bodies[self.physics.robots()[i].body];
            self.rigs[i].update_truth(pose, body);
            let contact = self.physics.robot_contact(i);
            self.rigs[i].contacts.record(contact);
            self.sense(i);
        }
    }

    /// Steps until the clock reaches `seconds` (passing it by less than a step).
    pub fn run_until(&mut self, seconds: f64) {
        let end = (seconds * 1e9).round() as u64;
        while self.now_ns < end {
            self.step();
        }
    }

    /// Every sensor of robot `i` whose instant has come samples the world as
    /// it is now.
    fn sense(&mut self, i: usize) {
        self.rigs[i].sense(self.now_ns, i, &self.physics, &self.field);
    }

    /// Simulated time, seconds.
    pub fn seconds(&self) -> f64 {
        self.now_ns as f64 * 1e-9
    }

    /// Robot `i`'s rig (0: the first robot), for its truth and state.
    pub fn rig(&self, i: usize) -> &Rig {
        &self.rigs[i]
    }

    /// The first robot's true state now (evaluation only).
    pub fn truth(&self) -> TrueState {
        self.rigs[0].truth
    }

    /// The first robot's contact statistics so far.
    pub fn contacts(&self) -> ContactStats {
        self.rigs[0].contacts
    }

    /// Distance the first robot truly travelled, m.
    pub fn distance_travelled(&self) -> f64 {
        self.rigs[0].truth.distance
    }

    /// The first robot's wheels' speeds (rad/s) and turned angles (rad),
    /// left then right.
    pub fn wheels(&self) -> [drive::Wheel; 2] {
        self.rigs[0].drive.wheels
    }

    /// The first robot's current gyro bias, rad/s (evaluation only).
    pub fn gyro_bias(&self) -> f64 {
        self.rigs[0].imu.bias()
    }

    /// The field the first robot's magnetometer would read now without
    /// noise or offsets, tesla (evaluation only).
    pub fn ideal_magnetometer(&self) -> nalgebra::Vector3<f64> {
        let rig = &self.rigs[0];
        rig.magnetometer.ideal_reading(&rig.truth.pose, &self.field)
    }

    /// The physics state, for queries in tests and tools.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The first robot's model.
    pub fn robot(&self) -> &RobotModel {
        &self.rigs[0].robot
    }

    /// Places (or replaces) a kinematic obstacle.
    pub fn place_obstacle(&mut self, name: &str, shape: &Shape, pose: Pose2) -> Result<()> {
        self.physics.place_obstacle(name, shape, pose)
    }

    /// Moves a kinematic obstacle to `pose` during the next step.
    pub fn move_obstacle(&mut self, name: &str, pose: Pose2) -> Result<()> {
        self.physics.move_obstacle(name, pose)
    }

    /// Removes a kinematic obstacle; returns whether there was one.
    pub fn remove_obstacle(&mut self, name: &str) -> bool {
        self.physics.remove_obstacle(name)
    }

    /// Robot `i` of the fleet as a [`RobotInterface`]: its commands and
    /// messages alone, on the world's clock.
    pub fn member(&mut self, i: usize) -> Member<'_> {
        Member {
            sim: self,
            index: i,
        }
    }
}

/// One robot of a running simulation, as the services see a robot.
pub struct Member<'a> {
    sim: &'a mut Simulator,
    index: usize,
}

impl RobotInterface for Member<'_> {
    fn now(&self) -> Time {
        Time::from_nanos(self.sim.now_ns)
    }

    fn send_command(&mut self, cmd: Twist) {
        let now = Time::from_nanos(self.sim.now_ns);
        self.sim.rigs[self.index].drive.command(cmd, now);
    }

    fn take_messages(&mut self, out: &mut Vec<Message>) {
        out.append(&mut self.sim.rigs[self.index].outbox);
    }
}

impl RobotInterface for Simulator {
    fn now(&self) -> Time {
        Time::from_nanos(self.now_ns)
    }

    fn send_command(&mut self, cmd: Twist) {
        self.member(0).send_command(cmd);
    }

    fn take_messages(&mut self, out: &mut Vec<Message>) {
        self.member(0).take_messages(out);
    }
}
