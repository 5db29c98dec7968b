//! The curl-free model (Solin et al. 2018): the field is B = −∇φ of one
//! scalar potential φ ~ GP(0, k_lin + k_SE), so the three outputs come from
//! one model and are physically consistent (zero curl by construction). The
//! gradient of the linear part is a constant vector (the Earth's field);
//! the SE part is expanded in Laplace eigenfunctions, and a field reading on
//! axis c is linear in the weights with the row [e_c, ∂φ₁/∂x_c, …,
//! ∂φ_m/∂x_c] (the minus sign is absorbed into the weights).
//!
//! Geometry: the survey is planar, so the potential lives on a 3-D box whose
//! z half-width is thin (`half_z`, default 0.5 m) and centred on the sensor
//! plane, and it is evaluated at z = 0. A 2-D potential would have no
//! ∂φ/∂z and so could not explain B_z; a 3-D box keeps the physics (B_z is
//! the vertical derivative of the same potential) and the spectral density
//! is the 3-D one, as it must be for a potential in space. A thin z extent
//! keeps the number of vertical modes, and so m, small: the data say nothing
//! about the field's change with height beyond what the potential implies.

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{DMatrix, Vector2, Vector3};

use super::basis::{LaplaceBasis, se_log_spectral};
use super::lbfgs::{self, LbfgsOptions};
use super::memory::{MemMeter, Tracked};
use super::stats::{self, Gram, RrPosterior, RrWork, Target};
use super::{FieldModel, FitReport, MagmapError, Prediction, Sample, StreamingModel, check_samples, sanitize};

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
    /// Number of eigenfunctions m of the 3-D box.
    pub basis: usize,
    /// Margin around the domain rectangle, metres.
    pub margin: f64,
    /// Half-height of the box around the sensor plane, metres.
    pub half_z: f64,
    /// Length-scale bounds, metres (the lower one is raised to what the
    /// basis resolves).
    pub length: (f64, f64),
    /// Bounds of σ_lin, σ_f and σ_noise.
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
            basis: 800,
            margin: 0.5,
            half_z: 0.5,
            length: (0.1, 5.0),
            sigma_lin: (1e-4, 1e3),
            sigma_f: (1e-4, 1e4),
            sigma_noise: (1e-3, 1e2),
            restarts: 2,
            lbfgs: LbfgsOptions::default(),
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
    gram: Gram,
    params: CurlParams,
    offset: Vector3<f64>,
    post: Option<RrPosterior>,
    report: FitReport,
    accumulate_seconds: f64,
}

fn prior(basis: &LaplaceBasis, p: &CurlParams, rel: bool) -> (Vec<f64>, Option<DMatrix<f64>>) {
    let lam = basis.lambda();
    let mut ll = vec![2.0 * p.sigma_lin.ln(); 3];
    ll.extend(lam.iter().map(|&l| se_log_spectral(p.sigma_f, p.length, 3, l)));
    let r = rel.then(|| {
        let mut r = DMatrix::zeros(lam.len() + 3, 3);
        for c in 0..3 {
            r[(c, 0)] = 2.0;
        }
        for (j, &l) in lam.iter().enumerate() {
            r[(j + 3, 1)] = 2.0;
            r[(j + 3, 2)] = 3.0 - p.length * p.length * l;
        }
        r
    });
    (ll, r)
}

