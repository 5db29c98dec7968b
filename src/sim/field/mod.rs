//! The synthetic geomagnetic field: Earth's main field plus indoor sources
//! (point dipoles, straight line currents, magnetised bars), all in closed
//! form, so the field is exactly curl-free wherever there is no source.
//!
//! Frame: the map frame, x and y of the map, z up; positions in metres, the
//! field in tesla. [`preset`] generates whole floor fields.

pub mod preset;
pub mod spec;

use nalgebra::{Matrix3, Vector3};

/// μ0 / 4π in T·m/A (exact enough: the 2019 SI value differs by 1e-10).
const MU0_OVER_4PI: f64 = 1e-7;

/// Below this distance (metres) from a source its own term is left out:
/// the field of an ideal source is undefined on it.
const SINGULAR: f64 = 1e-9;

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
