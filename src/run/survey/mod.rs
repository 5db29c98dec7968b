//! What `navtwin survey` does: run a scenario with the survey recorder and
//! say what it took; and `navtwin survey calibrate`: run a scenario, fit the
//! magnetometer calibration, and compare it with the twin's configuration.

pub mod calibration_recorder;
pub mod recorder;

use std::fmt::Write as _;

use crate::base::error::{Error, Result};
use crate::robot::calibration::{Calibration, fit_ellipse, fit_reference};
use crate::run::observe::RunObserver;
use crate::run::report::Report;
use crate::run::runner;
use crate::run::scenario::Scenario;
use crate::run::survey::calibration_recorder::CalibrationRecorder;
use crate::run::survey::recorder::SurveyRecorder;
use crate::services::magmap::readings::SurveyReading;

/// A finished survey run.
#[derive(Debug)]
pub struct SurveyRun {
    /// The run's report.
    pub report: Report,
    /// Every reading, with its truth.
    pub readings: Vec<SurveyReading>,
}

/// Runs `scenario` (which must drive by the services: its estimate places
/// the readings), recording every reading; `others` watch too.
pub fn survey(scenario: &Scenario, others: &mut [&mut dyn RunObserver]) -> Result<SurveyRun> {
    if !scenario.drives() {
        return Err(Error::invalid(
            &scenario.path,
            "survey",
            "the scenario drives by raw timeline commands, without a localizer to place the readings: add a [survey] section",
        ));
    }
    let mut recorder = SurveyRecorder::default();
    let mut observers: Vec<&mut dyn RunObserver> = vec![&mut recorder];
    for o in others.iter_mut() {
        observers.push(&mut **o);
    }
    let report = runner::run_observed(scenario, &mut observers)?;
    drop(observers);
    Ok(SurveyRun {
        report,
        readings: recorder.readings,
    })
}

impl SurveyRun {
    /// The online map's report, when the scenario has `[mapping]`.
    pub fn online_map(&self) -> Option<&crate::services::survey::online::MappingReport> {
        self.report.mission.as_ref()?.mapping.as_ref()
    }

    /// A few lines: readings, distance, duration, the map's score.
    pub fn summary(&self) -> String {
        let r = &self.report;
        let xy = self.readings.iter().filter(|r| r.bx.is_some()).count();
        let mut s = format!(
            "{}: {} readings ({} with x/y), {} m driven in {:.1} s simulated ({:.2} s wall), collisions {}",
            r.scenario,
            self.readings.len(),
            xy,
            r.distance_m.map_or("n/a".into(), |d| format!("{d:.2}")),
            r.simulated_s,
            r.timing.wall_s,
            r.collisions.map_or("n/a".into(), |c| c.to_string())
        );
        let Some(m) = &r.mission else { return s };
        if let Some(sv) = &m.survey {
            let _ = write!(
                s,
                "\n  survey {}: finished at {}",
                sv.mode,
                sv.finished_at_s
                    .map_or("the end (still going)".into(), |t| format!("{t:.1} s"))
            );
            if let (Some(d), Some(k), Some(n)) = (sv.runs_done, sv.runs_skipped, sv.runs) {
                let _ = write!(s, ", lanes {d} of {n} driven, {k} skipped");
            }
            if let Some(t) = sv.turns {
                let _ = write!(s, ", {t} turns");
            }
        }
        if let Some(map) = &m.mapping {
            let e = map.mse_ut2;
            let _ = write!(
                s,
                "\n  online map {} (m = {}): {} readings{}, {} solves (mean {:.1} ms, max {:.1} ms); MSE x {:.3} y {:.3} z {:.3} µT² on {} free cells (field variance {:.1} / {:.1} / {:.1})",
                map.model,
                map.basis,
                map.readings,
                map.z_readings
                    .map_or(String::new(), |z| format!(" ({z} for z)")),
                map.solves,
                r.timing.map_solve_mean_s.unwrap_or(0.0) * 1e3,
                r.timing.map_solve_max_s.unwrap_or(0.0) * 1e3,
                e[0],
                e[1],
                e[2],
                map.cells,
                map.field_variance_ut2[0],
                map.field_variance_ut2[1],
                map.field_variance_ut2[2],
            );
        }
        s
    }
}

/// How the calibration is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// An axis-aligned ellipse through bx, by of a rotate-in-place run
    /// (offsets x, y and the x/y gain ratio; z untouched).
    Ellipse,
    /// A per-axis line against the true field at the sensor (all axes; needs
    /// a run over varied field, e.g. a survey).
    Reference,
}

/// A fitted calibration and how it compares with the twin's configuration.
#[derive(Debug, Clone)]
pub struct CalibrationRun {
    /// The method.
    pub method: Method,
    /// The fit.
    pub calibration: Calibration,
    /// The exact correction of the configured sensor.
    pub configured: Calibration,
    /// Readings used.
    pub readings: usize,
    /// RMS residual of the fit, µT (ellipse: one number, repeated).
    pub rms_ut: [f64; 3],
}

/// Runs `scenario` and fits the calibration by `method`.
pub fn calibrate(scenario: &Scenario, method: Method) -> Result<CalibrationRun> {
    let mut rec = CalibrationRecorder::default();
    runner::run_observed(scenario, &mut [&mut rec])?;
    let in_scenario = |e: Error| Error::invalid(&scenario.path, "calibration", e.to_string());
    let (calibration, rms_ut) = match method {
        Method::Ellipse => {
            let e = fit_ellipse(&rec.raw).map_err(in_scenario)?;
            (e.calibration(), [e.rms_ut; 3])
        }
        Method::Reference => fit_reference(&rec.raw, &rec.reference).map_err(in_scenario)?,
    };
    let m = &scenario.sensors.magnetometer;
    Ok(CalibrationRun {
        method,
        calibration,
        configured: Calibration::inverse_of(m.hard_iron, m.gain),
        readings: rec.raw.len(),
        rms_ut,
    })
}

impl CalibrationRun {
    /// The fitted sensor model (hard iron, gain) beside the configured one.
    pub fn summary(&self) -> String {
        let (h, g) = self.calibration.sensor_model();
        let (h0, mut g0) = self.configured.sensor_model();
        if self.method == Method::Ellipse {
            // The ellipse sees only the x/y gain ratio: compare like with like.
            let r = (g0[0] * g0[1]).sqrt();
            g0 = [g0[0] / r, g0[1] / r, 1.0];
        }
        let axes = ["x", "y", "z"];
        let mut s = format!(
            "{:?} fit on {} readings (RMS residual {:.4} / {:.4} / {:.4} µT)\n  axis  hard iron fitted / configured (µT)   gain fitted / configured",
            self.method, self.readings, self.rms_ut[0], self.rms_ut[1], self.rms_ut[2]
        );
        for c in 0..3 {
            let _ = write!(
                s,
                "\n  {}     {:+9.4} / {:+9.4}                  {:.5} / {:.5}",
                axes[c], h[c], h0[c], g[c], g0[c]
            );
        }
        if self.method == Method::Ellipse {
            s.push_str("\n  (ellipse: z is not observable by turning in the plane; the x/y gains are relative, both scaled to √(gx·gy) = 1)");
        }
        s
    }
}
