//! `navtwin localize`'s flags made into a localization config: the rules
//! the flags keep (the bounds registry, outputs apart from inputs, a method
//! that replays and what it needs) and the [`LocalizationConfig`] they
//! assemble.

use std::path::{Path, PathBuf};

use crate::base::bounds::{check_flag, memory_context};
use crate::base::error::{Error, Result, check_not_input};
use crate::services::localize::config::LocalizationConfig;
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::magnetic::MagneticParams;
use crate::services::localize::slam::SlamParams;

/// The flags of `navtwin localize` that its rules and its config read,
/// as given on the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalizeFlags {
    /// The readings file (`READINGS`).
    pub readings: Option<PathBuf>,
    /// `--map`: the field map.
    pub map: Option<PathBuf>,
    /// `--out`: the track (or the study's folder).
    pub out: Option<PathBuf>,
    /// `--png`: the figure.
    pub png: Option<PathBuf>,
    /// `--map-out`: the learned map of magnetic-slam.
    pub map_out: Option<PathBuf>,
    /// `--study`.
    pub study: bool,
    /// `--jobs`: runs of the study at once.
    pub jobs: usize,
    /// `--method`: magnetic or magnetic-slam.
    pub method: String,
    /// `--basis`: basis functions of the SLAM map.
    pub basis: Option<usize>,
    /// `--length`: length-scale of the SLAM map, m.
    pub length: Option<f64>,
    /// `--sigma-f`: σ_f of the SLAM map's potential, µT·m.
    pub sigma_f: Option<f64>,
    /// `--sigma`: the field's extra per-axis σ (SLAM: a reading's σ), µT.
    pub sigma: Option<f64>,
    /// `--particles`: most particles.
    pub particles: usize,
    /// `--min-particles`: fewest particles KLD sampling keeps.
    pub min_particles: usize,
    /// `--global`: start with particles over the whole map.
    pub global: bool,
    /// `--magnitude-only`: match |B| alone.
    pub magnitude_only: bool,
    /// `--mount-x`: the magnetometer's x in base_link, m.
    pub mount_x: f64,
    /// The `[localization.magnetic]` knobs given on the command line.
    pub magnetic: MagneticFlags,
}

/// `[localization.magnetic]`'s settings as `navtwin localize` flags, each
/// over its default when given (the names in [`MagneticParams`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MagneticFlags {
    /// `--lost-nis`: the lost test's threshold (0: never lost).
    pub lost_nis: Option<f64>,
    /// `--lost-window`: field updates the lost test averages over.
    pub lost_window: Option<usize>,
    /// `--max-inflation`: the largest factor on the sensor's σ² before a challenge.
    pub max_inflation: Option<f64>,
    /// `--challenge-log-ratio`: the log Bayes factor a fresh cloud needs to replace.
    pub challenge_log_ratio: Option<f64>,
    /// `--challenge-window`: field updates after which the held cloud stays.
    pub challenge_window: Option<usize>,
    /// `--outlier-fraction`: the weight of each axis's outlier component.
    pub outlier_fraction: Option<f64>,
    /// `--outlier-sigma`: its standard deviation beyond the inlier's, µT.
    pub outlier_sigma: Option<f64>,
    /// `--bias-length`: path over which the residual offset is estimated, m.
    pub bias_length: Option<f64>,
    /// `--misalignment`: the mount's known roll, pitch, yaw, degrees.
    pub misalignment: Option<[f64; 3]>,
    /// `--misalignment-std`: the mount's unknown misalignment, degrees.
    pub misalignment_std: Option<f64>,
    /// `--error-length`: path over which the map's error stays correlated, m.
    pub error_length: Option<f64>,
    /// `--update-min-d`: odometry translation between field updates, m.
    pub update_min_d: Option<f64>,
    /// `--update-min-a`: odometry rotation between field updates, rad.
    pub update_min_a: Option<f64>,
    /// `--surveyed-std`: cells at most this RMS σ are surveyed, µT.
    pub surveyed_std: Option<f64>,
}

