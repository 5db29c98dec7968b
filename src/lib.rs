//! navtwin: a physics-simulated digital twin of a TurtleBot3 for indoor
//! navigation and geomagnetic mapping.
//!
//! The crate in layers, lowest first (`docs/ARCHITECTURE.md`):
//!
//! - base ([`base`]): poses, solids, noise, the error type, bounds, signals;
//! - messages ([`msg`], [`rosmsg`]): ROS-shaped message types, the vendored
//!   definitions and their JSON and CDR codecs;
//! - model ([`robot`], [`world`]): the robot's model and interface, and the
//!   world as a service may know it;
//! - sim ([`sim`]): the virtual entity, physics, sensors and the true field;
//! - services ([`services`]), a peer of sim that never sees it: planners,
//!   followers, localizers, field maps, surveys, the mission;
//! - eval ([`eval`]): the run against the truth;
//! - run ([`run`]): scenarios, the runner, reports, figures, sweeps, studies;
//! - edges ([`edges`]): rosbridge, serve, drive, replay, bags, the panel,
//!   Rerun;
//! - the command line (`src/main.rs`, `src/cli/`), on the library's API.
//!
//! A module uses its own layer and those below it, never one above, and
//! sim and services never each other; `tests/layers.rs` reads every path a
//! module names and keeps it so.

pub mod base; // poses, shapes, noise, errors, bounds, signals (base)
pub mod edges; // rosbridge, ROS names and topics, serve, drive, replay, bags, the panel, Rerun (edges)
pub mod eval; // the run against the truth: ground truth, errors, locks, the field oracle, expectations (eval)
pub mod msg; // ROS-shaped message types (messages)
pub mod robot; // URDF -> RobotModel, the magnetometer's calibration, the robot's interface (model)
pub mod rosmsg; // vendored definitions, JSON and CDR codecs (messages)
pub mod run; // scenarios, the runner, reports, logs, figures, sweeps, studies (run)
pub mod services; // planners, followers, localizers, maps, surveys, the mission; no truth (services)
pub mod sim; // the virtual entity: rapier2d physics, sensors, the true field (sim)
pub mod world; // what a service may know of the world: geometry, landmarks, the occupancy grid (model)
