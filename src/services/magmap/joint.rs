//! The shared model (the thesis's model (b)): one SE + constant kernel and
//! one set of hyperparameters for all three axes, the axes independent a
//! priori, each with its own constant (its sample mean plus the constant
//! kernel's part). One Cholesky factor serves all three axes.

use std::time::Instant;

use nalgebra::{DMatrix, Vector2, Vector3};

use crate::services::magmap::exact::{self, ExactOptions, ExactPosterior};
use crate::services::magmap::individual::centred;
use crate::services::magmap::kernel::SeParams;
use crate::services::magmap::memory::MemMeter;
use crate::services::magmap::{
    FieldModel, FitReport, MagmapError, Prediction, Sample, check_samples, sanitize,
};

/// One exact GP with three outputs sharing a kernel.
#[derive(Debug)]
pub struct JointGp {
    offset: Vector3<f64>,
    post: ExactPosterior,
    report: FitReport,
}

impl JointGp {
    /// Fits the shared hyperparameters by maximising the log marginal
    /// likelihood summed over the axes (unless `opt.fixed`), then the
    /// posterior of all three axes from one factorisation.
    pub fn fit(samples: &[Sample], opt: &ExactOptions) -> Result<JointGp, MagmapError> {
        check_samples(samples, 4)?;
        let t0 = Instant::now();
        let meter = MemMeter::new();
        let pos: Vec<Vector2<f64>> = samples.iter().map(|s| s.position).collect();
        let (offset, ys) = centred(samples);
        let y = DMatrix::from_fn(samples.len(), 3, |i, c| ys[c][(i, 0)]);
        drop(ys);
        let (params, nll, evals) = match opt.fixed {
            Some(p) => (p, f64::NAN, 0),
            None => exact::optimise(&pos, &y, opt, &meter),
        };
        let post = ExactPosterior::new(&pos, &y, &params, &meter)?;
        let mut report = FitReport {
            neg_log_likelihood: nll,
            evaluations: evals,
            ..FitReport::default()
        };
        if post.jitter > 0.0 {
            report
                .warnings
                .push(format!("Cholesky needed jitter {:e} µT²", post.jitter));
        }
        report.close(t0.elapsed().as_secs_f64(), &meter);
        Ok(JointGp {
            offset,
            post,
            report,
        })
    }

    /// The shared hyperparameters.
    pub fn params(&self) -> SeParams {
        self.post.params
    }
}

impl FieldModel for JointGp {
    fn name(&self) -> &'static str {
        "joint"
    }

    fn predict(&self, points: &[Vector2<f64>]) -> Prediction {
        let (m, v) = self.post.predict(points);
        let mut out = Prediction::default();
        for i in 0..points.len() {
            let mut mean = Vector3::zeros();
            let mut var = Vector3::zeros();
            for c in 0..3 {
                let (mi, vi) = sanitize(m[(i, c)] + self.offset[c], v[i], self.offset[c]);
                mean[c] = mi;
                var[c] = vi;
            }
            out.mean.push(mean);
            out.variance.push(var);
        }
        out
    }

    fn hyperparameters(&self) -> Vec<(String, f64)> {
        self.post.params.named("")
    }

    fn report(&self) -> &FitReport {
        &self.report
    }
}
