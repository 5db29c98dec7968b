//! The AMCL node logic around the particle filter, as ROS amcl runs it:
//! odometry kept in a short history (the tf buffer), each scan held until
//! odometry at its stamp is known (the tf message filter), a filter update only
//! after `update_min_d` / `update_min_a` of odometry motion (or right after an
//! initial pose), a resampling every `resample_interval` updates, and the
//! `map → odom` correction that carries the estimate forward between updates.

use super::filter::{FilterConfig, Gaussian, ParticleFilter};
use super::history::OdomHistory;
use super::likelihood::LikelihoodField;
use super::motion::DiffMotionModel;
use super::params::AmclParams;
use super::scan::{ScanBeams, stamp_ns};
use crate::error::{Error, Result};
use crate::msg::{Message, Time};
use crate::noise::NoiseStream;
use crate::plan::grid::OccupancyGrid;
use crate::pose::{Pose2, angle_diff};
use std::time::{Duration, Instant};

/// Odometry poses kept: 4 s at the firmware's 30 Hz.
const HISTORY: usize = 120;

/// What one message did to the filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Nothing new to publish.
    Idle,
    /// A new odometry pose arrived (the carried-forward pose changed).
    Odometry,
    /// The filter took a scan and has a new estimate.
    Updated,
}

/// The AMCL state: filter, odometry history, correction and latest estimate.
#[derive(Debug, Clone)]
pub struct Amcl {
    params: AmclParams,
    model: DiffMotionModel,
    filter: ParticleFilter,
    field: LikelihoodField,
    history: OdomHistory,
    scan: ScanBeams,
    laser: Pose2,
    filter_odom: Option<Pose2>,
    force_update: bool,
    pending_initial: Option<Pose2>,
    map_to_odom: Option<Pose2>,
    estimate: Gaussian,
    clusters: usize,
    last_update: Option<Time>,
    updates: u64,
    update_time: Duration,
    resample_count: u32,
}

impl Amcl {
    /// AMCL on `map` with `params` (checked), its random stream from `seed`.
    /// The particles start around the initial pose of `params`, or over all
    /// free space with `global_localization`.
    pub fn new(map: &OccupancyGrid, params: &AmclParams, seed: u64) -> Result<Amcl> {
        params
            .check()
            .map_err(|(f, m)| Error::Request(format!("localization.amcl.{f}: {m}")))?;
        let field = LikelihoodField::new(
            map,
            params.sigma_hit,
            params.laser_likelihood_max_dist,
            params.map_surface_at_cell_edge,
        );
        let config = FilterConfig {
            min_particles: params.min_particles,
            max_particles: params.max_particles,
            kld_err: params.kld_err,
            kld_z: params.kld_z,
            z_hit: params.z_hit,
            z_rand: params.z_rand,
            alpha_slow: params.recovery_alpha_slow,
            alpha_fast: params.recovery_alpha_fast,
            laser_model: params.laser_model_type,
        };
        let filter = ParticleFilter::new(config, map, NoiseStream::new(seed, "amcl"));
        let [lx, ly, la] = params.laser_pose;
        let mut amcl = Amcl {
            model: DiffMotionModel {
                alpha1: params.odom_alpha1,
                alpha2: params.odom_alpha2,
                alpha3: params.odom_alpha3,
                alpha4: params.odom_alpha4,
            },
            filter,
            field,
            history: OdomHistory::new(HISTORY),
            scan: ScanBeams::default(),
            laser: Pose2::new(lx, ly, la),
            filter_odom: None,
            force_update: true,
            pending_initial: None,
            map_to_odom: None,
            estimate: Gaussian::default(),
            clusters: 0,
            last_update: None,
            updates: 0,
            update_time: Duration::ZERO,
            resample_count: 0,
            params: params.clone(),
        };
        let initial = Pose2::new(
            params.initial_pose_x,
            params.initial_pose_y,
            params.initial_pose_a,
        );
        if params.global_localization {
            if !amcl.filter.init_uniform() {
                return Err(Error::Request(
                    "localization.amcl.global_localization: the map has no free cell".into(),
                ));
            }
            amcl.estimate = amcl.filter.estimate().0;
        } else {
            let var = [
                params.initial_cov_xx,
                params.initial_cov_yy,
                params.initial_cov_aa,
            ];
            amcl.set_initial_pose(initial, var);
        }
        Ok(amcl)
    }

    /// Restarts the filter around `pose` (map frame) with variances `var`
    /// (x, y, yaw), as a `/initialpose` message does. The pose holds at the
    /// newest odometry (or the first one to come).
    pub fn set_initial_pose(&mut self, pose: Pose2, var: [f64; 3]) {
        self.filter.init_gaussian(pose, var);
        self.estimate = Gaussian {
            mean: pose,
            cov: [[var[0], 0.0, 0.0], [0.0, var[1], 0.0], [0.0, 0.0, var[2]]],
        };
        self.force_update = true;
        self.resample_count = 0;
        match self.history.latest() {
            Some((_, odom)) => {
                self.filter_odom = Some(odom);
                self.map_to_odom = Some(pose.compose(&odom.inverse()));
                self.pending_initial = None;
            }
            None => {
                self.filter_odom = None;
                self.pending_initial = Some(pose);
            }
        }
    }

