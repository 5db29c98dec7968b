//! The pose histogram of KLD sampling (bins 0.5 m × 0.5 m × 10°, as amcl),
//! the KLD sample-size bound, and clusters of adjacent occupied bins.
//!
//! The histogram is an open-addressing hash table allocated once for the
//! largest particle count and cleared in O(1) by a generation counter, so an
//! update allocates nothing.

use crate::base::pose::Pose2;

/// Bin size in x and y, m (amcl's kd-tree resolution).
pub const BIN_XY: f64 = 0.5;
/// Bin size in yaw, rad (10°).
pub const BIN_YAW: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Yaw bins a turn.
const YAW_BINS: i32 = 36;
const EMPTY: u32 = u32::MAX;

/// The sample size KLD sampling needs for `k` occupied bins (Fox 2003, amcl's
/// `pf_resample_limit`), clamped to `[min, max]`. `z` is used directly as the
/// normal quantile, as amcl does with `kld_z`.
pub fn kld_limit(k: usize, err: f64, z: f64, min: usize, max: usize) -> usize {
    if k <= 1 {
        return max;
    }
    let km1 = (k - 1) as f64;
    let b = 2.0 / (9.0 * km1);
    let x = 1.0 - b + b.sqrt() * z;
    let n = (km1 / (2.0 * err) * x * x * x).ceil();
    (n.min(max as f64) as usize).clamp(min, max)
}

/// A histogram of poses over bins, with connected-component clustering.
#[derive(Debug, Clone)]
pub struct BinTable {
    keys: Vec<u64>,
    generation: Vec<u32>,
    label: Vec<u32>,
    current: u32,
    occupied: Vec<u32>,
    stack: Vec<u32>,
    mask: usize,
}

impl BinTable {
    /// A table for up to `max_items` distinct bins.
    pub fn new(max_items: usize) -> BinTable {
        let size = (2 * max_items.max(8)).next_power_of_two();
        BinTable {
            keys: vec![0; size],
            generation: vec![0; size],
            label: vec![EMPTY; size],
            current: 1,
            occupied: Vec::with_capacity(max_items),
            stack: Vec::with_capacity(max_items),
            mask: size - 1,
        }
    }

    /// Empties the table.
    pub fn clear(&mut self) {
        self.current = self.current.wrapping_add(1);
        if self.current == 0 {
            self.generation.fill(0);
            self.current = 1;
        }
        self.occupied.clear();
    }

    /// Number of occupied bins.
    pub fn len(&self) -> usize {
        self.occupied.len()
    }

    /// Whether no bin is occupied.
    pub fn is_empty(&self) -> bool {
        self.occupied.is_empty()
    }

    /// Adds a pose; returns its bin's slot.
    pub fn insert(&mut self, pose: &Pose2) -> u32 {
        let key = bin_key(pose);
        let mut i = hash(key) & self.mask;
        loop {
            if self.generation[i] != self.current {
                self.generation[i] = self.current;
                self.keys[i] = key;
                self.label[i] = EMPTY;
                self.occupied.push(i as u32);
                return i as u32;
            }
            if self.keys[i] == key {
                return i as u32;
            }
            i = (i + 1) & self.mask;
        }
    }

    fn find(&self, key: u64) -> Option<usize> {
        let mut i = hash(key) & self.mask;
        while self.generation[i] == self.current {
            if self.keys[i] == key {
                return Some(i);
            }
            i = (i + 1) & self.mask;
        }
        None
    }

    /// Labels every occupied bin with its cluster (bins touching in x, y or
    /// yaw, yaw wrapping round); returns the number of clusters.
    pub fn cluster(&mut self) -> usize {
        let mut clusters = 0u32;
        for n in 0..self.occupied.len() {
            let start = self.occupied[n] as usize;
            if self.label[start] != EMPTY {
                continue;
            }
            self.label[start] = clusters;
            self.stack.clear();
            self.stack.push(start as u32);
            while let Some(slot) = self.stack.pop() {
                let (bx, by, ba) = unpack(self.keys[slot as usize]);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for da in -1..=1 {
                            if dx == 0 && dy == 0 && da == 0 {
                                continue;
                            }
                            let a = (ba + da + YAW_BINS / 2).rem_euclid(YAW_BINS) - YAW_BINS / 2;
                            if let Some(j) = self.find(pack(bx + dx, by + dy, a))
                                && self.label[j] == EMPTY
                            {
                                self.label[j] = clusters;
                                self.stack.push(j as u32);
                            }
                        }
                    }
                }
            }
            clusters += 1;
        }
        clusters as usize
    }

    /// The cluster of a slot, after [`BinTable::cluster`].
    pub fn label(&self, slot: u32) -> usize {
        self.label[slot as usize] as usize
    }
}

fn bin_key(p: &Pose2) -> u64 {
    let bx = floor_i32(p.x / BIN_XY);
    let by = floor_i32(p.y / BIN_XY);
    let ba = (floor_i32(p.yaw / BIN_YAW) + YAW_BINS / 2).rem_euclid(YAW_BINS) - YAW_BINS / 2;
    pack(bx, by, ba)
}

/// `v.floor() as i32` without the library call (saturating like `as`).
#[inline]
fn floor_i32(v: f64) -> i32 {
    let t = v as i32;
    t - ((t as f64) > v) as i32
}

const FIELD: u64 = (1 << 21) - 1;

fn pack(x: i32, y: i32, a: i32) -> u64 {
    ((x as u64 & FIELD) << 42) | ((y as u64 & FIELD) << 21) | (a as u64 & FIELD)
}

fn unpack(k: u64) -> (i32, i32, i32) {
    let ext = |v: u64| ((v << 43) as i64 >> 43) as i32;
    (
        ext((k >> 42) & FIELD),
        ext((k >> 21) & FIELD),
        ext(k & FIELD),
    )
}

fn hash(k: u64) -> usize {
    (k.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 20) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kld_limit_grows_with_bins() {
        assert_eq!(kld_limit(1, 0.02, 0.99, 500, 3000), 3000);
        let a = kld_limit(10, 0.02, 0.99, 1, 100_000);
        let b = kld_limit(100, 0.02, 0.99, 1, 100_000);
        assert!(a < b && a > 100, "{a} {b}");
        assert_eq!(kld_limit(2, 0.02, 0.99, 500, 3000), 500);
    }

    #[test]
    fn floor_i32_is_floor() {
        for v in [-2.5, -2.0, -0.1, -0.0, 0.0, 0.3, 1.0, 7.9] {
            assert_eq!(floor_i32(v), v.floor() as i32, "{v}");
        }
    }

    #[test]
    fn pack_round_trips_negative_bins() {
        assert_eq!(unpack(pack(-3, 7, -18)), (-3, 7, -18));
    }

    #[test]
    fn clusters_join_touching_bins_and_wrap_yaw() {
        let mut t = BinTable::new(100);
        let a = t.insert(&Pose2::new(0.1, 0.1, 3.1));
        let b = t.insert(&Pose2::new(0.6, 0.1, -3.1));
        let c = t.insert(&Pose2::new(3.0, 3.0, 0.0));
        assert_eq!(t.insert(&Pose2::new(0.2, 0.3, 3.12)), a);
        assert_eq!(t.len(), 3);
        assert_eq!(t.cluster(), 2);
        assert_eq!(t.label(a), t.label(b));
        assert_ne!(t.label(a), t.label(c));
        t.clear();
        assert!(t.is_empty());
    }
}
