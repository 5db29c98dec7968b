//! The curl-free model (Solin et al. 2018): the field is B = −∇φ of one
//! scalar potential φ ~ GP(0, k_lin + k_SE), so the three outputs come from
//! one model and are physically consistent (zero curl by construction). The
//! gradient of the linear part is a constant vector (the Earth's field);
//! the SE part is expanded in Laplace eigenfunctions, and a field reading on
//! axis c is linear in the weights with the row [e_c, ∂φ₁/∂x_c, …,
//! ∂φ_m/∂x_c] (the minus sign is absorbed into the weights).
//!
//! Geometry: the survey is planar (every reading at the sensor height), so
//! the 3-D potential is needed only on that plane, and there it splits
//! exactly. With k(r, Δz) = σ_f² exp(−(r² + Δz²)/2ℓ²), the horizontal field
//! (B_x, B_y) is the 2-D gradient of the potential's restriction to the
//! plane, a 2-D SE GP with the same σ_f and ℓ; B_z = −∂φ/∂z has covariance
//! −∂²k/∂Δz² at Δz = 0, i.e. (σ_f²/ℓ²) exp(−r²/2ℓ²); and the cross
//! covariance ∂²k/∂z∂x' vanishes at Δz = 0 because k is even in Δz. So the
//! model is two blocks that share the four hyperparameters: the gradient
//! rows of a 2-D eigenbasis for (B_x, B_y) and the value rows of the same
//! basis (spectral density / ℓ²) for B_z, each with its constant. This is
//! the limit of a 3-D Dirichlet box whose z extent grows without bound (in
//! a finite symmetric box, odd j_z feed B_x, B_y and even j_z feed B_z, as
//! here), without the aliasing a thin box brings and with a 2-D basis, so
//! m stays small. The horizontal curl ∂B_y/∂x − ∂B_x/∂y is zero exactly.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{DMatrix, Vector2, Vector3};

use crate::services::magmap::basis::{GramKind, LaplaceBasis, length_on_bound, se_log_spectral};
use crate::services::magmap::lbfgs::{self, LbfgsOptions};
use crate::services::magmap::memory::{MemMeter, Tracked};
use crate::services::magmap::reduced::SIGMA_CAP;
use crate::services::magmap::stats::{self, Gram, Moments, RrPosterior, RrWork, Target};
use crate::services::magmap::{
    FieldModel, FitReport, MagmapError, Prediction, Sample, StreamingModel, check_samples, sanitize,
};

/// Hyperparameters of the scalar-potential kernel σ_lin² xᵀx' + SE(σ_f, ℓ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurlParams {
    /// Standard deviation of each component of the constant field, µT.
    pub sigma_lin: f64,
    /// Signal standard deviation of the potential, µT·m (the field's
    /// per-axis standard deviation is about σ_f / ℓ).
    pub sigma_f: f64,
    /// Length-scale of the potential, metres.
    pub length: f64,
    /// Noise standard deviation per axis, µT.
    pub sigma_noise: f64,
}

impl CurlParams {
    /// Log values in the order of the struct.
    pub fn to_log(&self) -> [f64; 4] {
        [
            self.sigma_lin.ln(),
            self.sigma_f.ln(),
            self.length.ln(),
            self.sigma_noise.ln(),
        ]
    }

    /// The inverse of [`CurlParams::to_log`].
    pub fn from_log(t: &[f64]) -> CurlParams {
        CurlParams {
            sigma_lin: t[0].exp(),
            sigma_f: t[1].exp(),
            length: t[2].exp(),
            sigma_noise: t[3].exp(),
        }
    }
}

