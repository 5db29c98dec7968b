//! The mission's part of a run's report: what the services ended with
//! ([`MissionOutcome`]) and, where a truth exists, the figures against it —
//! each goal's true error and distance, the localization error and lock,
//! the clearance, the odometry drift and braking, and the maps' errors
//! against the true field.

use nalgebra::Vector3;
use serde::Serialize;

use crate::eval::drive_metrics::{Braking, OdometryDrift, UpdateRate};
use crate::eval::lock::LockStats;
use crate::eval::map_score::{Score, complete, score};
use crate::services::control::event::NavEvent;
use crate::services::control::navigator::NavState;
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::magnetic::lost::Challenge;
use crate::services::magmap::CellPrediction;
use crate::services::mission::outcome::{
    FieldReading, GoalOutcome, MissionOutcome, PlannerMetrics,
};
use crate::services::survey::SurveyReport;
use crate::services::survey::online::MappingReport;
use crate::sim::true_world::TrueWorld;

/// One goal's outcome and its truth figures.
#[derive(Debug, Clone, Serialize)]
pub struct GoalResult {
    /// What the services know of it.
    #[serde(flatten)]
    pub outcome: GoalOutcome,
    /// Distance truly driven for this goal, m (evaluation: none without a truth).
    pub driven_m: Option<f64>,
    /// True distance from the goal at arrival (or at the end), m (evaluation).
    pub final_error_m: Option<f64>,
    /// For a field goal: how good the chosen point truly is (evaluation only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<FieldGoalCheck>,
}

