//! Fleet services: goals for several robots at once that do not deadlock
//! in doors and corridors. Routes are planned in space and time with
//! priorities and reservations, and kept in order while driving by a
//! precedence between the robots' steps. A cooperative survey's floor is
//! shared out among the robots, each part reachable through itself.

pub mod coordinator; // plans the fleet's goals, hands out legs, holds robots back
pub mod partition; // a cooperative survey's floor shared out among the robots
pub mod precedence; // which robot's step waits for which other's
pub mod prioritised; // robots planned one after another around the earlier ones
pub mod reservations; // the routes a later robot keeps clear of
pub mod route; // a route in space and time
pub mod simplify; // a timed route's corners, detours kept
pub mod spacetime; // space-time A* for one leg
pub mod track; // a robot's progress along the corners it follows
