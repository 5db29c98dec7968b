//! The robot parameters file (`<robot>.toml` beside the URDF): what a URDF
//! does not carry. Every value is documented in the shipped files.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::base::bounds;
use crate::base::error::Result;

/// Drive limits and the firmware's command handling.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DriveParams {
    /// Largest forward speed, m/s.
    pub max_linear: f64,
    /// Largest turn rate, rad/s.
    pub max_angular: f64,
    /// Wheel separation the firmware uses to split a command into wheel speeds, m.
    pub firmware_wheel_separation: f64,
    /// Seconds without a command after which the firmware stops the wheels.
    pub command_timeout: f64,
    /// Quantum of the linear command, m/s.
    pub linear_step: f64,
    /// Quantum of the angular command, rad/s.
    pub angular_step: f64,
    /// Rate of the firmware's motor control loop, Hz.
    pub control_rate: f64,
}

/// The wheel actuators (Dynamixel velocity loop) and encoders.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Time constant of the wheel's first-order velocity response, s.
    pub velocity_time_constant: f64,
    /// Largest wheel rim acceleration, m/s².
    pub max_rim_acceleration: f64,
    /// Largest wheel speed, rad/s.
    pub max_wheel_speed: f64,
    /// Encoder ticks per wheel revolution.
    pub encoder_ticks: u32,
}

/// The wheel–floor contact.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    /// Coulomb friction coefficient μ: traction saturates at μ·N.
    pub friction: f64,
    /// Rolling resistance coefficient: a drag of this × N against rolling.
    pub rolling_resistance: f64,
}

/// All robot parameters.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotParams {
    /// Drive limits and command handling.
    pub drive: DriveParams,
    /// Wheel actuators and encoders.
    pub motor: MotorParams,
    /// Wheel–floor contact.
    pub contact: ContactParams,
}

impl RobotParams {
    /// Reads and checks a parameters file.
    pub fn load(path: &Path) -> Result<RobotParams> {
        let text = crate::base::error::read_text(path)?;
        let params: RobotParams = crate::base::error::parse_toml(path, &text)?;
        params.check(path)?;
        Ok(params)
    }

    fn check(&self, path: &Path) -> Result<()> {
        bounds::check(
            bounds::Source::RobotParams,
            &crate::base::leaves::of(self),
            &[],
        )
        .map_err(|v| v.in_file(path))
    }
}
