//! The per-axis model in reduced-rank form (Solin & Särkkä 2020): each axis
//! is a constant plus an SE GP on a 2-D box, approximated by `m` Laplace
//! eigenfunctions. The design row of a sample, [1, φ₁(x), …, φ_m(x)], is the
//! same for the three axes, so one Φᵀ Φ serves all of them; each axis has
//! its own hyperparameters and its own m + 1 square factor.
//!
//! Accumulating costs O(n m²) in one streamed pass and O(m²) memory; every
//! hyperparameter evaluation costs O(m³) from the statistics alone.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{DMatrix, Vector2, Vector3};

use crate::services::magmap::basis::{GramKind, LaplaceBasis, length_on_bound, se_log_spectral};
use crate::services::magmap::kernel::{SeBounds, SeParams};
use crate::services::magmap::lbfgs::{self, LbfgsOptions};
use crate::services::magmap::memory::{MemMeter, Tracked};
use crate::services::magmap::stats::{self, Gram, Moments, RrPosterior, RrWork, Target};
use crate::services::magmap::{
    FieldModel, FitReport, MagmapError, Prediction, Sample, StreamingModel, check_samples, sanitize,
};

/// What one axis's search returns: evaluations, the best log-parameters
/// with −log p (if any was finite), and the axis's data standard deviation.
type Search = (usize, Option<(Vec<f64>, f64)>, f64);

/// σ_SE (and σ_f / ℓ of the curl-free model) is capped at this many data
/// standard deviations.
pub const SIGMA_CAP: f64 = 3.0;

/// Options of the reduced-rank models.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedOptions {
    /// Number of eigenfunctions m.
    pub basis: usize,
    /// Margin added around the domain rectangle on every side, metres (the
    /// Dirichlet boundary forces the prior to zero on the box's edge).
    pub margin: f64,
    /// Bounds of the hyperparameter search; the length-scale's lower bound
    /// is raised to `resolution_factor` times what the basis resolves
    /// ([`LaplaceBasis::min_length`]).
    pub bounds: SeBounds,
    /// Deterministic restarts of the search (default 1: on the apartment
    /// survey at n = 22,000 a second start found the same optimum, the same
    /// MSE to three digits, at 2.7 times the fit time).
    pub restarts: usize,
    /// The optimiser.
    pub lbfgs: LbfgsOptions,
    /// Skip the search and use these hyperparameters (x, y, z).
    pub fixed: Option<[SeParams; 3]>,
    /// Samples per internal block of design rows.
    pub block: usize,
    /// The length-scale's lower bound is at least this times the basis's
    /// resolution. At 1.0 the basis leaves out 2.3 % of the SE prior's
    /// variance (e^{−(ℓ ω_max)²/2}); at 1.5, 0.02 %.
    pub resolution_factor: f64,
}

impl Default for ReducedOptions {
    fn default() -> Self {
        ReducedOptions {
            basis: 1000,
            margin: 0.3,
            bounds: SeBounds::default(),
            restarts: 1,
            lbfgs: LbfgsOptions {
                max_evals: 40,
                ..LbfgsOptions::default()
            },
            fixed: None,
            block: 512,
            resolution_factor: 1.5,
        }
    }
}

/// The streamed reduced-rank per-axis model.
#[derive(Debug)]
pub struct ReducedRankGp {
    basis: LaplaceBasis,
    opt: ReducedOptions,
    meter: Arc<MemMeter>,
    gram: Gram,
    moments: Moments,
    params: [SeParams; 3],
    offset: Vector3<f64>,
    post: Vec<RrPosterior>,
    report: FitReport,
    accumulate_seconds: f64,
}

