//! `magnetic-slam`: localization and mapping by the field without a prior
//! map — an EKF over the pose and a reduced-rank curl-free map ([`ekf`]),
//! odometry in, magnetometer out (Viset, Helmons & Kok 2022). The node
//! logic is AMCL's: odometry kept in a short history, each reading held
//! until odometry at its stamp is known, an update only after
//! `update_min_d` / `update_min_a` of motion, and the `map → odom`
//! correction that carries the estimate forward at odometry rate.

pub mod ekf;

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

use crate::base::pose::{Pose2, angle_diff};
use crate::base::shapes::Bounds;
use crate::msg::{Message, Time};
use crate::robot::Mount;
use crate::robot::calibration::Calibration;
use crate::services::localize::estimate::PoseEstimate;
use crate::services::localize::history::OdomHistory;
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::localizer::Localizer;
use crate::services::localize::motion::DiffMotionModel;
use crate::services::localize::scan::stamp_ns;
use crate::services::magmap::Prediction;
use crate::services::magmap::basis::LaplaceBasis;
use crate::services::magmap::curlfree::CurlParams;
use ekf::FieldSlam;

/// Odometry poses kept: 4 s at the firmware's 30 Hz.
const HISTORY: usize = 120;

/// The `[localization.slam]` settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlamParams {
    /// Eigenfunctions m of the map on the world's box (the state has
    /// 2m + 6 entries).
    pub basis: usize,
    /// Margin added around the box, m.
    pub margin: f64,
    /// Length-scale of the potential, m (fixed).
    pub length: f64,
    /// Signal σ of the potential, µT·m (the field's per-axis σ ≈ σ_f / ℓ).
    pub sigma_f: f64,
    /// Prior σ of each component of the constant field, µT.
    pub sigma_lin: f64,
    /// σ of a reading per axis, µT (sensor noise, calibration residue).
    pub sigma_noise: f64,
    /// The odometry noise model's alphas (rotation from rotation, rotation
    /// from translation, translation from translation, translation from
    /// rotation; variances per squared motion, as amcl's `odom_alpha1..4`).
    /// AMCL's 0.1 (σ = 32 % of each step) lets the field move the pose
    /// wherever an unfinished map suggests; a worn robot's odometry errs by
    /// a few per cent (`sensors.odometry.wear`), so 0.0025 (σ = 5 %).
    pub odom_alphas: [f64; 4],
    /// Odometry translation between updates, m.
    pub update_min_d: f64,
    /// Odometry rotation between updates, rad.
    pub update_min_a: f64,
    /// The correction applied to every raw reading; unset: the survey's.
    pub calibration: Option<Calibration>,
    /// Write the map the run ends with here (CSV as `navtwin magmap --out`,
    /// on the world's free cells; relative to the scenario file).
    pub map_out: Option<String>,
}

impl Default for SlamParams {
    fn default() -> Self {
        // ℓ as the curl-free fit of the strong-floor survey (0.30 m; σ_f
        // 3.9 µT·m there, 1.4 on the apartment's own field). On 176 m of
        // tours of the strong floor, m = 300 / 400 / 600 gave RMSE 0.071 /
        // 0.069 / 0.058 m at 0.9 / 2.4 / 8.3 ms an update.
        SlamParams {
            basis: 400,
            margin: 0.3,
            length: 0.3,
            sigma_f: 3.0,
            sigma_lin: 50.0,
            sigma_noise: 1.0,
            odom_alphas: [0.0025; 4],
            update_min_d: 0.05,
            update_min_a: 0.1,
            calibration: None,
            map_out: None,
        }
    }
}

/// Where these settings sit in a scenario file.
const SECTION: &str = "localization.slam";

impl SlamParams {
    /// Checks every value against the bounds registry; returns the
    /// offending field and the problem.
    pub fn check(&self) -> Result<(), (String, String)> {
        crate::base::bounds::check_section(SECTION, self).map_err(|v| {
            let field = v.field.strip_prefix(SECTION).unwrap_or(&v.field);
            (field.trim_start_matches('.').to_string(), v.message)
        })
    }
}

/// The SLAM localizer.
#[derive(Debug, Clone)]
pub struct SlamLocalizer {
    ekf: FieldSlam,
    model: DiffMotionModel,
    calibration: Calibration,
    update_min: (f64, f64),
    history: OdomHistory,
    pending: Option<(u64, Vector3<f64>)>,
    filter_odom: Option<Pose2>,
    map_to_odom: Option<Pose2>,
    initial: Pose2,
    last_update: Option<Time>,
    updates: u64,
    update_time: Duration,
}

