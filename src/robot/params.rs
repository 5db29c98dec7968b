//! The robot parameters file (`<robot>.toml` beside the URDF): what a URDF
//! does not carry. Every value is documented in the shipped files.

use serde::Deserialize;
use std::path::Path;

use crate::error::{Error, Result};

/// Drive limits and the firmware's command handling.
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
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
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    /// Coulomb friction coefficient μ: traction saturates at μ·N.
    pub friction: f64,
    /// Rolling resistance coefficient: a drag of this × N against rolling.
    pub rolling_resistance: f64,
}

/// All robot parameters.
#[derive(Debug, Clone, Deserialize)]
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
        let text = crate::error::read_text(path)?;
        let params: RobotParams = crate::error::parse_toml(path, &text)?;
        params.check(path)?;
        Ok(params)
    }

    fn check(&self, path: &Path) -> Result<()> {
        let positive = [
            ("drive.max_linear", self.drive.max_linear),
            ("drive.max_angular", self.drive.max_angular),
            (
                "drive.firmware_wheel_separation",
                self.drive.firmware_wheel_separation,
            ),
            ("drive.command_timeout", self.drive.command_timeout),
            ("drive.linear_step", self.drive.linear_step),
            ("drive.angular_step", self.drive.angular_step),
            ("drive.control_rate", self.drive.control_rate),
            (
                "motor.velocity_time_constant",
                self.motor.velocity_time_constant,
            ),
            (
                "motor.max_rim_acceleration",
                self.motor.max_rim_acceleration,
            ),
            ("motor.max_wheel_speed", self.motor.max_wheel_speed),
            ("contact.friction", self.contact.friction),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::invalid(
                    path,
                    field,
                    format!("must be a positive number, got {value}"),
                ));
            }
        }
        if !(self.contact.rolling_resistance.is_finite() && self.contact.rolling_resistance >= 0.0)
        {
            return Err(Error::invalid(
                path,
                "contact.rolling_resistance",
                "must be zero or positive",
            ));
        }
        if self.motor.encoder_ticks == 0 {
            return Err(Error::invalid(
                path,
                "motor.encoder_ticks",
                "must be at least 1",
            ));
        }
        Ok(())
    }
}