/// Options of the curl-free model.
#[derive(Debug, Clone, PartialEq)]
pub struct CurlFreeOptions {
    /// Number of eigenfunctions m of the 2-D box.
    pub basis: usize,
    /// Margin around the domain rectangle, metres.
    pub margin: f64,
    /// Length-scale bounds, metres (the lower one is raised to what the
    /// basis resolves).
    pub length: (f64, f64),
    /// The length-scale's lower bound is at least this times the basis's
    /// resolution ([`LaplaceBasis::min_length`]): the field is the potential's
    /// gradient, whose spectrum ω² S(ω) reaches further out than S(ω), so it
    /// needs a wider guard than a plain SE model. At 2.0 (ℓ ω_max ≥ 5.5) the
    /// truncated part of the horizontal field's prior variance is below
    /// 10⁻⁵ (1.3 left 1.2 %); on the apartment bench at n = 22,000 and
    /// m = 1000 it took the unseen-path MSE of B_y from 42.8 to 0.75 µT²
    /// at the same cost (`benches/magmap.rs`).
    pub resolution_factor: f64,
    /// Bounds of σ_lin.
    pub sigma_lin: (f64, f64),
    /// Bounds of σ_f.
    pub sigma_f: (f64, f64),
    /// Bounds of σ_noise.
    pub sigma_noise: (f64, f64),
    /// Deterministic restarts.
    pub restarts: usize,
    /// The optimiser.
    pub lbfgs: LbfgsOptions,
    /// Skip the search and use these hyperparameters.
    pub fixed: Option<CurlParams>,
    /// Samples per internal block of design rows.
    pub block: usize,
}

impl Default for CurlFreeOptions {
    fn default() -> Self {
        CurlFreeOptions {
            basis: 1000,
            margin: 0.3,
            length: (0.1, 5.0),
            resolution_factor: 2.0,
            sigma_lin: (1e-4, 1e3),
            sigma_f: (1e-4, 1e4),
            sigma_noise: (1e-3, 1e2),
            restarts: 2,
            lbfgs: LbfgsOptions {
                max_evals: 40,
                ..LbfgsOptions::default()
            },
            fixed: None,
            block: 256,
        }
    }
}

/// The streamed curl-free reduced-rank model.
#[derive(Debug)]
pub struct CurlFreeGp {
    basis: LaplaceBasis,
    opt: CurlFreeOptions,
    meter: Arc<MemMeter>,
    horizontal: Gram,
    vertical: Gram,
    moments: Moments,
    params: CurlParams,
    offset: Vector3<f64>,
    post: Option<[RrPosterior; 2]>,
    report: FitReport,
    accumulate_seconds: f64,
}

/// Which block of the model: (B_x, B_y) from the potential's gradient, or
/// B_z from its vertical derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Block {
    Horizontal,
    Vertical,
}

/// ln Λ of a block's columns and ∂ln Λ/∂(ln σ_lin, ln σ_f, ln ℓ).
fn prior(
    basis: &LaplaceBasis,
    p: &CurlParams,
    block: Block,
    rel: bool,
) -> (Vec<f64>, Option<DMatrix<f64>>) {
    let lam = basis.lambda();
    let k = if block == Block::Horizontal { 2 } else { 1 };
    let shift = if block == Block::Horizontal {
        0.0
    } else {
        -2.0 * p.length.ln()
    };
    let mut ll = vec![2.0 * p.sigma_lin.ln(); k];
    ll.extend(
        lam.iter()
            .map(|&l| se_log_spectral(p.sigma_f, p.length, 2, l) + shift),
    );
    let r = rel.then(|| {
        let mut r = DMatrix::zeros(lam.len() + k, 3);
        for c in 0..k {
            r[(c, 0)] = 2.0;
        }
        let dl = if block == Block::Horizontal { 2.0 } else { 0.0 };
        for (j, &l) in lam.iter().enumerate() {
            r[(j + k, 1)] = 2.0;
            r[(j + k, 2)] = dl - p.length * p.length * l;
        }
        r
    });
    (ll, r)
}

/// The prior log-variances of the model's weights at `p`: the (B_x, B_y)
/// block's columns [e_x, e_y, ∂φ_j] and the B_z block's [e_z, φ_j] (an
/// EKF over the weights starts from these).
pub fn prior_log_variances(basis: &LaplaceBasis, p: &CurlParams) -> (Vec<f64>, Vec<f64>) {
    (
        prior(basis, p, Block::Horizontal, false).0,
        prior(basis, p, Block::Vertical, false).0,
    )
}

