//! Train/test splits of a survey for held-out scores. A random hold-out
//! mostly tests interpolation along the driven path (its test points have
//! training neighbours centimetres away); holding out whole stretches of the
//! path tests prediction where the robot has not been, which is what a map
//! is for. The two give very different numbers, so both are reported.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// Indices of the training and test readings of one split, each ascending.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// A name for reports, saying how the split was made.
    pub name: String,
    /// Training readings.
    pub train: Vec<usize>,
    /// Held-out readings.
    pub test: Vec<usize>,
}

/// Holds out `round(fraction · n)` readings drawn at random with `seed`.
pub fn random_holdout(n: usize, fraction: f64, seed: u64) -> Split {
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let k = ((fraction.clamp(0.0, 1.0) * n as f64).round() as usize).min(n);
    let mut test = order[..k].to_vec();
    let mut train = order[k..].to_vec();
    test.sort_unstable();
    train.sort_unstable();
    Split {
        name: format!("random {:.0} % hold-out (seed {seed})", 100.0 * fraction),
        train,
        test,
    }
}

/// Orders the readings by `times` (ties in file order), cuts them into
/// `segments` contiguous stretches of near-equal size and holds out every
/// `every`-th stretch (the `every`-th, the 2·`every`-th, …).
pub fn path_segments(times: &[f64], segments: usize, every: usize) -> Split {
    let n = times.len();
    let segments = segments.clamp(1, n.max(1));
    let every = every.max(1);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| times[a].total_cmp(&times[b]).then(a.cmp(&b)));
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for k in 0..segments {
        let part = &order[k * n / segments..(k + 1) * n / segments];
        if k % every == every - 1 {
            test.extend_from_slice(part);
        } else {
            train.extend_from_slice(part);
        }
    }
    test.sort_unstable();
    train.sort_unstable();
    Split {
        name: format!("unseen path segments ({segments} in time, every {every}th held out)"),
        train,
        test,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_holdout_takes_a_fifth_and_is_seeded() {
        let a = random_holdout(1003, 0.2, 7);
        assert_eq!(a.test.len(), 201);
        assert_eq!(a.train.len() + a.test.len(), 1003);
        assert!(a.test.iter().all(|i| a.train.binary_search(i).is_err()));
        assert_eq!(a, random_holdout(1003, 0.2, 7));
        assert_ne!(a.test, random_holdout(1003, 0.2, 8).test);
    }

    #[test]
    fn path_segments_hold_out_the_fifth_and_tenth_stretch_in_time() {
        // 100 readings written in reverse time order: segment k (in time)
        // holds times 10k..10k + 9, i.e. rows 99 − t.
        let times: Vec<f64> = (0..100).rev().map(|t| t as f64).collect();
        let s = path_segments(&times, 10, 5);
        let mut held: Vec<usize> = (40..50).chain(90..100).map(|t| 99 - t).collect();
        held.sort_unstable();
        assert_eq!(s.test, held);
        assert_eq!(s.train.len(), 80);
    }
}
