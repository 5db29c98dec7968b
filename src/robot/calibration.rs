//! Magnetometer calibration: a per-axis linear correction
//! `value = raw · gain + offset` (µT, sensor frame), estimated either from a
//! rotate-in-place run (an axis-aligned ellipse fitted to bx, by) or against
//! a reference field (a per-axis least-squares line, as the thesis did in a
//! coil cage; in the twin the reference is the true field at the sensor,
//! which only calibration and evaluation may read).
//!
//! The twin's sensor reads `raw = ideal · g + h` per axis
//! (`sensors.magnetometer.gain`, `hard_iron`), so the exact correction is
//! gain 1/g and offset −h/g ([`Calibration::inverse_of`]).

use std::path::Path;

use nalgebra::{Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use crate::base::error::{Error, Result};

/// A per-axis linear correction of the raw readings.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Added after scaling, µT, sensor frame (x, y, z).
    pub offset_ut: [f64; 3],
    /// Multiplies the raw reading, per axis.
    pub gain: [f64; 3],
}

impl Default for Calibration {
    /// The identity: readings pass unchanged.
    fn default() -> Self {
        Calibration {
            offset_ut: [0.0; 3],
            gain: [1.0; 3],
        }
    }
}

impl Calibration {
    /// Applies the correction to a raw reading (µT, sensor frame).
    pub fn apply(&self, raw: Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|c, _| raw[c] * self.gain[c] + self.offset_ut[c])
    }

    /// The correction that undoes a sensor reading `ideal · gain + hard_iron`
    /// (hard iron in tesla, as in `sensors.magnetometer`).
    pub fn inverse_of(hard_iron_t: [f64; 3], gain: [f64; 3]) -> Calibration {
        Calibration {
            offset_ut: std::array::from_fn(|c| -hard_iron_t[c] * 1e6 / gain[c]),
            gain: std::array::from_fn(|c| 1.0 / gain[c]),
        }
    }

    /// The sensor model this correction undoes: (hard iron in µT, gain), the
    /// inverse of [`Calibration::inverse_of`].
    pub fn sensor_model(&self) -> ([f64; 3], [f64; 3]) {
        (
            std::array::from_fn(|c| -self.offset_ut[c] / self.gain[c]),
            std::array::from_fn(|c| 1.0 / self.gain[c]),
        )
    }

    /// Reads a calibration file (TOML with `offset_ut` and `gain`, as written
    /// by [`Calibration::write`]).
    pub fn load(path: &Path) -> Result<Calibration> {
        let text = crate::base::error::read_text(path)?;
        let c: Calibration = crate::base::error::parse_toml(path, &text)?;
        crate::base::bounds::check(
            crate::base::bounds::Source::Calibration,
            &crate::base::leaves::of(&c),
            &[],
        )
        .map_err(|v| v.in_file(path))?;
        Ok(c)
    }

    /// Writes the calibration as TOML, whole or not at all.
    pub fn write(&self, path: &Path, comment: &str) -> Result<()> {
        crate::base::error::check_written(path, self)?;
        let body = toml::to_string(self)
            .map_err(|e| Error::Request(format!("calibration: cannot encode: {e}")))?;
        let head: String = comment.lines().map(|l| format!("# {l}\n")).collect();
        crate::base::error::write_atomic(path, format!("{head}{body}").as_bytes())
    }
}

/// An axis-aligned ellipse through the horizontal readings of a rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Centre (x, y), µT: the horizontal hard-iron offset.
    pub center: [f64; 2],
    /// Semi-axes along x and y, µT: gain times the horizontal field.
    pub semi_axes: [f64; 2],
    /// RMS of the fit's algebraic residual, µT (distance from the ellipse,
    /// to first order).
    pub rms_ut: f64,
}

impl Ellipse {
    /// The correction that maps the ellipse onto the circle of radius
    /// √(a·b) about the origin; z is left alone (a robot that cannot tilt
    /// cannot tell a z offset from the field's own z).
    pub fn calibration(&self) -> Calibration {
        let r = (self.semi_axes[0] * self.semi_axes[1]).sqrt();
        let gain = [r / self.semi_axes[0], r / self.semi_axes[1], 1.0];
        Calibration {
            offset_ut: [-self.center[0] * gain[0], -self.center[1] * gain[1], 0.0],
            gain,
        }
    }
}