impl CurlFreeGp {
    /// An empty model on the rectangle `[min, max]` (plus the margin).
    pub fn new(
        min: Vector2<f64>,
        max: Vector2<f64>,
        opt: &CurlFreeOptions,
    ) -> Result<CurlFreeGp, MagmapError> {
        let basis = LaplaceBasis::new(min, max, opt.margin, None, opt.basis)?;
        let meter = MemMeter::new();
        let horizontal = Gram::new(&meter, basis.len() + 2, 1, 2);
        let vertical = Gram::new(&meter, basis.len() + 1, 1, 1);
        let j = basis.jmax();
        let moments = Moments::new(&meter, 2 * j[0] + 1, 2 * j[1] + 1);
        Ok(CurlFreeGp {
            basis,
            opt: opt.clone(),
            meter,
            horizontal,
            vertical,
            moments,
            params: opt.fixed.unwrap_or(CurlParams {
                sigma_lin: 1.0,
                sigma_f: 1.0,
                length: 1.0,
                sigma_noise: 0.1,
            }),
            offset: Vector3::zeros(),
            post: None,
            report: FitReport::default(),
            accumulate_seconds: 0.0,
        })
    }

    /// Builds, accumulates `samples` and solves in one call.
    pub fn fit(
        samples: &[Sample],
        min: Vector2<f64>,
        max: Vector2<f64>,
        opt: &CurlFreeOptions,
    ) -> Result<CurlFreeGp, MagmapError> {
        check_samples(samples, 4)?;
        let mut m = CurlFreeGp::new(min, max, opt)?;
        m.accumulate(samples)?;
        m.solve()?;
        Ok(m)
    }

    /// The hyperparameters.
    pub fn params(&self) -> CurlParams {
        self.params
    }

    /// The basis in use.
    pub fn basis(&self) -> &LaplaceBasis {
        &self.basis
    }

    /// A block's statistics centred on the per-axis means: (b, yᵀy).
    fn target(&self, block: Block) -> (Vec<f64>, f64) {
        let (g, mu): (&Gram, Vec<f64>) = match block {
            Block::Horizontal => (&self.horizontal, vec![self.offset.x, self.offset.y]),
            Block::Vertical => (&self.vertical, vec![self.offset.z]),
        };
        let b: Vec<f64> = (0..g.b.nrows())
            .map(|j| {
                g.b[(j, 0)]
                    - mu.iter()
                        .enumerate()
                        .map(|(k, m)| m * g.s[(j, k)])
                        .sum::<f64>()
            })
            .collect();
        let yy = g.yy[0]
            - mu.iter()
                .enumerate()
                .map(|(k, m)| 2.0 * m * g.sum_y[(k, 0)] - g.rows[k] as f64 * m * m)
                .sum::<f64>();
        (b, yy)
    }

    /// −log p of both blocks at `p` with the gradient (log-parameters); the
    /// vertical block runs on a second thread.
    fn both(
        &self,
        p: &CurlParams,
        ws: &mut [RrWork; 2],
        targets: &[(Vec<f64>, f64); 2],
    ) -> Option<(f64, Vec<f64>)> {
        let one = |block: Block, gram: &Gram, t: &(Vec<f64>, f64), w: &mut RrWork| {
            let t = Target {
                a: &gram.a,
                b: &t.0,
                yy: t.1,
                n: gram.n(),
            };
            let (ll, rel) = prior(&self.basis, p, block, true);
            stats::neg_log_lik(t, &ll, p.sigma_noise, rel.as_ref(), w)
        };
        let (wh, wv) = ws.split_at_mut(1);
        let (h, v) = std::thread::scope(|s| {
            let v = s.spawn(|| one(Block::Vertical, &self.vertical, &targets[1], &mut wv[0]));
            let h = one(Block::Horizontal, &self.horizontal, &targets[0], &mut wh[0]);
            (h, v.join().ok().flatten())
        });
        let ((fh, gh), (fv, gv)) = (h?, v?);
        Some((fh + fv, gh.iter().zip(&gv).map(|(a, b)| a + b).collect()))
    }

