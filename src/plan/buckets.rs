//! The frontier of the 4-connected best-first searches: a circular bucket
//! queue (Dial's algorithm).
//!
//! On the 4-connected grid every key `f = g + h` is a multiple of
//! [`UNIT`] (moves cost [`STRAIGHT`], and the estimates are whole multiples
//! of `UNIT`), and a consistent estimate keeps every key in the frontier
//! within `2 · STRAIGHT` of the smallest. So one bucket per key value, in a
//! ring, pops the minimum in O(1) with no comparisons at all.
//!
//! Ties: within a bucket, last in, first out, so on a plateau of equal `f`
//! A* continues from the cell it just opened. The order depends only on the
//! sequence of pushes and pops, so it is the same on every run.

use crate::plan::graph::STRAIGHT;

/// The key granularity: 1/64 of a cell length.
pub(crate) const UNIT: u64 = STRAIGHT / 64;
/// Ring size: a power of two above the key spread `2 · STRAIGHT / UNIT`.
const RING: usize = 256;

/// A ring of LIFO buckets of padded cell indices.
#[derive(Debug, Clone)]
pub(crate) struct BucketQueue {
    buckets: Vec<Vec<u32>>,
    /// Key of the bucket the next pop looks at first.
    current: u64,
    /// Whether `current` has been set by the first push since `clear`.
    started: bool,
    len: usize,
}

impl Default for BucketQueue {
    fn default() -> Self {
        BucketQueue {
            buckets: vec![Vec::new(); RING],
            current: 0,
            started: false,
            len: 0,
        }
    }
}

impl BucketQueue {
    /// Empties the queue, keeping its buffers.
    pub fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.current = 0;
        self.started = false;
        self.len = 0;
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Adds a cell with `key`: a multiple of [`UNIT`], not below the last key
    /// popped and less than `RING · UNIT` above it (debug-checked; the
    /// searches guarantee it).
    #[inline(always)]
    pub fn push(&mut self, key: u64, index: u32) {
        if !self.started {
            self.current = key;
            self.started = true;
        }
        debug_assert!(key.is_multiple_of(UNIT) && key >= self.current);
        debug_assert!(key - self.current < (RING as u64) * UNIT);
        self.buckets[(key / UNIT) as usize % RING].push(index);
        self.len += 1;
    }

    /// Removes a cell with the smallest key.
    #[inline(always)]
    pub fn pop(&mut self) -> Option<u32> {
        if self.len == 0 {
            return None;
        }
        loop {
            let slot = (self.current / UNIT) as usize % RING;
            if let Some(i) = self.buckets[slot].pop() {
                self.len -= 1;
                return Some(i);
            }
            self.current += UNIT;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_by_key_then_last_in_first_out() {
        let mut q = BucketQueue::default();
        q.push(10 * UNIT, 1);
        q.push(12 * UNIT, 2);
        q.push(10 * UNIT, 3);
        q.push(200 * UNIT, 4);
        assert_eq!(q.pop(), Some(3));
        q.push(11 * UNIT, 5);
        let rest: Vec<u32> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(rest, vec![1, 5, 2, 4]);
        assert_eq!(q.len(), 0);
        // Emptied mid-use, the queue still orders the next pushes.
        q.push(230 * UNIT, 6);
        q.push(201 * UNIT, 7);
        assert_eq!(q.pop(), Some(7));
    }
}