/// Fits A x² + B y² + C x + D y = 1 to the (x, y) of `raw` (µT) by linear
/// least squares and returns the ellipse. Needs readings spread round the
/// ellipse (a full turn or more).
pub fn fit_ellipse(raw: &[Vector3<f64>]) -> Result<Ellipse> {
    if raw.len() < 8 {
        return Err(Error::Request(format!(
            "ellipse fit: {} readings, need at least 8 spread over a full turn",
            raw.len()
        )));
    }
    // Centre first, for conditioning.
    let n = raw.len() as f64;
    let (mx, my) = (
        raw.iter().map(|r| r.x).sum::<f64>() / n,
        raw.iter().map(|r| r.y).sum::<f64>() / n,
    );
    let mut ata = Matrix4::zeros();
    let mut atb = Vector4::zeros();
    for r in raw {
        let (x, y) = (r.x - mx, r.y - my);
        let row = Vector4::new(x * x, y * y, x, y);
        ata += row * row.transpose();
        atb += row;
    }
    let p = ata.cholesky().map(|c| c.solve(&atb)).ok_or_else(|| {
        Error::Request("ellipse fit: the readings do not span an ellipse (no full turn?)".into())
    })?;
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    let (cx, cy) = (-c / (2.0 * a), -d / (2.0 * b));
    let k = 1.0 + a * cx * cx + b * cy * cy;
    if !(a > 0.0 && b > 0.0 && k > 0.0) {
        return Err(Error::Request(
            "ellipse fit: the readings do not lie on an ellipse (no full turn?)".into(),
        ));
    }
    let semi = [(k / a).sqrt(), (k / b).sqrt()];
    let rms = (raw
        .iter()
        .map(|r| {
            let (x, y) = ((r.x - mx - cx) / semi[0], (r.y - my - cy) / semi[1]);
            let e = (x * x + y * y).sqrt() - 1.0;
            (e * (semi[0] * semi[1]).sqrt()).powi(2)
        })
        .sum::<f64>()
        / n)
        .sqrt();
    Ok(Ellipse {
        center: [mx + cx, my + cy],
        semi_axes: semi,
        rms_ut: rms,
    })
}

/// A per-axis line `reference = raw · gain + offset` by least squares, with
/// the RMS residual per axis (µT).
pub fn fit_reference(
    raw: &[Vector3<f64>],
    reference: &[Vector3<f64>],
) -> Result<(Calibration, [f64; 3])> {
    if raw.len() != reference.len() || raw.len() < 3 {
        return Err(Error::Request(format!(
            "reference fit: {} readings against {} references, need at least 3 pairs",
            raw.len(),
            reference.len()
        )));
    }
    let n = raw.len() as f64;
    let mut cal = Calibration::default();
    let mut rms = [0.0; 3];
    for c in 0..3 {
        let mx = raw.iter().map(|r| r[c]).sum::<f64>() / n;
        let my = reference.iter().map(|r| r[c]).sum::<f64>() / n;
        let sxx: f64 = raw.iter().map(|r| (r[c] - mx).powi(2)).sum();
        let sxy: f64 = raw
            .iter()
            .zip(reference)
            .map(|(r, t)| (r[c] - mx) * (t[c] - my))
            .sum();
        // A spread below the sensor's resolution cannot fix a gain.
        if sxx / n < 1e-4 {
            return Err(Error::Request(format!(
                "reference fit: axis {} barely varies (std {:.4} µT): drive where the field changes",
                ["x", "y", "z"][c],
                (sxx / n).sqrt()
            )));
        }
        let gain = sxy / sxx;
        cal.gain[c] = gain;
        cal.offset_ut[c] = my - gain * mx;
        rms[c] = (raw
            .iter()
            .zip(reference)
            .map(|(r, t)| (r[c] * gain + cal.offset_ut[c] - t[c]).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
    }
    Ok((cal, rms))
}
