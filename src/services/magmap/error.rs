//! What can go wrong when fitting or using a magnetic-field model.

/// An error from a model fit or a prediction request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MagmapError {
    /// Fewer training points than the model has hyperparameters.
    #[error("{got} training points for {needed} hyperparameters: need at least {needed}")]
    TooFewPoints {
        /// Points given.
        got: usize,
        /// Points needed (the number of hyperparameters).
        needed: usize,
    },
    /// A position or field value is NaN or infinite.
    #[error("training point {index} is not finite ({what})")]
    NotFinite {
        /// Index of the point in the input.
        index: usize,
        /// Which part: "position" or "field".
        what: &'static str,
    },
    /// A domain with no area, or a bad option value.
    #[error("bad model option: {0}")]
    BadOption(String),
    /// The covariance stayed indefinite even with the largest jitter.
    #[error("covariance not positive definite even with jitter {jitter:e}")]
    NotPositiveDefinite {
        /// The largest jitter tried (added to the diagonal).
        jitter: f64,
    },
    /// `solve` was called before any data was accumulated.
    #[error("no data accumulated")]
    NoData,
}
