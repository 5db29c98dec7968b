//! Expectations: what must hold for a scenario to pass, checked against the
//! report, each with how far it was off.
//!
//! ```toml
//! [expect]
//! reach_all_goals = true
//! goal_tolerance_m = 0.1
//! max_time_s = 60.0
//! no_collision = true
//! max_localization_error_m = 0.1
//! min_obstacle_clearance_m = 0.2
//! expect_event = ["obstacle stop"]
//! field_goal_margin_ut = 2.0         # a field goal's true |B| within this of the true extreme
//! field_goal_within_m = 0.5          # a field goal's point within this of the true extreme
//! max_map_mse_ut2 = 4.0              # the online map's final MSE, every axis ([mapping])
//! min_survey_coverage = 0.9          # share of the free floor a reading came within 0.25 m of ([survey])
//! min_readings = 1000                # magnetometer readings taken
//! ```

use serde::{Deserialize, Serialize};

use crate::eval::report::{GoalResult, MissionReport};
use crate::services::control::event::{EventKind, KindTest};

/// `[expect]`: what must hold for the run to pass.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Expectations {
    /// Every goal reached within `goal_tolerance_m`.
    pub reach_all_goals: Option<bool>,
    /// How close to a goal counts as reached, m (default: the follower's tolerance).
    pub goal_tolerance_m: Option<f64>,
    /// All goals reached by this simulated time, s.
    pub max_time_s: Option<f64>,
    /// No contact with walls or obstacles.
    pub no_collision: Option<bool>,
    /// The localizer's estimate never further than this from the truth, m.
    pub max_localization_error_m: Option<f64>,
    /// The robot never closer than this to a wall or obstacle, m.
    pub min_obstacle_clearance_m: Option<f64>,
    /// Events that must happen, by kind (the words their text begins with).
    #[serde(default)]
    pub expect_event: Vec<ExpectedEvent>,
    /// Each field goal's point has a true |B| within this of the true
    /// extreme over the same cells, µT.
    pub field_goal_margin_ut: Option<f64>,
    /// Each field goal's point is within this of the true extreme, m.
    pub field_goal_within_m: Option<f64>,
    /// The online map's final MSE against the true field, every axis, µT².
    pub max_map_mse_ut2: Option<f64>,
    /// At least this many magnetometer readings taken.
    pub min_readings: Option<u64>,
    /// At least this share (0–1) of the world's free cells had a reading
    /// truly taken within `eval::coverage::COVERAGE_RADIUS` ([survey]; a
    /// fleet's robots together).
    pub min_survey_coverage: Option<f64>,
    /// A fleet's robots never touch each other.
    pub no_robot_contact: Option<bool>,
    /// A fleet's robots' footprints never closer than this, m.
    pub min_robot_separation_m: Option<f64>,
}

/// An `expect_event` entry: a kind of navigator event, named by the words
/// its text begins with ("obstacle stop", "mode auto"; see
/// [`EventKind::WORDS`]).
#[derive(Debug, Clone, Copy)]
pub struct ExpectedEvent {
    words: &'static str,
    test: KindTest,
}

impl ExpectedEvent {
    /// The kind named `words`.
    pub fn named(words: &str) -> Option<ExpectedEvent> {
        EventKind::WORDS
            .iter()
            .find(|(w, _)| *w == words)
            .map(|&(words, test)| ExpectedEvent { words, test })
    }

    /// Whether `event` is of this kind.
    pub fn matches(&self, event: &EventKind) -> bool {
        (self.test)(event)
    }
}

impl Serialize for ExpectedEvent {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.words)
    }
}

impl<'de> Deserialize<'de> for ExpectedEvent {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let words = String::deserialize(d)?;
        ExpectedEvent::named(&words).ok_or_else(|| {
            let known: Vec<String> = EventKind::WORDS
                .iter()
                .map(|(w, _)| format!("\"{w}\""))
                .collect();
            serde::de::Error::custom(format!(
                "unknown event \"{words}\": expected one of {}",
                known.join(", ")
            ))
        })
    }
}

/// One checked expectation.
#[derive(Debug, Clone, Serialize)]
pub struct Checked {
    /// Its name as in the file.
    pub name: String,
    /// Whether it held (true when it could not be checked).
    pub passed: bool,
    /// What was measured against what was asked.
    pub detail: String,
    /// It needs what this run has not (the truth, the twin's physics): not checked.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub unavailable: bool,
}

/// A checked expectation.
pub fn check(name: &str, passed: bool, detail: String) -> Checked {
    Checked {
        name: name.into(),
        passed,
        detail,
        unavailable: false,
    }
}

/// Needed by an expectation: the true pose (a twin, or a truth topic).
pub const TRUTH: &str = "the ground truth";
/// Needed by an expectation: the twin's walls and contacts.
pub const PHYSICS: &str = "the twin's physics";

/// An expectation this run cannot check: it needs `what` ([`TRUTH`] or [`PHYSICS`]).
pub fn unavailable(name: &str, what: &str) -> Checked {
    Checked {
        name: name.into(),
        passed: true,
        detail: format!("not checked: it needs {what}, which this run has not"),
        unavailable: true,
    }
}

