//! A restart that cannot make things worse: when the lost test fires, a
//! fresh cloud spread over the surveyed cells runs beside the held one, on
//! the same odometry and readings, and replaces it only when it is
//! decisively better. Each reading's likelihood under a whole cloud,
//! `p(z | cloud) = Σ wᵢ·p(z | xᵢ)`, is that cloud's predictive evidence; the
//! sum of the log ratios over the challenge is the log Bayes factor of "the
//! robot is anywhere the map knows" against "the robot is where the held
//! cloud says" (Kass & Raftery 1995, "Bayes factors", JASA 90). The fresh
//! cloud pays for not knowing where it is, so it wins only against a held
//! cloud that keeps misexplaining the field: the two-hypothesis form of
//! sensor-resetting localization (Lenser & Veloso 2000, ICRA), with the
//! reset kept apart until it has proved itself.

use serde::{Deserialize, Serialize};

use crate::services::localize::estimate::position_sigma;
use crate::services::localize::filter::{Gaussian, ParticleFilter};
use crate::services::localize::magnetic::likelihood::FieldLikelihood;
use crate::services::localize::magnetic::lost::CLAIM_SIGMA;

/// When a challenge ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChallengeRule {
    /// The log Bayes factor the fresh cloud needs to replace the held one.
    pub decisive: f64,
    /// Field updates the fresh cloud runs at least before it may replace.
    pub min_updates: usize,
    /// Field updates after which the held cloud stays.
    pub max_updates: usize,
}

/// What a challenge's latest update says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Not decided yet.
    Running,
    /// The fresh cloud replaces the held one.
    Replace,
    /// The fresh cloud claims the held one's place: the held cloud stays.
    Confirm,
    /// The window ran out: the held cloud stays.
    Keep,
}

/// The fresh cloud of a running challenge, with its own particles' beliefs
/// about the map's error, and the evidence so far.
#[derive(Debug, Clone)]
pub struct Challenger {
    /// The fresh particles.
    pub filter: ParticleFilter,
    /// Its sensor model, with its particles' map-error beliefs.
    pub model: FieldLikelihood,
    /// Its estimate after the latest update.
    pub estimate: Gaussian,
    log_ratio: f64,
    updates: usize,
}

impl Challenger {
    /// A challenge by the fresh cloud `filter` weighed by `model`.
    pub fn new(filter: ParticleFilter, model: FieldLikelihood) -> Challenger {
        Challenger {
            filter,
            model,
            estimate: Gaussian::default(),
            log_ratio: 0.0,
            updates: 0,
        }
    }

    /// One field update's evidence: `ln p(z | fresh)` and `ln p(z | held)`.
    /// Either cloud may have lost every weight (−∞): the other then wins
    /// this reading by a bounded margin, so one bad reading cannot decide.
    pub fn record(&mut self, fresh: f64, held: f64) {
        const ONE_READING: f64 = 50.0;
        let ratio = (fresh - held).clamp(-ONE_READING, ONE_READING);
        if !ratio.is_nan() {
            self.log_ratio += ratio;
        }
        self.updates += 1;
    }

    /// The log Bayes factor of the fresh cloud over the held one so far.
    pub fn log_ratio(&self) -> f64 {
        self.log_ratio
    }

    /// The field updates run.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// What `rule` says after this update, the held cloud's estimate being
    /// `held`: a fresh cloud that claims a position (σ ≤ [`CLAIM_SIGMA`])
    /// where the held one is confirms it; one that claims a position
    /// elsewhere replaces it once decisively better over at least
    /// `min_updates`; at `max_updates` the held cloud stays.
    pub fn judge(&self, rule: &ChallengeRule, held: &Gaussian) -> Verdict {
        let claims = position_sigma(&self.estimate.cov) <= CLAIM_SIGMA;
        let apart = self.estimate.mean.distance(&held.mean) > CLAIM_SIGMA;
        if claims && !apart {
            Verdict::Confirm
        } else if claims && self.updates >= rule.min_updates && self.log_ratio >= rule.decisive {
            Verdict::Replace
        } else if self.updates >= rule.max_updates {
            Verdict::Keep
        } else {
            Verdict::Running
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::noise::NoiseStream;
    use crate::base::pose::Pose2;
    use crate::robot::Mount;
    use crate::services::localize::filter::FilterConfig;
    use crate::world::grid::OccupancyGrid;

    fn challenger() -> Challenger {
        let config = FilterConfig {
            min_particles: 10,
            max_particles: 10,
            kld_err: 0.05,
            kld_z: 0.99,
            z_hit: 0.95,
            z_rand: 0.05,
            alpha_slow: 0.0,
            alpha_fast: 0.0,
            laser_model: Default::default(),
        };
        let grid = OccupancyGrid::new(10, 10, 0.1, 0.0, 0.0, 0).unwrap();
        let filter = ParticleFilter::new(config, &grid, NoiseStream::new(1, "t"));
        let mount = Mount {
            x: -0.18,
            y: 0.0,
            z: 0.2,
            yaw: 0.0,
        };
        let model = FieldLikelihood::new(mount, 3.0, false);
        Challenger::new(filter, model)
    }

    fn at(x: f64, var: f64) -> Gaussian {
        Gaussian {
            mean: Pose2::new(x, 0.0, 0.0),
            cov: [[var, 0.0, 0.0], [0.0, var, 0.0], [0.0, 0.0, 0.01]],
        }
    }

    const RULE: ChallengeRule = ChallengeRule {
        decisive: 5.0,
        min_updates: 3,
        max_updates: 10,
    };

    #[test]
    fn a_fresh_cloud_replaces_only_when_it_claims_elsewhere_and_is_decisively_better() {
        let held = at(0.0, 0.01);
        let mut c = challenger();
        // Spread over the map: no claim, whatever the evidence.
        c.estimate = at(3.0, 4.0);
        c.record(-1.0, -5.0);
        assert_eq!(c.judge(&RULE, &held), Verdict::Running);
        // Claims elsewhere, ahead by 4: not yet decisive.
        c.estimate = at(3.0, 0.01);
        assert_eq!(c.judge(&RULE, &held), Verdict::Running);
        // Ahead by 8 but after 2 updates: not yet a window of its own.
        c.record(-1.0, -5.0);
        assert_eq!(c.judge(&RULE, &held), Verdict::Running);
        c.record(-1.0, -1.0);
        assert_eq!(c.log_ratio(), 8.0);
        assert_eq!(c.judge(&RULE, &held), Verdict::Replace);
        // Settled on the held cloud's place: that confirms the held one.
        c.estimate = at(0.2, 0.01);
        assert_eq!(c.judge(&RULE, &held), Verdict::Confirm);
    }

    #[test]
    fn a_held_cloud_that_explains_the_readings_as_well_is_kept() {
        let held = at(0.0, 0.01);
        let mut c = challenger();
        c.estimate = at(3.0, 0.01);
        // Level with the held cloud for the whole window.
        for _ in 0..9 {
            c.record(-2.0, -2.0);
            assert_eq!(c.judge(&RULE, &held), Verdict::Running);
        }
        c.record(-2.0, -2.0);
        assert_eq!(c.judge(&RULE, &held), Verdict::Keep);
    }

    #[test]
    fn one_reading_no_cloud_explains_cannot_decide() {
        let mut c = challenger();
        c.record(-1.0, f64::NEG_INFINITY);
        assert_eq!(c.log_ratio(), 50.0);
        c.record(f64::NEG_INFINITY, f64::NEG_INFINITY);
        assert_eq!((c.log_ratio(), c.updates()), (50.0, 2));
    }
}