/// ln Λ of [constant, φ₁ … φ_m] and (optionally) ∂ln Λ/∂(ln σ_SE, ln ℓ,
/// ln σ_const) as an (m + 1) × 3 matrix.
fn prior(basis: &LaplaceBasis, p: &SeParams, rel: bool) -> (Vec<f64>, Option<DMatrix<f64>>) {
    let lam = basis.lambda();
    let mut ll = Vec::with_capacity(lam.len() + 1);
    ll.push(2.0 * p.sigma_const.ln());
    ll.extend(
        lam.iter()
            .map(|&l| se_log_spectral(p.sigma_se, p.length, 2, l)),
    );
    let r = rel.then(|| {
        let mut r = DMatrix::zeros(lam.len() + 1, 3);
        r[(0, 2)] = 2.0;
        for (j, &l) in lam.iter().enumerate() {
            r[(j + 1, 0)] = 2.0;
            r[(j + 1, 1)] = 2.0 - p.length * p.length * l;
        }
        r
    });
    (ll, r)
}

impl ReducedRankGp {
    /// An empty model on the rectangle `[min, max]` (plus the margin).
    pub fn new(
        min: Vector2<f64>,
        max: Vector2<f64>,
        opt: &ReducedOptions,
    ) -> Result<ReducedRankGp, MagmapError> {
        let basis = LaplaceBasis::new(min, max, opt.margin, None, opt.basis)?;
        let meter = MemMeter::new();
        let m = basis.len() + 1;
        let gram = Gram::new(&meter, m, 3, 1);
        let j = basis.jmax();
        let moments = Moments::new(&meter, 2 * j[0] + 1, 2 * j[1] + 1);
        let p0 = SeParams {
            sigma_se: 1.0,
            length: 1.0,
            sigma_const: 1.0,
            sigma_noise: 0.1,
        };
        Ok(ReducedRankGp {
            basis,
            opt: opt.clone(),
            meter,
            gram,
            moments,
            params: opt.fixed.unwrap_or([p0; 3]),
            offset: Vector3::zeros(),
            post: Vec::new(),
            report: FitReport::default(),
            accumulate_seconds: 0.0,
        })
    }

    /// Builds, accumulates `samples` in one pass and solves: the one-call
    /// form of [`StreamingModel`]. The domain is `[min, max]`.
    pub fn fit(
        samples: &[Sample],
        min: Vector2<f64>,
        max: Vector2<f64>,
        opt: &ReducedOptions,
    ) -> Result<ReducedRankGp, MagmapError> {
        check_samples(samples, 4)?;
        let mut m = ReducedRankGp::new(min, max, opt)?;
        m.accumulate(samples)?;
        m.solve()?;
        Ok(m)
    }

    /// The basis in use.
    pub fn basis(&self) -> &LaplaceBasis {
        &self.basis
    }

    /// The hyperparameters of each axis.
    pub fn params(&self) -> [SeParams; 3] {
        self.params
    }

    /// The statistics of axis c centred on `offset[c]`: (b, yᵀy).
    fn target(&self, c: usize) -> (Vec<f64>, f64) {
        let g = &self.gram;
        let n = g.n() as f64;
        let mu = self.offset[c];
        let b: Vec<f64> = (0..g.b.nrows())
            .map(|j| g.b[(j, c)] - mu * g.s[(j, 0)])
            .collect();
        let yy = g.yy[c] - 2.0 * mu * g.sum_y[(0, c)] + n * mu * mu;
        (b, yy)
    }

    /// Writes Φᵀ Φ (lower triangle) from the moments and the column sums.
    fn assemble(&mut self) {
        let g = &mut self.gram;
        self.basis
            .gram_from_moments(&self.moments.c, GramKind::Values, &mut g.a, 1);
        g.a[(0, 0)] = g.rows[0] as f64;
        for j in 1..g.a.nrows() {
            g.a[(j, 0)] = g.s[(j, 0)];
        }
    }

