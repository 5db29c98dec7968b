//! The JSON run report. Everything but `timing` is a pure function of the
//! scenario, the seed and the build, so two runs compare byte for byte once
//! `timing` is set aside.

use serde::Serialize;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;

/// A planar pose in a report.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseReport {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub yaw: f64,
}

impl From<Pose2> for PoseReport {
    fn from(p: Pose2) -> Self {
        PoseReport {
            x: p.x,
            y: p.y,
            yaw: p.yaw,
        }
    }
}

/// How far an estimate is from the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseError {
    /// Position error, m.
    pub position_m: f64,
    /// Heading error, rad (absolute, wrapped).
    pub heading_rad: f64,
}

impl PoseError {
    /// The error of `estimate` against `truth`.
    pub fn between(estimate: &Pose2, truth: &Pose2) -> PoseError {
        PoseError {
            position_m: estimate.distance(truth),
            heading_rad: crate::base::pose::angle_diff(estimate.yaw, truth.yaw).abs(),
        }
    }
}

/// How many messages of each kind the robot published.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct MessageCounts {
    /// `/scan`.
    pub scan: u64,
    /// `/odom`.
    pub odom: u64,
    /// `/imu`.
    pub imu: u64,
    /// `/magnetic_field`.
    pub magnetic_field: u64,
    /// `/joint_states`.
    pub joint_states: u64,
}

