//! Generated floor fields closer to real buildings than a handful of listed
//! sources: a sheet of point dipoles with seeded random moments on a
//! jittered grid under the whole world, scaled to a target per-axis
//! standard deviation at the magnetometer's height.
//!
//! The sheet's depth sets the correlation length: above a sheet of
//! independent dipoles at distance h the potential's spectrum falls as
//! e^{−2kh}, so the field's (k² e^{−2kh}) peaks at k = 1/h
//! (gp-magnetic.md §4.2: the height filtering of floor rebar). Its tail is
//! heavier than an SE kernel's, so for the same correlation a sheet has
//! steeper gradients; the depths below trade the two. The grid's own period
//! is invisible at the sensor when the spacing is well below h (its part
//! decays as e^{−2πh/s}).
//!
//! Measured on the apartment's free space at the sensor's height
//! (`tests/field_presets.rs`) against the anchors:
//!
//! | preset | per-axis σ (µT) | \|B\| 1–99 % (µT) | \|B\| correlation 0.5 at | median gradient (µT/m) |
//! |---|---|---|---|---|
//! | `strong_floor` | 7.8 / 7.3 / 10.4 | 30–73 | 0.35 m | 44 |
//! | anchor: floor-level lab | 8–15 | 22–85 | 0.2–0.3 m (length 0.3–0.4 m) | 30–40 |
//! | `weak_office` | 2.3 / 2.6 / 3.4 | 42–57 | 0.7 m | 7 |
//! | anchor: office, handheld height | 2–4 | | length 1–2 m | |
//!
//! The anchors are from the Aalto robot lab data
//! (turtlebot3-facts §8.2: vector change 3.9 µT per 0.1 m, correlation 0.5
//! at 0.2–0.3 m) and gp-magnetic.md §4.3 (handheld height: σ 2.4–8.7 µT,
//! correlation 1–3 m; UK homes σ 1.2–2.6 µT). `strong_floor`: dipoles
//! 0.25 m under the floor on a 0.15 m mesh (the rebar mesh of §4.2,
//! 0.15–0.3 m), σ 9 µT on the box; its gradient is 10 % above the anchor's
//! top because of the sheet's heavy tail. `weak_office`: sources 0.8 m down
//! (steel of the floor below), 0.5 m apart, σ 3 µT.

use nalgebra::Vector3;
use serde::Deserialize;

use crate::base::noise::NoiseStream;
use crate::base::shapes::Bounds;
use crate::sim::field::Dipole;

/// A generated field, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FieldPreset {
    /// Floor-level lab: σ ≈ 9 µT, \|B\| correlation 0.5 at 0.35 m.
    StrongFloor,
    /// Office at handheld scale: σ ≈ 3 µT, \|B\| correlation 0.5 at 0.7 m.
    WeakOffice,
}

/// Height of the sensor plane the presets are scaled at, m: the Waffle Pi's
/// `mag_link`, 0.20 m above the floor (robots/turtlebot3_waffle_pi.urdf).
pub const SENSOR_HEIGHT: f64 = 0.20;

/// The geometry and strength of a preset's dipole sheet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SheetShape {
    /// Depth of the sheet below the floor, m.
    pub depth: f64,
    /// Grid spacing, m.
    pub spacing: f64,
    /// Target per-axis standard deviation at [`SENSOR_HEIGHT`], µT.
    pub sigma_ut: f64,
}

/// How far the sheet reaches beyond the world's box, in sheet distances
/// (sensor to sheet): sources outside the walls still shape the field inside.
const REACH: f64 = 2.0;

/// Grid step of the scaling's sample of the field, m.
const SAMPLE_STEP: f64 = 0.1;

impl FieldPreset {
    /// The preset's sheet.
    pub fn shape(self) -> SheetShape {
        match self {
            FieldPreset::StrongFloor => SheetShape {
                depth: 0.25,
                spacing: 0.15,
                sigma_ut: 9.0,
            },
            FieldPreset::WeakOffice => SheetShape {
                depth: 0.8,
                spacing: 0.5,
                sigma_ut: 3.0,
            },
        }
    }

    /// The preset's dipoles under `bounds`, their moments drawn from `seed`
    /// and scaled so the anomaly's per-axis standard deviation (RMS over
    /// the axes) on a 0.1 m grid over `bounds` at [`SENSOR_HEIGHT`] is the
    /// preset's σ.
    pub fn dipoles(self, bounds: &Bounds, seed: u64) -> Vec<Dipole> {
        let shape = self.shape();
        let mut rng = NoiseStream::new(seed, "field.preset");
        let h = SENSOR_HEIGHT + shape.depth;
        let reach = REACH * h;
        let (nx, ny) = (
            ((bounds.max_x - bounds.min_x + 2.0 * reach) / shape.spacing).ceil() as usize + 1,
            ((bounds.max_y - bounds.min_y + 2.0 * reach) / shape.spacing).ceil() as usize + 1,
        );
        let mut dipoles = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let jitter = |rng: &mut NoiseStream| (rng.uniform() - 0.5) * shape.spacing;
                let x = bounds.min_x - reach + i as f64 * shape.spacing + jitter(&mut rng);
                let y = bounds.min_y - reach + j as f64 * shape.spacing + jitter(&mut rng);
                let moment = Vector3::new(rng.gaussian(1.0), rng.gaussian(1.0), rng.gaussian(1.0));
                dipoles.push(Dipole {
                    position: Vector3::new(x, y, -shape.depth),
                    moment,
                });
            }
        }
        let sigma_t = anomaly_sigma(&dipoles, bounds);
        let scale = if sigma_t > 0.0 {
            shape.sigma_ut * 1e-6 / sigma_t
        } else {
            0.0
        };
        for d in &mut dipoles {
            d.moment *= scale;
        }
        dipoles
    }
}

/// The per-axis standard deviation (RMS over the axes) of the dipoles'
/// field on a [`SAMPLE_STEP`] grid over `bounds` at [`SENSOR_HEIGHT`], tesla.
fn anomaly_sigma(dipoles: &[Dipole], bounds: &Bounds) -> f64 {
    let nx = ((bounds.max_x - bounds.min_x) / SAMPLE_STEP).floor() as usize + 1;
    let ny = ((bounds.max_y - bounds.min_y) / SAMPLE_STEP).floor() as usize + 1;
    let mut sum = Vector3::zeros();
    let mut sum_sq = Vector3::zeros();
    for j in 0..ny {
        for i in 0..nx {
            let p = Vector3::new(
                bounds.min_x + i as f64 * SAMPLE_STEP,
                bounds.min_y + j as f64 * SAMPLE_STEP,
                SENSOR_HEIGHT,
            );
            let b: Vector3<f64> = dipoles.iter().map(|d| d.field_at(p)).sum();
            sum += b;
            sum_sq += b.component_mul(&b);
        }
    }
    let n = (nx * ny) as f64;
    let var = sum_sq / n - (sum / n).component_mul(&(sum / n));
    (var.sum() / 3.0).max(0.0).sqrt()
}
