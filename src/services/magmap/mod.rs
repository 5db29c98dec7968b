//! Gaussian-process maps of the magnetic field in the sensor plane.
//!
//! Four models share one small API ([`FieldModel`]): fit from training
//! samples `(x, y) → (bx, by, bz)` (positions in metres, field in
//! microtesla), predict the mean and variance of each axis at new points,
//! and report the learned hyperparameters, the fit time and the model's own
//! peak bytes ([`FitReport`], counted by [`memory::MemMeter`]).
//!
//! - [`individual::IndividualGp`]: one exact GP per axis, SE + constant
//!   kernel, Gaussian noise, hyperparameters by maximum marginal likelihood.
//! - [`joint::JointGp`]: one exact GP whose kernel and hyperparameters are
//!   shared by the three axes, each axis with its own constant.
//! - [`reduced::ReducedRankGp`]: the per-axis model in the Hilbert-space
//!   (Laplace eigenfunction) form, streamed through [`StreamingModel`].
//! - [`curlfree::CurlFreeGp`]: the field as the negative gradient of one
//!   scalar-potential GP, reduced-rank, streamed.
//!
//! The models know nothing of the simulator: they take samples and points.

pub mod basis; // Laplace eigenfunctions on a box and the SE spectral density
pub mod curlfree; // scalar-potential (curl-free) reduced-rank model
pub mod error; // what a fit can report as an error
pub mod exact; // exact SE + constant GP: likelihood, gradient, posterior
pub mod individual; // one exact GP per axis
pub mod joint; // one exact GP shared by the three axes
pub mod kernel; // SE + constant hyperparameters, bounds, start points
pub mod lbfgs; // box-bounded L-BFGS
pub mod linalg; // blocked Cholesky and inverses on dgemm
pub mod map_file; // --at points in, predicted map out (CSV)
pub mod memory; // exact byte accounting of model matrices
pub mod readings; // the survey readings file (CSV)
pub mod reduced; // reduced-rank per-axis model (Solin & Särkkä)
pub mod select; // a model by name, fitted on survey readings
pub mod split; // random and path-segment hold-out splits
pub mod stats; // streamed sufficient statistics Φᵀ Φ, Φᵀ y, yᵀ y
pub mod thin; // one reading per few centimetres of path (pose errors are correlated along it)

use nalgebra::{Vector2, Vector3};

pub use error::MagmapError;

/// One training reading: where it was taken and what was measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Sensor position in the map frame, metres.
    pub position: Vector2<f64>,
    /// Field in the map frame, microtesla.
    pub field: Vector3<f64>,
}

/// Predictive mean and variance, one entry per requested point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Prediction {
    /// Posterior mean of the field, µT, per axis.
    pub mean: Vec<Vector3<f64>>,
    /// Posterior variance of the noise-free field, µT², per axis (add the
    /// noise variance for the spread of a new reading).
    pub variance: Vec<Vector3<f64>>,
}

/// A map's prediction on a set of cells (a world's free cells), for the
/// evaluation to score against the true field there.
#[derive(Debug, Clone, Default)]
pub struct CellPrediction {
    /// The cell centres, m.
    pub cells: Vec<Vector2<f64>>,
    /// The prediction at each, if the map has one yet.
    pub prediction: Option<Prediction>,
}

impl Prediction {
    /// |B| at point `i` and its standard deviation to first order,
    /// √(Σ (m_c/|m|)² σ_c²), µT.
    pub fn magnitude(&self, i: usize) -> (f64, f64) {
        let (m, v) = (self.mean[i], self.variance[i]);
        let n = m.norm();
        let unit = m / n.max(1e-12);
        (
            n,
            (0..3).map(|c| unit[c].powi(2) * v[c]).sum::<f64>().sqrt(),
        )
    }
}

/// What a fit did and what it cost.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FitReport {
    /// Wall-clock seconds of the fit, hyperparameter optimisation included.
    pub fit_seconds: f64,
    /// The most bytes the model's counted matrices held at once during the
    /// fit (see [`memory`] for what is counted).
    pub peak_bytes: usize,
    /// Bytes the fitted model keeps for prediction.
    pub model_bytes: usize,
    /// Negative log marginal likelihood at the chosen hyperparameters
    /// (summed over axes).
    pub neg_log_likelihood: f64,
    /// Likelihood evaluations used by the optimiser.
    pub evaluations: usize,
    /// Numerical warnings, e.g. the jitter a Cholesky factor needed.
    pub warnings: Vec<String>,
}

impl FitReport {
    /// Closes the report of a fit that took `seconds`: the meter's peak and
    /// current bytes become the fit's peak and the model's size.
    pub fn close(&mut self, seconds: f64, meter: &memory::MemMeter) {
        self.fit_seconds = seconds;
        self.peak_bytes = meter.peak();
        self.model_bytes = meter.current();
    }
}

/// A fitted map of the field.
pub trait FieldModel {
    /// A short name: "individual", "joint", "reduced-rank" or "curl-free".
    fn name(&self) -> &'static str;
    /// Mean and variance at each point (metres, map frame). Always finite.
    fn predict(&self, points: &[Vector2<f64>]) -> Prediction;
    /// The learned hyperparameters by name, e.g. `("x.length", 0.3)`.
    fn hyperparameters(&self) -> Vec<(String, f64)>;
    /// Time, memory and warnings of the fit.
    fn report(&self) -> &FitReport;
}

/// A reduced-rank model fed in batches, so the samples are never all held.
pub trait StreamingModel: FieldModel {
    /// Adds a batch of samples to the sufficient statistics (O(b·m²)).
    fn accumulate(&mut self, batch: &[Sample]) -> Result<(), MagmapError>;
    /// Optimises the hyperparameters (unless they are fixed) and solves for
    /// the posterior from everything accumulated so far (O(m³) per step).
    fn solve(&mut self) -> Result<(), MagmapError>;
    /// Samples accumulated so far.
    fn count(&self) -> usize;
}

/// Checks that every sample is finite and that there are at least `needed`.
pub fn check_samples(samples: &[Sample], needed: usize) -> Result<(), MagmapError> {
    for (index, s) in samples.iter().enumerate() {
        if !s.position.iter().all(|v| v.is_finite()) {
            return Err(MagmapError::NotFinite {
                index,
                what: "position",
            });
        }
        if !s.field.iter().all(|v| v.is_finite()) {
            return Err(MagmapError::NotFinite {
                index,
                what: "field",
            });
        }
    }
    if samples.len() < needed {
        return Err(MagmapError::TooFewPoints {
            got: samples.len(),
            needed,
        });
    }
    Ok(())
}

/// Replaces a non-finite or negative variance by 0 and a non-finite mean by
/// `fallback`, so a map never carries a NaN.
pub(crate) fn sanitize(mean: f64, var: f64, fallback: f64) -> (f64, f64) {
    let m = if mean.is_finite() { mean } else { fallback };
    let v = if var.is_finite() { var.max(0.0) } else { 0.0 };
    (m, v)
}
