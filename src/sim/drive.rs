//! The drive train: the firmware's command handling, the two velocity-
//! controlled wheels (Dynamixel loop), and the wheel–floor traction that
//! pushes the body.
//!
//! The XM430 stalls at about 3 N·m at the output (facts §2.2), i.e. ~90 N at
//! a 0.033 m rim, far above the μ·N ≈ 5 N a wheel can transmit. So the motor
//! always wins against the floor: each wheel follows its own velocity loop,
//! and the floor answers with a traction force that saturates at μ·N. That
//! force is what drives the body; when it saturates, the wheel slips and the
//! encoders keep counting.

use rapier2d::prelude::*;

use crate::msg::{Time, Twist};
use crate::robot::RobotModel;

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.80665;

/// Gauss–Seidel sweeps of the traction solve (4 coupled scalar constraints).
const TRACTION_SWEEPS: usize = 6;

/// The firmware's view of `/cmd_vel`: quantised, clamped, timed out.
#[derive(Debug, Clone, Default)]
pub struct Firmware {
    command: Twist,
    command_time: Option<Time>,
}

/// One driven wheel: its speed, its target, and the angle it has turned.
#[derive(Debug, Clone, Copy, Default)]
pub struct Wheel {
    /// Angular speed, rad/s (positive rolls forward).
    pub speed: f64,
    /// The speed the velocity loop is driving towards, rad/s.
    pub target: f64,
    /// Angle turned since the start, rad (what the encoder sees).
    pub angle: f64,
}

/// Both wheels and the parameters that move them.
#[derive(Debug, Clone)]
pub struct DriveTrain {
    /// Left then right.
    pub wheels: [Wheel; 2],
    firmware: Firmware,
    radius: f64,
    half_separation: f64,
    load_per_wheel: f64,
}

impl DriveTrain {
    /// A drive train at rest for `robot`.
    pub fn new(robot: &RobotModel, caster_x: f64) -> DriveTrain {
        let load = robot.mass * GRAVITY * robot.wheel_load_fraction(caster_x) / 2.0;
        DriveTrain {
            wheels: [Wheel::default(); 2],
            firmware: Firmware::default(),
            radius: robot.wheel_radius,
            half_separation: robot.wheel_separation / 2.0,
            load_per_wheel: load,
        }
    }

    /// A `/cmd_vel` arrives at `now`.
    pub fn command(&mut self, cmd: Twist, now: Time) {
        self.firmware.command = cmd;
        self.firmware.command_time = Some(now);
    }

    /// One tick of the firmware's motor control loop: the latest command,
    /// quantised to the host's int32 × 100 (rounded), clamped to the limits and
    /// zeroed when older than the timeout, split into wheel targets.
    pub fn control_tick(&mut self, now: Time, robot: &RobotModel) {
        let p = &robot.params.drive;
        let fresh = self
            .firmware
            .command_time
            .is_some_and(|t| now.seconds() - t.seconds() <= p.command_timeout);
        let (v, w) = if fresh {
            let quantise =
                |x: f64, step: f64, max: f64| ((x / step).round() * step).clamp(-max, max);
            let v = quantise(self.firmware.command.linear.x, p.linear_step, p.max_linear);
            let w = quantise(
                self.firmware.command.angular.z,
                p.angular_step,
                p.max_angular,
            );
            if v.is_finite() && w.is_finite() {
                (v, w)
            } else {
                (0.0, 0.0)
            }
        } else {
            (0.0, 0.0)
        };
        let half = p.firmware_wheel_separation / 2.0;
        let max = robot.params.motor.max_wheel_speed;
        self.wheels[0].target = ((v - w * half) / self.radius).clamp(-max, max);
        self.wheels[1].target = ((v + w * half) / self.radius).clamp(-max, max);
    }

    /// Advances both velocity loops by `dt`: an exact first-order step towards
    /// the target, limited by the rim acceleration; and turns the wheels.
    pub fn advance_motors(&mut self, dt: f64, robot: &RobotModel) {
        let m = &robot.params.motor;
        let blend = 1.0 - (-dt / m.velocity_time_constant).exp();
        let max_change = m.max_rim_acceleration / self.radius * dt;
        for wheel in &mut self.wheels {
            let change = ((wheel.target - wheel.speed) * blend).clamp(-max_change, max_change);
            wheel.speed += change;
            wheel.angle += wheel.speed * dt;
        }
    }

