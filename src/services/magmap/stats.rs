//! Sufficient statistics of a linear-in-the-weights GP, y = Φ w + ε, and the
//! reduced-rank likelihood and posterior computed from them alone.
//!
//! A batch of design rows H (k × M) and targets Y (k × r) adds Hᵀ H to A
//! (lower triangle, by dgemm), Hᵀ Y to B, and the column sums needed to
//! centre the targets afterwards, so the order and size of the batches do
//! not change the result (up to rounding). Memory is O(M²) whatever n.
//!
//! With prior w ~ N(0, Λ) and noise σ², Z = A + σ² Λ⁻¹ = L Lᵀ, v = L⁻¹ b:
//! −log p = ½ (yᵀy − vᵀv)/σ² + ½ [(N − M) ln σ² + Σ ln Λ_j + 2 Σ ln L_jj]
//! plus (N/2) ln 2π (Woodbury and the determinant lemma), and the gradient
//! uses ŵ = Z⁻¹ b and diag Z⁻¹ (from L⁻¹), O(M³) per evaluation.

use std::sync::Arc;

use nalgebra::DMatrix;

use crate::services::magmap::MagmapError;
use crate::services::magmap::linalg;
use crate::services::magmap::memory::{MemMeter, Tracked};

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// log Λ_j is floored here: functions whose prior weight is this small carry
/// nothing, and the floor keeps σ²/Λ_j finite.
pub const LOG_LAMBDA_FLOOR: f64 = -500.0;

/// Streamed Φᵀ Φ, Φᵀ Y, and the sums that allow centring afterwards.
#[derive(Debug)]
pub struct Gram {
    /// Σ hᵀ h, lower triangle (M × M).
    pub a: Tracked,
    /// Σ hᵀ y (M × r).
    pub b: Tracked,
    /// Σ h over the rows of each row group (M × g).
    pub s: Tracked,
    /// Σ y per (group, column), g × r.
    pub sum_y: DMatrix<f64>,
    /// Σ y² per column.
    pub yy: Vec<f64>,
    /// Rows per group.
    pub rows: Vec<usize>,
}

impl Gram {
    /// Empty statistics for M columns, r targets and g row groups.
    pub fn new(meter: &Arc<MemMeter>, m: usize, r: usize, g: usize) -> Gram {
        Gram {
            a: Tracked::zeros(meter, m, m),
            b: Tracked::zeros(meter, m, r),
            s: Tracked::zeros(meter, m, g),
            sum_y: DMatrix::zeros(g, r),
            yy: vec![0.0; r],
            rows: vec![0; g],
        }
    }

    /// Adds a batch given as the transposed design `ht` (M × k, one column
    /// per design row, so each row is contiguous) with targets `y` (k × r);
    /// `group(i)` names the row group of row i. Φᵀ Φ itself comes from
    /// [`Moments`].
    pub fn add(
        &mut self,
        meter: &Arc<MemMeter>,
        ht: &DMatrix<f64>,
        y: &DMatrix<f64>,
        group: impl Fn(usize) -> usize,
    ) {
        let k = ht.ncols();
        linalg::gemm_nn(1.0, ht, y, 1.0, &mut self.b);
        let mut ind = Tracked::zeros(meter, k, self.rows.len());
        for i in 0..k {
            let g = group(i);
            ind[(i, g)] = 1.0;
            self.rows[g] += 1;
            for c in 0..y.ncols() {
                self.sum_y[(g, c)] += y[(i, c)];
                self.yy[c] += y[(i, c)] * y[(i, c)];
            }
        }
        linalg::gemm_nn(1.0, ht, &ind, 1.0, &mut self.s);
    }

    /// Total rows.
    pub fn n(&self) -> usize {
        self.rows.iter().sum()
    }
}

