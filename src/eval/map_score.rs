//! A field map against a reference (the true field, held-out readings):
//! the mean squared error per axis beside the reference's own variance.

use nalgebra::Vector3;
use serde::Serialize;

/// Mean squared errors per axis, µT².
#[derive(Debug, Clone, Serialize)]
pub struct Score {
    /// What the predictions were compared with.
    pub against: String,
    /// Points compared per axis (x, y, z).
    pub points: [usize; 3],
    /// MSE per axis (x, y, z), µT²; `None` for an axis with no points.
    pub mse: [Option<f64>; 3],
    /// Variance of the reference per axis, µT² (the MSE of predicting its mean).
    pub variance: [Option<f64>; 3],
}

/// Per-axis MSE of `pred` against `truth`; an axis's reference may be
/// missing (`None`) at some points.
pub fn score(against: &str, pred: &[Vector3<f64>], truth: &[[Option<f64>; 3]]) -> Score {
    let mut points = [0usize; 3];
    let mut mse = [None; 3];
    let mut variance = [None; 3];
    for c in 0..3 {
        let pairs: Vec<(f64, f64)> = pred
            .iter()
            .zip(truth)
            .filter_map(|(p, t)| t[c].map(|t| (p[c], t)))
            .collect();
        points[c] = pairs.len();
        if pairs.is_empty() {
            continue;
        }
        let n = pairs.len() as f64;
        mse[c] = Some(pairs.iter().map(|(p, t)| (p - t).powi(2)).sum::<f64>() / n);
        let mean = pairs.iter().map(|(_, t)| t).sum::<f64>() / n;
        variance[c] = Some(pairs.iter().map(|(_, t)| (t - mean).powi(2)).sum::<f64>() / n);
    }
    Score {
        against: against.into(),
        points,
        mse,
        variance,
    }
}

/// The reference of a score from complete vectors.
pub fn complete(v: &[Vector3<f64>]) -> Vec<[Option<f64>; 3]> {
    v.iter()
        .map(|t| [Some(t.x), Some(t.y), Some(t.z)])
        .collect()
}

/// Warnings for every axis of `score` whose MSE exceeds the variance of its
/// reference (the MSE of predicting the reference's mean).
pub fn worse_than_mean(what: &str, score: &Score) -> Vec<String> {
    (0..3)
        .filter_map(|c| {
            let (m, v) = (score.mse[c]?, score.variance[c]?);
            (m > v).then(|| {
                format!(
                    "{what}: axis {} MSE {m:.3} µT² is worse than the plain mean ({v:.3} µT²): the map should not be trusted there",
                    ["x", "y", "z"][c]
                )
            })
        })
        .collect()
}
