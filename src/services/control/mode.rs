//! The navigator's two modes: teleop keys drive, or go-to requests do.

use serde::{Deserialize, Serialize};

/// The mode the robot is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Teleop keys drive; go-to requests are refused.
    Manual,
    /// Go-to requests drive.
    Auto,
}
