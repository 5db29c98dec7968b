//! The exact GP with an SE + constant kernel, shared by the individual and
//! joint models: negative log marginal likelihood with its analytic gradient
//! in log-parameters, hyperparameter search, and the posterior.
//!
//! For `r` outputs that share one kernel K (r = 1 per axis, r = 3 joint):
//! −log p = ½ Σ_c y_cᵀ K⁻¹ y_c + (r/2) log|K| + (r n/2) log 2π and
//! ∂/∂θ = ½ tr((r K⁻¹ − Σ_c α_c α_cᵀ) ∂K/∂θ) with α_c = K⁻¹ y_c. One
//! evaluation costs a Cholesky factor, the inverse of the factor and K⁻¹
//! (about 1.7 n³ flops on dgemm) and holds two n × n matrices.

use std::sync::Arc;

use nalgebra::{DMatrix, Vector2};

use crate::services::magmap::MagmapError;
use crate::services::magmap::kernel::{SeBounds, SeParams};
use crate::services::magmap::lbfgs::{self, LbfgsOptions};
use crate::services::magmap::linalg;
use crate::services::magmap::memory::{MemMeter, Tracked};

const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// How the exact models choose their hyperparameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactOptions {
    /// Bounds of the search.
    pub bounds: SeBounds,
    /// Deterministic restarts (start length-scales spread over the bounds).
    pub restarts: usize,
    /// Restarts run on an evenly strided subset of at most this many points;
    /// the best is then refined on all points. 0 means always use all.
    pub subset: usize,
    /// The optimiser for the restarts.
    pub lbfgs: LbfgsOptions,
    /// Most evaluations of the refinement on all points.
    pub refine_evals: usize,
    /// Skip the search and use these hyperparameters.
    pub fixed: Option<SeParams>,
    /// Fit the three axes of the individual model on three threads (three
    /// workspaces alive at once, so about three times the peak bytes).
    pub parallel: bool,
}

impl Default for ExactOptions {
    fn default() -> Self {
        ExactOptions {
            bounds: SeBounds::default(),
            restarts: 3,
            subset: 500,
            lbfgs: LbfgsOptions {
                max_evals: 40,
                ..LbfgsOptions::default()
            },
            refine_evals: 6,
            fixed: None,
            parallel: true,
        }
    }
}

/// Scratch matrices for likelihood evaluations on `n` points.
pub struct Workspace {
    k: Tracked,
    w: Tracked,
    tmp: Tracked,
}

impl Workspace {
    /// Two n × n matrices and an n × BLOCK scratch, counted by `meter`.
    pub fn new(meter: &Arc<MemMeter>, n: usize) -> Workspace {
        Workspace {
            k: Tracked::zeros(meter, n, n),
            w: Tracked::zeros(meter, n, n),
            tmp: Tracked::zeros(meter, n, linalg::BLOCK),
        }
    }
}

fn sq_dist(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let dx = a.x - b.x;
    let dy = a.y - b.y;
    dx * dx + dy * dy
}

/// Writes K (lower triangle) for `pos` and `p` into `k`.
fn fill_kernel(k: &mut DMatrix<f64>, pos: &[Vector2<f64>], p: &SeParams) {
    let s2 = p.sigma_se * p.sigma_se;
    let c2 = p.sigma_const * p.sigma_const;
    let inv = -0.5 / (p.length * p.length);
    let n = pos.len();
    for j in 0..n {
        let col = k.column_mut(j);
        let col = col.data.into_slice_mut();
        let pj = pos[j];
        for i in j..n {
            col[i] = s2 * (inv * sq_dist(&pos[i], &pj)).exp() + c2;
        }
        col[j] += p.sigma_noise * p.sigma_noise;
    }
}

/// α = K⁻¹ Y from the factor in `l`, and ½ Σ yᵀα.
fn alpha_of(l: &DMatrix<f64>, y: &DMatrix<f64>) -> (DMatrix<f64>, f64) {
    let mut a = y.clone();
    let mut fit = 0.0;
    for c in 0..y.ncols() {
        let mut col = a.column_mut(c);
        let s = col.as_mut_slice();
        linalg::solve_lower(l, s);
        fit += 0.5 * s.iter().map(|v| v * v).sum::<f64>();
        linalg::solve_lower_t(l, s);
    }
    (a, fit)
}

