//! When a localizer locks on: the first instant after which its error stays
//! within a radius to the end (the time and distance travelled to get
//! there), the error after it, and false locks — stretches where the
//! localizer claims to know where it is (its position σ within the radius)
//! while it is farther off — and losses: stretches outside the radius
//! after it was first within it. Evaluation only: it compares with the
//! truth.

use serde::Serialize;

/// The lock radius of the kidnapped-robot study, m.
pub const LOCK_RADIUS: f64 = 0.3;

/// The lock figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LockStats {
    /// The radius, m.
    pub radius_m: f64,
    /// When the error came within the radius for good, s (`None`: not
    /// within it at the end).
    pub lock_time_s: Option<f64>,
    /// Distance truly travelled by then, m.
    pub lock_distance_m: Option<f64>,
    /// RMS error from the lock on, m.
    pub rmse_after_lock_m: Option<f64>,
    /// The longest stretch claimed within the radius but truly outside, s.
    pub longest_false_lock_s: f64,
    /// The longest stretch outside the radius after the error had first
    /// come within it, s (left out of the JSON when never lost).
    #[serde(skip_serializing_if = "never")]
    pub longest_loss_s: f64,
}

fn never(seconds: &f64) -> bool {
    *seconds == 0.0
}

/// Follows the error sample by sample.
#[derive(Debug, Clone)]
pub struct LockTracker {
    radius: f64,
    since: Option<(f64, f64)>,
    after_sq: f64,
    after_n: u64,
    false_since: Option<f64>,
    longest_false: f64,
    /// When the error last left the radius after a first lock (none while
    /// within it, or before any lock).
    lost_since: Option<f64>,
    ever_within: bool,
    longest_loss: f64,
}

impl LockTracker {
    /// A tracker of lock within `radius` m.
    pub fn new(radius: f64) -> LockTracker {
        LockTracker {
            radius,
            since: None,
            after_sq: 0.0,
            after_n: 0,
            false_since: None,
            longest_false: 0.0,
            lost_since: None,
            ever_within: false,
            longest_loss: 0.0,
        }
    }

    /// One sample at `time` (s), `distance` truly travelled so far (m): the
    /// true `error` (m) and the localizer's own position σ (m).
    pub fn push(&mut self, time: f64, distance: f64, error: f64, sigma: f64) {
        if error <= self.radius {
            if self.since.is_none() {
                self.since = Some((time, distance));
                self.after_sq = 0.0;
                self.after_n = 0;
            }
            self.after_sq += error * error;
            self.after_n += 1;
        } else {
            self.since = None;
        }
        if error <= self.radius {
            if let Some(start) = self.lost_since.take() {
                self.longest_loss = self.longest_loss.max(time - start);
            }
            self.ever_within = true;
        } else if self.ever_within {
            let start = *self.lost_since.get_or_insert(time);
            self.longest_loss = self.longest_loss.max(time - start);
        }
        if error > self.radius && sigma <= self.radius {
            let start = *self.false_since.get_or_insert(time);
            self.longest_false = self.longest_false.max(time - start);
        } else {
            self.false_since = None;
        }
    }

    /// The figures so far.
    pub fn stats(&self) -> LockStats {
        LockStats {
            radius_m: self.radius,
            lock_time_s: self.since.map(|s| s.0),
            lock_distance_m: self.since.map(|s| s.1),
            rmse_after_lock_m: (self.since.is_some() && self.after_n > 0)
                .then(|| (self.after_sq / self.after_n as f64).sqrt()),
            longest_false_lock_s: self.longest_false,
            longest_loss_s: self.longest_loss,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lock_is_the_last_entry_into_the_radius_and_false_locks_are_timed() {
        let mut t = LockTracker::new(0.3);
        // (time, distance, error, sigma): lost, a brief false lock, a
        // first entry that does not hold, then the lock for good.
        let samples = [
            (0.0, 0.0, 2.0, 1.5),
            (1.0, 0.2, 2.0, 0.1),
            (3.5, 0.5, 2.0, 0.1),
            (4.0, 0.6, 0.2, 0.1),
            (5.0, 0.8, 0.5, 0.4),
            (6.0, 1.0, 0.1, 0.1),
            (7.0, 1.2, 0.3, 0.1),
        ];
        for (time, d, e, s) in samples {
            t.push(time, d, e, s);
        }
        let s = t.stats();
        assert_eq!(s.lock_time_s, Some(6.0));
        assert_eq!(s.lock_distance_m, Some(1.0));
        let rmse = ((0.01 + 0.09) / 2.0f64).sqrt();
        assert!((s.rmse_after_lock_m.unwrap() - rmse).abs() < 1e-12);
        assert_eq!(s.longest_false_lock_s, 2.5);
        // Within at 4 s, out from 5 s, back at 6 s: lost for 1 s.
        assert_eq!(s.longest_loss_s, 1.0);
        t.push(8.0, 1.4, 0.9, 0.5);
        t.push(10.5, 1.9, 0.9, 0.5);
        assert_eq!(t.stats().lock_time_s, None);
        assert_eq!(t.stats().longest_loss_s, 2.5);
    }
}