    /// The hyperparameter search of axis `c` (restarts, L-BFGS): evaluations
    /// used, the best log-parameters with −log p, and the axis's data
    /// standard deviation.
    fn search(
        &self,
        c: usize,
        bounds: &SeBounds,
        lo: [f64; 4],
        hi: [f64; 4],
    ) -> (usize, Option<(Vec<f64>, f64)>, f64) {
        let n = self.gram.n();
        let (b, yy) = self.target(c);
        let t = Target {
            a: &self.gram.a,
            b: &b,
            yy,
            n,
        };
        let std = (yy / n as f64).sqrt().max(1e-6);
        // A data-relative cap on σ_SE: with ℓ on its lower bound the
        // likelihood can buy high-frequency power only by inflating σ_SE
        // without limit.
        let mut hi = hi;
        hi[0] = hi[0].min((SIGMA_CAP * std).ln()).max(lo[0]);
        let mut ws = RrWork::new(&self.meter, self.gram.a.nrows());
        let mut best: Option<(Vec<f64>, f64)> = None;
        let mut evals = 0;
        for start in bounds.starts(std, self.opt.restarts) {
            let res = lbfgs::minimize(
                |th| {
                    let p = SeParams::from_log(th);
                    let (ll, rel) = prior(&self.basis, &p, true);
                    stats::neg_log_lik(t, &ll, p.sigma_noise, rel.as_ref(), &mut ws)
                        .unwrap_or((f64::INFINITY, vec![0.0; 4]))
                },
                &start.to_log(),
                &lo,
                &hi,
                &self.opt.lbfgs,
            );
            evals += res.evals;
            if res.f.is_finite() && best.as_ref().is_none_or(|(_, f)| res.f < *f) {
                best = Some((res.x, res.f));
            }
        }
        (evals, best, std)
    }

    /// Φᵀ Φ of the accumulated samples, lower triangle, column 0 the
    /// constant (assembled from the moments on each call).
    pub fn phi_t_phi(&mut self) -> &DMatrix<f64> {
        self.assemble();
        &self.gram.a
    }

    /// −log p of axis `c` at `p` and its gradient in the log-parameters of
    /// [`SeParams::to_log`], from the accumulated statistics (for checks).
    /// Call after accumulating (it assembles Φᵀ Φ).
    pub fn neg_log_lik(&mut self, c: usize, p: &SeParams) -> Option<(f64, [f64; 4])> {
        self.assemble();
        let mut ws = RrWork::new(&self.meter, self.gram.a.nrows());
        let (b, yy) = self.target(c);
        let t = Target {
            a: &self.gram.a,
            b: &b,
            yy,
            n: self.gram.n(),
        };
        let (ll, rel) = prior(&self.basis, p, true);
        let (f, g) = stats::neg_log_lik(t, &ll, p.sigma_noise, rel.as_ref(), &mut ws)?;
        // Reorder (σ_SE, ℓ, σ_const, σ_noise) — already in that order.
        Some((f, [g[0], g[1], g[2], g[3]]))
    }

    /// The transposed design block ((m + 1) × k, a column per point) of
    /// `points`, counted by the meter.
    fn design(&self, points: &[Vector2<f64>]) -> Tracked {
        let m = self.basis.len() + 1;
        let mut ht = Tracked::zeros(&self.meter, m, points.len());
        let data = ht.as_mut_slice();
        for (i, p) in points.iter().enumerate() {
            let col = &mut data[i * m..(i + 1) * m];
            col[0] = 1.0;
            self.basis.values(*p, &mut col[1..]);
        }
        ht
    }
}

impl StreamingModel for ReducedRankGp {
    fn accumulate(&mut self, batch: &[Sample]) -> Result<(), MagmapError> {
        check_samples(batch, 0)?;
        let t0 = Instant::now();
        for chunk in batch.chunks(self.opt.block.max(1)) {
            let pts: Vec<Vector2<f64>> = chunk.iter().map(|s| s.position).collect();
            let h = self.design(&pts);
            let y = Tracked::copy_of(
                &self.meter,
                &DMatrix::from_fn(chunk.len(), 3, |i, c| chunk[i].field[c]),
            );
            self.gram.add(&self.meter, &h, &y, |_| 0);
            let angles: Vec<(f64, f64)> = pts.iter().map(|p| self.basis.angles(*p)).collect();
            self.moments.add(&self.meter, &angles);
        }
        self.accumulate_seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }

