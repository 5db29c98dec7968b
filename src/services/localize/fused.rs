//! The particle-filter localizers. `amcl` publishes at each filter update,
//! as the `amcl_pose` topic (the thesis read that topic, so its pose came at
//! `update_min_d` intervals); between updates its estimate is the last one
//! carried forward by odometry. `fused` and `magnetic` publish at every
//! odometry message: the `map → odom` correction of the newest update
//! applied to the newest odometry (what tf gives a ROS consumer), its
//! covariance the filter's grown by the odometry model since that update.
//! So it is high-rate and drift-free.

use crate::base::pose::Pose2;
use crate::msg::Message;
use crate::services::localize::amcl::{Amcl, Step};
use crate::services::localize::estimate::{PoseEstimate, diagonal, propagate};
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::localizer::Localizer;
use crate::services::localize::magnetic::lost::Challenge;

/// `amcl`, `fused` or `magnetic`: one filter, published at updates
/// (`amcl`) or at odometry rate.
#[derive(Debug, Clone)]
pub struct AmclLocalizer {
    amcl: Amcl,
    kind: LocalizerKind,
    every_odometry: bool,
    online_map: bool,
    grown: [[f64; 3]; 3],
    grown_from: Option<Pose2>,
}

impl AmclLocalizer {
    /// The localizer `kind` around `amcl`; `online_map` when its field map
    /// is the run's online map.
    pub fn new(amcl: Amcl, kind: LocalizerKind, online_map: bool) -> AmclLocalizer {
        AmclLocalizer {
            grown: amcl.filter_estimate().cov,
            grown_from: amcl.filter_odom(),
            amcl,
            kind,
            every_odometry: kind != LocalizerKind::Amcl,
            online_map,
        }
    }

    /// The filter inside.
    pub fn amcl(&self) -> &Amcl {
        &self.amcl
    }

    fn carried(&self) -> PoseEstimate {
        let stamp = self.amcl.latest_odom().map(|(t, _)| t).unwrap_or_default();
        PoseEstimate {
            stamp,
            pose: self.amcl.carried_pose(),
            covariance: if self.every_odometry {
                self.grown
            } else {
                self.amcl.filter_estimate().cov
            },
            last_update: self.amcl.last_update(),
        }
    }

    /// Restarts the covariance growth at the filter's newest update.
    fn regrow(&mut self) {
        self.grown = self.amcl.filter_estimate().cov;
        self.grown_from = self.amcl.filter_odom();
        self.grow();
    }

    /// Grows the covariance by the odometry since it was last grown.
    fn grow(&mut self) {
        let (Some(from), Some((_, to)), Some(c)) = (
            self.grown_from,
            self.amcl.latest_odom(),
            self.amcl.map_to_odom(),
        ) else {
            return;
        };
        let model = self.amcl.motion_model();
        propagate(&mut self.grown, &model, &from, &to, c.compose(&from).yaw);
        self.grown_from = Some(to);
    }
}

impl Localizer for AmclLocalizer {
    fn kind(&self) -> LocalizerKind {
        self.kind
    }

    fn update(&mut self, msg: &Message) -> Option<PoseEstimate> {
        match self.amcl.update(msg) {
            Step::Idle => None,
            Step::Updated if !self.every_odometry => {
                let g = self.amcl.filter_estimate();
                Some(PoseEstimate {
                    stamp: self.amcl.last_update().unwrap_or_default(),
                    pose: g.mean,
                    covariance: g.cov,
                    last_update: self.amcl.last_update(),
                })
            }
            Step::Updated => {
                self.regrow();
                Some(self.carried())
            }
            Step::Odometry if self.every_odometry => {
                if self.grown_from.is_none() {
                    self.grown_from = self.amcl.filter_odom();
                }
                self.grow();
                Some(self.carried())
            }
            Step::Odometry => None,
        }
    }

    fn estimate(&self) -> PoseEstimate {
        self.carried()
    }

    fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]) {
        self.amcl.set_initial_pose(pose, var);
        self.grown = diagonal(var);
        self.grown_from = self.amcl.filter_odom();
    }

    fn filter_updates(&self) -> u64 {
        self.amcl.updates()
    }

    fn challenges(&self) -> &[Challenge] {
        self.amcl.challenges()
    }

    fn particles(&self) -> &[Pose2] {
        self.amcl.particles()
    }

    fn field_bias(&self) -> Option<nalgebra::Vector3<f64>> {
        self.amcl.field_bias()
    }

    fn filter_update_time(&self) -> std::time::Duration {
        self.amcl.update_time()
    }

    fn wants_online_map(&self) -> bool {
        self.online_map
    }

    fn set_field_map(&mut self, map: crate::services::localize::magnetic::field_grid::FieldGrid) {
        self.amcl.set_field_map(map);
    }
}