    fn work(&self) -> [RrWork; 2] {
        [
            RrWork::new(&self.meter, self.horizontal.a.nrows()),
            RrWork::new(&self.meter, self.vertical.a.nrows()),
        ]
    }

    /// Writes both blocks' Φᵀ Φ (lower triangles) from the moments and the
    /// column sums (the constant columns).
    fn assemble(&mut self) {
        let c = &self.moments.c;
        let h = &mut self.horizontal;
        self.basis
            .gram_from_moments(c, GramKind::Gradients, &mut h.a, 2);
        h.a[(0, 0)] = h.rows[0] as f64;
        h.a[(1, 0)] = 0.0;
        h.a[(1, 1)] = h.rows[1] as f64;
        for j in 2..h.a.nrows() {
            h.a[(j, 0)] = h.s[(j, 0)];
            h.a[(j, 1)] = h.s[(j, 1)];
        }
        let v = &mut self.vertical;
        self.basis
            .gram_from_moments(c, GramKind::Values, &mut v.a, 1);
        v.a[(0, 0)] = v.rows[0] as f64;
        for j in 1..v.a.nrows() {
            v.a[(j, 0)] = v.s[(j, 0)];
        }
    }

    /// Φᵀ Φ of the (B_x, B_y) block (columns e_x, e_y, ∂φ_j) and of the B_z
    /// block (columns e_z, φ_j), lower triangles, assembled on each call.
    pub fn phi_t_phi(&mut self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        self.assemble();
        (&self.horizontal.a, &self.vertical.a)
    }

    /// −log p at `p` and its gradient in the log-parameters of
    /// [`CurlParams::to_log`], from the accumulated statistics (call after
    /// accumulating: it assembles Φᵀ Φ).
    pub fn neg_log_lik(&mut self, p: &CurlParams) -> Option<(f64, [f64; 4])> {
        self.assemble();
        let mut ws = self.work();
        let targets = [self.target(Block::Horizontal), self.target(Block::Vertical)];
        let (f, g) = self.both(p, &mut ws, &targets)?;
        Some((f, [g[0], g[1], g[2], g[3]]))
    }

    /// Transposed design blocks of `points` (a column per design row):
    /// (B_x, B_y) rows ((m + 2) × 2k) and B_z rows ((m + 1) × k).
    fn design(&self, points: &[Vector2<f64>]) -> (Tracked, Tracked) {
        let m = self.basis.len();
        let (mh, mv) = (m + 2, m + 1);
        let mut h = Tracked::zeros(&self.meter, mh, 2 * points.len());
        let mut v = Tracked::zeros(&self.meter, mv, points.len());
        let mut gz = vec![0.0; m];
        let (hd, vd) = (h.as_mut_slice(), v.as_mut_slice());
        for (i, p) in points.iter().enumerate() {
            let (cx, rest) = hd[2 * i * mh..(2 * i + 2) * mh].split_at_mut(mh);
            cx[0] = 1.0;
            rest[1] = 1.0;
            self.basis
                .gradients(*p, &mut cx[2..], &mut rest[2..], &mut gz);
            let cz = &mut vd[i * mv..(i + 1) * mv];
            cz[0] = 1.0;
            self.basis.values(*p, &mut cz[1..]);
        }
        (h, v)
    }

    /// The length-scale's bounds (lmin, lmax): the options' bounds, the
    /// lower one raised to what the basis resolves.
    fn length_bounds(&self) -> (f64, f64) {
        let o = &self.opt;
        let lmin = o
            .length
            .0
            .max(o.resolution_factor * self.basis.min_length());
        let lmax = o.length.1.max(lmin);
        (lmin, lmax)
    }

