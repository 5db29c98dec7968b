//! `--inflation robot|RADIUS` (with `--margin`): how far the planning
//! grid keeps the robot's centre from obstacles, parsed.

use crate::base::error::{Error, Result};
use crate::world::planning_grid::Inflation;

/// The inflation `--inflation text` asks for: `robot` is the robot's
/// radius plus `margin`; otherwise a radius in metres, finite and ≥ 0
/// (`margin` unused).
pub fn parse_inflation(text: &str, margin: f64) -> Result<Inflation> {
    if text == "robot" {
        return Ok(Inflation::Robot { margin });
    }
    text.parse::<f64>()
        .ok()
        .filter(|r| r.is_finite() && *r >= 0.0)
        .map(Inflation::Radius)
        .ok_or_else(|| {
            Error::Request(format!(
                "--inflation {text}: expected \"robot\" or a radius ≥ 0 in metres"
            ))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_takes_the_margin() {
        assert_eq!(
            parse_inflation("robot", 0.05).unwrap(),
            Inflation::Robot { margin: 0.05 }
        );
    }

    #[test]
    fn a_radius_is_metres_at_least_zero() {
        assert_eq!(parse_inflation("0", 1.0).unwrap(), Inflation::Radius(0.0));
        assert_eq!(
            parse_inflation("0.25", 1.0).unwrap(),
            Inflation::Radius(0.25)
        );
    }

    #[test]
    fn anything_else_is_refused() {
        for bad in ["-0.1", "Robot", "", "nan", "inf", "0.2m"] {
            assert_eq!(
                parse_inflation(bad, 0.0).unwrap_err().to_string(),
                format!("--inflation {bad}: expected \"robot\" or a radius ≥ 0 in metres")
            );
        }
    }
}
