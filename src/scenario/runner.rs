//! Runs a scenario headless, as fast as it can: loads the world and the robot,
//! plays the timeline into the simulator through [`RobotInterface`], and
//! reports.

use std::path::Path;
use std::time::Instant;

use super::log::Logger;
use super::mission::Mission;
use super::observe::{RunObserver, RunView};
use super::report::{MessageCounts, PoseError, Report, Timing};
use super::track::{Recording, TrackRecorder};
use super::{Action, Scenario};
use crate::error::{Error, Result};
use crate::interface::RobotInterface;
use crate::msg::{Message, Twist};
use crate::pose::Pose2;
use crate::robot::RobotModel;
use crate::sim::Simulator;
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
    let mut logger = log_dir.map(Logger::create).transpose()?;
    let mut track = TrackRecorder::default();
    let mut observers: Vec<&mut dyn RunObserver> = vec![&mut track];
    if let Some(l) = logger.as_mut() {
        observers.push(l);
    }
    for o in others.iter_mut() {
        observers.push(&mut **o);
    }
    let report = run_observed(scenario, &mut observers)?;
    drop(observers);
    Ok((report, track.recording))
}

/// Runs `scenario`, showing every step to each observer.
pub fn run_observed(scenario: &Scenario, observers: &mut [&mut dyn RunObserver]) -> Result<Report> {
    let world = World::load(&scenario.world)?;
    let robot = RobotModel::load(&scenario.robot)?;
    let start = super::preflight::check(scenario, &world, &robot)?;
    let mut sim = Simulator::new(
        &world,
        &robot,
        start,
        &scenario.physics,
        &scenario.sensors,
        scenario.seed,
    )
    .map_err(|e| Error::invalid(&scenario.path, "physics/sensors", e.to_string()))?;
    let mut mission = if scenario.drives() {
        Some(Mission::new(scenario, &world, &robot, start)?)
    } else {
        None
    };
    let mut next_clearance = 0.0;
    let mut left_world = None;

    let wall = Instant::now();
    let mut counts = MessageCounts::default();
    let mut last_odom = Pose2::default();
    let mut odom_distance = 0.0;
    let mut held: Option<Twist> = None;
    let mut next_send = 0.0;
    let mut next_event = 0;
    let mut inbox = Vec::new();
    // What the observers see now (a macro: the view borrows what the loop mutates).
    macro_rules! view {
        ($mission:expr) => {
            RunView {
                scenario,
                world: &world,
                sim: &sim,
                mission: $mission,
                odometry: start.compose(&last_odom),
            }
        };
    }
    for o in observers.iter_mut() {
        o.begin(&view!(mission.as_ref()))?;
    }
    while sim.seconds() < scenario.duration - 1e-9 {
        if let Some(signal) = crate::interrupt::requested() {
            return Err(Error::Interrupted(signal));
        }
        let now = sim.seconds();
        while let Some(event) = scenario
            .timeline
            .get(next_event)
            .filter(|e| e.at <= now + 1e-9)
        {
            if let Some(m) = mission.as_mut() {
                m.apply(&event.action, sim.now(), &world).map_err(|e| {
                    Error::invalid(
                        &scenario.path,
                        format!("timeline[{next_event}]"),
                        e.to_string(),
                    )
                })?;
            }
            apply(&mut sim, &event.action, &mut held, scenario, next_event)?;
            for o in observers.iter_mut() {
                o.action(&view!(mission.as_ref()), &event.action)?;
            }
            next_send = now;
            next_event += 1;
        }
        if let Some(cmd) = held.filter(|_| now >= next_send - 1e-9) {
            sim.send_command(cmd);
            for o in observers.iter_mut() {
                o.command(now, &cmd)?;
            }
            next_send = now + RESEND_PERIOD;
        }
        sim.step();
        let at = sim.truth().pose;
        if !world.bounds.contains(at.x, at.y) {
            left_world = Some(super::expect::left_world(sim.seconds(), at.x, at.y));
            break;
        }
        sim.take_messages(&mut inbox);
        let mut tick = false;
        if let Some(mission) = mission.as_mut() {
            for m in &inbox {
                tick |= mission.on_message(m)?;
            }
            if tick {
                let cmd =
                    mission.tick(sim.now(), &world, &sim.truth(), sim.distance_travelled())?;
                sim.send_command(cmd);
                for o in observers.iter_mut() {
                    o.command(sim.seconds(), &cmd)?;
                }
            }
            if sim.seconds() >= next_clearance {
                mission.clearance(sim.physics().clearance(1.0));
                next_clearance += 0.1;
            }
        }
        for m in &inbox {
            match m {
                Message::Scan(_) => counts.scan += 1,
                Message::Odom(o) => {
                    counts.odom += 1;
                    let p = o.pose.pose.to_pose2();
                    odom_distance += p.distance(&last_odom);
                    last_odom = p;
                }
                Message::Imu(_) => counts.imu += 1,
                Message::Mag(_) => counts.magnetic_field += 1,
                Message::Joints(_) => counts.joint_states += 1,
            }
        }
        for o in observers.iter_mut() {
            o.step(&view!(mission.as_ref()), &inbox)?;
        }
        inbox.clear();
    }
    if let Some(m) = mission.as_mut() {
        m.solve_map()?;
    }
    for o in observers.iter_mut() {
        o.last_step(&view!(mission.as_ref()))?;
    }
    let wall_s = wall.elapsed().as_secs_f64();

    let truth = sim.truth().pose;
    let odometry = start.compose(&last_odom);
    let contacts = sim.contacts();
    let filter_update_ms = mission.as_ref().and_then(Mission::filter_update_ms);
    let map_solves = mission
        .as_ref()
        .map_or(&[][..], |m| m.map_solve_seconds())
        .to_vec();
    let mission = mission
        .map(|m| m.finish(&sim.truth(), &world))
        .transpose()?;
    let mut expectations = super::expect::evaluate(
        &scenario.navigation.expect,
        mission.as_ref(),
        contacts.collisions,
    );
    expectations.extend(crate::survey::expect::evaluate(
        &scenario.navigation.expect,
        mission.as_ref(),
    ));
    expectations.extend(left_world);
    let verdict = if expectations.iter().all(|e| e.passed) {
        "pass"
    } else {
        "fail"
    }
    .to_string();
    let report = Report {
        scenario: scenario.name.clone(),
        world: world.name.clone(),
        robot: robot.name.clone(),
        seed: scenario.seed,
        simulated_s: sim.seconds(),
        final_truth: truth.into(),
        final_odometry: odometry.into(),
        odometry_error: PoseError::between(&odometry, &truth),
        distance_m: sim.distance_travelled(),
        odometry_distance_m: odom_distance,
        collisions: contacts.collisions,
        max_penetration_m: contacts.max_penetration,
        messages: counts,
        mission,
        expectations,
        verdict,
        timing: Timing {
            wall_s,
            real_time_factor: sim.seconds() / wall_s.max(1e-9),
            map_solve_mean_s: (!map_solves.is_empty())
                .then(|| map_solves.iter().sum::<f64>() / map_solves.len() as f64),
            map_solve_max_s: map_solves.iter().copied().reduce(f64::max),
            filter_update_ms,
        },
    };
    for o in observers.iter_mut() {
        o.finish(&view!(None), &report)?;
    }
    Ok(report)
}

fn apply(
    sim: &mut Simulator,
    action: &Action,
    held: &mut Option<Twist>,
    scenario: &Scenario,
    index: usize,
) -> Result<()> {
    let in_timeline =
        |e: Error| Error::invalid(&scenario.path, format!("timeline[{index}]"), e.to_string());
    match action {
        Action::Command { linear, angular } => *held = Some(Twist::planar(*linear, *angular)),
        Action::PlaceObstacle { name, shape, pose } => sim
            .place_obstacle(name, shape, *pose)
            .map_err(in_timeline)?,
        Action::MoveObstacle { name, pose } => {
            sim.move_obstacle(name, *pose).map_err(in_timeline)?
        }
        Action::RemoveObstacle { name } => {
            if !sim.remove_obstacle(name) {
                return Err(in_timeline(Error::Request(format!(
                    "no obstacle named {name} to remove"
                ))));
            }
        }
        Action::SetMode(_) | Action::Key(_) | Action::GoTo(_) | Action::ReadField => {}
    }
    Ok(())
}
