//! Seeded randomness split into named streams: each sensor draws from its own
//! stream, so adding a sensor never changes another's noise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// A named, seeded random stream.
#[derive(Debug, Clone)]
pub struct NoiseStream {
    rng: ChaCha8Rng,
}

impl NoiseStream {
    /// The stream `name` of run seed `seed`.
    pub fn new(seed: u64, name: &str) -> NoiseStream {
        NoiseStream {
            rng: ChaCha8Rng::seed_from_u64(stream_seed(seed, name)),
        }
    }

    /// A normal sample with mean 0 and standard deviation `sigma`.
    pub fn gaussian(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }

    /// A uniform sample in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        rand::RngExt::random::<f64>(&mut self.rng)
    }
}

/// FNV-1a of the name, mixed with the seed by splitmix64: stable across
/// platforms and releases, unlike `std`'s hasher.
fn stream_seed(seed: u64, name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    let mut z = seed ^ h;
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_independent() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut s = NoiseStream::new(7, "lidar");
                move |_| s.gaussian(1.0)
            })
            .collect();
        let b: Vec<f64> = (0..4)
            .map({
                let mut s = NoiseStream::new(7, "lidar");
                move |_| s.gaussian(1.0)
            })
            .collect();
        let c: Vec<f64> = (0..4)
            .map({
                let mut s = NoiseStream::new(7, "imu");
                move |_| s.gaussian(1.0)
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