/// Cosine moments C(p, q) = Σᵢ cos(p uᵢ) cos(q vᵢ) of the phase angles of
/// the samples, from which a 2-D Laplace basis assembles its Gram matrices
/// ([`crate::services::magmap::basis::LaplaceBasis::gram_from_moments`]); one batch of k
/// samples is one dgemm of (k × P)ᵀ (k × Q).
#[derive(Debug)]
pub struct Moments {
    /// The table, (P × Q).
    pub c: Tracked,
}

impl Moments {
    /// A zero table for p < `p`, q < `q`.
    pub fn new(meter: &Arc<MemMeter>, p: usize, q: usize) -> Moments {
        Moments {
            c: Tracked::zeros(meter, p, q),
        }
    }

    /// Adds the samples with phase angles `angles`.
    pub fn add(&mut self, meter: &Arc<MemMeter>, angles: &[(f64, f64)]) {
        let (p, q) = self.c.shape();
        let k = angles.len();
        let mut cu = Tracked::zeros(meter, k, p);
        let mut cv = Tracked::zeros(meter, k, q);
        for (i, &(u, v)) in angles.iter().enumerate() {
            cos_series(u, p, |j, x| cu[(i, j)] = x);
            cos_series(v, q, |j, x| cv[(i, j)] = x);
        }
        linalg::gemm_tn(1.0, &cu, &cv, 1.0, &mut self.c);
    }
}

/// cos(j θ) for j = 0..n by the angle-addition recurrence.
fn cos_series(theta: f64, n: usize, mut put: impl FnMut(usize, f64)) {
    let (s1, c1) = theta.sin_cos();
    let (mut s, mut c) = (0.0, 1.0);
    for j in 0..n {
        put(j, c);
        let sn = s * c1 + c * s1;
        c = c * c1 - s * s1;
        s = sn;
    }
}

/// Scratch for reduced-rank evaluations on M columns.
#[derive(Debug)]
pub struct RrWork {
    z: Tracked,
    tmp: Tracked,
}

impl RrWork {
    /// An M × M matrix and an M × BLOCK scratch, counted.
    pub fn new(meter: &Arc<MemMeter>, m: usize) -> RrWork {
        RrWork {
            z: Tracked::zeros(meter, m, m),
            tmp: Tracked::zeros(meter, m, linalg::BLOCK),
        }
    }
}

/// One target's statistics: A (lower), b, yᵀy, N.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    /// Φᵀ Φ, lower triangle.
    pub a: &'a DMatrix<f64>,
    /// Φᵀ y.
    pub b: &'a [f64],
    /// yᵀ y.
    pub yy: f64,
    /// Number of scalar observations.
    pub n: usize,
}

fn fill_z(z: &mut DMatrix<f64>, a: &DMatrix<f64>, log_lambda: &[f64], sigma2: f64) {
    let m = a.nrows();
    for j in 0..m {
        for i in j..m {
            z[(i, j)] = a[(i, j)];
        }
        z[(j, j)] += sigma2 * (-log_lambda[j].max(LOG_LAMBDA_FLOOR)).exp();
    }
}

