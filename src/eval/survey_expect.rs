//! The survey's and the field goals' expectations, checked against the
//! mission's report (the `[expect]` keys `field_goal_margin_ut`,
//! `field_goal_within_m`, `max_map_mse_ut2`, `min_readings` and
//! `min_survey_coverage`).

use crate::eval::expect::{Checked, Expectations, check};
use crate::eval::report::MissionReport;
use crate::services::survey::online::MappingReport;

/// Checks every survey expectation set in `expect` on one robot's run; one
/// with nothing to check (no field goal, no map) fails.
pub fn evaluate(expect: &Expectations, mission: Option<&MissionReport>) -> Vec<Checked> {
    let mut out = evaluate_field_goals(expect, mission);
    let survey = Gathered {
        mapping: mission.and_then(|m| m.mapping.as_ref()),
        readings: mission.map_or(0, |m| m.readings),
        coverage: mission.and_then(|m| m.survey_coverage),
    };
    out.extend(evaluate_survey(expect, &survey));
    out
}

/// What a survey, of one robot or a fleet, gathered.
pub struct Gathered<'a> {
    /// The online map, scored.
    pub mapping: Option<&'a MappingReport>,
    /// Magnetometer readings taken.
    pub readings: u64,
    /// The share of the free cells covered (`eval::coverage`).
    pub coverage: Option<f64>,
}

/// Checks `expect`'s field goal keys on one robot's goals.
pub fn evaluate_field_goals(
    expect: &Expectations,
    mission: Option<&MissionReport>,
) -> Vec<Checked> {
    let mut out = Vec::new();
    let field_goals: Vec<_> = mission
        .map(|m| {
            m.goals
                .iter()
                .filter_map(|g| g.field.as_ref().map(|f| (g.outcome.to.as_str(), f)))
                .collect()
        })
        .unwrap_or_default();
    if let Some(margin) = expect.field_goal_margin_ut {
        let worst = field_goals
            .iter()
            .map(|(to, f)| (to, (f.true_extreme_ut - f.true_b_ut).abs()))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        out.push(match worst {
            Some((to, off)) => check(
                "field_goal_margin_ut",
                off <= margin,
                format!("{to}: true |B| {off:.2} µT from the true extreme, limit {margin} µT"),
            ),
            None => check("field_goal_margin_ut", false, "no field goal".into()),
        });
    }
    if let Some(limit) = expect.field_goal_within_m {
        let worst = field_goals
            .iter()
            .map(|(to, f)| (to, f.distance_m))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        out.push(match worst {
            Some((to, d)) => check(
                "field_goal_within_m",
                d <= limit,
                format!("{to}: {d:.2} m from the true extreme, limit {limit} m"),
            ),
            None => check("field_goal_within_m", false, "no field goal".into()),
        });
    }
    out
}

/// Checks `expect`'s map, readings and coverage keys on what `survey`
/// gathered.
pub fn evaluate_survey(expect: &Expectations, survey: &Gathered) -> Vec<Checked> {
    let mut out = Vec::new();
    if let Some(limit) = expect.max_map_mse_ut2 {
        out.push(match survey.mapping {
            Some(map) => {
                let worst = map.mse_ut2.iter().copied().fold(f64::NAN, f64::max);
                check(
                    "max_map_mse_ut2",
                    worst <= limit,
                    format!(
                        "MSE x {:.3}, y {:.3}, z {:.3} µT², limit {limit} µT²",
                        map.mse_ut2[0], map.mse_ut2[1], map.mse_ut2[2]
                    ),
                )
            }
            None => check("max_map_mse_ut2", false, "no online map".into()),
        });
    }
    if let Some(least) = expect.min_readings {
        let n = survey.readings;
        out.push(check(
            "min_readings",
            n >= least,
            format!("{n} readings, at least {least}"),
        ));
    }
    if let Some(least) = expect.min_survey_coverage {
        out.push(match survey.coverage {
            Some(c) => check(
                "min_survey_coverage",
                c >= least,
                format!(
                    "{:.1} % of the free floor covered, at least {:.1} %",
                    c * 100.0,
                    least * 100.0
                ),
            ),
            None => check("min_survey_coverage", false, "no survey".into()),
        });
    }
    out
}