    /// Sets the hyperparameters to the best of the restarts (`n` samples,
    /// centred statistics `targets`); the evaluations and any warning go
    /// into `report`.
    fn search(&mut self, targets: &[(Vec<f64>, f64); 2], n: usize, report: &mut FitReport) {
        let (lmin, lmax) = self.length_bounds();
        match self.best_restart(targets, n, (lmin, lmax), report) {
            Some((x, f)) => {
                self.params = CurlParams::from_log(&x);
                report.neg_log_likelihood = f;
                report.warnings.extend(length_on_bound(
                    "potential",
                    self.params.length,
                    lmin,
                    self.basis.len(),
                ));
            }
            None => report
                .warnings
                .push("no finite likelihood; start values kept".into()),
        }
    }

    /// The lowest finite −log p found by L-BFGS from the deterministic
    /// restarts (length-scales spread log-evenly over `length`), as
    /// log-parameters of [`CurlParams::to_log`] and value; the evaluations
    /// are counted into `report`.
    fn best_restart(
        &self,
        targets: &[(Vec<f64>, f64); 2],
        n: usize,
        (lmin, lmax): (f64, f64),
        report: &mut FitReport,
    ) -> Option<(Vec<f64>, f64)> {
        let o = &self.opt;
        let lb = [o.sigma_lin.0, o.sigma_f.0, lmin, o.sigma_noise.0].map(f64::ln);
        let ub = [o.sigma_lin.1, o.sigma_f.1, lmax, o.sigma_noise.1].map(f64::ln);
        let std = ((targets[0].1 + targets[1].1) / (3 * n) as f64)
            .sqrt()
            .max(1e-6);
        let mut ws = self.work();
        let mut best: Option<(Vec<f64>, f64)> = None;
        let k = o.restarts.max(1);
        // The search runs in (ln σ_lin, ln σ_B, ln ℓ, ln σ_noise) with
        // σ_B = σ_f / ℓ, the field's prior standard deviation, so that
        // σ_B can be capped at SIGMA_CAP data standard deviations by a
        // box bound (see `reduced::SIGMA_CAP`).
        let (mut lbb, mut ubb) = (lb, ub);
        lbb[1] = (o.sigma_f.0 / lmax).ln();
        ubb[1] = (o.sigma_f.1 / lmin)
            .ln()
            .min((SIGMA_CAP * std).ln())
            .max(lbb[1]);
        let to_params = |th: &[f64]| CurlParams {
            sigma_lin: th[0].exp(),
            sigma_f: (th[1] + th[2]).exp(),
            length: th[2].exp(),
            sigma_noise: th[3].exp(),
        };
        for i in 0..k {
            let len = lmin * (lmax / lmin).powf((i as f64 + 0.5) / k as f64);
            let start = [(0.1 * std).ln(), std.ln(), len.ln(), (0.1 * std).ln()];
            let res = lbfgs::minimize(
                |th| match self.both(&to_params(th), &mut ws, targets) {
                    Some((f, g)) => (f, vec![g[0], g[1], g[2] + g[1], g[3]]),
                    None => (f64::INFINITY, vec![0.0; 4]),
                },
                &start,
                &lbb,
                &ubb,
                &o.lbfgs,
            );
            report.evaluations += res.evals;
            if res.f.is_finite() && best.as_ref().is_none_or(|(_, f)| res.f < *f) {
                best = Some((to_params(&res.x).to_log().to_vec(), res.f));
            }
        }
        best
    }

    /// Both blocks' posteriors at the current hyperparameters, from the
    /// centred statistics `targets`; a jitter a Cholesky needed is warned
    /// of in `report`.
    fn posteriors(
        &self,
        targets: &[(Vec<f64>, f64); 2],
        report: &mut FitReport,
    ) -> Result<Option<[RrPosterior; 2]>, MagmapError> {
        let mut posts = Vec::with_capacity(2);
        for (i, (block, gram)) in [
            (Block::Horizontal, &self.horizontal),
            (Block::Vertical, &self.vertical),
        ]
        .into_iter()
        .enumerate()
        {
            let t = Target {
                a: &gram.a,
                b: &targets[i].0,
                yy: targets[i].1,
                n: gram.n(),
            };
            let (ll, _) = prior(&self.basis, &self.params, block, false);
            let post = RrPosterior::new(t, &ll, self.params.sigma_noise, &self.meter)?;
            if post.jitter > 0.0 {
                report.warnings.push(format!(
                    "{block:?} block: Cholesky needed jitter {:e}",
                    post.jitter
                ));
            }
            posts.push(post);
        }
        let v = posts.pop();
        let hz = posts.pop();
        Ok(hz.zip(v).map(|(a, b)| [a, b]))
    }
}

