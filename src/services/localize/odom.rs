//! `odom`: the firmware odometry as the pose (the thesis's choice), placed in
//! `map` by the initial pose; its covariance grows with the motion by the
//! odometry model's alphas and never shrinks.

use crate::base::pose::Pose2;
use crate::msg::{Message, Time};
use crate::services::localize::estimate::{PoseEstimate, diagonal, propagate};
use crate::services::localize::localizer::Localizer;
use crate::services::localize::motion::DiffMotionModel;

/// Dead reckoning from `/odom`.
#[derive(Debug, Clone)]
pub struct OdomLocalizer {
    initial: Pose2,
    model: DiffMotionModel,
    map_to_odom: Option<Pose2>,
    last: Option<(Time, Pose2)>,
    covariance: [[f64; 3]; 3],
}

impl OdomLocalizer {
    /// Odometry placed at `initial` (map frame, variances `var`) at its first message.
    pub fn new(initial: Pose2, var: [f64; 3], model: DiffMotionModel) -> OdomLocalizer {
        OdomLocalizer {
            initial,
            model,
            map_to_odom: None,
            last: None,
            covariance: diagonal(var),
        }
    }

    fn current(&self) -> PoseEstimate {
        let (stamp, pose) = match (self.map_to_odom, self.last) {
            (Some(c), Some((t, odom))) => (t, c.compose(&odom)),
            _ => (Time::default(), self.initial),
        };
        PoseEstimate {
            stamp,
            pose,
            covariance: self.covariance,
            last_update: None,
        }
    }
}

impl Localizer for OdomLocalizer {
    fn kind(&self) -> crate::services::localize::kind::LocalizerKind {
        crate::services::localize::kind::LocalizerKind::Odom
    }

    fn update(&mut self, msg: &Message) -> Option<PoseEstimate> {
        let Message::Odom(odom) = msg else {
            return None;
        };
        let pose = odom.pose.pose.to_pose2();
        let correction = *self
            .map_to_odom
            .get_or_insert_with(|| self.initial.compose(&pose.inverse()));
        if let Some((_, prev)) = self.last {
            let heading = correction.compose(&prev).yaw;
            propagate(&mut self.covariance, &self.model, &prev, &pose, heading);
        }
        self.last = Some((odom.header.stamp, pose));
        Some(self.current())
    }

    fn estimate(&self) -> PoseEstimate {
        self.current()
    }

    fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]) {
        self.initial = pose;
        self.covariance = diagonal(var);
        self.map_to_odom = self.last.map(|(_, odom)| pose.compose(&odom.inverse()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::Odometry;

    fn odom(t: u64, p: Pose2) -> Message {
        Message::Odom(Box::new(Odometry::planar(
            Time::from_nanos(t),
            &p,
            0.0,
            0.0,
        )))
    }

    #[test]
    fn odometry_is_placed_by_the_initial_pose_and_grows_uncertain() {
        let model = DiffMotionModel {
            alpha1: 0.1,
            alpha2: 0.1,
            alpha3: 0.1,
            alpha4: 0.1,
        };
        let initial = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let mut loc = OdomLocalizer::new(initial, [0.0; 3], model);
        // The odometry frame starts elsewhere; only its motion counts.
        let first = loc.update(&odom(0, Pose2::new(5.0, 5.0, 0.0))).unwrap();
        assert!(first.pose.distance(&initial) < 1e-12);
        let e = loc
            .update(&odom(1_000_000_000, Pose2::new(5.5, 5.0, 0.0)))
            .unwrap();
        assert!((e.pose.x - 1.0).abs() < 1e-12 && (e.pose.y - 2.5).abs() < 1e-12);
        // Heading +y in the map: the along-track variance lands on y.
        assert!(e.covariance[1][1] > e.covariance[0][0] && e.covariance[0][0] > 0.0);
        assert_eq!(e.stamp.seconds(), 1.0);
        assert!(loc.update(&Message::Scan(Default::default())).is_none());
    }
}
