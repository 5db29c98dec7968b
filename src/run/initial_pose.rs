//! `--initial x,y,yaw`: a start pose typed on the command line, parsed.

use std::str::FromStr;

use crate::base::error::Error;
use crate::base::pose::Pose2;

/// The start `navtwin localize --initial` gives in the map: `x,y,yaw`
/// (m, m, rad), three finite numbers, each trimmed of spaces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialPose(pub Pose2);

impl FromStr for InitialPose {
    type Err = Error;

    /// Parses `x,y,yaw`; anything else is a request error naming the flag
    /// and the text as given.
    fn from_str(s: &str) -> Result<Self, Error> {
        let expected = || Error::Request(format!("--initial {s}: expected x,y,yaw"));
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| expected())?;
        match v[..] {
            [x, y, yaw] if v.iter().all(|c| c.is_finite()) => {
                Ok(InitialPose(Pose2::new(x, y, yaw)))
            }
            _ => Err(expected()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Pose2, String> {
        s.parse::<InitialPose>()
            .map(|p| p.0)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn accepts_three_numbers() {
        assert_eq!(parse("1,2,0.5"), Ok(Pose2::new(1.0, 2.0, 0.5)));
        assert_eq!(parse("-1.5,-2,-3.1"), Ok(Pose2::new(-1.5, -2.0, -3.1)));
        assert_eq!(parse(" 1 , 2 ,3 "), Ok(Pose2::new(1.0, 2.0, 3.0)));
        assert_eq!(parse("1e0,2E1,0"), Ok(Pose2::new(1.0, 20.0, 0.0)));
    }

    #[test]
    fn rejects_what_is_not_three_finite_numbers() {
        for bad in [
            "", "1", "1,2", "1,2,3,4", "a,b,c", "1,,3", "1;2;3", "1,2,nan", "inf,0,0", "1,2,3,",
        ] {
            assert_eq!(
                parse(bad),
                Err(format!("--initial {bad}: expected x,y,yaw")),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn the_message_keeps_the_text_as_given() {
        assert_eq!(
            parse(" 1, x ,3"),
            Err("--initial  1, x ,3: expected x,y,yaw".to_string())
        );
    }
}
