//! A sweep's metrics: dotted paths into a run's JSON report
//! (`mission.goals.0.final_error_m`), read from each report, and checked
//! before the first run against the report of a short trial of the first
//! point, so a misspelt path fails at once instead of giving empty columns.

use crate::base::error::{Error, Result};
use crate::run::scenario::Scenario;

use crate::run::sweep::Sweep;

/// Simulated seconds of the trial run whose report the paths are checked on.
const TRIAL_S: f64 = 0.1;

/// The value at a dotted path of a JSON report (array items by number), as
/// a number; NaN where there is none.
pub fn value(report: &serde_json::Value, path: &str) -> f64 {
    path.split('.')
        .try_fold(report, |v, k| match v {
            serde_json::Value::Array(items) => k.parse::<usize>().ok().and_then(|i| items.get(i)),
            _ => v.get(k),
        })
        .and_then(|v| v.as_f64())
        .unwrap_or(f64::NAN)
}

/// Fails unless every metric of `sweep` names a field of the report that
/// `first` (its first point) makes. An array item that the trial did not
/// reach (a braking event, a goal's later sample) is taken on trust, its
/// path checked against the first item when there is one.
pub fn check(sweep: &Sweep, first: &Scenario) -> Result<()> {
    let mut trial = first.clone();
    trial.duration = trial.duration.min(TRIAL_S);
    // The trial is only a shape; if it cannot run, the real run will say why.
    let Ok(report) = crate::run::runner::run(&trial, None) else {
        return Ok(());
    };
    let report = serde_json::to_value(&report).map_err(|e| Error::Request(e.to_string()))?;
    for metric in &sweep.metrics {
        names_something(&report, metric).map_err(|why| {
            Error::invalid(
                &sweep.path,
                "metrics",
                format!("{metric} names nothing in the report: {why}"),
            )
        })?;
    }
    Ok(())
}

/// Whether `path` can name a value of reports shaped like `report`.
fn names_something(report: &serde_json::Value, path: &str) -> std::result::Result<(), String> {
    let mut at = report;
    let mut walked = Vec::new();
    for key in path.split('.') {
        at = match at {
            serde_json::Value::Object(fields) => match fields.get(key) {
                Some(v) => v,
                None => {
                    let known: Vec<&str> = fields.keys().map(String::as_str).collect();
                    return Err(format!(
                        "{} has no {key} (it has: {})",
                        if walked.is_empty() {
                            "the report".to_string()
                        } else {
                            walked.join(".")
                        },
                        known.join(", ")
                    ));
                }
            },
            serde_json::Value::Array(items) => {
                if key.parse::<usize>().is_err() {
                    return Err(format!(
                        "{} is a list: index it by number",
                        walked.join(".")
                    ));
                }
                match items
                    .get(key.parse::<usize>().unwrap_or(0))
                    .or(items.first())
                {
                    Some(v) => v,
                    None => return Ok(()),
                }
            }
            _ => return Err(format!("{} is a value, not a section", walked.join("."))),
        };
        walked.push(key);
    }
    if at.is_object() || at.is_array() {
        return Err(format!("{path} is a section, not a number"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_checked_against_the_report_shape() {
        let report = serde_json::json!({
            "odometry_error": {"position_m": 0.1},
            "mission": {"braking": [], "goals": [{"final_error_m": 0.02}]}
        });
        assert_eq!(
            names_something(&report, "odometry_error.position_m"),
            Ok(())
        );
        assert_eq!(
            names_something(&report, "mission.braking.3.braking_m"),
            Ok(())
        );
        assert_eq!(
            names_something(&report, "mission.goals.1.final_error_m"),
            Ok(())
        );
        assert!(names_something(&report, "mission.goals.0.nothing").is_err());
        assert!(names_something(&report, "odometry_eror.position_m").is_err());
        assert!(names_something(&report, "mission").is_err());
        assert!(value(&report, "mission.goals.0.final_error_m") == 0.02);
        assert!(value(&report, "mission.goals.5.final_error_m").is_nan());
    }
}