impl CurlFreeGp {
    /// An empty model on the rectangle `[min, max]` (plus the margin).
    pub fn new(min: Vector2<f64>, max: Vector2<f64>, opt: &CurlFreeOptions) -> Result<CurlFreeGp, MagmapError> {
        let basis = LaplaceBasis::new(min, max, opt.margin, Some(opt.half_z), opt.basis)?;
        let meter = MemMeter::new();
        let gram = Gram::new(&meter, basis.len() + 3, 1, 3);
        Ok(CurlFreeGp {
            basis,
            opt: opt.clone(),
            meter,
            gram,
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

    fn target(&self) -> (Vec<f64>, f64) {
        let g = &self.gram;
        let mu = self.offset;
        let b: Vec<f64> = (0..g.b.nrows())
            .map(|j| g.b[(j, 0)] - (0..3).map(|k| mu[k] * g.s[(j, k)]).sum::<f64>())
            .collect();
        let yy = g.yy[0]
            - (0..3)
                .map(|k| 2.0 * mu[k] * g.sum_y[(k, 0)] - g.rows[k] as f64 * mu[k] * mu[k])
                .sum::<f64>();
        (b, yy)
    }

    /// −log p at `p` and its gradient in the log-parameters of
    /// [`CurlParams::to_log`], from the accumulated statistics.
    pub fn neg_log_lik(&self, p: &CurlParams) -> Option<(f64, [f64; 4])> {
        let mut ws = RrWork::new(&self.meter, self.gram.a.nrows());
        let (b, yy) = self.target();
        let t = Target { a: &self.gram.a, b: &b, yy, n: self.gram.n() };
        let (ll, rel) = prior(&self.basis, p, true);
        let (f, g) = stats::neg_log_lik(t, &ll, p.sigma_noise, rel.as_ref(), &mut ws)?;
        Some((f, [g[0], g[1], g[2], g[3]]))
    }

    /// Design rows (3k × (m + 3)) of `points`, x, y, z rows per point.
    fn design(&self, points: &[Vector2<f64>]) -> Tracked {
        let m = self.basis.len();
        let mut h = Tracked::zeros(&self.meter, 3 * points.len(), m + 3);
        let (mut gx, mut gy, mut gz) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        for (i, p) in points.iter().enumerate() {
            self.basis.gradients(*p, &mut gx, &mut gy, &mut gz);
            for (c, g) in [&gx, &gy, &gz].into_iter().enumerate() {
                let r = 3 * i + c;
                h[(r, c)] = 1.0;
                for j in 0..m {
                    h[(r, j + 3)] = g[j];
                }
            }
        }
        h
    }
}

impl StreamingModel for CurlFreeGp {
    fn accumulate(&mut self, batch: &[Sample]) -> Result<(), MagmapError> {
        check_samples(batch, 0)?;
        let t0 = Instant::now();
        for chunk in batch.chunks(self.opt.block.max(1)) {
            let pts: Vec<Vector2<f64>> = chunk.iter().map(|s| s.position).collect();
            let h = self.design(&pts);
            let y = Tracked::copy_of(
                &self.meter,
                &DMatrix::from_fn(3 * chunk.len(), 1, |r, _| chunk[r / 3].field[r % 3]),
            );
            self.gram.add(&h, &y, |r| r % 3);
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
        self.post = None;
        self.offset = Vector3::from_fn(|c, _| self.gram.sum_y[(c, 0)] / self.gram.rows[c].max(1) as f64);
        let o = &self.opt;
        let lmin = o.length.0.max(self.basis.min_length());
        let lb = [o.sigma_lin.0, o.sigma_f.0, lmin, o.sigma_noise.0].map(f64::ln);
        let ub = [o.sigma_lin.1, o.sigma_f.1, o.length.1.max(lmin), o.sigma_noise.1].map(f64::ln);
        let mut report = FitReport::default();
        let (b, yy) = self.target();
        let t = Target { a: &self.gram.a, b: &b, yy, n };
        if o.fixed.is_none() {
            let std = (yy / n as f64).sqrt().max(1e-6);
            let mut ws = RrWork::new(&self.meter, self.gram.a.nrows());
            let mut best: Option<(Vec<f64>, f64)> = None;
            let k = o.restarts.max(1);
            for i in 0..k {
                let (lo, hi) = (lmin, o.length.1.max(lmin));
                let len = lo * (hi / lo).powf((i as f64 + 0.5) / k as f64);
                let start = CurlParams {
                    sigma_lin: 0.1 * std,
                    sigma_f: std * len,
                    length: len,
                    sigma_noise: 0.1 * std,
                };
                let res = lbfgs::minimize(
                    |th| {
                        let p = CurlParams::from_log(th);
                        let (ll, rel) = prior(&self.basis, &p, true);
                        match stats::neg_log_lik(t, &ll, p.sigma_noise, rel.as_ref(), &mut ws) {
                            Some((f, g)) => (f, g),
                            None => (f64::INFINITY, vec![0.0; 4]),
                        }
                    },
                    &start.to_log(),
                    &lb,
                    &ub,
                    &o.lbfgs,
                );
                report.evaluations += res.evals;
                if res.f.is_finite() && best.as_ref().is_none_or(|(_, f)| res.f < *f) {
                    best = Some((res.x, res.f));
                }
            }
            match best {
                Some((x, f)) => {
                    self.params = CurlParams::from_log(&x);
                    report.neg_log_likelihood = f;
                }
                None => report.warnings.push("no finite likelihood; start values kept".into()),
            }
        }
        let (ll, _) = prior(&self.basis, &self.params, false);
        let post = RrPosterior::new(t, &ll, self.params.sigma_noise, &self.meter)?;
        if post.jitter > 0.0 {
            report.warnings.push(format!("Cholesky needed jitter {:e}", post.jitter));
        }
        self.post = Some(post);
        report.fit_seconds = self.accumulate_seconds + t0.elapsed().as_secs_f64();
        report.peak_bytes = self.meter.peak();
        report.model_bytes = self.meter.current();
        self.report = report;
        Ok(())
    }

    fn count(&self) -> usize {
        self.gram.rows[0]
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
        let Some(post) = &self.post else {
            return out;
        };
        for (ci, chunk) in points.chunks(128).enumerate() {
            let h = self.design(chunk);
            let (m, v) = post.predict_rows(&h);
            for i in 0..chunk.len() {
                for c in 0..3 {
                    let r = 3 * i + c;
                    let (mi, vi) = sanitize(m[r] + self.offset[c], v[r], self.offset[c]);
                    out.mean[ci * 128 + i][c] = mi;
                    out.variance[ci * 128 + i][c] = vi;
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