/// −log p(Y | θ) and (when `grad`) its gradient in the log-parameters of
/// [`SeParams::to_log`]. `y` is n × r (centred). `None` when K is not
/// numerically positive definite at these hyperparameters.
pub fn neg_log_lik(
    pos: &[Vector2<f64>],
    y: &DMatrix<f64>,
    p: &SeParams,
    ws: &mut Workspace,
    grad: bool,
) -> Option<(f64, [f64; 4])> {
    let n = pos.len();
    let r = y.ncols() as f64;
    fill_kernel(&mut ws.k, pos, p);
    linalg::cholesky_in_place(&mut ws.k, &mut ws.tmp).ok()?;
    let logdet: f64 = (0..n).map(|i| ws.k[(i, i)].ln()).sum::<f64>() * 2.0;
    let (alpha, fit) = alpha_of(&ws.k, y);
    let nll = fit + 0.5 * r * logdet + 0.5 * r * n as f64 * LN_2PI;
    if !grad {
        return nll.is_finite().then_some((nll, [0.0; 4]));
    }
    linalg::invert_lower_in_place(&mut ws.k, &mut ws.tmp);
    linalg::inverse_from_inv_factor(&ws.k, &mut ws.w);
    let s2 = p.sigma_se * p.sigma_se;
    let c2 = p.sigma_const * p.sigma_const;
    let l2 = p.length * p.length;
    let inv = -0.5 / l2;
    let (mut g_se, mut g_l, mut g_c, mut g_n) = (0.0, 0.0, 0.0, 0.0);
    for j in 0..n {
        let wcol = ws.w.column(j);
        let pj = pos[j];
        let aj: Vec<f64> = (0..alpha.ncols()).map(|c| alpha[(j, c)]).collect();
        for i in j..n {
            let mut q = r * wcol[i];
            for (c, &a) in aj.iter().enumerate() {
                q -= alpha[(i, c)] * a;
            }
            let d2 = sq_dist(&pos[i], &pj);
            let kr = s2 * (inv * d2).exp();
            let wgt = if i == j { 1.0 } else { 2.0 };
            let qw = q * wgt;
            g_se += qw * 2.0 * kr;
            g_l += qw * kr * d2 / l2;
            g_c += qw * 2.0 * c2;
            if i == j {
                g_n += q * 2.0 * p.sigma_noise * p.sigma_noise;
            }
        }
    }
    let g = [0.5 * g_se, 0.5 * g_l, 0.5 * g_c, 0.5 * g_n];
    (nll.is_finite() && g.iter().all(|v| v.is_finite())).then_some((nll, g))
}

/// Searches the hyperparameters for positions `pos` and centred targets `y`
/// (n × r): deterministic restarts on a strided subset, then a refinement
/// on all points. Returns the parameters, −log p on all points and the
/// number of evaluations.
pub fn optimise(
    pos: &[Vector2<f64>],
    y: &DMatrix<f64>,
    opt: &ExactOptions,
    meter: &Arc<MemMeter>,
) -> (SeParams, f64, usize) {
    let n = pos.len();
    let std = (y.iter().map(|v| v * v).sum::<f64>() / y.len().max(1) as f64).sqrt();
    let (lo, hi) = opt.bounds.log_box();
    let use_subset = opt.subset > 0 && n > opt.subset;
    let (spos, sy) = if use_subset {
        let m = opt.subset;
        let idx: Vec<usize> = (0..m).map(|i| i * n / m).collect();
        let sp: Vec<Vector2<f64>> = idx.iter().map(|&i| pos[i]).collect();
        let sy = DMatrix::from_fn(m, y.ncols(), |i, c| y[(idx[i], c)]);
        (sp, sy)
    } else {
        (pos.to_vec(), y.clone())
    };
    let mut evals = 0;
    let mut best: Option<(Vec<f64>, f64)> = None;
    {
        let mut ws = Workspace::new(meter, spos.len());
        for start in opt.bounds.starts(std, opt.restarts) {
            let res = lbfgs::minimize(
                |t| objective(&spos, &sy, t, &mut ws),
                &start.to_log(),
                &lo,
                &hi,
                &opt.lbfgs,
            );
            evals += res.evals;
            if res.f.is_finite() && best.as_ref().is_none_or(|(_, f)| res.f < *f) {
                best = Some((res.x, res.f));
            }
        }
    }
    let start = best
        .map(|(x, _)| x)
        .unwrap_or_else(|| opt.bounds.starts(std, 1)[0].to_log().to_vec());
    let mut ws = Workspace::new(meter, n);
    let (x, f) = if use_subset && opt.refine_evals > 0 {
        let refine = LbfgsOptions {
            max_evals: opt.refine_evals,
            ..opt.lbfgs
        };
        let res = lbfgs::minimize(|t| objective(pos, y, t, &mut ws), &start, &lo, &hi, &refine);
        evals += res.evals;
        (res.x, res.f)
    } else {
        let f = objective(pos, y, &start, &mut ws).0;
        evals += 1;
        (start, f)
    };
    (SeParams::from_log(&x), f, evals)
}

