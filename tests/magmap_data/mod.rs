//! Survey data for the magnetic-map tests and benchmarks: lawnmower paths
//! through a world's free space, the analytic field sampled along them with
//! Gaussian sensor noise, and draws from a known GP. Shared by
//! `tests/magmap.rs` and `benches/magmap.rs`.

#![allow(dead_code)]

use nalgebra::{DMatrix, Vector2, Vector3};
use navtwin::services::magmap::Sample;
use navtwin::services::magmap::kernel::SeParams;
use navtwin::sim::field::MagneticField;
use navtwin::sim::true_world::TrueWorld;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// RM3100-like white noise, µT (15 nT).
pub const NOISE_UT: f64 = 0.015;
/// Sensor height above the floor, metres.
pub const SENSOR_Z: f64 = 0.2;

/// The apartment world of the repository.
pub fn apartment() -> TrueWorld {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/apartment.toml");
    TrueWorld::load(&path).expect("apartment world loads")
}

/// Free cells of a world on a square grid, for cheap "can the robot be
/// here" checks on long paths.
pub struct FreeMask {
    min: Vector2<f64>,
    cell: f64,
    cols: usize,
    rows: usize,
    free: Vec<bool>,
}

impl FreeMask {
    /// Cells of `cell` metres whose centre has at least `clearance` metres
    /// to every solid.
    pub fn new(world: &TrueWorld, cell: f64, clearance: f64) -> FreeMask {
        let b = &world.bounds;
        let min = Vector2::new(b.min_x, b.min_y);
        let cols = ((b.max_x - b.min_x) / cell).ceil() as usize;
        let rows = ((b.max_y - b.min_y) / cell).ceil() as usize;
        let mut free = vec![false; cols * rows];
        for r in 0..rows {
            for c in 0..cols {
                let x = min.x + (c as f64 + 0.5) * cell;
                let y = min.y + (r as f64 + 0.5) * cell;
                free[r * cols + c] = world.is_free(x, y) && world.clearance(x, y) >= clearance;
            }
        }
        FreeMask {
            min,
            cell,
            cols,
            rows,
            free,
        }
    }

    /// Whether `p` lies in a free cell.
    pub fn is_free(&self, p: Vector2<f64>) -> bool {
        let c = ((p.x - self.min.x) / self.cell).floor();
        let r = ((p.y - self.min.y) / self.cell).floor();
        if c < 0.0 || r < 0.0 || c as usize >= self.cols || r as usize >= self.rows {
            return false;
        }
        self.free[r as usize * self.cols + c as usize]
    }

    /// The box of the world, metres.
    pub fn bounds(&self) -> (Vector2<f64>, Vector2<f64>) {
        let max = self.min + Vector2::new(self.cols as f64, self.rows as f64) * self.cell;
        (self.min, max)
    }
}

/// A lawnmower path: rows `spacing` apart along x, alternating direction,
/// a point every `step` metres, only in free cells. Returns the points and
/// the row index of each.
pub fn lawnmower(mask: &FreeMask, spacing: f64, step: f64) -> (Vec<Vector2<f64>>, Vec<usize>) {
    let (min, max) = mask.bounds();
    let (mut pts, mut rows) = (Vec::new(), Vec::new());
    let nrows = ((max.y - min.y) / spacing).floor() as usize;
    let ncols = ((max.x - min.x) / step).floor() as usize;
    for r in 0..nrows {
        let y = min.y + (r as f64 + 0.5) * spacing;
        for k in 0..ncols {
            let k = if r % 2 == 0 { k } else { ncols - 1 - k };
            let p = Vector2::new(min.x + (k as f64 + 0.5) * step, y);
            if mask.is_free(p) {
                pts.push(p);
                rows.push(r);
            }
        }
    }
    (pts, rows)
}

/// The field in µT at `p` on the sensor plane `z`.
pub fn field_ut(field: &MagneticField, p: Vector2<f64>, z: f64) -> Vector3<f64> {
    field.at(Vector3::new(p.x, p.y, z)) * 1e6
}

/// Readings of `field` at `points` (height `z`) with white noise `noise` µT.
pub fn survey(
    field: &MagneticField,
    points: &[Vector2<f64>],
    z: f64,
    noise: f64,
    seed: u64,
) -> Vec<Sample> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    points
        .iter()
        .map(|&p| {
            let e = Vector3::from_fn(|_, _| {
                let g: f64 = StandardNormal.sample(&mut rng);
                g * noise
            });
            Sample {
                position: p,
                field: field_ut(field, p, z) + e,
            }
        })
        .collect()
}

