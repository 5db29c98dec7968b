//! The AMCL node logic around the particle filter, as ROS amcl runs it:
//! odometry kept in a short history (the tf buffer), each measurement held
//! until odometry at its stamp is known (the tf message filter), a filter
//! update only after `update_min_d` / `update_min_a` of odometry motion (or
//! right after an initial pose), a resampling every `resample_interval`
//! updates, and the `map → odom` correction that carries the estimate
//! forward between updates.
//!
//! The measurement is the laser scan (AMCL), the scan and the latest
//! magnetometer reading together (LiDAR + field fusion: each particle's
//! weight is the product of both likelihoods), or the magnetometer reading
//! alone (the magnetic localizer). The magnetic localizer, which sees no
//! walls, may be given the floor plan: a particle whose centre is in an
//! occupied cell is all but ruled out.

use crate::base::error::{Error, Result};
use crate::base::noise::NoiseStream;
use crate::base::pose::{Pose2, angle_diff};
use crate::msg::{Message, Time};
use crate::services::localize::challenge::{ChallengeRule, Challenger, Verdict};
use crate::services::localize::estimate::position_sigma;
use crate::services::localize::filter::{FilterConfig, Gaussian, ParticleFilter};
use crate::services::localize::history::OdomHistory;
use crate::services::localize::likelihood::LikelihoodField;
use crate::services::localize::magnetic::field_grid::FieldGrid;
use crate::services::localize::magnetic::lost::{
    Challenge, Fit, LostDetector, Outcome, weighted_median,
};
use crate::services::localize::magnetic::sensor::{FieldSensor, MAX_READING_AGE};
use crate::services::localize::motion::{DiffMotionModel, DiffStep};
use crate::services::localize::params::AmclParams;
use crate::services::localize::scan::{ScanBeams, stamp_ns};
use crate::world::grid::{OCCUPIED_THRESHOLD, OccupancyGrid};
use std::time::{Duration, Instant};

/// Odometry poses kept: 4 s at the firmware's 30 Hz.
const HISTORY: usize = 120;

/// The likelihood factor of a particle whose centre is in an occupied cell
/// of the floor plan: the robot cannot be inside a wall or a cabinet, but
/// not zero, so a floor plan a little off (a cabinet moved since) does not
/// empty the filter.
const IN_OBSTACLE: f64 = 1e-3;

/// What one message did to the filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Nothing new to publish.
    Idle,
    /// A new odometry pose arrived (the carried-forward pose changed).
    Odometry,
    /// The filter took a measurement and has a new estimate.
    Updated,
}

/// The laser and its likelihood field.
#[derive(Debug, Clone)]
struct Laser {
    field: LikelihoodField,
    scan: ScanBeams,
    pose: Pose2,
}

/// The filter state: filter, sensors, odometry history, correction and
/// latest estimate.
#[derive(Debug, Clone)]
pub struct Amcl {
    params: AmclParams,
    model: DiffMotionModel,
    filter: ParticleFilter,
    laser: Option<Laser>,
    magnetic: Option<FieldSensor>,
    floor_plan: Option<OccupancyGrid>,
    lost: Option<(LostDetector, ChallengeRule)>,
    nis_order: Vec<(f64, f64)>,
    challenges: Vec<Challenge>,
    /// The fresh cloud of the last challenge while it runs.
    challenger: Option<Challenger>,
    fresh_log_likelihood: Vec<f64>,
    seed: u64,
    update_min: (f64, f64),
    history: OdomHistory,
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
    field_log_likelihood: Vec<f64>,
}

