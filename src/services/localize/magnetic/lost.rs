//! Knowing when the magnetic filter is lost, and what it does about it.
//! While its cloud claims a position (the estimate's position σ within
//! [`CLAIM_SIGMA`]), the field readings should fit the sensor model: the
//! normalised innovation squared (NIS) per axis of the cloud's typical
//! particle (the weighted median) is about 1 for a model that is right, and
//! below it for the twin's cautious one (10-update means of 0.2–0.6
//! tracking on the strong floor). A cloud that has settled on a place whose
//! field only resembles the robot's runs above 1 within a few updates
//! (0.55–7 on the kidnapped study's false locks).
//!
//! A window of high NIS is not yet proof of a wrong place: a real floor's
//! map error has heavier tails and longer correlation than the model's, and
//! a real sensor adds bias and bursts. So a misfit first inflates the sensor
//! model's variance, by covariance matching (Mehra 1972, "Approaches to
//! adaptive filtering", IEEE TAC 17(5); Mohamed & Schwarz 1999, J. Geodesy
//! 73): the factor that would bring the window's mean NIS back to the
//! threshold, up to `max_inflation`, relaxing towards 1 as the fit returns.
//! Nothing is thrown away: the misfit also starts a challenge, a fresh
//! cloud beside the held one that must prove itself decisively better
//! before it replaces it (see [`crate::services::localize::challenge`]).

use std::collections::VecDeque;

use serde::Serialize;

use crate::base::pose::Pose2;

/// How a challenge of the held cloud ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Still running when the data ended.
    Running,
    /// The fresh cloud explained the readings decisively better and claimed
    /// a position elsewhere: it replaced the held cloud.
    Replaced,
    /// The fresh cloud settled where the held one was: the held cloud was
    /// right, and stays.
    Confirmed,
    /// The window ran out without a decisive winner: the held cloud stays.
    Kept,
    /// A new initial pose replaced both clouds.
    Cancelled,
}

/// One time the lost test fired: when, what the held cloud claimed and how
/// badly it explained the field, and how the challenge it started ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Challenge {
    /// The update's stamp, s.
    pub at_s: f64,
    /// The held estimate when the test fired (map frame).
    pub held: Pose2,
    /// Its position σ, m (at most [`CLAIM_SIGMA`]: it claimed a position).
    pub held_sigma_m: f64,
    /// The mean NIS per axis over the window that fired.
    pub nis: f64,
    /// The threshold it passed.
    pub threshold: f64,
    /// The updates in the window.
    pub window: usize,
    /// The sensor variance's inflation the misfit led to.
    pub inflation: f64,
    /// Particles of the fresh cloud, spread over the surveyed cells.
    pub fresh_particles: usize,
    /// How it ended.
    pub outcome: Outcome,
    /// When it ended, s (none while running).
    pub ended_s: Option<f64>,
    /// The field updates it ran.
    pub updates: usize,
    /// ln of the Bayes factor of the fresh cloud over the held one: the
    /// readings' log-likelihood under each, summed over the challenge.
    pub log_ratio: f64,
    /// The fresh cloud's estimate when it ended.
    pub fresh: Option<Pose2>,
}

impl Challenge {
    /// Whether the fresh cloud replaced the held one.
    pub fn replaced(&self) -> bool {
        self.outcome == Outcome::Replaced
    }

    /// One line of what happened, and why.
    pub fn describe(&self) -> String {
        let h = &self.held;
        let fresh = self.fresh.map_or(String::new(), |f| {
            format!(" (the fresh estimate then ({:.2}, {:.2}))", f.x, f.y)
        });
        let end = match self.outcome {
            Outcome::Running => "still running at the end".to_string(),
            Outcome::Replaced => "the fresh cloud replaced the held one".to_string(),
            Outcome::Confirmed => {
                "the fresh cloud settled on the held one, which stays".to_string()
            }
            Outcome::Kept => "no decisive winner, the held cloud stays".to_string(),
            Outcome::Cancelled => "a new initial pose replaced both clouds".to_string(),
        };
        format!(
            "lost test at {:.1} s: the held cloud at ({:.2}, {:.2}, {:.2} rad) claimed σ {:.3} m but its field NIS averaged {:.2} over {} updates (above --lost-nis {}; σ² now inflated ×{:.2}); a fresh cloud of {} particles ran beside it for {} updates, ln Bayes factor {:+.1}: {end}{}{fresh}",
            self.at_s,
            h.x,
            h.y,
            h.yaw,
            self.held_sigma_m,
            self.nis,
            self.window,
            self.threshold,
            self.inflation,
            self.fresh_particles,
            self.updates,
            self.log_ratio,
            self.ended_s
                .map_or(String::new(), |t| format!(" at {t:.1} s")),
        )
    }
}

