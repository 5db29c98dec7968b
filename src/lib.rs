//! navtwin: a physics-simulated digital twin of a TurtleBot3 for indoor
//! navigation and geomagnetic mapping.
//!
//! The crate in layers, lowest first (docs/ARCHITECTURE.md). A module may
//! use its own layer and those below it, never one above; `tests/layers.rs`
//! reads every `use` and keeps it so.

pub mod base; // poses, shapes, noise, errors, bounds, signals
pub mod edges;
pub mod eval; // the run against the truth: errors, locks, expectations
pub mod msg; // ROS-shaped message types
pub mod robot; // URDF -> RobotModel, the magnetometer's calibration, the robot's interface
pub mod rosmsg; // the one message layer: vendored definitions, JSON and CDR codecs
pub mod run; // scenarios, the runner, reports, logs, figures, sweeps, studies
pub mod services; // planners, followers, localizers, maps, surveys, the mission (no truth)
pub mod sim; // the virtual entity: rapier2d physics, sensors, the true field (knows the truth)
pub mod world; // what a service may know of the world: geometry, landmarks, the occupancy grid // rosbridge, bags, the panel, drive, Rerun