/// `n` uniform points in `[0, side]²`.
pub fn uniform_points(n: usize, side: f64, seed: u64) -> Vec<Vector2<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vector2::new(rng.random_range(0.0..side), rng.random_range(0.0..side)))
        .collect()
}

/// Three independent noisy draws (one per axis) from the GP with SE +
/// constant kernel `p` at `points`; also returns the noise-free values.
pub fn gp_draw(
    points: &[Vector2<f64>],
    p: &[SeParams; 3],
    seed: u64,
) -> (Vec<Sample>, Vec<Vector3<f64>>) {
    let n = points.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut clean = vec![Vector3::zeros(); n];
    let mut noisy = vec![Vector3::zeros(); n];
    for c in 0..3 {
        let q = &p[c];
        let k = DMatrix::from_fn(n, n, |i, j| {
            let d2 = (points[i] - points[j]).norm_squared();
            q.sigma_se.powi(2) * (-0.5 * d2 / q.length.powi(2)).exp()
                + q.sigma_const.powi(2)
                + if i == j { 1e-8 } else { 0.0 }
        });
        let l = k
            .cholesky()
            .expect("prior covariance is positive definite")
            .l();
        let z = nalgebra::DVector::from_fn(n, |_, _| StandardNormal.sample(&mut rng));
        let f = l * z;
        for i in 0..n {
            clean[i][c] = f[i];
            let e: f64 = StandardNormal.sample(&mut rng);
            noisy[i][c] = f[i] + q.sigma_noise * e;
        }
    }
    let samples = points
        .iter()
        .zip(&noisy)
        .map(|(&position, &field)| Sample { position, field })
        .collect();
    (samples, clean)
}

/// Mean squared error per axis.
pub fn mse(pred: &[Vector3<f64>], truth: &[Vector3<f64>]) -> Vector3<f64> {
    let n = pred.len().max(1) as f64;
    pred.iter()
        .zip(truth)
        .map(|(a, b)| (a - b).component_mul(&(a - b)))
        .sum::<Vector3<f64>>()
        / n
}

/// Variance per axis.
pub fn variance(v: &[Vector3<f64>]) -> Vector3<f64> {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<Vector3<f64>>() / n;
    v.iter()
        .map(|x| (x - mean).component_mul(&(x - mean)))
        .sum::<Vector3<f64>>()
        / n
}

/// The peak resident set of this process (VmHWM), bytes, if known.
pub fn vm_hwm_bytes() -> Option<usize> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: usize = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU seconds (user + system) used by this process so far, if known.
pub fn cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = s.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// A survey of `world` as the robot would record it: base_link driven along
/// a lawnmower (passes `spacing` apart, a reading every `step` metres,
/// heading along the pass), the sensor at pose ⊕ (−0.18, 0) m at height
/// `z`, the true field there with white noise `noise` µT, 10 readings a
/// second. The estimated pose is the true one.
pub fn survey_readings(
    world: &TrueWorld,
    spacing: f64,
    step: f64,
    z: f64,
    noise: f64,
    seed: u64,
) -> Vec<navtwin::services::magmap::readings::SurveyReading> {
    use navtwin::base::pose::Pose2;
    use navtwin::services::magmap::readings::{SurveyReading, TruePose, sensor_position};
    let mask = FreeMask::new(world, 0.05, 0.3);
    let (path, rows) = lawnmower(&mask, spacing, step);
    let mount = Vector2::new(-0.18, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    path.iter()
        .zip(&rows)
        .enumerate()
        .map(|(i, (p, row))| {
            let heading = if row % 2 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            };
            let pose = Pose2::new(p.x, p.y, heading);
            let sensor = sensor_position(&pose, mount);
            let b = field_ut(&world.field, sensor, z)
                + Vector3::from_fn(|_, _| {
                    let g: f64 = StandardNormal.sample(&mut rng);
                    g * noise
                });
            SurveyReading {
                time: 0.1 * i as f64,
                pose,
                sensor,
                bx: Some(b.x),
                by: Some(b.y),
                bz: b.z,
                truth: Some(TruePose { pose, sensor }),
                odom: None,
            }
        })
        .collect()
}
