//! A scenario checked against its world and robot before anything runs: the
//! start pose's whole footprint clear of every solid, each goal given as a
//! point or a landmark inside the world and free, and the planner's
//! inflation at most half the world's size. A sweep runs this for every
//! point of its product before the first run.

use crate::base::bounds;
use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::robot::RobotModel;
use crate::run::scenario::{Action, Scenario};
use crate::services::plan::goal::Goal;
use crate::sim::physics::Physics;
use crate::world::World;

/// Checks `scenario` against `world` and `robot`; returns the start pose.
pub fn check(scenario: &Scenario, world: &World, robot: &RobotModel) -> Result<Pose2> {
    let bad = |field: &str, message: String| Error::invalid(&scenario.path, field, message);
    let half_size = 0.5 * world.bounds.width().min(world.bounds.height());
    bounds::check(
        bounds::Source::Scenario,
        &crate::base::leaves::under("planner", &scenario.mission.navigation.planner),
        &[("world.half_size", half_size)],
    )
    .map_err(|v| v.in_file(&scenario.path))?;
    scenario
        .physics
        .step_ns()
        .map_err(|m| bad("[physics] rate", m))?;
    let start = scenario.start.unwrap_or(world.start);
    if !world.is_free(start.x, start.y) {
        return Err(bad(
            "start",
            format!(
                "({}, {}) is outside the world or inside a solid of {}",
                start.x,
                start.y,
                scenario.world.display()
            ),
        ));
    }
    let physics = Physics::new(&world.shapes, robot, start, &scenario.physics)?;
    if physics.footprint_overlaps(0) {
        return Err(bad(
            "start",
            format!(
                "the robot's footprint at ({}, {}, yaw {}) overlaps a solid of {}",
                start.x,
                start.y,
                start.yaw,
                scenario.world.display()
            ),
        ));
    }
    check_goals(scenario, world)?;
    Ok(start)
}

/// Checks that every goal and timeline go-to that names a point or a
/// landmark names a free place of `world` (field goals are found later).
fn check_goals(scenario: &Scenario, world: &World) -> Result<()> {
    let bad = |field: &str, message: String| Error::invalid(&scenario.path, field, message);
    let goals = scenario
        .mission
        .navigation
        .goals
        .iter()
        .enumerate()
        .map(|(i, g)| {
            (
                format!("goals[{i}].to"),
                g.to.parse::<Goal>()
                    .map_err(|e| bad(&format!("goals[{i}].to"), e.to_string())),
            )
        });
    let events = scenario
        .timeline
        .iter()
        .enumerate()
        .filter_map(|(i, e)| match &e.action {
            Action::GoTo(goal) => Some((format!("timeline[{i}]"), Ok(goal.clone()))),
            _ => None,
        });
    for (field, goal) in goals.chain(events) {
        let point = match goal? {
            Goal::Point(x, y) => (x, y),
            Goal::Landmark(name) => match world.named_landmark(&name) {
                Ok(l) => (l.x, l.y),
                Err(message) => return Err(bad(&field, message)),
            },
            _ => continue,
        };
        if !world.is_free(point.0, point.1) {
            return Err(bad(
                &field,
                format!(
                    "({}, {}) is outside the world or inside a solid of {}: no path can end there",
                    point.0,
                    point.1,
                    scenario.world.display()
                ),
            ));
        }
    }
    Ok(())
}
