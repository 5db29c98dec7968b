//! The drive physics against hand-computed expectations.

mod common;

use navtwin::base::pose::Pose2;
use navtwin::msg::{Message, Twist};
use navtwin::robot::interface::RobotInterface;
use navtwin::sim::Simulator;

/// Holds a command for `seconds`, re-sending it every 0.1 s as teleop does.
fn drive(sim: &mut Simulator, linear: f64, angular: f64, seconds: f64) {
    let end = sim.seconds() + seconds;
    while sim.seconds() < end - 1e-9 {
        sim.send_command(Twist::planar(linear, angular));
        sim.run_until((sim.seconds() + 0.1).min(end));
    }
}

#[test]
fn straight_drive_covers_speed_times_time_less_the_motor_lag() {
    let world = common::square_room(6.0);
    let mut sim = common::simulator(&world, Pose2::new(-2.0, 0.0, 0.0), 1);
    let tau = sim.robot().params.motor.velocity_time_constant;
    drive(&mut sim, 0.1, 0.0, 10.0);
    // First-order wheel response from rest: x(T) = v (T − τ (1 − e^(−T/τ))).
    let expected = 0.1 * (10.0 - tau * (1.0 - (-10.0f64 / tau).exp()));
    let travelled = sim.truth().pose.x + 2.0;
    assert!(
        (travelled - expected).abs() < 0.02 * expected,
        "travelled {travelled}, expected {expected}"
    );
    assert!(sim.truth().pose.y.abs() < 0.005);
}

#[test]
fn turning_in_place_at_half_a_radian_per_second_for_four_pi_seconds_is_one_turn() {
    let world = common::square_room(6.0);
    let mut sim = common::simulator(&world, Pose2::default(), 2);
    let tau = sim.robot().params.motor.velocity_time_constant;
    let mut turned = 0.0;
    let mut last = 0.0;
    let end = 4.0 * std::f64::consts::PI;
    while sim.seconds() < end - 1e-9 {
        sim.send_command(Twist::planar(0.0, 0.5));
        sim.run_until((sim.seconds() + 0.05).min(end));
        let yaw = sim.truth().pose.yaw;
        turned += navtwin::base::pose::angle_diff(yaw, last);
        last = yaw;
    }
    // Wheel speeds come from the firmware's 0.287 m separation, the body turns
    // about the URDF's 0.288 m one: ω_body = ω · 0.287 / 0.288.
    let robot = sim.robot();
    let ratio = robot.params.drive.firmware_wheel_separation / robot.wheel_separation;
    let expected = 0.5 * ratio * (end - tau * (1.0 - (-end / tau).exp()));
    let tau_turn = std::f64::consts::TAU;
    assert!(
        (turned - expected).abs() < 0.02 * tau_turn,
        "turned {turned}, expected {expected}"
    );
    assert!(sim.truth().pose.x.abs() < 0.01 && sim.truth().pose.y.abs() < 0.01);
}

#[test]
fn braking_takes_a_finite_distance() {
    let world = common::square_room(6.0);
    let mut sim = common::simulator(&world, Pose2::new(-2.0, 0.0, 0.0), 3);
    drive(&mut sim, 0.26, 0.0, 3.0);
    let at_stop = sim.truth().pose.x;
    drive(&mut sim, 0.0, 0.0, 1.0);
    let braking = sim.truth().pose.x - at_stop;
    assert!(
        braking > 0.005 && braking < 0.05,
        "braking distance {braking}"
    );
    assert!(sim.truth().linear.abs() < 1e-3);
}

#[test]
fn stale_commands_stop_the_robot_after_half_a_second() {
    let world = common::square_room(6.0);
    let mut sim = common::simulator(&world, Pose2::new(-2.0, 0.0, 0.0), 4);
    sim.send_command(Twist::planar(0.1, 0.0));
    sim.run_until(2.0);
    let x = sim.truth().pose.x + 2.0;
    // 0.5 s of command plus one control tick, then the wheels spin down.
    assert!(x > 0.04 && x < 0.06, "moved {x}");
    assert!(sim.truth().linear.abs() < 1e-3);
}

#[test]
fn driven_into_a_wall_it_stops_there_and_the_wheels_slip() {
    let world = common::square_room(2.0);
    let mut sim = common::simulator(&world, Pose2::new(0.0, 0.0, 0.0), 5);
    let mut worst: f64 = 0.0;
    let mut odom_distance = 0.0;
    let mut messages = Vec::new();
    while sim.seconds() < 30.0 {
        sim.send_command(Twist::planar(0.26, 0.0));
        sim.run_until(sim.seconds() + 0.1);
        worst = worst.max(sim.contacts().max_penetration);
        sim.take_messages(&mut messages);
        for m in messages.drain(..) {
            if let Message::Odom(o) = m {
                odom_distance = o.pose.pose.position.x;
            }
        }
    }
    let front = sim.robot().footprint.max_x;
    let x = sim.truth().pose.x;
    assert!(
        x + front < 1.0 + 0.01,
        "front at {} passes the wall at 1.0",
        x + front
    );
    assert!(x + front > 0.98, "robot stopped short at {}", x + front);
    assert!(worst < 0.01, "overlap {worst}");
    assert!(sim.contacts().collisions >= 1);
    assert!(
        odom_distance > 2.0 * sim.distance_travelled(),
        "odometry {odom_distance}, true {}",
        sim.distance_travelled()
    );
}