    /// Takes one message; says whether the estimate changed.
    pub fn update(&mut self, msg: &Message) -> Step {
        match msg {
            Message::Odom(odom) => {
                let t = stamp_ns(odom.header.stamp);
                let pose = odom.pose.pose.to_pose2();
                self.history.push(t, pose);
                if self.filter_odom.is_none() {
                    self.filter_odom = Some(pose);
                }
                if let Some(initial) = self.pending_initial.take() {
                    self.map_to_odom = Some(initial.compose(&pose.inverse()));
                }
                if self.scan.pending() && t >= self.scan.stamp_ns() && self.process_scan() {
                    return Step::Updated;
                }
                Step::Odometry
            }
            Message::Scan(scan) => {
                self.scan.load(
                    scan,
                    self.params.laser_max_beams,
                    self.params.laser_min_range,
                    self.params.laser_max_range,
                );
                let ready = self
                    .history
                    .latest()
                    .is_some_and(|(t, _)| t >= self.scan.stamp_ns());
                if ready && self.process_scan() {
                    Step::Updated
                } else {
                    Step::Idle
                }
            }
            _ => Step::Idle,
        }
    }

    /// Runs the filter on the pending scan if the robot moved enough.
    fn process_scan(&mut self) -> bool {
        self.scan.consume();
        let stamp = self.scan.stamp_ns();
        let (Some(odom), Some(last)) = (self.history.at(stamp), self.filter_odom) else {
            return false;
        };
        let delta = last.inverse().compose(&odom);
        let moved = delta.x.hypot(delta.y) >= self.params.update_min_d
            || angle_diff(odom.yaw, last.yaw).abs() >= self.params.update_min_a;
        if !(moved || self.force_update) || self.scan.is_empty() {
            return false;
        }
        let began = Instant::now();
        let step = self.model.step(&last, &odom);
        self.filter.apply_motion(&step);
        self.filter_odom = Some(odom);
        let history = self.params.deskew.then_some(&self.history);
        self.scan.compute_endpoints(&self.laser, history);
        let max_range = self.scan.max_range();
        self.filter
            .apply_scan(&mut self.field, self.scan.x(), self.scan.y(), max_range);
        let (estimate, clusters) = self.filter.estimate();
        self.estimate = estimate;
        self.clusters = clusters;
        self.resample_count += 1;
        if self
            .resample_count
            .is_multiple_of(self.params.resample_interval)
        {
            self.filter.resample();
        }
        self.map_to_odom = Some(estimate.mean.compose(&odom.inverse()));
        self.force_update = false;
        self.last_update = Some(Time::from_nanos(stamp));
        self.updates += 1;
        self.update_time += began.elapsed();
        true
    }

    /// Makes the next scan update the filter even without motion (amcl's
    /// `request_nomotion_update` service).
    pub fn request_nomotion_update(&mut self) {
        self.force_update = true;
    }

    /// The estimate of the last filter update (or the initial pose).
    pub fn filter_estimate(&self) -> Gaussian {
        self.estimate
    }

    /// The `map → odom` correction, once odometry has arrived.
    pub fn map_to_odom(&self) -> Option<Pose2> {
        self.map_to_odom
    }

    /// The odometry pose of the last filter update (or of the initial pose).
    pub fn filter_odom(&self) -> Option<Pose2> {
        self.filter_odom
    }

    /// The newest odometry pose and its stamp.
    pub fn latest_odom(&self) -> Option<(Time, Pose2)> {
        self.history.latest().map(|(t, p)| (Time::from_nanos(t), p))
    }

    /// The estimate carried forward to the newest odometry.
    pub fn carried_pose(&self) -> Pose2 {
        match (self.map_to_odom, self.history.latest()) {
            (Some(c), Some((_, odom))) => c.compose(&odom),
            _ => self.estimate.mean,
        }
    }

    /// Stamp of the last filter update.
    pub fn last_update(&self) -> Option<Time> {
        self.last_update
    }

    /// Filter updates so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Wall-clock time spent in filter updates so far (motion, scan,
    /// estimate, resampling). Not deterministic: for timing figures only.
    pub fn update_time(&self) -> Duration {
        self.update_time
    }

    /// Particles now.
    pub fn particle_count(&self) -> usize {
        self.filter.len()
    }

    /// Clusters at the last update.
    pub fn clusters(&self) -> usize {
        self.clusters
    }

    /// The particle set (for plots and tests).
    pub fn particles(&self) -> &[Pose2] {
        self.filter.poses()
    }

    /// The motion model (for covariance propagation between updates).
    pub fn motion_model(&self) -> DiffMotionModel {
        self.model
    }

    /// The parameters in use.
    pub fn params(&self) -> &AmclParams {
        &self.params
    }
}