/// −log p and, when `rel` is given, its gradient: `rel` (M × P) holds
/// ∂ln Λ_j/∂θ_p for the prior parameters; the returned gradient has P + 1
/// entries, the last for ln σ_noise. `None` if Z is not positive definite.
pub fn neg_log_lik(
    t: Target,
    log_lambda: &[f64],
    sigma_noise: f64,
    rel: Option<&DMatrix<f64>>,
    ws: &mut RrWork,
) -> Option<(f64, Vec<f64>)> {
    let m = t.a.nrows();
    let s2 = sigma_noise * sigma_noise;
    let ll: Vec<f64> = log_lambda.iter().map(|v| v.max(LOG_LAMBDA_FLOOR)).collect();
    fill_z(&mut ws.z, t.a, &ll, s2);
    linalg::cholesky_in_place(&mut ws.z, &mut ws.tmp).ok()?;
    let mut v = t.b.to_vec();
    linalg::solve_lower(&ws.z, &mut v);
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let yqy = (t.yy - vv).max(0.0) / s2;
    let logdet = (t.n as f64 - m as f64) * s2.ln()
        + ll.iter().sum::<f64>()
        + 2.0 * (0..m).map(|j| ws.z[(j, j)].ln()).sum::<f64>();
    let nll = 0.5 * yqy + 0.5 * logdet + 0.5 * t.n as f64 * LN_2PI;
    let Some(rel) = rel else {
        return nll.is_finite().then(|| (nll, Vec::new()));
    };
    let mut w = v;
    linalg::solve_lower_t(&ws.z, &mut w);
    linalg::invert_lower_in_place(&mut ws.z, &mut ws.tmp);
    let p = rel.ncols();
    let mut g = vec![0.0; p + 1];
    let mut gs2 = (t.n as f64 - m as f64) / s2 - yqy / s2;
    for j in 0..m {
        let zinv: f64 = ws.z.column(j).rows(j, m - j).iter().map(|x| x * x).sum();
        let inv_l = (-ll[j]).exp();
        let floored = log_lambda[j] < LOG_LAMBDA_FLOOR;
        let term = 1.0 - s2 * zinv * inv_l - w[j] * w[j] * inv_l;
        if !floored {
            for q in 0..p {
                g[q] += 0.5 * rel[(j, q)] * term;
            }
        }
        gs2 += zinv * inv_l + w[j] * w[j] * inv_l / s2;
    }
    g[p] = 0.5 * gs2 * 2.0 * s2;
    (nll.is_finite() && g.iter().all(|x| x.is_finite())).then_some((nll, g))
}

/// The weight posterior for fixed hyperparameters: ŵ and L⁻¹ with
/// Cov(w | y) = σ² L⁻ᵀ L⁻¹.
#[derive(Debug)]
pub struct RrPosterior {
    /// Posterior mean of the weights.
    pub w: Vec<f64>,
    /// Inverse Cholesky factor of Z (lower, M × M).
    pub linv: Tracked,
    /// Noise variance σ².
    pub sigma2: f64,
    /// Jitter the factorisation needed (0 if none).
    pub jitter: f64,
}

impl RrPosterior {
    /// Factorises Z (jitter escalation) and solves for ŵ.
    pub fn new(
        t: Target,
        log_lambda: &[f64],
        sigma_noise: f64,
        meter: &Arc<MemMeter>,
    ) -> Result<RrPosterior, MagmapError> {
        let m = t.a.nrows();
        let s2 = sigma_noise * sigma_noise;
        let mut l = Tracked::zeros(meter, m, m);
        let mut tmp = Tracked::zeros(meter, m, linalg::BLOCK);
        let jitter = linalg::cholesky_jitter(&mut l, &mut tmp, |z| fill_z(z, t.a, log_lambda, s2))?;
        let mut w = t.b.to_vec();
        linalg::solve_lower(&l, &mut w);
        linalg::solve_lower_t(&l, &mut w);
        linalg::invert_lower_in_place(&mut l, &mut tmp);
        Ok(RrPosterior {
            w,
            linv: l,
            sigma2: s2,
            jitter,
        })
    }

    /// Means hᵢᵀ ŵ and variances σ² |L⁻¹ hᵢ|² for the design rows hᵢ given
    /// as the columns of `ht` (M × k).
    pub fn predict_rows(&self, ht: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
        let k = ht.ncols();
        let mean: Vec<f64> = (0..k)
            .map(|i| ht.column(i).iter().zip(&self.w).map(|(a, b)| a * b).sum())
            .collect();
        let mut v = DMatrix::zeros(self.linv.nrows(), k);
        linalg::gemm_nn(1.0, &self.linv, ht, 0.0, &mut v);
        let var = (0..k)
            .map(|i| self.sigma2 * v.column(i).iter().map(|x| x * x).sum::<f64>())
            .collect();
        (mean, var)
    }
}
