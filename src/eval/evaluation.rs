//! The run against the truth, apart from the services: the localization
//! error, the odometry drift and braking ([`DriveMetrics`]), each goal's
//! true final error and distance driven, how good a field goal's point truly
//! is, the clearance to walls, and when the localizer locked on
//! ([`LockTracker`]). It exists only when the robot has a truth
//! (the twin; a served twin's truth topic; a recording's) and fills the
//! report's truth figures, which are otherwise left empty ("unavailable").

use crate::base::pose::Pose2;
use crate::eval::coverage::Coverage;
use crate::eval::drive_metrics::DriveMetrics;
use crate::eval::ground_truth::GroundTruth;
use crate::eval::lock::{LOCK_RADIUS, LockTracker};
use crate::eval::report::{FieldGoalCheck, MissionReport};
use crate::msg::Message;
use crate::services::localize::localizer::Localizer;
use crate::services::mission::Mission;
use crate::services::plan::goal::{FieldOracle, Goal};
use crate::sim::true_world::TrueWorld;
use crate::world::grid::OccupancyGrid;

/// The truth figures of one goal.
#[derive(Debug, Clone, Default)]
struct GoalTruth {
    started_at_m: f64,
    final_error_m: Option<f64>,
    driven_m: Option<f64>,
    field: Option<FieldGoalCheck>,
}

/// The evaluation of a run in progress.
pub struct Evaluation {
    drive: DriveMetrics,
    lock: LockTracker,
    /// The error at the last tick, m, and the challenges and replacements
    /// seen by then.
    last_error: f64,
    challenges_seen: (u64, u64),
    false_alarms: u64,
    false_replacements: u64,
    error_sq: f64,
    error_max: f64,
    samples: u64,
    min_clearance: Option<f64>,
    goals: Vec<GoalTruth>,
    finished_seen: usize,
    grid: OccupancyGrid,
    sensor_height: f64,
    coverage: Option<Coverage>,
    reading_pending: bool,
}

impl Evaluation {
    /// An evaluation from `start` (odometry's origin in the map), the
    /// localizer's first estimate `initial`; `grid` holds the cells field
    /// goals were chosen among, at the magnetometer's height; `coverage`
    /// (a survey's) is marked at the true pose of each reading.
    pub fn new(
        start: Pose2,
        initial: Pose2,
        grid: OccupancyGrid,
        sensor_height: f64,
        coverage: Option<Coverage>,
    ) -> Evaluation {
        Evaluation {
            drive: DriveMetrics::new(start, initial),
            lock: LockTracker::new(LOCK_RADIUS),
            last_error: f64::INFINITY,
            challenges_seen: (0, 0),
            false_alarms: 0,
            false_replacements: 0,
            error_sq: 0.0,
            error_max: 0.0,
            samples: 0,
            min_clearance: None,
            goals: Vec::new(),
            finished_seen: 0,
            grid,
            sensor_height,
            coverage,
            reading_pending: false,
        }
    }

    /// A message the services took, and the estimate it made them publish.
    pub fn on_message(&mut self, m: &Message, published: Option<Pose2>) {
        self.drive.on_message(m, published);
        self.reading_pending |= matches!(m, Message::Mag(_));
    }

    /// The survey's coverage so far (when it has one).
    pub fn coverage(&self) -> Option<&Coverage> {
        self.coverage.as_ref()
    }