/// The estimate's position σ at and below which a cloud claims a position,
/// m (the kidnapped study's lock radius).
pub const CLAIM_SIGMA: f64 = 0.3;

/// What a window of a claimed lock's updates says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fit {
    /// Nothing to change.
    Holds,
    /// A fit with room to spare: the sensor variance's inflation relaxes to
    /// this factor.
    Relaxed(f64),
    /// The window's mean NIS passed the threshold: the filter may be lost.
    /// The inflation grew to what brings the mean back to the threshold
    /// (at most the largest): this factor.
    Misfit(f64, f64),
}

/// The mean NIS of the last updates of a claimed lock, and the sensor
/// variance's inflation it has led to.
#[derive(Debug, Clone)]
pub struct LostDetector {
    threshold: f64,
    window: usize,
    max_inflation: f64,
    inflation: f64,
    recent: VecDeque<f64>,
}

impl LostDetector {
    /// A misfit when the mean NIS per axis of `window` updates in a row,
    /// all with a claimed position, exceeds `threshold`; the sensor's
    /// variance is inflated up to `max_inflation` times (1: never).
    pub fn new(threshold: f64, window: usize, max_inflation: f64) -> LostDetector {
        LostDetector {
            threshold,
            window: window.max(1),
            max_inflation: max_inflation.max(1.0),
            inflation: 1.0,
            recent: VecDeque::with_capacity(window.max(1)),
        }
    }

    /// Whether a cloud whose estimate has this position σ (m) claims a
    /// position (a NaN σ claims nothing).
    pub fn claims(position_sigma: f64) -> bool {
        position_sigma <= CLAIM_SIGMA
    }

    /// One update's NIS per axis (the cloud's weighted median, under the
    /// current inflation), and the estimate's position σ before it (m).
    /// After a full window whose mean passes the threshold, the inflation
    /// grows to what would bring the mean to the threshold (covariance
    /// matching; at most the largest) and the window is a misfit; after a
    /// full window that fits with room to spare, the inflation relaxes the
    /// same way, down to 1. Each verdict other than [`Fit::Holds`] starts
    /// the count again.
    pub fn push(&mut self, nis: f64, position_sigma: f64) -> Fit {
        if !Self::claims(position_sigma) {
            self.recent.clear();
            return Fit::Holds;
        }
        if self.recent.len() == self.window {
            self.recent.pop_front();
        }
        self.recent.push_back(nis);
        if self.recent.len() < self.window {
            return Fit::Holds;
        }
        let mean = self.recent.iter().sum::<f64>() / self.window as f64;
        // The innovation's variance is mostly the sensor's: scaling it by
        // mean / threshold brings the mean NIS to the threshold.
        let matched = (self.inflation * mean / self.threshold).clamp(1.0, self.max_inflation);
        if mean > self.threshold {
            self.recent.clear();
            self.inflation = matched;
            return Fit::Misfit(mean, matched);
        }
        if matched < self.inflation {
            self.recent.clear();
            self.inflation = matched;
            return Fit::Relaxed(matched);
        }
        Fit::Holds
    }

    /// Whether the last `window` updates all claimed a position and fitted
    /// (no verdict among them).
    pub fn settled(&self) -> bool {
        self.recent.len() == self.window
    }

    /// The sensor variance's inflation now (1: the model's own σ).
    pub fn inflation(&self) -> f64 {
        self.inflation
    }

    /// The threshold and the window.
    pub fn settings(&self) -> (f64, usize) {
        (self.threshold, self.window)
    }

    /// Forgets the updates so far (a new particle set).
    pub fn reset(&mut self) {
        self.recent.clear();
    }
}

