//! What a fleet's run adds to the report: each robot's part, the contacts
//! between robots and their smallest separation.

use serde::Serialize;

use crate::base::pose::Pose2;
use crate::eval::report::MissionReport;

/// One robot's part of a fleet's report.
#[derive(Debug, Clone, Serialize)]
pub struct MemberReport {
    /// Its name and namespace.
    pub name: String,
    /// Its true pose at the end (evaluation).
    pub final_truth: Pose2,
    /// Distance it truly travelled, m.
    pub distance_m: f64,
    /// Contacts it began, with anything.
    pub collisions: u32,
    /// Of those, with another robot.
    pub robot_collisions: u32,
    /// With coordination: how many times it was held back for another.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub holds: Option<u32>,
    /// Its goals, localization and events.
    pub mission: MissionReport,
}

/// What a fleet's run adds to the report.
#[derive(Debug, Clone, Serialize)]
pub struct FleetReport {
    /// Every robot, in the order of `[[robots]]`.
    pub robots: Vec<MemberReport>,
    /// The smallest distance between two robots' footprints seen, m (none
    /// with one robot).
    pub min_separation_m: Option<f64>,
    /// Contacts between robots, each counted by both.
    pub robot_contacts: u32,
    /// With `[survey]`: the share of the free floor the robots' readings
    /// together came near (`eval::coverage`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey_coverage: Option<f64>,
    /// With `[survey]`: when the last robot's survey ended, s (none while
    /// one still ran at the end).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub survey_finished_s: Option<f64>,
    /// With coordination: the robots by priority, highest first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub priority: Option<Vec<String>>,
}
