//! The interface every localizer serves: messages in, pose estimates out.

use crate::base::pose::Pose2;
use crate::msg::Message;
use crate::services::localize::estimate::PoseEstimate;
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::magnetic::field_grid::FieldGrid;
use crate::services::localize::magnetic::lost::Challenge;

/// A localization service: messages in, pose estimates out.
pub trait Localizer {
    /// Which localizer this is.
    fn kind(&self) -> LocalizerKind;

    /// Takes one message; returns an estimate when this localizer publishes
    /// one (`odom`, `fused`: at every odometry message; `amcl`: at each
    /// filter update).
    fn update(&mut self, msg: &Message) -> Option<PoseEstimate>;

    /// The current estimate, carried forward to the newest odometry.
    fn estimate(&self) -> PoseEstimate;

    /// Restarts at `pose` (map frame) with variances (x, y, yaw), as
    /// `/initialpose` does.
    fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]);

    /// Filter updates so far (0 for odometry alone).
    fn filter_updates(&self) -> u64 {
        0
    }

    /// Every time the filter found itself maybe lost and let a fresh cloud
    /// challenge the held one (the magnetic localizer's lost test; none for
    /// the others).
    fn challenges(&self) -> &[Challenge] {
        &[]
    }

    /// How many times a fresh cloud replaced the held one.
    fn relocalizations(&self) -> u64 {
        self.challenges().iter().filter(|c| c.replaced()).count() as u64
    }

    /// The field sensor's estimated residual offset, sensor frame, µT (none
    /// without one, or when it is not estimated).
    fn field_bias(&self) -> Option<nalgebra::Vector3<f64>> {
        None
    }

    /// The particle set in `map`, for display (empty without a filter).
    fn particles(&self) -> &[Pose2] {
        &[]
    }

    /// Wall-clock time spent in filter updates so far (zero for odometry
    /// alone). Not deterministic: for timing figures only.
    fn filter_update_time(&self) -> std::time::Duration {
        std::time::Duration::ZERO
    }

    /// Whether this localizer reads the run's online field map.
    fn wants_online_map(&self) -> bool {
        false
    }

    /// Takes a new solve of the online field map (ignored by localizers
    /// that do not read the field).
    fn set_field_map(&mut self, _map: FieldGrid) {}

    /// The field map this localizer has learned, at `points` (SLAM only).
    fn learned_map(
        &self,
        _points: &[nalgebra::Vector2<f64>],
    ) -> Option<crate::services::magmap::Prediction> {
        None
    }
}