/// The flag that sets `field` of [`MagneticParams`].
fn magnetic_flag(field: &str) -> String {
    let name = match field {
        "sigma_ut" => "sigma",
        "surveyed_std_ut" => "surveyed_std",
        "outlier_sigma_ut" => "outlier_sigma",
        "misalignment_std_deg" => "misalignment_std",
        f if f.starts_with("misalignment_deg") => "misalignment",
        other => other,
    };
    format!("--{}", name.replace('_', "-"))
}

impl LocalizeFlags {
    /// The flags against the bounds registry (`--jobs` only for a study),
    /// and every output apart from the readings and the map.
    pub fn check(&self) -> Result<()> {
        check_flag("--mount-x", self.mount_x, &[])?;
        check_flag("--particles", self.particles as f64, &[])?;
        check_flag("--min-particles", self.min_particles as f64, &[])?;
        if self.study {
            check_flag("--jobs", self.jobs as f64, &[("runs", f64::INFINITY)])?;
        }
        if let Some(basis) = self.basis {
            check_flag("--basis", basis as f64, &memory_context())?;
        }
        for (flag, value) in [
            ("--length", self.length),
            ("--sigma-f", self.sigma_f),
            ("--sigma", self.sigma),
        ] {
            if let Some(v) = value {
                check_flag(flag, v, &[])?;
            }
        }
        if self.map.is_some() && !self.study {
            self.magnetic_params().check().map_err(|(field, why)| {
                Error::Request(format!("{}: {why}", magnetic_flag(&field)))
            })?;
        }
        let inputs: Vec<&Path> = [self.readings.as_ref(), self.map.as_ref()]
            .into_iter()
            .flatten()
            .map(|p| p.as_path())
            .collect();
        for out in [&self.out, &self.png, &self.map_out].into_iter().flatten() {
            check_not_input(out, &inputs)?;
        }
        Ok(())
    }

    /// The localizer `--method` names, if it is one a readings file
    /// replays through: magnetic (which needs `--map`) or magnetic-slam.
    pub fn localizer(&self) -> Result<LocalizerKind> {
        match LocalizerKind::from_name(&self.method)? {
            LocalizerKind::Magnetic if self.map.is_none() => Err(Error::Request(
                "--method magnetic localizes on a map: give --map MAP.csv".into(),
            )),
            kind @ (LocalizerKind::Magnetic | LocalizerKind::MagneticSlam) => Ok(kind),
            _ => Err(Error::Request(format!(
                "--method {}: navtwin localize replays magnetic or magnetic-slam",
                self.method
            ))),
        }
    }

    /// The config of `method` (from [`LocalizeFlags::localizer`]): the
    /// particle counts (the fewest kept at most the most), the global
    /// start, and the SLAM settings or the magnetic ones (`--map`,
    /// `--sigma`, `--magnitude-only`) over their defaults.
    pub fn config(&self, method: LocalizerKind) -> LocalizationConfig {
        let mut config = LocalizationConfig {
            method,
            ..LocalizationConfig::default()
        };
        config.amcl.max_particles = self.particles;
        config.amcl.min_particles = self.min_particles.min(self.particles);
        config.amcl.global_localization = self.global;
        if method == LocalizerKind::MagneticSlam {
            config.slam = Some(self.slam_params());
        } else {
            config.magnetic = Some(self.magnetic_params());
        }
        config
    }

    /// The SLAM filter's settings: the defaults, with `--basis`,
    /// `--length`, `--sigma-f` and `--sigma` (the reading's σ) when given.
    fn slam_params(&self) -> SlamParams {
        let mut s = SlamParams::default();
        if let Some(m) = self.basis {
            s.basis = m;
        }
        if let Some(l) = self.length {
            s.length = l;
        }
        if let Some(f) = self.sigma_f {
            s.sigma_f = f;
        }
        if let Some(n) = self.sigma {
            s.sigma_noise = n;
        }
        s
    }

