//! The sim layer, the virtual entity: a rapier2d world with the robot, its
//! drive train and sensors, stepped at a fixed rate on one simulated clock,
//! and the truth — the world's true magnetic field ([`field`],
//! [`true_world::TrueWorld`]) and the robot's true state ([`TrueState`]).
//! Services talk to it only through [`RobotInterface`]: commands in,
//! messages out. The services layer is its peer and neither names the
//! other; ground truth is for evaluation and never flows to them.

pub mod config;
pub mod drive;
pub mod field;
pub mod imu;
pub mod lidar;
pub mod magnetometer;
pub mod odometry;
pub mod physics;
pub mod schedule;
pub mod true_world;

use config::{PhysicsConfig, SensorConfig};
use drive::DriveTrain;
use imu::{ImuSensor, Motion};
use lidar::Lidar;
use magnetometer::Magnetometer;
use odometry::FirmwareOdometry;
use physics::Physics;
use schedule::Schedule;

use crate::base::bounds;
use crate::base::error::{Error, Result};
use crate::base::noise::NoiseStream;
use crate::base::pose::Pose2;
use crate::base::shapes::Shape;
use crate::msg::{Message, Time, Twist};
use crate::robot::RobotModel;
use crate::robot::interface::RobotInterface;
use crate::sim::field::MagneticField;
use crate::sim::true_world::TrueWorld;

/// The true state of the robot, for evaluation only.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrueState {
    /// `base_footprint` in the map frame.
    pub pose: Pose2,
    /// Forward speed of `base_footprint`, m/s.
    pub linear: f64,
    /// Sideways speed of `base_footprint`, m/s (slip).
    pub lateral: f64,
    /// Yaw rate, rad/s.
    pub angular: f64,
    /// Distance truly travelled since the start, m.
    pub distance: f64,
}

/// Contact bookkeeping of the robot with walls and obstacles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactStats {
    /// Number of times the robot came into contact.
    pub collisions: u32,
    /// Whether it touches something now.
    pub touching: bool,
    /// Deepest overlap seen so far, m.
    pub max_penetration: f64,
}