/// The check every run gets, asked or not, when the robot left the world's
/// bounds (at `time`, at `x`, `y`): the run fails saying so and ends there.
pub fn left_world(time: f64, x: f64, y: f64) -> Checked {
    check(
        "inside_world",
        false,
        format!("the robot left the world's bounds at {time:.2} s, at ({x:.2}, {y:.2})"),
    )
}

/// Needed by an expectation: a fleet of robots in one world.
pub const FLEET: &str = "a fleet ([[robots]])";

/// Checks the fleet's expectations set in `expect`: the contacts between
/// robots (`robot_contacts`, none without a fleet) and their smallest
/// separation (m).
pub fn evaluate_fleet(
    expect: &Expectations,
    robot_contacts: Option<u32>,
    min_separation: Option<f64>,
) -> Vec<Checked> {
    let mut out = Vec::new();
    if expect.no_robot_contact == Some(true) {
        out.push(match robot_contacts {
            Some(n) => check(
                "no_robot_contact",
                n == 0,
                format!("{n} contacts between robots"),
            ),
            None => unavailable("no_robot_contact", FLEET),
        });
    }
    if let Some(limit) = expect.min_robot_separation_m {
        let name = "min_robot_separation_m";
        out.push(match (robot_contacts, min_separation) {
            (Some(_), Some(gap)) => check(
                name,
                gap >= limit,
                format!("closest {gap:.3} m, limit {limit} m"),
            ),
            _ => unavailable(name, FLEET),
        });
    }
    out
}

/// Checks every expectation set in `expect`.
pub fn evaluate(
    expect: &Expectations,
    mission: Option<&MissionReport>,
    collisions: Option<u32>,
) -> Vec<Checked> {
    let mut out = Vec::new();
    let goals = mission.map_or(&[][..], |m| &m.goals[..]);
    if expect.reach_all_goals == Some(true) {
        out.push(reach_all_goals(goals, expect.goal_tolerance_m));
    }
    if let Some(limit) = expect.max_time_s {
        out.push(max_time(goals, limit));
    }
    if expect.no_collision == Some(true) {
        out.push(match collisions {
            Some(n) => check("no_collision", n == 0, format!("{n} collisions")),
            None => unavailable("no_collision", PHYSICS),
        });
    }
    if let (Some(limit), Some(m)) = (expect.max_localization_error_m, mission) {
        out.push(match m.localization.max_m {
            Some(e) => check(
                "max_localization_error_m",
                e <= limit,
                format!("max error {e:.3} m, limit {limit} m"),
            ),
            None => unavailable("max_localization_error_m", TRUTH),
        });
    }
    if let (Some(limit), Some(m)) = (expect.min_obstacle_clearance_m, mission) {
        out.push(match m.min_clearance_m {
            Some(c) => check(
                "min_obstacle_clearance_m",
                c >= limit,
                format!("min clearance {c:.3} m, limit {limit} m"),
            ),
            None => unavailable("min_obstacle_clearance_m", PHYSICS),
        });
    }
    for wanted in &expect.expect_event {
        let seen = mission.is_some_and(|m| m.events.iter().any(|e| wanted.matches(&e.kind)));
        out.push(check(
            "expect_event",
            seen,
            format!(
                "\"{}\" {}",
                wanted.words,
                if seen { "happened" } else { "never happened" }
            ),
        ));
    }
    out
}

/// `reach_all_goals`: every goal reached, within `tolerance` of it when
/// given and a truth measured it (without a truth the navigator's own
/// "arrived" is all there is).
fn reach_all_goals(goals: &[GoalResult], tolerance: Option<f64>) -> Checked {
    let missed: Vec<String> = goals
        .iter()
        .filter(|g| {
            !g.outcome.reached
                || tolerance
                    .zip(g.final_error_m)
                    .is_some_and(|(t, e)| e.is_nan() || e > t)
        })
        .map(|g| match g.final_error_m {
            Some(e) if e.is_finite() => format!("{} (off by {e:.3} m)", g.outcome.to),
            _ if g.outcome.point.0.is_nan() => format!("{} (never started)", g.outcome.to),
            _ => g.outcome.to.clone(),
        })
        .collect();
    let passed = missed.is_empty() && !goals.is_empty();
    let judged_by_truth = goals.iter().all(|g| g.final_error_m.is_some());
    let detail = if passed && !judged_by_truth {
        format!(
            "{} goals reached (by the navigator; no truth to measure the error)",
            goals.len()
        )
    } else if passed {
        format!("{} goals reached", goals.len())
    } else if goals.is_empty() {
        "no goals".into()
    } else {
        format!("not reached: {}", missed.join(", "))
    };
    check("reach_all_goals", passed, detail)
}

/// `max_time_s`: every goal reached by `limit` seconds.
fn max_time(goals: &[GoalResult], limit: f64) -> Checked {
    let last = goals
        .iter()
        .map(|g| g.outcome.time_s)
        .try_fold(0.0, |latest: f64, t| t.map(|t| latest.max(t)));
    check(
        "max_time_s",
        last.is_some_and(|t| t <= limit),
        match last {
            Some(t) => format!("last goal at {t:.2} s, limit {limit} s"),
            None => format!("a goal was never reached, limit {limit} s"),
        },
    )
}
