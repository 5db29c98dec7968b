//! What a navigation run's services end with, and what they answer on the
//! way: each goal's outcome, the first plan, the readings asked for, the
//! maps to be scored. Nothing here is measured against the truth; the
//! report that adds those figures is the evaluation's
//! (`crate::eval::report`).

use serde::Serialize;

use crate::services::control::event::NavEvent;
use crate::services::control::navigator::NavState;
use crate::services::localize::kind::LocalizerKind;
use crate::services::magmap::CellPrediction;
use crate::services::plan::Algorithm;
use crate::services::survey::SurveyReport;
use crate::services::survey::online::MappingReport;

/// One goal's outcome, as the services know it.
#[derive(Debug, Clone, Serialize)]
pub struct GoalOutcome {
    /// As written.
    pub to: String,
    /// Where that is, m (null for a goal never started).
    #[serde(serialize_with = "crate::base::serde_fields::unknown_as_null")]
    pub point: (f64, f64),
    /// Whether the navigator arrived there.
    pub reached: bool,
    /// When it arrived, s.
    pub time_s: Option<f64>,
    /// Planned path length, m.
    pub planned_length_m: Option<f64>,
}

/// The first plan's figures.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerMetrics {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Path length, m.
    pub length_m: f64,
    /// Expanded nodes.
    pub expanded: usize,
    /// Search memory, KiB.
    pub memory_kib: f64,
}

/// A magnetometer reading asked for by `read_field`.
#[derive(Debug, Clone, Serialize)]
pub struct FieldReading {
    /// When, s.
    pub time: f64,
    /// Where the robot believed it was.
    pub estimate: (f64, f64),
    /// The reading, µT, sensor frame.
    pub field_ut: [f64; 3],
}

/// The localizer's own figures over the run.
#[derive(Debug, Clone)]
pub struct LocalizerOutcome {
    /// Which localizer.
    pub kind: LocalizerKind,
    /// Filter updates (AMCL), 0 for odometry alone.
    pub filter_updates: u64,
    /// Times a fresh cloud replaced the held one.
    pub relocalizations: u64,
    /// Each time the lost test fired, and how its challenge ended.
    pub challenges: Vec<crate::services::localize::magnetic::lost::Challenge>,
}

/// What a navigation run's services end with.
#[derive(Debug, Clone)]
pub struct MissionOutcome {
    /// Per goal, in order (unstarted ones not reached, at an unknown point).
    pub goals: Vec<GoalOutcome>,
    /// The localizer.
    pub localizer: LocalizerOutcome,
    /// The first plan.
    pub planner: Option<PlannerMetrics>,
    /// Obstacle stops.
    pub stop_events: usize,
    /// The states the navigator went through.
    pub states: Vec<NavState>,
    /// Everything that happened.
    pub events: Vec<NavEvent>,
    /// `read_field` answers.
    pub field_readings: Vec<FieldReading>,
    /// Magnetometer readings taken (the survey file's rows).
    pub readings: u64,
    /// The survey drive, if the scenario has `[survey]`.
    pub survey: Option<SurveyReport>,
    /// The online map, if the scenario has `[mapping]`, and its final
    /// prediction on the world's free cells.
    pub mapping: Option<(MappingReport, CellPrediction)>,
    /// The map a SLAM localizer ends with, on the world's free cells.
    pub learned_map: Option<CellPrediction>,
}

/// The answer to a go-to request.
#[derive(Debug, Clone, PartialEq)]
pub struct GoToAnswer {
    /// Whether the navigator took it (planned a path there).
    pub accepted: bool,
    /// Why not, or where to.
    pub message: String,
    /// Where the destination is, m.
    pub point: (f64, f64),
}

/// A plan as figures draw it: the path's cell centres and its corners, m.
#[derive(Debug, Clone, Default)]
pub struct PlannedPath {
    /// Every cell centre, start to goal.
    pub points: Vec<(f64, f64)>,
    /// The corners.
    pub corners: Vec<(f64, f64)>,
}