/// A running simulation.
pub struct Simulator {
    robot: RobotModel,
    field: MagneticField,
    physics: Physics,
    drive: DriveTrain,
    lidar: Lidar,
    imu: ImuSensor,
    magnetometer: Magnetometer,
    odometry: FirmwareOdometry,
    control: Schedule,
    imu_schedule: Schedule,
    odom_schedule: Schedule,
    mag_schedule: Schedule,
    step_ns: u64,
    now_ns: u64,
    imu_yaw: f64,
    last_imu_point_velocity: Option<(u64, [f64; 2])>,
    truth: TrueState,
    contacts: ContactStats,
    outbox: Vec<Message>,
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
        bounds::check(bounds::Source::Scenario, &settings, &[]).map_err(|v| {
            Error::Request(format!(
                "{}: {}",
                crate::base::error::display_field(&v.field),
                v.message
            ))
        })?;
        let step_ns = physics_config.step_ns().map_err(Error::Request)?;
        let physics = Physics::new(&world.shapes, robot, start, physics_config)?;
        let mut sim = Simulator {
            robot: robot.clone(),
            field: world.field.clone(),
            drive: DriveTrain::new(robot, robot.caster_x),
            lidar: Lidar::new(
                &sensors.lidar,
                robot.scan_mount,
                NoiseStream::new(seed, "lidar"),
            ),
            imu: ImuSensor::new(
                &sensors.imu,
                sensors.odometry_errors().gyro_scale_error,
                NoiseStream::new(seed, "imu"),
            ),
            magnetometer: Magnetometer::new(
                &sensors.magnetometer,
                robot.mag_mount,
                NoiseStream::new(seed, "magnetometer"),
            ),
            odometry: FirmwareOdometry::new(
                robot.wheel_radius,
                robot.params.drive.firmware_wheel_separation,
                robot.params.motor.encoder_ticks,
                sensors.odometry.heading,
                sensors.odometry_errors(),
            ),
            control: Schedule::new(robot.params.drive.control_rate),
            imu_schedule: Schedule::new(sensors.imu.rate),
            odom_schedule: Schedule::new(sensors.odometry.rate),
            mag_schedule: Schedule::new(sensors.magnetometer.rate),
            step_ns,
            now_ns: 0,
            imu_yaw: 0.0,
            last_imu_point_velocity: None,
            truth: TrueState {
                pose: start,
                ..TrueState::default()
            },
            contacts: ContactStats::default(),
            outbox: Vec::new(),
            physics,
        };
        sim.sense();
        Ok(sim)
    }

    /// Advances the world by one physics step and lets every sensor sample.
    pub fn step(&mut self) {
        let dt = self.step_ns as f64 * 1e-9;
        let now = Time::from_nanos(self.now_ns);
        if self.control.take_due(self.now_ns).is_some() {
            self.drive.control_tick(now, &self.robot);
        }
        self.drive.advance_motors(dt, &self.robot);
        let body = &mut self.physics.world.bodies[self.physics.robot];
        self.drive
            .apply_traction(body, dt, self.robot.params.contact.friction);
        self.physics.world.step();
        self.now_ns += self.step_ns;
        self.update_truth();
        let (touching, depth) = self.physics.robot_contact();
        if touching && !self.contacts.touching {
            self.contacts.collisions += 1;
        }
        self.contacts.touching = touching;
        self.contacts.max_penetration = self.contacts.max_penetration.max(depth);
        self.sense();
    }

    /// Steps until the clock reaches `seconds` (passing it by less than a step).
    pub fn run_until(&mut self, seconds: f64) {
        let end = (seconds * 1e9).round() as u64;
        while self.now_ns < end {
            self.step();
        }
    }

    fn update_truth(&mut self) {
        let body = &self.physics.world.bodies[self.physics.robot];
        let pose = self.physics.robot_pose();
        let origin = body.position().translation;
        let v = body.velocity_at_point(origin);
        let (s, c) = pose.yaw.sin_cos();
        let (vx, vy) = (v.x as f64, v.y as f64);
        self.truth = TrueState {
            linear: c * vx + s * vy,
            lateral: -s * vx + c * vy,
            angular: body.angvel() as f64,
            distance: self.truth.distance + pose.distance(&self.truth.pose),
            pose,
        };
    }

    /// Every sensor whose instant has come samples the world as it is now.
    fn sense(&mut self) {
        let pose = self.truth.pose;
        if let Some(scan) = self.lidar.sample(self.now_ns, &pose, &self.physics) {
            self.outbox.push(Message::Scan(scan));
        }
        if self.imu_schedule.take_due(self.now_ns).is_some() {
            let motion = self.imu_motion();
            let imu = self.imu.sample(self.now_ns, motion);
            self.imu_yaw = imu.orientation.yaw();
            self.outbox.push(Message::Imu(imu));
        }
        if self.odom_schedule.take_due(self.now_ns).is_some() {
            let tpr = self.robot.params.motor.encoder_ticks;
            let ticks = self.drive.wheels.map(|w| odometry::ticks(w.angle, tpr));
            let (odom, joints) = self.odometry.update(self.now_ns, ticks, self.imu_yaw);
            self.outbox.push(Message::Odom(Box::new(odom)));
            self.outbox.push(Message::Joints(joints));
        }
        if self.mag_schedule.take_due(self.now_ns).is_some() {
            let max = self.robot.params.motor.max_wheel_speed;
            let load = self.drive.wheels.map(|w| (w.speed / max).clamp(-1.0, 1.0));
            let reading = self
                .magnetometer
                .sample(self.now_ns, &pose, &self.field, load);
            self.outbox.push(Message::Mag(reading));
        }
    }

    /// The IMU point's acceleration from its velocity change since the last sample.
    fn imu_motion(&mut self) -> Motion {
        let body = &self.physics.world.bodies[self.physics.robot];
        let pose = self.truth.pose;
        let (px, py) = pose.transform_point(self.robot.imu_mount.x, self.robot.imu_mount.y);
        let v = body.velocity_at_point(rapier2d::prelude::Vector::new(px as f32, py as f32));
        let v = [v.x as f64, v.y as f64];
        let accel_world = match self.last_imu_point_velocity {
            Some((t, v0)) if self.now_ns > t => {
                let dt = (self.now_ns - t) as f64 * 1e-9;
                [(v[0] - v0[0]) / dt, (v[1] - v0[1]) / dt]
            }
            _ => [0.0, 0.0],
        };
        self.last_imu_point_velocity = Some((self.now_ns, v));
        let (s, c) = pose.yaw.sin_cos();
        Motion {
            yaw_rate: self.truth.angular,
            acceleration: [
                c * accel_world[0] + s * accel_world[1],
                -s * accel_world[0] + c * accel_world[1],
            ],
        }
    }

    /// Simulated time, seconds.
    pub fn seconds(&self) -> f64 {
        self.now_ns as f64 * 1e-9
    }

    /// The true state now (evaluation only).
    pub fn truth(&self) -> TrueState {
        self.truth
    }

    /// Contact statistics so far.
    pub fn contacts(&self) -> ContactStats {
        self.contacts
    }

    /// Distance the robot truly travelled, m.
    pub fn distance_travelled(&self) -> f64 {
        self.truth.distance
    }

    /// The wheels' speeds (rad/s) and turned angles (rad), left then right.
    pub fn wheels(&self) -> [drive::Wheel; 2] {
        self.drive.wheels
    }

    /// The current gyro bias, rad/s (evaluation only).
    pub fn gyro_bias(&self) -> f64 {
        self.imu.bias()
    }

    /// The field the magnetometer would read now without noise or offsets, tesla
    /// (evaluation only).
    pub fn ideal_magnetometer(&self) -> nalgebra::Vector3<f64> {
        self.magnetometer
            .ideal_reading(&self.truth.pose, &self.field)
    }

    /// The physics state, for queries in tests and tools.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The robot model this simulation runs.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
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
}

impl RobotInterface for Simulator {
    fn now(&self) -> Time {
        Time::from_nanos(self.now_ns)
    }

    fn send_command(&mut self, cmd: Twist) {
        self.drive.command(cmd, Time::from_nanos(self.now_ns));
    }

    fn take_messages(&mut self, out: &mut Vec<Message>) {
        out.append(&mut self.outbox);
    }
}