    fn solve(&mut self) -> Result<(), MagmapError> {
        let n = self.gram.n();
        if n == 0 {
            return Err(MagmapError::NoData);
        }
        let t0 = Instant::now();
        self.assemble();
        self.post.clear();
        self.offset = Vector3::from_fn(|c, _| self.gram.sum_y[(0, c)] / n as f64);
        let mut bounds = self.opt.bounds;
        bounds.length.0 = bounds
            .length
            .0
            .max(self.opt.resolution_factor * self.basis.min_length());
        bounds.length.1 = bounds.length.1.max(bounds.length.0);
        let (lo, hi) = bounds.log_box();
        let mut report = FitReport::default();
        if self.opt.fixed.is_none() {
            // The three searches are independent: one thread per axis.
            let this = &*self;
            let found: Vec<Search> = std::thread::scope(|s| {
                let hs: Vec<_> = (0..3)
                    .map(|c| s.spawn(move || this.search(c, &bounds, lo, hi)))
                    .collect();
                hs.into_iter()
                    .map(|h| h.join().unwrap_or((0, None, 1.0)))
                    .collect()
            });
            for (c, (evals, best, std)) in found.into_iter().enumerate() {
                report.evaluations += evals;
                if let Some((x, f)) = best {
                    self.params[c] = SeParams::from_log(&x);
                    report.neg_log_likelihood += f;
                    report.warnings.extend(length_on_bound(
                        &format!("axis {}", ["x", "y", "z"][c]),
                        self.params[c].length,
                        bounds.length.0,
                        self.basis.len(),
                    ));
                } else {
                    report
                        .warnings
                        .push(format!("axis {c}: no finite likelihood; start values kept"));
                    self.params[c] = bounds.starts(std, 1)[0];
                }
            }
        }
        for c in 0..3 {
            let (b, yy) = self.target(c);
            let t = Target {
                a: &self.gram.a,
                b: &b,
                yy,
                n,
            };
            let p = self.params[c];
            let (ll, _) = prior(&self.basis, &p, false);
            let post = RrPosterior::new(t, &ll, p.sigma_noise, &self.meter)?;
            if post.jitter > 0.0 {
                report.warnings.push(format!(
                    "axis {}: Cholesky needed jitter {:e}",
                    ["x", "y", "z"][c],
                    post.jitter
                ));
            }
            self.post.push(post);
        }
        report.close(
            self.accumulate_seconds + t0.elapsed().as_secs_f64(),
            &self.meter,
        );
        self.report = report;
        Ok(())
    }

    fn count(&self) -> usize {
        self.gram.n()
    }
}

impl FieldModel for ReducedRankGp {
    fn name(&self) -> &'static str {
        "reduced-rank"
    }

    fn predict(&self, points: &[Vector2<f64>]) -> Prediction {
        let mut out = Prediction {
            mean: vec![self.offset; points.len()],
            variance: vec![Vector3::zeros(); points.len()],
        };
        if self.post.len() != 3 {
            return out;
        }
        for (ci, chunk) in points.chunks(256).enumerate() {
            let h = self.design(chunk);
            for (c, post) in self.post.iter().enumerate() {
                let (m, v) = post.predict_rows(&h);
                for i in 0..chunk.len() {
                    let k = ci * 256 + i;
                    let (mi, vi) = sanitize(m[i] + self.offset[c], v[i], self.offset[c]);
                    out.mean[k][c] = mi;
                    out.variance[k][c] = vi;
                }
            }
        }
        out
    }

    fn hyperparameters(&self) -> Vec<(String, f64)> {
        let mut v = Vec::new();
        for (c, p) in self.params.iter().enumerate() {
            v.extend(p.named(&format!("{}.", ["x", "y", "z"][c])));
        }
        v
    }

    fn report(&self) -> &FitReport {
        &self.report
    }
}
