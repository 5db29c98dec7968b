//! What a timeline action does: to the services (a mode, a key, a goal, a
//! field reading) and to the world (an obstacle placed, moved or removed),
//! for the one-robot runner and the fleet's alike.

use crate::base::error::{Error, Result};
use crate::msg::Time;
use crate::run::scenario::Action;
use crate::services::mission::Mission;
use crate::sim::Simulator;
use crate::world::World;

/// Carries out what a timeline action asks of the services: a mode, a key,
/// a goal, a field reading.
pub fn apply_to_mission(
    mission: &mut Mission,
    action: &Action,
    now: Time,
    world: &World,
) -> Result<()> {
    match action {
        Action::SetMode(mode) => mission.set_mode(*mode, now),
        Action::Key(key) => mission.key(*key, now),
        Action::GoTo(goal) => {
            mission.go_to(goal, now, world)?;
        }
        Action::ReadField => mission.read_field(now),
        Action::Command { .. }
        | Action::PlaceObstacle { .. }
        | Action::MoveObstacle { .. }
        | Action::RemoveObstacle { .. } => {}
    }
    Ok(())
}

/// Carries out what a timeline action asks of the world: an obstacle
/// placed, moved or removed (other actions are not the world's).
pub fn apply_to_world(sim: &mut Simulator, action: &Action) -> Result<()> {
    match action {
        Action::PlaceObstacle { name, shape, pose } => sim.place_obstacle(name, shape, *pose)?,
        Action::MoveObstacle { name, pose } => sim.move_obstacle(name, *pose)?,
        Action::RemoveObstacle { name } => {
            if !sim.remove_obstacle(name) {
                return Err(Error::Request(format!(
                    "no obstacle named {name} to remove"
                )));
            }
        }
        Action::Command { .. }
        | Action::SetMode(_)
        | Action::Key(_)
        | Action::GoTo(_)
        | Action::ReadField => {}
    }
    Ok(())
}