    /// The field's sensor model: the `--map` path, `--magnitude-only`, and
    /// `--sigma` and the [`MagneticFlags`] when given, over the defaults.
    fn magnetic_params(&self) -> MagneticParams {
        let mut magnetic = MagneticParams {
            map: self
                .map
                .as_deref()
                .unwrap_or(Path::new(""))
                .to_string_lossy()
                .into_owned(),
            magnitude_only: self.magnitude_only,
            ..MagneticParams::default()
        };
        if let Some(s) = self.sigma {
            magnetic.sigma_ut = s;
        }
        let m = &self.magnetic;
        magnetic.lost_nis = m.lost_nis.unwrap_or(magnetic.lost_nis);
        magnetic.lost_window = m.lost_window.unwrap_or(magnetic.lost_window);
        magnetic.max_inflation = m.max_inflation.unwrap_or(magnetic.max_inflation);
        magnetic.challenge_log_ratio = m
            .challenge_log_ratio
            .unwrap_or(magnetic.challenge_log_ratio);
        magnetic.challenge_window = m.challenge_window.unwrap_or(magnetic.challenge_window);
        magnetic.outlier_fraction = m.outlier_fraction.unwrap_or(magnetic.outlier_fraction);
        magnetic.outlier_sigma_ut = m.outlier_sigma.unwrap_or(magnetic.outlier_sigma_ut);
        magnetic.bias_length = m.bias_length.unwrap_or(magnetic.bias_length);
        magnetic.misalignment_deg = m.misalignment.unwrap_or(magnetic.misalignment_deg);
        magnetic.misalignment_std_deg = m.misalignment_std.unwrap_or(magnetic.misalignment_std_deg);
        magnetic.error_length = m.error_length.unwrap_or(magnetic.error_length);
        magnetic.update_min_d = m.update_min_d.unwrap_or(magnetic.update_min_d);
        magnetic.update_min_a = m.update_min_a.unwrap_or(magnetic.update_min_a);
        magnetic.surveyed_std_ut = m.surveyed_std.or(magnetic.surveyed_std_ut);
        magnetic
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One flag changed from the defaults.
    type Change = fn(&mut LocalizeFlags);

    /// The flags as `navtwin localize READINGS --map MAP` has them by default.
    fn flags() -> LocalizeFlags {
        LocalizeFlags {
            readings: Some("readings.csv".into()),
            map: Some("map.csv".into()),
            out: None,
            png: None,
            map_out: None,
            study: false,
            jobs: 1,
            method: "magnetic".into(),
            basis: None,
            length: None,
            sigma_f: None,
            sigma: None,
            particles: 5000,
            min_particles: 500,
            global: false,
            magnitude_only: false,
            mount_x: -0.18,
            magnetic: MagneticFlags::default(),
        }
    }

    #[test]
    fn the_magnetic_knobs_reach_the_config_and_a_bad_one_is_named_by_its_flag() {
        let mut f = flags();
        f.magnetic.lost_nis = Some(2.5);
        f.magnetic.lost_window = Some(20);
        f.magnetic.error_length = Some(0.5);
        let config = f.config(LocalizerKind::Magnetic);
        let m = config.magnetic.unwrap();
        assert_eq!((m.lost_nis, m.lost_window, m.error_length), (2.5, 20, 0.5));
        assert_eq!(m.update_min_d, MagneticParams::default().update_min_d);
        f.magnetic.error_length = Some(-1.0);
        let e = message(f.check());
        assert!(e.starts_with("--error-length: "), "{e}");
        let mut f = flags();
        f.sigma = None;
        f.magnetic.surveyed_std = Some(f64::NAN);
        assert!(message(f.check()).starts_with("--surveyed-std: "));
    }

    fn message<T: std::fmt::Debug>(r: Result<T>) -> String {
        r.expect_err("an error").to_string()
    }

    #[test]
    fn the_defaults_pass_the_checks() {
        flags().check().unwrap();
    }

    #[test]
    fn flags_out_of_bounds_are_refused_by_name() {
        let cases: [(&str, Change); 5] = [
            ("--particles 0:", |f| f.particles = 0),
            ("--min-particles 0:", |f| f.min_particles = 0),
            ("--mount-x 11:", |f| f.mount_x = 11.0),
            ("--sigma 0:", |f| f.sigma = Some(0.0)),
            ("--length 0:", |f| f.length = Some(0.0)),
        ];
        for (start, change) in cases {
            let mut f = flags();
            change(&mut f);
            let m = message(f.check());
            assert!(m.starts_with(start), "{start} {m}");
        }
    }

    #[test]
    fn jobs_are_checked_only_for_a_study() {
        let mut f = flags();
        f.jobs = 0;
        f.check().unwrap();
        f.study = true;
        assert!(message(f.check()).starts_with("--jobs 0:"));
    }

    #[test]
    fn an_output_may_not_be_an_input() {
        let mut f = flags();
        f.readings = Some("Cargo.toml".into());
        f.png = Some("./Cargo.toml".into());
        assert_eq!(
            message(f.check()),
            "./Cargo.toml: is the input Cargo.toml; write the output elsewhere"
        );
    }

    #[test]
    fn the_method_is_one_that_replays() {
        assert_eq!(flags().localizer().unwrap(), LocalizerKind::Magnetic);
        let mut f = flags();
        f.method = "magnetic-slam".into();
        f.map = None;
        assert_eq!(f.localizer().unwrap(), LocalizerKind::MagneticSlam);
        f.method = "magnetic".into();
        assert_eq!(
            message(f.localizer()),
            "--method magnetic localizes on a map: give --map MAP.csv"
        );
        f.method = "amcl".into();
        assert_eq!(
            message(f.localizer()),
            "--method amcl: navtwin localize replays magnetic or magnetic-slam"
        );
        f.method = "sonar".into();
        assert_eq!(
            message(f.localizer()),
            "unknown localization `sonar`, expected one of odom, amcl, fused, magnetic, magnetic-slam"
        );
    }

    #[test]
    fn magnetic_config_takes_the_map_and_the_particles() {
        let mut f = flags();
        f.particles = 300;
        f.global = true;
        f.sigma = Some(2.5);
        f.magnitude_only = true;
        let config = f.config(LocalizerKind::Magnetic);
        assert_eq!(config.method, LocalizerKind::Magnetic);
        assert_eq!(config.amcl.max_particles, 300);
        assert_eq!(config.amcl.min_particles, 300, "kept at most --particles");
        assert!(config.amcl.global_localization);
        assert_eq!(config.slam, None);
        let magnetic = config.magnetic.unwrap();
        assert_eq!(magnetic.map, "map.csv");
        assert_eq!(magnetic.sigma_ut, 2.5);
        assert!(magnetic.magnitude_only);
    }

    #[test]
    fn magnetic_config_keeps_the_defaults_left_alone() {
        let config = flags().config(LocalizerKind::Magnetic);
        assert_eq!(config.amcl.min_particles, 500);
        let magnetic = config.magnetic.unwrap();
        assert_eq!(magnetic.sigma_ut, MagneticParams::default().sigma_ut);
        assert!(!magnetic.magnitude_only);
    }

    #[test]
    fn slam_config_takes_its_map_settings() {
        let mut f = flags();
        f.map = None;
        f.basis = Some(64);
        f.length = Some(0.7);
        f.sigma_f = Some(30.0);
        f.sigma = Some(1.5);
        let config = f.config(LocalizerKind::MagneticSlam);
        assert_eq!(config.method, LocalizerKind::MagneticSlam);
        assert_eq!(config.magnetic, None);
        let slam = config.slam.unwrap();
        assert_eq!(
            slam,
            SlamParams {
                basis: 64,
                length: 0.7,
                sigma_f: 30.0,
                sigma_noise: 1.5,
                ..SlamParams::default()
            }
        );
        let plain = flags().config(LocalizerKind::MagneticSlam).slam.unwrap();
        assert_eq!(plain, SlamParams::default());
    }
}