fn objective(
    pos: &[Vector2<f64>],
    y: &DMatrix<f64>,
    t: &[f64],
    ws: &mut Workspace,
) -> (f64, Vec<f64>) {
    match neg_log_lik(pos, y, &SeParams::from_log(t), ws, true) {
        Some((f, g)) => (f, g.to_vec()),
        None => (f64::INFINITY, vec![0.0; 4]),
    }
}

/// The posterior of an exact GP with fixed hyperparameters: what
/// prediction needs (the inverse Cholesky factor and α).
#[derive(Debug)]
pub struct ExactPosterior {
    /// Training positions.
    pub positions: Vec<Vector2<f64>>,
    /// Hyperparameters.
    pub params: SeParams,
    /// L⁻¹ with K + jitter·I = L Lᵀ (n × n, lower).
    pub linv: Tracked,
    /// α = K⁻¹ Y (n × r).
    pub alpha: Tracked,
    /// The jitter the factorisation needed (0 if none).
    pub jitter: f64,
}

impl ExactPosterior {
    /// Factorises K for `p` (with jitter escalation) and solves for α.
    pub fn new(
        pos: &[Vector2<f64>],
        y: &DMatrix<f64>,
        p: &SeParams,
        meter: &Arc<MemMeter>,
    ) -> Result<ExactPosterior, MagmapError> {
        let n = pos.len();
        let mut l = Tracked::zeros(meter, n, n);
        let mut tmp = Tracked::zeros(meter, n, linalg::BLOCK);
        let jitter = linalg::cholesky_jitter(&mut l, &mut tmp, |k| fill_kernel(k, pos, p))?;
        let (a, _) = alpha_of(&l, y);
        let alpha = Tracked::copy_of(meter, &a);
        drop(a);
        linalg::invert_lower_in_place(&mut l, &mut tmp);
        Ok(ExactPosterior {
            positions: pos.to_vec(),
            params: *p,
            linv: l,
            alpha,
            jitter,
        })
    }

    /// Mean (without the data offset) and latent variance of each output at
    /// `points`: `(means p × r, variances p)`; computed in chunks.
    pub fn predict(&self, points: &[Vector2<f64>]) -> (DMatrix<f64>, Vec<f64>) {
        let n = self.positions.len();
        let r = self.alpha.ncols();
        let p = &self.params;
        let s2 = p.sigma_se * p.sigma_se;
        let c2 = p.sigma_const * p.sigma_const;
        let inv = -0.5 / (p.length * p.length);
        let mut mean = DMatrix::zeros(points.len(), r);
        let mut var = vec![0.0; points.len()];
        const CHUNK: usize = 256;
        for (ci, chunk) in points.chunks(CHUNK).enumerate() {
            let q = chunk.len();
            let ks = DMatrix::from_fn(n, q, |i, j| {
                s2 * (inv * sq_dist(&self.positions[i], &chunk[j])).exp() + c2
            });
            let mut m = DMatrix::zeros(q, r);
            linalg::gemm_tn(1.0, &ks, &self.alpha, 0.0, &mut m);
            let mut v = DMatrix::zeros(n, q);
            linalg::gemm_nn(1.0, &self.linv, &ks, 0.0, &mut v);
            for j in 0..q {
                let red: f64 = v.column(j).iter().map(|x| x * x).sum();
                var[ci * CHUNK + j] = (s2 + c2 - red).max(0.0);
                for c in 0..r {
                    mean[(ci * CHUNK + j, c)] = m[(j, c)];
                }
            }
        }
        (mean, var)
    }
}
