//! The readings of a calibration drive: each raw magnetometer reading and,
//! for the reference fit, the noise-free field the sensor saw (the
//! simulator's truth).

use nalgebra::Vector3;

use crate::base::error::Result;
use crate::msg::Message;
use crate::run::observe::{RunObserver, RunView};

/// Collects each raw reading (µT, sensor frame) and, for the reference fit,
/// the noise-free field the sensor saw (the simulator's truth).
#[derive(Debug, Default)]
pub struct CalibrationRecorder {
    /// Raw readings, µT.
    pub raw: Vec<Vector3<f64>>,
    /// The true field at the sensor in the sensor frame, µT (evaluation only).
    pub reference: Vec<Vector3<f64>>,
}

impl RunObserver for CalibrationRecorder {
    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        for m in messages {
            if let Message::Mag(b) = m {
                let f = &b.magnetic_field;
                self.raw.push(Vector3::new(f.x, f.y, f.z) * 1e6);
                if let Some(sim) = run.sim {
                    self.reference.push(sim.ideal_magnetometer() * 1e6);
                }
            }
        }
        Ok(())
    }
}