/// How far a sensor at `mount` (x, y in the robot frame) moved between the
/// odometry poses `from` and `to`, m.
fn sensor_travel(from: &Pose2, to: &Pose2, mount: (f64, f64)) -> f64 {
    let a = from.transform_point(mount.0, mount.1);
    let b = to.transform_point(mount.0, mount.1);
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// Multiplies the likelihood of each of `poses` whose centre is in an
/// occupied cell of the floor `plan` by [`IN_OBSTACLE`] (its log added to
/// `log_likelihood`); nothing without a plan.
fn penalise_obstacles(plan: Option<&OccupancyGrid>, poses: &[Pose2], log_likelihood: &mut [f64]) {
    let Some(plan) = plan else {
        return;
    };
    let penalty = IN_OBSTACLE.ln();
    for (ll, p) in log_likelihood.iter_mut().zip(poses) {
        let occupied = plan
            .world_to_cell(p.x, p.y)
            .and_then(|c| plan.get(c))
            .is_some_and(|v| v >= OCCUPIED_THRESHOLD);
        if occupied {
            *ll += penalty;
        }
    }
}

impl Amcl {
    /// AMCL on `map` with `params` (checked), its random stream from `seed`.
    /// The particles start around the initial pose of `params`, or over all
    /// free space with `global_localization`.
    pub fn new(map: &OccupancyGrid, params: &AmclParams, seed: u64) -> Result<Amcl> {
        let laser = Laser {
            field: LikelihoodField::new(
                map,
                params.sigma_hit,
                params.laser_likelihood_max_dist,
                params.map_surface_at_cell_edge,
            ),
            scan: ScanBeams::default(),
            pose: Pose2::new(
                params.laser_pose[0],
                params.laser_pose[1],
                params.laser_pose[2],
            ),
        };
        let update_min = (params.update_min_d, params.update_min_a);
        Self::build(map, params, seed, Some(laser), None, update_min)
    }

    /// AMCL that also weights every particle by the latest magnetometer
    /// reading of `sensor` (LiDAR + field fusion).
    pub fn with_field(mut self, sensor: FieldSensor) -> Amcl {
        self.magnetic = Some(sensor);
        self
    }

    /// The magnetic localizer's floor plan (the raw occupancy grid): each
    /// field update multiplies a particle whose centre is in an occupied
    /// cell by [`IN_OBSTACLE`]. Off the plan and in unknown cells nothing
    /// changes.
    pub fn with_floor_plan(mut self, plan: &OccupancyGrid) -> Amcl {
        self.floor_plan = Some(plan.clone());
        self
    }

    /// The magnetic localizer's test of being lost (see [`LostDetector`]):
    /// a misfit inflates the sensor's variance, and a fresh cloud over the
    /// free cells, any heading, challenges the held one by `rule` (see
    /// [`Challenger`]).
    pub fn with_lost_detector(mut self, detector: LostDetector, rule: ChallengeRule) -> Amcl {
        self.lost = Some((detector, rule));
        self
    }

    /// A filter on the magnetometer alone: `sensor` weights the particles at
    /// each reading after `update_min` (m, rad) of odometry motion; `free`
    /// holds the cells a global initialisation (and the recovery) draws
    /// from. The filter settings are those of `params`.
    pub fn magnetic(
        sensor: FieldSensor,
        free: &OccupancyGrid,
        params: &AmclParams,
        update_min: (f64, f64),
        seed: u64,
    ) -> Result<Amcl> {
        Self::build(free, params, seed, None, Some(sensor), update_min)
    }

    fn build(
        map: &OccupancyGrid,
        params: &AmclParams,
        seed: u64,
        laser: Option<Laser>,
        magnetic: Option<FieldSensor>,
        update_min: (f64, f64),
    ) -> Result<Amcl> {
        params
            .check()
            .map_err(|(f, m)| Error::Request(format!("localization.amcl.{f}: {m}")))?;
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
        let mut amcl = Amcl {
            model: DiffMotionModel {
                alpha1: params.odom_alpha1,
                alpha2: params.odom_alpha2,
                alpha3: params.odom_alpha3,
                alpha4: params.odom_alpha4,
            },
            filter,
            laser,
            magnetic,
            floor_plan: None,
            lost: None,
            nis_order: Vec::new(),
            challenges: Vec::new(),
            challenger: None,
            fresh_log_likelihood: Vec::new(),
            seed,
            update_min,
            history: OdomHistory::new(HISTORY),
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
            field_log_likelihood: Vec::new(),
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
        if let Some(sensor) = self.magnetic.as_mut() {
            sensor.reset();
        }
        if self.challenger.take().is_some()
            && let Some(record) = self.challenges.last_mut()
        {
            record.outcome = Outcome::Cancelled;
        }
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
                if self.pending_stamp().is_some_and(|s| t >= s) && self.process() {
                    return Step::Updated;
                }
                Step::Odometry
            }
            Message::Scan(scan) => {
                let Some(laser) = self.laser.as_mut() else {
                    return Step::Idle;
                };
                laser.scan.load(
                    scan,
                    self.params.laser_max_beams,
                    self.params.laser_min_range,
                    self.params.laser_max_range,
                );
                self.process_if_ready()
            }
            Message::Mag(m) => {
                let Some(sensor) = self.magnetic.as_mut() else {
                    return Step::Idle;
                };
                sensor.take(m);
                if self.laser.is_some() {
                    // Fused: the reading waits for the next scan.
                    sensor.consume();
                    return Step::Idle;
                }
                self.process_if_ready()
            }
            _ => Step::Idle,
        }
    }

    /// The stamp of the measurement waiting for odometry, if any.
    fn pending_stamp(&self) -> Option<u64> {
        match (&self.laser, &self.magnetic) {
            (Some(l), _) => l.scan.pending().then(|| l.scan.stamp_ns()),
            (None, Some(m)) => m.pending(),
            (None, None) => None,
        }
    }

    fn process_if_ready(&mut self) -> Step {
        let ready = match (self.history.latest(), self.pending_stamp()) {
            (Some((t, _)), Some(s)) => t >= s,
            _ => false,
        };
        if ready && self.process() {
            Step::Updated
        } else {
            Step::Idle
        }
    }

    /// Runs the filter on the pending measurement if the robot moved enough.
    fn process(&mut self) -> bool {
        let Some((stamp, last, odom)) = self.due_measurement() else {
            return false;
        };
        let began = Instant::now();
        let step = self.model.step(&last, &odom);
        self.filter.apply_motion(&step);
        self.filter_odom = Some(odom);
        let travel = self
            .magnetic
            .as_ref()
            .map_or(0.0, |sensor| sensor_travel(&last, &odom, sensor.mount()));
        if let Some(sensor) = self.magnetic.as_mut() {
            sensor.moved(travel);
        }
        let shift = self.field_likelihood(stamp, &odom);
        let fielded = shift.is_some();
        let prior_sigma = position_sigma(&self.estimate.cov);
        let misfit = self.lost_misfit(fielded, prior_sigma);
        let evidence = self.weigh(fielded);
        // The offset is learnt only from a cloud that has claimed a position
        // for a whole window that fits, and that no fresh one disputes.
        let settled = match &self.lost {
            Some((detector, _)) => detector.settled(),
            None => LostDetector::claims(prior_sigma),
        };
        if let Some(sensor) = self.magnetic.as_mut()
            && fielded
            && settled
            && self.challenger.is_none()
        {
            sensor.learn_bias(self.filter.weights());
        }
        let (estimate, clusters) = self.filter.estimate();
        self.estimate = estimate;
        self.clusters = clusters;
        let ended = match (shift, evidence) {
            (Some(shift), Some(held)) => self.challenge(stamp, &step, travel, &shift, held),
            _ => false,
        };
        if evidence.is_some() {
            self.resample_when_due();
        }
        // The misfit was the cloud's before a challenge's end: not tested.
        if !ended {
            self.test_fit(misfit, prior_sigma, stamp);
        }
        self.map_to_odom = Some(self.estimate.mean.compose(&odom.inverse()));
        self.force_update = false;
        self.last_update = Some(Time::from_nanos(stamp));
        self.updates += 1;
        self.update_time += began.elapsed();
        true
    }

    /// Consumes the pending measurement and, if the filter is to take it,
    /// gives its stamp with the odometry of the last update and at the
    /// stamp: the robot moved `update_min` (or an update is forced), and a
    /// scan has beams.
    fn due_measurement(&mut self) -> Option<(u64, Pose2, Pose2)> {
        let stamp = self.pending_stamp()?;
        match (self.laser.as_mut(), self.magnetic.as_mut()) {
            (Some(l), _) => l.scan.consume(),
            (None, Some(m)) => m.consume(),
            (None, None) => {}
        }
        let (Some(odom), Some(last)) = (self.history.at(stamp), self.filter_odom) else {
            return None;
        };
        let delta = last.inverse().compose(&odom);
        let moved = delta.x.hypot(delta.y) >= self.update_min.0
            || angle_diff(odom.yaw, last.yaw).abs() >= self.update_min.1;
        let no_beams = self.laser.as_ref().is_some_and(|l| l.scan.is_empty());
        if !(moved || self.force_update) || no_beams {
            return None;
        }
        Some((stamp, last, odom))
    }

    /// The cloud's field misfit for the lost test, before the reading is
    /// weighed: only a field-only update (`fielded`, no laser) of a cloud
    /// that claimed a position (`prior_sigma`) before it is tested.
    fn lost_misfit(&mut self, fielded: bool, prior_sigma: f64) -> Option<f64> {
        let tested = fielded && self.laser.is_none() && self.lost.is_some();
        if tested && LostDetector::claims(prior_sigma) {
            self.cloud_nis()
        } else {
            None
        }
    }

    /// Weighs the particles by the scan (times the field's likelihood when
    /// `fielded`) or by the field alone; the log of the measurement's
    /// likelihood under the cloud, or none when there was nothing to weigh by.
    fn weigh(&mut self, fielded: bool) -> Option<f64> {
        let extra: &[f64] = if fielded {
            &self.field_log_likelihood
        } else {
            &[]
        };
        match self.laser.as_mut() {
            Some(laser) => {
                let history = self.params.deskew.then_some(&self.history);
                laser.scan.compute_endpoints(&laser.pose, history);
                let max_range = laser.scan.max_range();
                let (x, y) = (laser.scan.x(), laser.scan.y());
                let (w_avg, _) =
                    self.filter
                        .apply_scan_and(&mut laser.field, x, y, max_range, extra);
                Some(w_avg.ln())
            }
            None if fielded => Some(self.filter.apply_log_likelihood(extra)),
            // The online map before its first solve: odometry alone.
            None => None,
        }
    }

    /// Feeds the lost detector this update's misfit (none: no claim, or no
    /// field reading weighed, and the count starts again) and acts on its
    /// verdict: a new inflation of the sensor's variance, or a challenge of
    /// the held cloud when none runs.
    fn test_fit(&mut self, misfit: Option<f64>, prior_sigma: f64, stamp: u64) {
        let Some((detector, _)) = self.lost.as_mut() else {
            return;
        };
        let Some(nis) = misfit else {
            detector.reset();
            return;
        };
        match detector.push(nis, prior_sigma) {
            Fit::Holds => {}
            Fit::Relaxed(factor) => self.inflate(factor),
            Fit::Misfit(mean, factor) => {
                self.inflate(factor);
                if self.challenger.is_none() {
                    self.start_challenge(stamp, mean, prior_sigma);
                }
            }
        }
    }

    /// Scales the sensor model's variance by `factor`, for both clouds.
    fn inflate(&mut self, factor: f64) {
        if let Some(sensor) = self.magnetic.as_mut() {
            sensor.set_inflation(factor);
        }
        if let Some(c) = self.challenger.as_mut() {
            c.model.set_inflation(factor);
        }
    }

    /// Counts a weighed update and resamples every `resample_interval` of
    /// them, the field sensor following the particles' parents.
    fn resample_when_due(&mut self) {
        self.resample_count += 1;
        if self
            .resample_count
            .is_multiple_of(self.params.resample_interval)
        {
            self.filter.resample();
            if let Some(sensor) = self.magnetic.as_mut() {
                sensor.follow(self.filter.parents());
            }
        }
    }

    /// The cloud's normalised innovation squared per axis at the field
    /// reading just weighed: the weighted median under the weights before
    /// it, the typical particle's (a few stray particles far off do not
    /// move it). `None` without a reading.
    fn cloud_nis(&mut self) -> Option<f64> {
        let nis = self.magnetic.as_ref()?.nis();
        let weights = self.filter.weights();
        if nis.len() != weights.len() {
            return None;
        }
        self.nis_order.clear();
        self.nis_order
            .extend(nis.iter().copied().zip(weights.iter().copied()));
        weighted_median(&mut self.nis_order)
    }

    /// Lost (the window's mean NIS `nis`, the held cloud claiming σ
    /// `held_sigma`): a fresh cloud of `max_particles` over the free cells,
    /// any heading, its own random stream, starts beside the held one, and
    /// the challenge is recorded.
    fn start_challenge(&mut self, stamp: u64, nis: f64, held_sigma: f64) {
        let (Some(sensor), Some((detector, _))) = (self.magnetic.as_ref(), self.lost.as_ref())
        else {
            return;
        };
        let name = format!("amcl-challenge-{}", self.challenges.len());
        let Some(filter) = self
            .filter
            .fresh_uniform(NoiseStream::new(self.seed, &name))
        else {
            return;
        };
        let (threshold, window) = detector.settings();
        self.challenges.push(Challenge {
            at_s: stamp as f64 * 1e-9,
            held: self.estimate.mean,
            held_sigma_m: held_sigma,
            nis,
            threshold,
            window,
            inflation: detector.inflation(),
            fresh_particles: filter.len(),
            outcome: Outcome::Running,
            ended_s: None,
            updates: 0,
            log_ratio: 0.0,
            fresh: None,
        });
        self.challenger = Some(Challenger::new(filter, sensor.fresh_model()));
    }

    /// One update of the running challenge: the fresh cloud moved by `step`
    /// (its sensor by `travel`) and weighed by the reading (the poses
    /// moved by `shift` to its instant), its evidence set against the held
    /// cloud's `held` (ln), and the rule's verdict carried out; whether
    /// the challenge ended.
    fn challenge(
        &mut self,
        stamp: u64,
        step: &DiffStep,
        travel: f64,
        shift: &Pose2,
        held: f64,
    ) -> bool {
        let (Some(c), Some(sensor), Some((_, rule))) = (
            self.challenger.as_mut(),
            self.magnetic.as_ref(),
            self.lost.as_ref(),
        ) else {
            return false;
        };
        c.filter.apply_motion(step);
        c.model.moved(travel);
        let out = &mut self.fresh_log_likelihood;
        if !sensor.log_likelihood_by(&mut c.model, c.filter.poses(), shift, out) {
            return false;
        }
        penalise_obstacles(self.floor_plan.as_ref(), c.filter.poses(), out);
        let fresh = c.filter.apply_log_likelihood(out);
        c.record(fresh, held);
        c.estimate = c.filter.estimate().0;
        let verdict = c.judge(rule, &self.estimate);
        if c.updates() % self.params.resample_interval as usize == 0 {
            c.filter.resample();
            c.model.follow(c.filter.parents());
        }
        let (Some(record), Some(c)) = (self.challenges.last_mut(), self.challenger.as_ref()) else {
            return false;
        };
        record.updates = c.updates();
        record.log_ratio = c.log_ratio();
        record.fresh = Some(c.estimate.mean);
        let outcome = match verdict {
            Verdict::Running => return false,
            Verdict::Replace => Outcome::Replaced,
            Verdict::Confirm => Outcome::Confirmed,
            Verdict::Keep => Outcome::Kept,
        };
        record.outcome = outcome;
        record.ended_s = Some(stamp as f64 * 1e-9);
        let Some(c) = self.challenger.take() else {
            return false;
        };
        if outcome == Outcome::Replaced {
            self.filter = c.filter;
            if let Some(sensor) = self.magnetic.as_mut() {
                sensor.replace_model(c.model);
            }
            let (estimate, clusters) = self.filter.estimate();
            self.estimate = estimate;
            self.clusters = clusters;
            self.resample_count = 0;
        }
        if let Some((detector, _)) = self.lost.as_mut() {
            detector.reset();
        }
        true
    }

    /// The field's log-likelihood at every particle into
    /// `field_log_likelihood`, for the measurement at `stamp` with odometry
    /// `odom` then: the latest reading, the particles moved by the odometry
    /// between the two instants (the shift returned). None without a
    /// sensor, map or fresh reading.
    fn field_likelihood(&mut self, stamp: u64, odom: &Pose2) -> Option<Pose2> {
        let sensor = self.magnetic.as_mut()?;
        let t = sensor.latest_stamp()?;
        if (t as f64 - stamp as f64).abs() * 1e-9 > MAX_READING_AGE {
            return None;
        }
        let shift = match self.history.at(t) {
            Some(then) if t != stamp => odom.inverse().compose(&then),
            _ => Pose2::default(),
        };
        let poses = self.filter.poses();
        if !sensor.log_likelihood(poses, &shift, &mut self.field_log_likelihood) {
            return None;
        }
        penalise_obstacles(
            self.floor_plan.as_ref(),
            poses,
            &mut self.field_log_likelihood,
        );
        Some(shift)
    }

    /// Replaces the field map (a new solve of the online map); no effect
    /// without a field sensor.
    pub fn set_field_map(&mut self, map: FieldGrid) {
        if let Some(sensor) = self.magnetic.as_mut() {
            sensor.set_map(map);
        }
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

    /// The field sensor's estimated residual offset, sensor frame, µT (none
    /// without a field sensor, or when it is not estimated).
    pub fn field_bias(&self) -> Option<nalgebra::Vector3<f64>> {
        self.magnetic.as_ref().and_then(FieldSensor::bias)
    }

    /// Every time the lost test fired, and how each challenge ended.
    pub fn challenges(&self) -> &[Challenge] {
        &self.challenges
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
