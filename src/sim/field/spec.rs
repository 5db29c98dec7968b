//! The `[field]` section of a world file, and the field built from it with
//! every number checked (errors name the field, e.g.
//! `field.dipoles[2].moment`).

use std::path::Path;

use nalgebra::Vector3;
use serde::Deserialize;

use crate::base::error::{Error, Result, check_finite};
use crate::base::serde_fields::exact;
use crate::base::shapes::Bounds;
use crate::sim::field::preset::FieldPreset;
use crate::sim::field::{Bar, Dipole, LineCurrent, MagneticField};

/// Eindhoven, 51.44° N 5.47° E, epoch 2026.0, WMM2025: total intensity in µT
/// (turtlebot3-facts §8.1).
pub const EINDHOVEN_TOTAL_UT: f64 = 49.331;
/// Eindhoven 2026.0 inclination (dip), degrees, positive downward (facts §8.1).
pub const EINDHOVEN_INCLINATION_DEG: f64 = 66.79;
/// Eindhoven 2026.0 declination, degrees east of geographic north (facts §8.1).
pub const EINDHOVEN_DECLINATION_DEG: f64 = 2.81;

impl Default for MagneticField {
    /// Earth only: Eindhoven 2026, geographic north along map +y.
    fn default() -> Self {
        MagneticField::earth_only(EarthSpec::default().vector())
    }
}

impl MagneticField {
    /// Builds the field from the `[field]` section of `path` for a world
    /// within `bounds` (where a preset spreads its sources), checking every
    /// number; errors name the field, e.g. `field.dipoles[2].moment`.
    pub fn from_spec(spec: &FieldSpec, path: &Path, bounds: &Bounds) -> Result<Self> {
        let e = &spec.earth;
        check_finite(path, "field.earth.total_ut", &[e.total_ut])?;
        if e.total_ut < 0.0 {
            return Err(Error::invalid(
                path,
                "field.earth.total_ut",
                format!("must be ≥ 0 µT, got {}", e.total_ut),
            ));
        }
        check_finite(path, "field.earth.inclination_deg", &[e.inclination_deg])?;
        if e.inclination_deg.abs() > 90.0 {
            return Err(Error::invalid(
                path,
                "field.earth.inclination_deg",
                format!("must be within ±90°, got {}", e.inclination_deg),
            ));
        }
        check_finite(path, "field.earth.declination_deg", &[e.declination_deg])?;
        check_finite(path, "field.earth.map_north_deg", &[e.map_north_deg])?;

        let mut field = MagneticField::earth_only(e.vector());
        if let Some(p) = spec.preset {
            field.dipoles = p.dipoles(bounds, spec.preset_seed);
        }
        for (i, d) in spec.dipoles.iter().enumerate() {
            let at = |f: &str| format!("field.dipoles[{i}].{f}");
            check_finite(path, at("position"), &d.position)?;
            check_finite(path, at("moment"), &d.moment)?;
            field.dipoles.push(Dipole {
                position: d.position.into(),
                moment: d.moment.into(),
            });
        }
        for (i, c) in spec.currents.iter().enumerate() {
            let at = |f: &str| format!("field.currents[{i}].{f}");
            check_finite(path, at("point"), &c.point)?;
            check_finite(path, at("direction"), &c.direction)?;
            check_finite(path, at("current_a"), &[c.current_a])?;
            let direction = Vector3::from(c.direction);
            if direction.norm() == 0.0 {
                return Err(Error::invalid(path, at("direction"), "must not be zero"));
            }
            field.currents.push(LineCurrent {
                point: c.point.into(),
                direction,
                current_a: c.current_a,
            });
        }
        for (i, b) in spec.bars.iter().enumerate() {
            let at = |f: &str| format!("field.bars[{i}].{f}");
            check_finite(path, at("from"), &b.from)?;
            check_finite(path, at("to"), &b.to)?;
            check_finite(path, at("moment_per_m"), &b.moment_per_m)?;
            if b.from == b.to {
                return Err(Error::invalid(
                    path,
                    at("to"),
                    "a bar needs two different ends",
                ));
            }
            field.bars.push(Bar {
                from: b.from.into(),
                to: b.to.into(),
                moment_per_m: b.moment_per_m.into(),
            });
        }
        Ok(field)
    }
}

