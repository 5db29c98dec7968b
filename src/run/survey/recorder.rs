//! The observer that writes the survey file: each reading the mission took
//! (estimated pose and sensor position, map-frame field), completed with the
//! true pose and true sensor position at that instant (evaluation only).

use crate::base::error::Result;
use crate::msg::Message;
use crate::run::observe::{RunObserver, RunView};
use crate::services::magmap::readings::{SurveyReading, TruePose};
use crate::services::survey::reading::ReadingFrame;

/// Collects the survey's readings as the run goes.
#[derive(Debug, Default)]
pub struct SurveyRecorder {
    /// The readings so far, in time order.
    pub readings: Vec<SurveyReading>,
    frame: Option<ReadingFrame>,
}

impl RunObserver for SurveyRecorder {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        self.frame = Some(ReadingFrame::new(run.robot.mag_mount, None));
        Ok(())
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        let (Some(mission), Some(frame)) = (run.mission, self.frame.as_ref()) else {
            return Ok(());
        };
        if !messages.iter().any(|m| matches!(m, Message::Mag(_))) {
            return Ok(());
        }
        if let Some(mut r) = mission.last_reading() {
            r.truth = run.truth.map(|t| TruePose {
                pose: t.pose,
                sensor: frame.sensor(&t.pose),
            });
            self.readings.push(r);
        }
        Ok(())
    }
}