    /// After a control tick: the services' state against the truth.
    pub fn on_tick(&mut self, now: f64, mission: &Mission, truth: &GroundTruth, world: &TrueWorld) {
        if let Some(c) = self.coverage.as_mut().filter(|_| self.reading_pending) {
            c.mark(&truth.pose);
        }
        self.reading_pending = false;
        let error = mission.estimate().distance(&truth.pose);
        let sigma = mission.localizer().estimate().position_sigma();
        self.lock.push(now, truth.distance, error, sigma);
        self.judge_challenges(mission.localizer());
        self.last_error = error;
        self.error_sq += error * error;
        self.error_max = self.error_max.max(error);
        self.samples += 1;
        self.drive.on_tick(
            now,
            truth,
            truth.distance,
            mission.localizer().filter_updates(),
            mission.navigator().events(),
        );
        while self.goals.len() < mission.goals_started() {
            self.goals.push(GoalTruth {
                started_at_m: truth.distance,
                ..GoalTruth::default()
            });
        }
        let finished = mission.finished_goals();
        for (i, g) in finished.iter().enumerate().skip(self.finished_seen) {
            if let Some(t) = self.goals.get_mut(i) {
                t.final_error_m = Some(truth.pose.distance(&Pose2::new(g.point.0, g.point.1, 0.0)));
                t.driven_m = Some(truth.distance - t.started_at_m);
            }
        }
        self.finished_seen = finished.len();
        if let (Some(current), Some(t)) = (mission.current_goal(), self.goals.last_mut())
            && t.field.is_none()
        {
            t.field = field_check(
                &current.to,
                current.point,
                world,
                &self.grid,
                self.sensor_height,
            );
        }
    }

    /// Counts the lost test's challenges and replacements since the last
    /// tick that came while the estimate was on the truth (then).
    fn judge_challenges(&mut self, localizer: &dyn Localizer) {
        let now = (
            localizer.challenges().len() as u64,
            localizer.relocalizations(),
        );
        if self.last_error <= LOCK_RADIUS {
            self.false_alarms += now.0.saturating_sub(self.challenges_seen.0);
            self.false_replacements += now.1.saturating_sub(self.challenges_seen.1);
        }
        self.challenges_seen = now;
    }

    /// The clearance to walls and obstacles measured now (the twin), m.
    pub fn on_clearance(&mut self, clearance: f64) {
        self.min_clearance = Some(self.min_clearance.map_or(clearance, |c| c.min(clearance)));
    }

    /// Fills `report`'s truth figures; `truth` is the truth at the end
    /// (for a goal still being driven to).
    pub fn fill(self, report: &mut MissionReport, truth: &GroundTruth) {
        for (g, t) in report.goals.iter_mut().zip(&self.goals) {
            let unfinished = t.final_error_m.is_none();
            let point = g.outcome.point;
            g.final_error_m = t.final_error_m.or_else(|| {
                unfinished.then(|| truth.pose.distance(&Pose2::new(point.0, point.1, 0.0)))
            });
            g.driven_m = t.driven_m.or(Some(truth.distance - t.started_at_m));
            g.field = t.field.clone();
        }
        let l = &mut report.localization;
        if self.samples > 0 {
            l.rmse_m = Some((self.error_sq / self.samples as f64).sqrt());
            l.max_m = Some(self.error_max);
        }
        l.samples = self.samples;
        l.update_rate = Some(self.drive.update_rate());
        l.lock = Some(self.lock.stats());
        l.false_alarms = self.false_alarms;
        l.false_replacements = self.false_replacements;
        report.min_clearance_m = self.min_clearance;
        report.survey_coverage = self.coverage.as_ref().map(Coverage::fraction);
        report.odometry = Some(self.drive.drift());
        report.braking = Some(self.drive.braking().to_vec());
    }
}

/// A field goal's point against the world's true field: its |B| there, and
/// the true extreme over the same cells (none for other goals, or a world
/// with no true field).
fn field_check(
    to: &str,
    point: (f64, f64),
    world: &TrueWorld,
    grid: &OccupancyGrid,
    h: f64,
) -> Option<FieldGoalCheck> {
    let max = match to.parse::<Goal>().ok()? {
        Goal::MaxField => true,
        Goal::MinField => false,
        Goal::MapField { max, .. } => max,
        _ => return None,
    };
    let field = world.true_field()?;
    let at = field.extreme(grid, h, max)?;
    let b = |(x, y): (f64, f64)| field.at(nalgebra::Vector3::new(x, y, h)).norm() * 1e6;
    Some(FieldGoalCheck {
        true_b_ut: b(point),
        true_extreme_ut: b(at),
        true_extreme_at: at,
        distance_m: (point.0 - at.0).hypot(point.1 - at.1),
    })
}