impl StreamingModel for CurlFreeGp {
    fn accumulate(&mut self, batch: &[Sample]) -> Result<(), MagmapError> {
        check_samples(batch, 0)?;
        let t0 = Instant::now();
        for chunk in batch.chunks(self.opt.block.max(1)) {
            let pts: Vec<Vector2<f64>> = chunk.iter().map(|s| s.position).collect();
            let (h, v) = self.design(&pts);
            let yh = Tracked::copy_of(
                &self.meter,
                &DMatrix::from_fn(2 * chunk.len(), 1, |r, _| chunk[r / 2].field[r % 2]),
            );
            self.horizontal.add(&self.meter, &h, &yh, |r| r % 2);
            drop((h, yh));
            let yv = Tracked::copy_of(
                &self.meter,
                &DMatrix::from_fn(chunk.len(), 1, |r, _| chunk[r].field.z),
            );
            self.vertical.add(&self.meter, &v, &yv, |_| 0);
            let angles: Vec<(f64, f64)> = pts.iter().map(|p| self.basis.angles(*p)).collect();
            self.moments.add(&self.meter, &angles);
        }
        self.accumulate_seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }

    fn solve(&mut self) -> Result<(), MagmapError> {
        let n = self.vertical.n();
        if n == 0 {
            return Err(MagmapError::NoData);
        }
        let t0 = Instant::now();
        self.assemble();
        self.post = None;
        let h = &self.horizontal;
        self.offset = Vector3::new(
            h.sum_y[(0, 0)] / h.rows[0] as f64,
            h.sum_y[(1, 0)] / h.rows[1] as f64,
            self.vertical.sum_y[(0, 0)] / n as f64,
        );
        let mut report = FitReport::default();
        let targets = [self.target(Block::Horizontal), self.target(Block::Vertical)];
        if self.opt.fixed.is_none() {
            self.search(&targets, n, &mut report);
        }
        self.post = self.posteriors(&targets, &mut report)?;
        report.close(
            self.accumulate_seconds + t0.elapsed().as_secs_f64(),
            &self.meter,
        );
        self.report = report;
        Ok(())
    }

    fn count(&self) -> usize {
        self.vertical.n()
    }
}

impl FieldModel for CurlFreeGp {
    fn name(&self) -> &'static str {
        "curl-free"
    }

    fn predict(&self, points: &[Vector2<f64>]) -> Prediction {
        let mut out = Prediction {
            mean: vec![self.offset; points.len()],
            variance: vec![Vector3::zeros(); points.len()],
        };
        let Some([ph, pv]) = &self.post else {
            return out;
        };
        for (ci, chunk) in points.chunks(128).enumerate() {
            let (h, v) = self.design(chunk);
            let (mh, vh) = ph.predict_rows(&h);
            let (mv, vv) = pv.predict_rows(&v);
            for i in 0..chunk.len() {
                let k = ci * 128 + i;
                for c in 0..3 {
                    let (m, var) = if c < 2 {
                        (mh[2 * i + c], vh[2 * i + c])
                    } else {
                        (mv[i], vv[i])
                    };
                    let (mi, vi) = sanitize(m + self.offset[c], var, self.offset[c]);
                    out.mean[k][c] = mi;
                    out.variance[k][c] = vi;
                }
            }
        }
        out
    }

    fn hyperparameters(&self) -> Vec<(String, f64)> {
        let p = self.params;
        vec![
            ("sigma_lin".into(), p.sigma_lin),
            ("sigma_f".into(), p.sigma_f),
            ("length".into(), p.length),
            ("sigma_noise".into(), p.sigma_noise),
        ]
    }

    fn report(&self) -> &FitReport {
        &self.report
    }
}
