//! The rules `navtwin magmap`'s flags keep before anything is read: each
//! number within the bounds registry, and no output over an input.

use std::path::{Path, PathBuf};

use crate::base::bounds::{check_flag, memory_context};
use crate::base::error::{Result, check_not_input};

/// The flags of `navtwin magmap` its rules read, as given on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct MagmapFlags {
    /// The survey readings file (`SURVEY`).
    pub survey: PathBuf,
    /// `--world`.
    pub world: Option<PathBuf>,
    /// `--at`: the points to predict at.
    pub at: Option<PathBuf>,
    /// `--out`: the map (or the study's folder).
    pub out: Option<PathBuf>,
    /// `--png`: the figure.
    pub png: Option<PathBuf>,
    /// `--spacing`, m of sensor path.
    pub spacing: f64,
    /// `--mount-x`, m.
    pub mount_x: f64,
    /// `--pose-sigma`, m.
    pub pose_sigma: f64,
    /// `--basis`: basis functions of the reduced-rank models.
    pub basis: Option<usize>,
    /// `--sizes`: the study's training sizes.
    pub sizes: Vec<usize>,
}

impl MagmapFlags {
    /// The flags against the bounds registry (`--basis` also against the
    /// memory free), and `--png` and `--out` apart from the survey, the
    /// world and the points.
    pub fn check(&self) -> Result<()> {
        check_flag("--spacing", self.spacing, &[])?;
        check_flag("--mount-x", self.mount_x, &[])?;
        check_flag("--pose-sigma", self.pose_sigma, &[])?;
        if let Some(basis) = self.basis {
            check_flag("--basis", basis as f64, &memory_context())?;
        }
        for size in &self.sizes {
            check_flag("--sizes", *size as f64, &[])?;
        }
        let inputs: Vec<&Path> = [Some(&self.survey), self.world.as_ref(), self.at.as_ref()]
            .into_iter()
            .flatten()
            .map(|p| p.as_path())
            .collect();
        for out in [&self.png, &self.out].into_iter().flatten() {
            check_not_input(out, &inputs)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One flag changed from the defaults.
    type Change = fn(&mut MagmapFlags);

    /// The flags as `navtwin magmap SURVEY --world W` has them by default.
    fn flags() -> MagmapFlags {
        MagmapFlags {
            survey: "survey.csv".into(),
            world: Some("world.toml".into()),
            at: None,
            out: None,
            png: None,
            spacing: crate::services::magmap::thin::DEFAULT_SPACING,
            mount_x: -0.18,
            pose_sigma: 0.0,
            basis: None,
            sizes: crate::run::study::magmap::DEFAULT_SIZES.to_vec(),
        }
    }

    fn message(f: &MagmapFlags) -> String {
        f.check().expect_err("an error").to_string()
    }

    #[test]
    fn the_defaults_pass() {
        flags().check().unwrap();
    }

    #[test]
    fn numbers_out_of_bounds_are_refused_by_name() {
        let cases: [(&str, Change); 6] = [
            ("--spacing -1:", |f| f.spacing = -1.0),
            ("--spacing 11:", |f| f.spacing = 11.0),
            ("--mount-x -10.5:", |f| f.mount_x = -10.5),
            ("--pose-sigma NaN:", |f| f.pose_sigma = f64::NAN),
            ("--basis 15:", |f| f.basis = Some(15)),
            ("--sizes 3:", |f| f.sizes = vec![100, 3]),
        ];
        for (start, change) in cases {
            let mut f = flags();
            change(&mut f);
            let m = message(&f);
            assert!(m.starts_with(start), "{start} {m}");
        }
    }

    #[test]
    fn the_spacing_is_checked_first() {
        let mut f = flags();
        f.spacing = -1.0;
        f.mount_x = 100.0;
        assert!(message(&f).starts_with("--spacing -1:"));
    }

    #[test]
    fn an_output_may_not_be_an_input() {
        let mut f = flags();
        f.at = Some("Cargo.toml".into());
        f.out = Some("Cargo.toml".into());
        assert_eq!(
            message(&f),
            "Cargo.toml: is the input Cargo.toml; write the output elsewhere"
        );
        f.out = Some("target-does-not-exist.csv".into());
        f.check().unwrap();
    }
}