/// Wall-clock figures: the only part of a report that differs between runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Timing {
    /// Wall seconds the run took.
    pub wall_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Mean wall seconds of an online-map solve (`[mapping]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_solve_mean_s: Option<f64>,
    /// Longest online-map solve, wall seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_solve_max_s: Option<f64>,
    /// Mean wall-clock time of one localization filter update, ms
    /// (`std::time::Instant` around the update); none without updates.
    pub filter_update_ms: Option<f64>,
}

/// The report of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// World name.
    pub world: String,
    /// Robot name.
    pub robot: String,
    /// The run's seed.
    pub seed: u64,
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Where the robot truly ended (map frame); none without a truth.
    pub final_truth: Option<PoseReport>,
    /// Where odometry says it ended, put in the map frame through the start pose.
    pub final_odometry: PoseReport,
    /// Odometry against the truth at the end.
    pub odometry_error: Option<PoseError>,
    /// Distance truly driven, m.
    pub distance_m: Option<f64>,
    /// Distance by odometry, m.
    pub odometry_distance_m: f64,
    /// Times the robot came into contact with a wall or an obstacle (the twin).
    pub collisions: Option<u32>,
    /// Deepest overlap with a wall or obstacle, m (the twin).
    pub max_penetration_m: Option<f64>,
    /// Messages published.
    pub messages: MessageCounts,
    /// What the link to a robot over the network did (`navtwin drive`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub link: Option<crate::run::link::LinkReport>,
    /// Goals, localization, planner, events: when the navigator drove.
    pub mission: Option<crate::eval::report::MissionReport>,
    /// Each expectation and whether it held.
    pub expectations: Vec<crate::eval::expect::Checked>,
    /// Pass when every expectation held (or none were set), else fail.
    pub verdict: Verdict,
    /// Wall-clock figures.
    pub timing: Timing,
    /// A fleet's every robot (the fields above are its first robot's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fleet: Option<crate::run::fleet_report::FleetReport>,
}

/// Whether a run held to its scenario's expectations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every expectation held (or none were set).
    Pass,
    /// One or more did not.
    Fail,
}

impl Verdict {
    /// The verdict on `expectations`.
    pub fn of(expectations: &[crate::eval::expect::Checked]) -> Verdict {
        if expectations.iter().all(|e| e.passed) {
            Verdict::Pass
        } else {
            Verdict::Fail
        }
    }

    /// As reports and sweep files write it: `pass` or `fail`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "fail",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Report {
    /// Writes the report as pretty JSON, whole or not at all; a figure
    /// that could not be computed is `null` with its reason beside it
    /// ([`crate::base::null_figures`]), and the rest is written.
    pub fn write(&self, path: &Path) -> Result<()> {
        let json = crate::base::null_figures::to_pretty_json(self)
            .map_err(|e| Error::Request(format!("report: cannot encode: {e}")))?;
        crate::base::error::write_atomic(path, format!("{json}\n").as_bytes())
    }

    /// Whether every expectation held.
    pub fn passed(&self) -> bool {
        self.expectations.iter().all(|e| e.passed)
    }

    /// One line: the verdict, and what failed by how much.
    pub fn verdict_line(&self) -> String {
        let failed: Vec<String> = self
            .expectations
            .iter()
            .filter(|e| !e.passed)
            .map(|e| format!("{}: {}", e.name, e.detail))
            .collect();
        if failed.is_empty() {
            format!(
                "PASS {} ({} expectations)",
                self.scenario,
                self.expectations.len()
            )
        } else {
            format!("FAIL {}: {}", self.scenario, failed.join("; "))
        }
    }

    /// A few lines for a person.
    pub fn summary(&self) -> String {
        let metres = |v: Option<f64>| v.map_or("n/a".to_string(), |v| format!("{v:.3} m"));
        let mut goals = String::new();
        if let Some(m) = &self.mission {
            for g in &m.goals {
                goals.push_str(&format!(
                    "\n  goal {:<10} {} at {}, off by {}",
                    g.outcome.to,
                    if g.outcome.reached {
                        "reached"
                    } else {
                        "NOT reached"
                    },
                    g.outcome.time_s.map_or("-".into(), |t| format!("{t:.1} s")),
                    metres(g.final_error_m)
                ));
            }
            goals.push_str(&format!(
                "\n  localization {}: RMSE {}, max {}; obstacle stops {}",
                m.localization.kind.name(),
                metres(m.localization.rmse_m),
                metres(m.localization.max_m),
                m.stop_events
            ));
            let l = &m.localization;
            if !l.challenges.is_empty() {
                goals.push_str(&format!(
                    "; the lost test fired {} time(s), a fresh cloud replaced the held one {} time(s)",
                    l.challenges.len(),
                    l.relocalizations
                ));
                for c in &l.challenges {
                    goals.push_str(&format!("\n    {}", c.describe()));
                }
            }
        }
        if let Some(f) = &self.fleet {
            goals.push_str(&format!(
                "\n  fleet of {} (above: {}): robot contacts {}, smallest separation {}",
                f.robots.len(),
                f.robots.first().map_or("", |r| r.name.as_str()),
                f.robot_contacts,
                metres(f.min_separation_m)
            ));
            for r in &f.robots {
                let reached = r.mission.goals.iter().filter(|g| g.outcome.reached).count();
                goals.push_str(&format!(
                    "\n    {:<8} at ({:+.3}, {:+.3}), driven {:.3} m, goals {reached} of {}, obstacle stops {}, collisions {} ({} with robots)",
                    r.name,
                    r.final_truth.x,
                    r.final_truth.y,
                    r.distance_m,
                    r.mission.goals.len(),
                    r.mission.stop_events,
                    r.collisions,
                    r.robot_collisions
                ));
            }
        }
        for e in &self.expectations {
            let tag = match (e.unavailable, e.passed) {
                (true, _) => "n/a ",
                (false, true) => "ok  ",
                (false, false) => "FAIL",
            };
            goals.push_str(&format!("\n  {tag} {}: {}", e.name, e.detail));
        }
        let o = &self.final_odometry;
        let truth = match (&self.final_truth, &self.odometry_error) {
            (Some(t), Some(e)) => format!(
                "\n  truth    x {:+.3} y {:+.3} yaw {:+.3}\n  \
                 odometry x {:+.3} y {:+.3} yaw {:+.3}  (error {:.3} m, {:.3} rad)",
                t.x, t.y, t.yaw, o.x, o.y, o.yaw, e.position_m, e.heading_rad
            ),
            _ => format!(
                "\n  odometry x {:+.3} y {:+.3} yaw {:+.3}  (no truth to compare)",
                o.x, o.y, o.yaw
            ),
        };
        let head = format!(
            "{}: {:.1} s simulated in {:.2} s ({:.0}x real time){truth}\n  \
             driven {} (odometry {:.3} m), collisions {}",
            self.scenario,
            self.simulated_s,
            self.timing.wall_s,
            self.timing.real_time_factor,
            metres(self.distance_m),
            self.odometry_distance_m,
            self.collisions.map_or("n/a".to_string(), |c| c.to_string()),
        );
        head + &goals
    }
}
