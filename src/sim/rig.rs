//! One robot in the simulated world: its model, drive train, sensors and
//! their schedules, its true state and contacts, and the messages it has
//! published since the services last took them. The world ([`super`])
//! steps every rig against one physics world and one field.

use rapier2d::prelude::RigidBody;

use crate::base::noise::NoiseStream;
use crate::base::pose::Pose2;
use crate::msg::Message;
use crate::robot::RobotModel;
use crate::sim::config::SensorConfig;
use crate::sim::drive::DriveTrain;
use crate::sim::field::MagneticField;
use crate::sim::imu::{ImuSensor, Motion};
use crate::sim::lidar::Lidar;
use crate::sim::magnetometer::Magnetometer;
use crate::sim::odometry::{self, FirmwareOdometry};
use crate::sim::physics::Physics;
use crate::sim::schedule::Schedule;
use crate::sim::state::{ContactStats, TrueState};

/// One robot's drive train, sensors, truth and outbox.
pub struct Rig {
    /// The robot's model.
    pub robot: RobotModel,
    pub(super) drive: DriveTrain,
    lidar: Lidar,
    pub(super) imu: ImuSensor,
    pub(super) magnetometer: Magnetometer,
    odometry: FirmwareOdometry,
    pub(super) control: Schedule,
    imu_schedule: Schedule,
    odom_schedule: Schedule,
    mag_schedule: Schedule,
    imu_yaw: f64,
    last_imu_point_velocity: Option<(u64, [f64; 2])>,
    pub(super) truth: TrueState,
    pub(super) contacts: ContactStats,
    pub(super) outbox: Vec<Message>,
}

impl Rig {
    /// A rig for `robot` at `start` with `sensors`, its noise streams seeded
    /// from `seed` under `name` (empty for the first robot, whose streams
    /// keep their plain names, so a one-robot run is unchanged).
    pub fn new(
        robot: &RobotModel,
        start: Pose2,
        sensors: &SensorConfig,
        seed: u64,
        name: &str,
    ) -> Rig {
        let stream = |sensor: &str| {
            if name.is_empty() {
                NoiseStream::new(seed, sensor)
            } else {
                NoiseStream::new(seed, &format!("{name}/{sensor}"))
            }
        };
        Rig {
            robot: robot.clone(),
            drive: DriveTrain::new(robot, robot.caster_x),
            lidar: Lidar::new(&sensors.lidar, robot.scan_mount, stream("lidar")),
            imu: ImuSensor::new(
                &sensors.imu,
                sensors.odometry_errors().gyro_scale_error,
                stream("imu"),
            ),
            magnetometer: Magnetometer::new(
                &sensors.magnetometer,
                robot.mag_mount,
                stream("magnetometer"),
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
            imu_yaw: 0.0,
            last_imu_point_velocity: None,
            truth: TrueState {
                pose: start,
                ..TrueState::default()
            },
            contacts: ContactStats::default(),
            outbox: Vec::new(),
        }
    }

    /// The true state now (evaluation only).
    pub fn truth(&self) -> TrueState {
        self.truth
    }

    /// Contact statistics so far.
    pub fn contacts(&self) -> ContactStats {
        self.contacts
    }

    /// The truth after a physics step: the body's `pose`, its velocity.
    pub(super) fn update_truth(&mut self, pose: Pose2, body: &RigidBody) {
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

    /// The velocity of the IMU's point on `body` now, map frame, m/s.
    fn imu_point_velocity(&self, body: &RigidBody) -> [f64; 2] {
        let pose = self.truth.pose;
        let (px, py) = pose.transform_point(self.robot.imu_mount.x, self.robot.imu_mount.y);
        let v = body.velocity_at_point(rapier2d::prelude::Vector::new(px as f32, py as f32));
        [v.x as f64, v.y as f64]
    }

    /// Every sensor whose instant has come samples the world as it is now
    /// (`index`: this robot's body in `physics`, which its LiDAR does not
    /// see).
    pub(super) fn sense(
        &mut self,
        now_ns: u64,
        index: usize,
        physics: &Physics,
        field: &MagneticField,
    ) {
        let pose = self.truth.pose;
        if let Some(scan) = self.lidar.sample(now_ns, &pose, physics, index) {
            self.outbox.push(Message::Scan(scan));
        }
        if self.imu_schedule.take_due(now_ns).is_some() {
            let body = &physics.world.bodies[physics.robots()[index].body];
            let motion = self.imu_motion(now_ns, self.imu_point_velocity(body));
            let imu = self.imu.sample(now_ns, motion);
            self.imu_yaw = imu.orientation.yaw();
            self.outbox.push(Message::Imu(imu));
        }
        if self.odom_schedule.take_due(now_ns).is_some() {
            let tpr = self.robot.params.motor.encoder_ticks;
            let ticks = self.drive.wheels.map(|w| odometry::ticks(w.angle, tpr));
            let (odom, joints) = self.odometry.update(now_ns, ticks, self.imu_yaw);
            self.outbox.push(Message::Odom(Box::new(odom)));
            self.outbox.push(Message::Joints(joints));
        }
        if self.mag_schedule.take_due(now_ns).is_some() {
            let max = self.robot.params.motor.max_wheel_speed;
            let load = self.drive.wheels.map(|w| (w.speed / max).clamp(-1.0, 1.0));
            let reading = self.magnetometer.sample(now_ns, &pose, field, load);
            self.outbox.push(Message::Mag(reading));
        }
    }

    /// The IMU point's acceleration from its velocity change since the last
    /// sample, `v` its velocity now.
    fn imu_motion(&mut self, now_ns: u64, v: [f64; 2]) -> Motion {
        let accel_world = match self.last_imu_point_velocity {
            Some((t, v0)) if now_ns > t => {
                let dt = (now_ns - t) as f64 * 1e-9;
                [(v[0] - v0[0]) / dt, (v[1] - v0[1]) / dt]
            }
            _ => [0.0, 0.0],
        };
        self.last_imu_point_velocity = Some((now_ns, v));
        let (s, c) = self.truth.pose.yaw.sin_cos();
        Motion {
            yaw_rate: self.truth.angular,
            acceleration: [
                c * accel_world[0] + s * accel_world[1],
                -s * accel_world[0] + c * accel_world[1],
            ],
        }
    }
}
