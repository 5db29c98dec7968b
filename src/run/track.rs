//! The run's track for figures: true, odometry and estimated poses every
//! 0.1 s, and the first plan.

use crate::base::error::Result;
use crate::base::pose::Pose2;
use crate::msg::Message;
use crate::run::observe::{RunObserver, RunView};
use crate::services::mission::outcome::PlannedPath;

/// How often the track is sampled, s.
const TRACK_PERIOD: f64 = 0.1;

/// One sample of the run's track.
#[derive(Debug, Clone, Copy)]
pub struct TrackSample {
    /// Simulated time, s.
    pub time: f64,
    /// The true pose, when the run has one.
    pub truth: Option<Pose2>,
    /// The odometry pose, put in the map through the start.
    pub odometry: Pose2,
    /// The localizer's estimate, when a navigator drove.
    pub estimate: Option<Pose2>,
}

/// What a recorded run gives besides its report.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// The track, every 0.1 s.
    pub track: Vec<TrackSample>,
    /// The first plan's path and corners, if one was made.
    pub plan: Option<PlannedPath>,
}

/// Samples a [`Recording`] as the run goes.
#[derive(Debug, Default)]
pub struct TrackRecorder {
    /// What has been recorded so far.
    pub recording: Recording,
    next: f64,
}

impl RunObserver for TrackRecorder {
    fn step(&mut self, run: &RunView, _messages: &[Message]) -> Result<()> {
        if self.recording.plan.is_none() {
            self.recording.plan = run.mission.and_then(|m| m.first_plan()).cloned();
        }
        let time = run.seconds();
        if time >= self.next {
            self.recording.track.push(TrackSample {
                time,
                truth: run.truth.map(|t| t.pose),
                odometry: run.odometry,
                estimate: run.mission.map(|m| m.estimate()),
            });
            self.next += TRACK_PERIOD;
        }
        Ok(())
    }
}