/// A field goal's point against the true field's extreme over the same cells.
#[derive(Debug, Clone, Serialize)]
pub struct FieldGoalCheck {
    /// The true |B| at the goal's point, µT.
    pub true_b_ut: f64,
    /// The true extreme |B| over the grid's traversable cells, µT.
    pub true_extreme_ut: f64,
    /// Where that extreme is, m.
    pub true_extreme_at: (f64, f64),
    /// Distance from the goal's point to it, m.
    pub distance_m: f64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// The localizer, and its error against the truth over the run.
#[derive(Debug, Clone, Serialize)]
pub struct LocalizationStats {
    /// Which localizer.
    pub kind: LocalizerKind,
    /// Root-mean-square position error, m (evaluation).
    pub rmse_m: Option<f64>,
    /// Largest position error, m (evaluation).
    pub max_m: Option<f64>,
    /// Samples (one per control tick; 0 without a truth).
    pub samples: u64,
    /// Filter updates (AMCL), 0 for odometry alone.
    pub filter_updates: u64,
    /// Times a fresh cloud replaced the held one (the magnetic localizer's
    /// lost test).
    pub relocalizations: u64,
    /// Each time the lost test fired and a fresh cloud challenged the held
    /// one: when, why, and how it ended.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub challenges: Vec<Challenge>,
    /// Of those, the times it fired while the estimate was within
    /// [`crate::eval::lock::LOCK_RADIUS`] of the truth (evaluation).
    #[serde(skip_serializing_if = "is_zero")]
    pub false_alarms: u64,
    /// Times a fresh cloud replaced a held one that was within the lock
    /// radius of the truth (evaluation).
    #[serde(skip_serializing_if = "is_zero")]
    pub false_replacements: u64,
    /// Filter updates per second of motion, and the published estimate's
    /// error (evaluation).
    pub update_rate: Option<UpdateRate>,
    /// When the estimate came within 0.3 m for good, and false locks
    /// (evaluation).
    pub lock: Option<LockStats>,
}

/// What a navigation run adds to the report.
#[derive(Debug, Clone, Serialize)]
pub struct MissionReport {
    /// Per goal.
    pub goals: Vec<GoalResult>,
    /// Localization error.
    pub localization: LocalizationStats,
    /// The first plan.
    pub planner: Option<PlannerMetrics>,
    /// Obstacle stops.
    pub stop_events: usize,
    /// Smallest clearance to walls and obstacles seen, m (the twin only).
    pub min_clearance_m: Option<f64>,
    /// With `[survey]`: the share of the world's free cells a reading was
    /// truly taken within `eval::coverage::COVERAGE_RADIUS` of (evaluation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey_coverage: Option<f64>,
    /// The states the navigator went through.
    pub states: Vec<NavState>,
    /// Everything that happened.
    pub events: Vec<NavEvent>,
    /// `read_field` answers.
    pub field_readings: Vec<FieldReading>,
    /// Magnetometer readings taken (the survey file's rows).
    pub readings: u64,
    /// The survey drive, if the scenario has `[survey]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey: Option<SurveyReport>,
    /// The online map, if the scenario has `[mapping]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mapping: Option<MappingReport>,
    /// The map a SLAM localizer ends with, against the true field on the
    /// world's free cells (when the world has one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub learned_map: Option<Score>,
    /// Odometry against the truth over time (evaluation).
    pub odometry: Option<OdometryDrift>,
    /// Each obstacle stop and the braking after it (evaluation).
    pub braking: Option<Vec<Braking>>,
}

impl MissionReport {
    /// The report of `outcome`, its maps scored on `world`'s true field at
    /// the magnetometer's `height` when the world has one; the run's truth
    /// figures are left empty for [`crate::eval::evaluation::Evaluation`].
    pub fn new(outcome: MissionOutcome, world: &TrueWorld, height: f64) -> MissionReport {
        let mapping = outcome
            .mapping
            .map(|(report, cells)| scored_mapping(report, &cells, world, height));
        let learned_map = outcome
            .learned_map
            .filter(|_| world.field_known)
            .and_then(|cells| scored_learned_map(&cells, world, height));
        MissionReport {
            goals: outcome
                .goals
                .into_iter()
                .map(|outcome| GoalResult {
                    outcome,
                    driven_m: None,
                    final_error_m: None,
                    field: None,
                })
                .collect(),
            localization: LocalizationStats {
                kind: outcome.localizer.kind,
                rmse_m: None,
                max_m: None,
                samples: 0,
                filter_updates: outcome.localizer.filter_updates,
                relocalizations: outcome.localizer.relocalizations,
                challenges: outcome.localizer.challenges,
                false_alarms: 0,
                false_replacements: 0,
                update_rate: None,
                lock: None,
            },
            planner: outcome.planner,
            stop_events: outcome.stop_events,
            min_clearance_m: None,
            survey_coverage: None,
            states: outcome.states,
            events: outcome.events,
            field_readings: outcome.field_readings,
            readings: outcome.readings,
            survey: outcome.survey,
            mapping,
            learned_map,
            odometry: None,
            braking: None,
        }
    }
}

/// The online map's report with its final map scored on the free cells
/// against the true field (unscored, null, when the world gives none; the
/// MSE null too before the first solve).
fn scored_mapping(
    mut report: MappingReport,
    cells: &CellPrediction,
    world: &TrueWorld,
    height: f64,
) -> MappingReport {
    if !world.field_known {
        return report;
    }
    let truth = complete(&world.field_at(&cells.cells, height));
    let unknown = |v: [Option<f64>; 3]| v.map(|v| v.unwrap_or(f64::NAN));
    let reference: Vec<Vector3<f64>>;
    let pred = match &cells.prediction {
        Some(p) => &p.mean,
        None => {
            reference = world.field_at(&cells.cells, height);
            &reference
        }
    };
    let s = score("truth", pred, &truth);
    if cells.prediction.is_some() {
        report.mse_ut2 = unknown(s.mse);
    }
    report.field_variance_ut2 = unknown(s.variance);
    report
}

/// The learned map scored where it has seen the field: the cells whose
/// RMS σ is at most half the largest (the prior's, far from the route).
fn scored_learned_map(cells: &CellPrediction, world: &TrueWorld, height: f64) -> Option<Score> {
    let pred = cells.prediction.as_ref()?;
    let rms = |v: &Vector3<f64>| (v.sum() / 3.0).sqrt();
    let largest = pred.variance.iter().map(rms).fold(0.0, f64::max);
    let (seen, mean): (Vec<_>, Vec<_>) = cells
        .cells
        .iter()
        .zip(pred.mean.iter().zip(&pred.variance))
        .filter(|(_, (_, v))| rms(v) <= 0.5 * largest)
        .map(|(p, (m, _))| (*p, *m))
        .unzip();
    let truth = world.field_at(&seen, height);
    Some(score(
        "the true field on the free cells the map has seen (RMS σ at most half its largest)",
        &mean,
        &complete(&truth),
    ))
}