impl SlamLocalizer {
    /// SLAM over `domain` (the world's box) from `initial` with variances
    /// `var`, the magnetometer at `mount`.
    pub fn new(
        params: &SlamParams,
        domain: &Bounds,
        mount: Mount,
        initial: Pose2,
        var: [f64; 3],
        calibration: Calibration,
    ) -> crate::base::error::Result<SlamLocalizer> {
        let [alpha1, alpha2, alpha3, alpha4] = params.odom_alphas;
        let model = DiffMotionModel {
            alpha1,
            alpha2,
            alpha3,
            alpha4,
        };
        let basis = LaplaceBasis::new(
            Vector2::new(domain.min_x, domain.min_y),
            Vector2::new(domain.max_x, domain.max_y),
            params.margin,
            None,
            params.basis,
        )
        .map_err(|e| crate::base::error::Error::Request(format!("localization.slam: {e}")))?;
        let field = CurlParams {
            sigma_lin: params.sigma_lin,
            sigma_f: params.sigma_f,
            length: params.length,
            sigma_noise: params.sigma_noise,
        };
        Ok(SlamLocalizer {
            ekf: FieldSlam::new(basis, &field, mount, initial, var),
            model,
            calibration: params.calibration.unwrap_or(calibration),
            update_min: (params.update_min_d, params.update_min_a),
            history: OdomHistory::new(HISTORY),
            pending: None,
            filter_odom: None,
            map_to_odom: None,
            initial,
            last_update: None,
            updates: 0,
            update_time: Duration::ZERO,
        })
    }

    /// The filter inside.
    pub fn ekf(&self) -> &FieldSlam {
        &self.ekf
    }

    /// Runs the pending reading if odometry at its stamp is known.
    fn process(&mut self) -> bool {
        let Some((stamp, reading)) = self.pending else {
            return false;
        };
        let Some((latest, _)) = self.history.latest() else {
            return false;
        };
        if latest < stamp {
            return false;
        }
        self.pending = None;
        let (Some(odom), Some(last)) = (self.history.at(stamp), self.filter_odom) else {
            return false;
        };
        let delta = last.inverse().compose(&odom);
        let moved = delta.x.hypot(delta.y) >= self.update_min.0
            || angle_diff(odom.yaw, last.yaw).abs() >= self.update_min.1;
        if !moved && self.updates > 0 {
            return false;
        }
        let began = Instant::now();
        let var = self.model.variances(&self.model.step(&last, &odom));
        self.ekf.predict(&delta, var);
        self.ekf.update(reading);
        self.filter_odom = Some(odom);
        self.map_to_odom = Some(self.ekf.pose().compose(&odom.inverse()));
        self.last_update = Some(Time::from_nanos(stamp));
        self.updates += 1;
        self.update_time += began.elapsed();
        true
    }

    fn current(&self) -> PoseEstimate {
        let (stamp, pose) = match (self.map_to_odom, self.history.latest()) {
            (Some(c), Some((t, odom))) => (Time::from_nanos(t), c.compose(&odom)),
            _ => (Time::default(), self.initial),
        };
        PoseEstimate {
            stamp,
            pose,
            covariance: self.ekf.pose_cov(),
            last_update: self.last_update,
        }
    }

    /// The map the filter has learned at `points`.
    pub fn map_at(&self, points: &[Vector2<f64>]) -> Prediction {
        self.ekf.field_at(points)
    }
}

impl Localizer for SlamLocalizer {
    fn kind(&self) -> LocalizerKind {
        LocalizerKind::MagneticSlam
    }

    fn update(&mut self, msg: &Message) -> Option<PoseEstimate> {
        match msg {
            Message::Odom(o) => {
                let pose = o.pose.pose.to_pose2();
                self.history.push(stamp_ns(o.header.stamp), pose);
                if self.filter_odom.is_none() {
                    self.filter_odom = Some(pose);
                    self.map_to_odom = Some(self.initial.compose(&pose.inverse()));
                }
                self.process();
                Some(self.current())
            }
            Message::Mag(m) => {
                let f = &m.magnetic_field;
                let raw = Vector3::new(f.x, f.y, f.z) * 1e6;
                if raw.iter().all(|v| v.is_finite()) {
                    self.pending = Some((stamp_ns(m.header.stamp), self.calibration.apply(raw)));
                }
                self.process().then(|| self.current())
            }
            _ => None,
        }
    }

    fn estimate(&self) -> PoseEstimate {
        self.current()
    }

    fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]) {
        self.initial = pose;
        self.ekf.set_pose(pose, var);
        self.map_to_odom = self
            .history
            .latest()
            .map(|(_, odom)| pose.compose(&odom.inverse()));
        self.filter_odom = self.history.latest().map(|(_, odom)| odom);
    }

    fn filter_updates(&self) -> u64 {
        self.updates
    }

    fn filter_update_time(&self) -> Duration {
        self.update_time
    }

    fn learned_map(&self, points: &[Vector2<f64>]) -> Option<Prediction> {
        Some(self.map_at(points))
    }
}