/// The weighted median of `(value, weight)` pairs (sorted in place by
/// value): the smallest value with at least half the total weight at or
/// below it. `None` when empty or weightless.
pub fn weighted_median(pairs: &mut [(f64, f64)]) -> Option<f64> {
    let total: f64 = pairs.iter().map(|p| p.1).sum();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    pairs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let mut below = 0.0;
    for &(value, weight) in pairs.iter() {
        below += weight;
        if below >= 0.5 * total {
            return Some(value);
        }
    }
    pairs.last().map(|p| p.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_weighted_median_ignores_light_outliers() {
        // 90 % of the weight at NIS 0.3–0.5, a tenth far off: the median
        // stays with the many; a mean would be pulled to 5.
        let mut pairs = vec![(0.5, 0.3), (50.0, 0.1), (0.3, 0.3), (0.4, 0.3)];
        assert_eq!(weighted_median(&mut pairs), Some(0.4));
        assert_eq!(weighted_median(&mut [(2.0, 1.0)]), Some(2.0));
        assert_eq!(weighted_median(&mut []), None);
        assert_eq!(weighted_median(&mut [(1.0, 0.0)]), None);
    }

    #[test]
    fn a_claimed_lock_that_misfits_for_a_window_is_flagged_and_one_that_fits_is_not() {
        // No inflation allowed: the plain test.
        let mut d = LostDetector::new(1.0, 4, 1.0);
        // Fits (NIS 0.3) for long: never flagged.
        assert!((0..50).all(|_| d.push(0.3, 0.05) == Fit::Holds));
        // Misfits: flagged at the fourth update whose window mean passes 1
        // (0.3, 0.3, 0.3, 3 → 0.975; then 0.3, 0.3, 3, 3 → 1.65).
        assert_eq!(d.push(3.0, 0.05), Fit::Holds);
        match d.push(3.0, 0.05) {
            Fit::Misfit(m, 1.0) => assert!((m - 1.65).abs() < 1e-12, "{m}"),
            other => panic!("{other:?}"),
        }
        // The count starts again: three more misfits are not yet a window.
        assert!((0..3).all(|_| d.push(3.0, 0.05) == Fit::Holds));
        assert_eq!(d.push(3.0, 0.05), Fit::Misfit(3.0, 1.0));
    }

    #[test]
    fn a_misfit_inflates_the_variance_by_covariance_matching_and_a_fit_relaxes_it() {
        let mut d = LostDetector::new(1.0, 2, 4.0);
        // Mean NIS 2: σ² doubled.
        assert_eq!(d.push(2.0, 0.1), Fit::Holds);
        assert_eq!(d.push(2.0, 0.1), Fit::Misfit(2.0, 2.0));
        // Under it the mean is 1.5: ×1.5 more, 3 in all.
        d.push(1.5, 0.1);
        assert_eq!(d.push(1.5, 0.1), Fit::Misfit(1.5, 3.0));
        // A fit with room to spare relaxes it: 3 × 0.5 = 1.5, then 1.
        d.push(0.5, 0.1);
        assert_eq!(d.push(0.5, 0.1), Fit::Relaxed(1.5));
        d.push(0.5, 0.1);
        assert_eq!(d.push(0.5, 0.1), Fit::Relaxed(1.0));
        // At the model's own σ a fit changes nothing.
        assert!((0..6).all(|_| d.push(0.5, 0.1) == Fit::Holds));
        // A misfit no inflation up to 4 explains (mean 5): the largest.
        d.reset();
        d.push(5.0, 0.1);
        assert_eq!(d.push(5.0, 0.1), Fit::Misfit(5.0, 4.0));
        assert_eq!(d.inflation(), 4.0);
    }

    #[test]
    fn a_cloud_that_claims_no_position_is_never_lost() {
        let mut d = LostDetector::new(1.0, 3, 1.0);
        // A global cloud misfits by far, but claims nothing.
        assert!((0..20).all(|_| d.push(40.0, 2.0) == Fit::Holds));
        // A claim interrupted by a spread cloud counts from the claim again.
        assert!(d.push(5.0, 0.1) == Fit::Holds && d.push(5.0, 0.1) == Fit::Holds);
        assert_eq!(d.push(5.0, 0.5), Fit::Holds);
        assert!(d.push(5.0, 0.1) == Fit::Holds && d.push(5.0, 0.1) == Fit::Holds);
        assert_eq!(d.push(5.0, 0.1), Fit::Misfit(5.0, 1.0));
        // NaN σ claims nothing.
        assert!((0..5).all(|_| d.push(5.0, f64::NAN) == Fit::Holds));
    }
}