    /// Sets the traction forces of both wheels on the body for the next step.
    ///
    /// The force at each contact point is the one that would bring the contact
    /// point's velocity to the rim's (longitudinal) and to zero (lateral) within
    /// `dt` — rigid rolling, solved for both wheels together by Gauss–Seidel —
    /// saturated on the friction circle μ·N. Stable at any step size, unlike a
    /// stiff slip-velocity spring.
    pub fn apply_traction(&self, body: &mut RigidBody, dt: f64, friction: f64) {
        let pose = body.position();
        // The rotation is stored as (cos, sin): no angle round trip needed.
        let (c, s) = (pose.rotation.re as f64, pose.rotation.im as f64);
        let forward = [c, s];
        let lateral = [-s, c];
        let com = body.center_of_mass();
        let (com_x, com_y) = (com.x as f64, com.y as f64);
        let mass = body.mass() as f64;
        let inv_inertia = body.mass_properties().effective_world_inv_inertia as f64;
        let mut v = [body.linvel().x as f64, body.linvel().y as f64];
        let mut w = body.angvel() as f64;
        let origin = [pose.translation.x as f64, pose.translation.y as f64];
        let sides = [self.half_separation, -self.half_separation];
        let mut contact = [[0.0; 2]; 2];
        let mut arm = [[0.0; 2]; 2];
        for i in 0..2 {
            contact[i] = [
                origin[0] + lateral[0] * sides[i],
                origin[1] + lateral[1] * sides[i],
            ];
            arm[i] = [contact[i][0] - com_x, contact[i][1] - com_y];
        }
        let cross = |r: [f64; 2], d: [f64; 2]| r[0] * d[1] - r[1] * d[0];
        let effective =
            |r: [f64; 2], d: [f64; 2]| 1.0 / (1.0 / mass + cross(r, d).powi(2) * inv_inertia);
        let effective_mass = arm.map(|r| [effective(r, forward), effective(r, lateral)]);
        let limit = friction * self.load_per_wheel * dt;
        // Accumulated impulse per wheel in (forward, lateral) components.
        let mut impulse = [[0.0f64; 2]; 2];
        for _ in 0..TRACTION_SWEEPS {
            for i in 0..2 {
                let r = arm[i];
                let point_v = [v[0] - w * r[1], v[1] + w * r[0]];
                let rim = self.wheels[i].speed * self.radius;
                let slip_f = point_v[0] * forward[0] + point_v[1] * forward[1] - rim;
                let slip_l = point_v[0] * lateral[0] + point_v[1] * lateral[1];
                let mut next = [
                    impulse[i][0] - slip_f * effective_mass[i][0],
                    impulse[i][1] - slip_l * effective_mass[i][1],
                ];
                let size_sq = next[0] * next[0] + next[1] * next[1];
                if size_sq > limit * limit {
                    let size = size_sq.sqrt();
                    next = [next[0] * limit / size, next[1] * limit / size];
                }
                let delta = [next[0] - impulse[i][0], next[1] - impulse[i][1]];
                impulse[i] = next;
                let d = [
                    delta[0] * forward[0] + delta[1] * lateral[0],
                    delta[0] * forward[1] + delta[1] * lateral[1],
                ];
                v = [v[0] + d[0] / mass, v[1] + d[1] / mass];
                w += cross(r, d) * inv_inertia;
            }
        }
        body.reset_forces(false);
        body.reset_torques(false);
        for i in 0..2 {
            let f = [
                (impulse[i][0] * forward[0] + impulse[i][1] * lateral[0]) / dt,
                (impulse[i][0] * forward[1] + impulse[i][1] * lateral[1]) / dt,
            ];
            body.add_force_at_point(
                Vector::new(f[0] as f32, f[1] as f32),
                Vector::new(contact[i][0] as f32, contact[i][1] as f32),
                true,
            );
        }
    }
}