/// The `[field]` section of a world file.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    /// Earth's main field; Eindhoven 2026 when left out.
    #[serde(default)]
    pub earth: EarthSpec,
    /// A generated floor field (see [`preset`]), added to the sources listed.
    #[serde(default)]
    pub preset: Option<FieldPreset>,
    /// The seed of the preset's random moments.
    #[serde(default)]
    pub preset_seed: u64,
    /// `[[field.dipoles]]`.
    #[serde(default)]
    pub dipoles: Vec<DipoleSpec>,
    /// `[[field.currents]]`.
    #[serde(default)]
    pub currents: Vec<CurrentSpec>,
    /// `[[field.bars]]`.
    #[serde(default)]
    pub bars: Vec<BarSpec>,
}

/// `[field.earth]`: Earth's main field as a magnetic model reports it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EarthSpec {
    /// Total intensity F in µT.
    pub total_ut: f64,
    /// Inclination I in degrees, positive when the field points down.
    pub inclination_deg: f64,
    /// Declination D in degrees, positive east of geographic north.
    pub declination_deg: f64,
    /// Direction of geographic north in the map frame, degrees CCW from map +x
    /// (90: north along +y, the ENU convention).
    pub map_north_deg: f64,
}

impl Default for EarthSpec {
    /// Eindhoven 2026.0, WMM2025 (facts §8.1), north along map +y.
    fn default() -> Self {
        EarthSpec {
            total_ut: EINDHOVEN_TOTAL_UT,
            inclination_deg: EINDHOVEN_INCLINATION_DEG,
            declination_deg: EINDHOVEN_DECLINATION_DEG,
            map_north_deg: 90.0,
        }
    }
}

impl EarthSpec {
    /// The field vector in tesla, map frame. From the model's NED components
    /// (X north = H cos D, Y east = H sin D, Z down = F sin I, H = F cos I) to
    /// the map: north and east rotated by `map_north_deg`, up = −Z.
    pub fn vector(&self) -> Vector3<f64> {
        let f = self.total_ut * 1e-6;
        let (inc, dec) = (
            self.inclination_deg.to_radians(),
            self.declination_deg.to_radians(),
        );
        let h = f * inc.cos();
        let (north, east, down) = (h * dec.cos(), h * dec.sin(), f * inc.sin());
        let (s, c) = self.map_north_deg.to_radians().sin_cos();
        // North is (c, s) in the map; east is north turned 90° clockwise: (s, −c).
        Vector3::new(north * c + east * s, north * s - east * c, -down)
    }
}

/// `[[field.dipoles]]`: a point dipole.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DipoleSpec {
    /// Position `[x, y, z]`, metres.
    #[serde(deserialize_with = "exact")]
    pub position: [f64; 3],
    /// Moment `[mx, my, mz]`, A·m².
    #[serde(deserialize_with = "exact")]
    pub moment: [f64; 3],
}

/// `[[field.currents]]`: an infinite straight line current.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentSpec {
    /// A point on the line `[x, y, z]`, metres.
    #[serde(deserialize_with = "exact")]
    pub point: [f64; 3],
    /// Direction of the current, non-zero.
    #[serde(deserialize_with = "exact")]
    pub direction: [f64; 3],
    /// Current in amperes.
    pub current_a: f64,
}

/// `[[field.bars]]`: a uniformly magnetised straight segment.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarSpec {
    /// One end `[x, y, z]`, metres.
    #[serde(deserialize_with = "exact")]
    pub from: [f64; 3],
    /// The other end `[x, y, z]`, metres.
    #[serde(deserialize_with = "exact")]
    pub to: [f64; 3],
    /// Moment per metre `[mx, my, mz]`, A·m.
    #[serde(deserialize_with = "exact")]
    pub moment_per_m: [f64; 3],
}
