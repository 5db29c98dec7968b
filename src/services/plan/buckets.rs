//! The frontier of the 4-connected best-first searches: a circular bucket
//! queue (Dial's algorithm).
//!
//! On the 4-connected grid every key `f = g + h` is a whole number of
//! [`UNITS_PER_MOVE`]-ths of a cell (moves cost [`UNITS_PER_MOVE`], and the
//! estimates are rounded down to whole units), and a consistent estimate
//! keeps every key in the frontier within two moves of the smallest. So one
//! bucket per key value, in a ring, pops the minimum in O(1) with no
//! comparisons at all.
//!
//! Ties: within a bucket, last in, first out, so on a plateau of equal `f`
//! A* continues from the cell it just opened. The order depends only on the
//! sequence of pushes and pops, so it is the same on every run.

/// Key units in one move: keys are in 1/64 of a cell length.
pub(crate) const UNITS_PER_MOVE: u64 = 64;
/// Ring size: a power of two above the key spread `2 · UNITS_PER_MOVE`.
const RING: usize = 256;

/// A ring of LIFO buckets of padded cell indices.
#[derive(Debug, Clone)]
pub(crate) struct BucketQueue {
    buckets: Box<[Vec<u32>; RING]>,
    /// Key of the bucket the next pop looks at first.
    current: u64,
    len: usize,
}

impl Default for BucketQueue {
    fn default() -> Self {
        BucketQueue {
            buckets: Box::new(std::array::from_fn(|_| Vec::new())),
            current: 0,
            len: 0,
        }
    }
}

impl BucketQueue {
    /// Empties the queue (keeping its buffers); no key below `floor` may be
    /// pushed until the next clear.
    pub fn clear(&mut self, floor: u64) {
        for b in self.buckets.iter_mut() {
            b.clear();
        }
        self.current = floor;
        self.len = 0;
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Adds a cell with `key`: not below the last key popped and less than
    /// `RING` above it (debug-checked; the searches guarantee it).
    #[inline(always)]
    pub fn push(&mut self, key: u64, index: u32) {
        debug_assert!(key >= self.current && key - self.current < RING as u64);
        self.buckets[key as usize % RING].push(index);
        self.len += 1;
    }

    /// Removes a cell with the smallest key; returns the key and the cell.
    #[inline(always)]
    pub fn pop(&mut self) -> Option<(u64, u32)> {
        if self.len == 0 {
            return None;
        }
        loop {
            if let Some(i) = self.buckets[self.current as usize % RING].pop() {
                self.len -= 1;
                return Some((self.current, i));
            }
            self.current += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_by_key_then_last_in_first_out() {
        let mut q = BucketQueue::default();
        q.clear(10);
        q.push(10, 1);
        q.push(12, 2);
        q.push(10, 3);
        q.push(200, 4);
        assert_eq!(q.pop(), Some((10, 3)));
        q.push(11, 5);
        let rest: Vec<(u64, u32)> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(rest, vec![(10, 1), (11, 5), (12, 2), (200, 4)]);
        assert_eq!(q.len(), 0);
        // Emptied mid-use, the queue still orders the next pushes.
        q.push(230, 6);
        q.push(201, 7);
        assert_eq!(q.pop(), Some((201, 7)));
        // Keys wrap round the ring.
        q.push(201 + 255, 8);
        assert_eq!(q.pop(), Some((230, 6)));
        assert_eq!(q.pop(), Some((456, 8)));
    }
}
