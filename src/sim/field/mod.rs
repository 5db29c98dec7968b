//! The synthetic geomagnetic field: Earth's main field plus indoor sources
//! (point dipoles, straight line currents, magnetised bars), all in closed
//! form, so the field is exactly curl-free wherever there is no source.
//!
//! Frame: the map frame, x and y of the map, z up; positions in metres, the
//! field in tesla. [`preset`] generates whole floor fields.

pub mod preset;

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

use crate::base::error::{Error, Result, check_finite};
use crate::base::serde_fields::exact;
use crate::base::shapes::Bounds;
use preset::FieldPreset;

/// μ0 / 4π in T·m/A (exact enough: the 2019 SI value differs by 1e-10).
const MU0_OVER_4PI: f64 = 1e-7;

/// Below this distance (metres) from a source its own term is left out:
/// the field of an ideal source is undefined on it.
const SINGULAR: f64 = 1e-9;

/// Eindhoven, 51.44° N 5.47° E, epoch 2026.0, WMM2025: total intensity in µT
/// (turtlebot3-facts §8.1).
pub const EINDHOVEN_TOTAL_UT: f64 = 49.331;
/// Eindhoven 2026.0 inclination (dip), degrees, positive downward (facts §8.1).
pub const EINDHOVEN_INCLINATION_DEG: f64 = 66.79;
/// Eindhoven 2026.0 declination, degrees east of geographic north (facts §8.1).
pub const EINDHOVEN_DECLINATION_DEG: f64 = 2.81;

/// A point dipole (a radiator, a fridge, a steel cabinet).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dipole {
    /// Position in metres (map frame).
    pub position: Vector3<f64>,
    /// Magnetic moment in A·m² (map frame).
    pub moment: Vector3<f64>,
}

/// An infinite straight wire carrying a steady current (a DC cable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineCurrent {
    /// Any point on the wire, metres.
    pub point: Vector3<f64>,
    /// Direction of the current (need not be unit length; zero gives no field).
    pub direction: Vector3<f64>,
    /// Current in amperes, flowing along `direction`.
    pub current_a: f64,
}

/// A uniformly magnetised straight segment (a steel beam, a rebar): a line of
/// dipoles from `from` to `to` with the same moment per metre everywhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    /// One end, metres.
    pub from: Vector3<f64>,
    /// The other end, metres.
    pub to: Vector3<f64>,
    /// Magnetic moment per metre of length, A·m (any direction).
    pub moment_per_m: Vector3<f64>,
}

/// The magnetic field everywhere: a uniform Earth part plus local sources.
#[derive(Debug, Clone, PartialEq)]
pub struct MagneticField {
    /// Earth's main field in tesla (map frame), uniform over a building.
    pub earth: Vector3<f64>,
    /// Point dipoles.
    pub dipoles: Vec<Dipole>,
    /// Line currents.
    pub currents: Vec<LineCurrent>,
    /// Magnetised bars.
    pub bars: Vec<Bar>,
}

impl Default for MagneticField {
    /// Earth only: Eindhoven 2026, geographic north along map +y.
    fn default() -> Self {
        MagneticField::earth_only(EarthSpec::default().vector())
    }
}

impl MagneticField {
    /// A field with a uniform Earth part (tesla) and no sources.
    pub fn earth_only(earth: Vector3<f64>) -> Self {
        MagneticField {
            earth,
            dipoles: Vec::new(),
            currents: Vec::new(),
            bars: Vec::new(),
        }
    }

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

    /// The field in tesla at `p` (metres, map frame). On a source itself that
    /// source's term is left out, so the result is always finite.
    pub fn at(&self, p: Vector3<f64>) -> Vector3<f64> {
        let mut b = self.earth;
        for d in &self.dipoles {
            b += d.field_at(p);
        }
        for c in &self.currents {
            b += c.field_at(p);
        }
        for bar in &self.bars {
            b += bar.field_at(p);
        }
        b
    }
}

impl Dipole {
    /// B = μ0/4π · (3 r̂ (m·r̂) − m) / r³, tesla.
    pub fn field_at(&self, p: Vector3<f64>) -> Vector3<f64> {
        let r = p - self.position;
        let d = r.norm();
        if d < SINGULAR {
            return Vector3::zeros();
        }
        let u = r / d;
        (3.0 * u * self.moment.dot(&u) - self.moment) * (MU0_OVER_4PI / (d * d * d))
    }
}

impl LineCurrent {
    /// Biot–Savart for an infinite wire: B = μ0 I / (2π ρ) along û × ρ̂, where
    /// ρ is the perpendicular offset from the wire to `p`. Tesla.
    pub fn field_at(&self, p: Vector3<f64>) -> Vector3<f64> {
        let n = self.direction.norm();
        if n == 0.0 {
            return Vector3::zeros();
        }
        let u = self.direction / n;
        let r = p - self.point;
        let rho = r - u * r.dot(&u);
        let rho2 = rho.norm_squared();
        if rho2 < SINGULAR * SINGULAR {
            return Vector3::zeros();
        }
        // μ0 I / (2π) · (u × ρ) / ρ²  with μ0/(2π) = 2 · μ0/(4π).
        u.cross(&rho) * (2.0 * MU0_OVER_4PI * self.current_a / rho2)
    }
}

impl Bar {
    /// The field of the line of dipoles, integrated in closed form. A point
    /// dipole's field is μ0/4π · H(1/r) m with H the Hessian, so a line of them
    /// gives μ0/4π · H(Φ) λ, where Φ = ∫ ds/|p − x(s)| is the potential of a
    /// uniformly charged segment: Φ = ln((S + L)/(S − L)), S = r_A + r_B, the
    /// sum of the distances to both ends. Then, with e = r̂_A + r̂_B,
    /// H(Φ) = 4LS/(S² − L²)² · e eᵀ − 2L/(S² − L²) · Σ (I − r̂ r̂ᵀ)/r.
    /// Tesla.
    pub fn field_at(&self, p: Vector3<f64>) -> Vector3<f64> {
        let len = (self.to - self.from).norm();
        let (ra, rb) = (p - self.from, p - self.to);
        let (da, db) = (ra.norm(), rb.norm());
        let s = da + db;
        // On the segment S = L; keep away from it like from a point source.
        if da < SINGULAR || db < SINGULAR || s - len < SINGULAR {
            return Vector3::zeros();
        }
        let (ua, ub) = (ra / da, rb / db);
        let e = ua + ub;
        let q = s * s - len * len;
        let id = Matrix3::identity();
        let hess = e * e.transpose() * (4.0 * len * s / (q * q))
            - ((id - ua * ua.transpose()) / da + (id - ub * ub.transpose()) / db) * (2.0 * len / q);
        hess * self.moment_per_m * MU0_OVER_4PI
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
