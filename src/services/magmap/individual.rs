//! One exact GP per field axis (the thesis's model (a)): SE + constant
//! kernel with Gaussian noise, each axis with its own hyperparameters found
//! by maximising its log marginal likelihood.

use std::time::Instant;

use nalgebra::{DMatrix, Vector2, Vector3};

use crate::services::magmap::exact::{self, ExactOptions, ExactPosterior};
use crate::services::magmap::kernel::SeParams;
use crate::services::magmap::memory::MemMeter;
use crate::services::magmap::{
    FieldModel, FitReport, MagmapError, Prediction, Sample, check_samples, sanitize,
};

/// Three independent exact GPs, one per axis.
#[derive(Debug)]
pub struct IndividualGp {
    offset: Vector3<f64>,
    axes: Vec<ExactPosterior>,
    report: FitReport,
}

/// The readings of one axis: positions (metres) and values (µT).
#[derive(Debug, Clone, Copy)]
pub struct AxisData<'a> {
    /// Sensor positions in the map frame, metres.
    pub positions: &'a [Vector2<f64>],
    /// The axis's readings at those positions, µT (same length).
    pub values: &'a [f64],
}

/// Checks one axis's readings: equal lengths, finite, at least `needed`.
fn check_axis(a: &AxisData, needed: usize) -> Result<(), MagmapError> {
    if a.positions.len() != a.values.len() {
        return Err(MagmapError::BadOption(format!(
            "{} positions for {} values",
            a.positions.len(),
            a.values.len()
        )));
    }
    for (index, (p, v)) in a.positions.iter().zip(a.values).enumerate() {
        if !p.iter().all(|x| x.is_finite()) {
            return Err(MagmapError::NotFinite {
                index,
                what: "position",
            });
        }
        if !v.is_finite() {
            return Err(MagmapError::NotFinite {
                index,
                what: "field",
            });
        }
    }
    if a.values.len() < needed {
        return Err(MagmapError::TooFewPoints {
            got: a.values.len(),
            needed,
        });
    }
    Ok(())
}

/// Per-axis sample means and the centred targets of one axis (n × 1).
pub(crate) fn centred(samples: &[Sample]) -> (Vector3<f64>, [DMatrix<f64>; 3]) {
    let n = samples.len().max(1) as f64;
    let offset = samples.iter().map(|s| s.field).sum::<Vector3<f64>>() / n;
    let col = |c: usize| DMatrix::from_fn(samples.len(), 1, |i, _| samples[i].field[c] - offset[c]);
    (offset, [col(0), col(1), col(2)])
}

impl IndividualGp {
    /// Fits the three axes: hyperparameters by L-BFGS on the exact log
    /// marginal likelihood (unless `opt.fixed`), then the posterior. The mean
    /// of each axis is its sample mean plus the constant kernel's part.
    pub fn fit(samples: &[Sample], opt: &ExactOptions) -> Result<IndividualGp, MagmapError> {
        check_samples(samples, 4)?;
        let pos: Vec<Vector2<f64>> = samples.iter().map(|s| s.position).collect();
        let values: [Vec<f64>; 3] =
            std::array::from_fn(|c| samples.iter().map(|s| s.field[c]).collect());
        let axis = |c: usize| AxisData {
            positions: &pos,
            values: &values[c],
        };
        IndividualGp::fit_axes([axis(0), axis(1), axis(2)], opt)
    }

    /// Fits each axis on its own readings (e.g. z at every heading, x and y
    /// only where they were kept), as [`IndividualGp::fit`] does.
    pub fn fit_axes(axes: [AxisData; 3], opt: &ExactOptions) -> Result<IndividualGp, MagmapError> {
        for a in &axes {
            check_axis(a, 4)?;
        }
        let t0 = Instant::now();
        let meter = MemMeter::new();
        let offset = Vector3::from_fn(|c, _| {
            let v = axes[c].values;
            v.iter().sum::<f64>() / v.len() as f64
        });
        let fit_axis = |c: usize| -> Result<(ExactPosterior, f64, usize), MagmapError> {
            let a = &axes[c];
            let y = DMatrix::from_fn(a.values.len(), 1, |i, _| a.values[i] - offset[c]);
            let (params, nll, evals) = match opt.fixed {
                Some(p) => (p, f64::NAN, 0),
                None => exact::optimise(a.positions, &y, opt, &meter),
            };
            Ok((
                ExactPosterior::new(a.positions, &y, &params, &meter)?,
                nll,
                evals,
            ))
        };
        let results: Vec<Result<(ExactPosterior, f64, usize), MagmapError>> = if opt.parallel {
            let fit_axis = &fit_axis;
            std::thread::scope(|s| {
                let handles: Vec<_> = (0..3).map(|c| s.spawn(move || fit_axis(c))).collect();
                handles
                    .into_iter()
                    .map(|h| {
                        h.join()
                            .unwrap_or(Err(MagmapError::BadOption("axis fit panicked".into())))
                    })
                    .collect()
            })
        } else {
            (0..3).map(fit_axis).collect()
        };
        let mut report = FitReport::default();
        let mut posteriors = Vec::with_capacity(3);
        for (c, r) in results.into_iter().enumerate() {
            let (post, nll, evals) = r?;
            if post.jitter > 0.0 {
                report.warnings.push(format!(
                    "axis {}: Cholesky needed jitter {:e} µT²",
                    ["x", "y", "z"][c],
                    post.jitter
                ));
            }
            report.evaluations += evals;
            report.neg_log_likelihood += nll;
            posteriors.push(post);
        }
        report.close(t0.elapsed().as_secs_f64(), &meter);
        Ok(IndividualGp {
            offset,
            axes: posteriors,
            report,
        })
    }

    /// The hyperparameters of each axis (x, y, z).
    pub fn params(&self) -> [SeParams; 3] {
        [
            self.axes[0].params,
            self.axes[1].params,
            self.axes[2].params,
        ]
    }
}

impl FieldModel for IndividualGp {
    fn name(&self) -> &'static str {
        "individual"
    }

    fn predict(&self, points: &[Vector2<f64>]) -> Prediction {
        let mut out = Prediction {
            mean: vec![Vector3::zeros(); points.len()],
            variance: vec![Vector3::zeros(); points.len()],
        };
        for (c, post) in self.axes.iter().enumerate() {
            let (m, v) = post.predict(points);
            for i in 0..points.len() {
                let (mi, vi) = sanitize(m[(i, 0)] + self.offset[c], v[i], self.offset[c]);
                out.mean[i][c] = mi;
                out.variance[i][c] = vi;
            }
        }
        out
    }

    fn hyperparameters(&self) -> Vec<(String, f64)> {
        let mut v = Vec::new();
        for (c, post) in self.axes.iter().enumerate() {
            v.extend(post.params.named(&format!("{}.", ["x", "y", "z"][c])));
        }
        v
    }

    fn report(&self) -> &FitReport {
        &self.report
    }
}
