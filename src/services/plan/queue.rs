//! The frontier of the best-first searches: a radix heap, a monotone
//! priority queue for integer keys.
//!
//! Dijkstra and A* with a consistent heuristic pop keys in non-decreasing
//! order, and a radix heap exploits that: an entry sits in the bucket of the
//! highest bit in which its key differs from the last key popped, and only
//! moves to lower buckets, so each entry is moved a few times at most and
//! there are no per-level comparisons as in a binary heap. On the grid's
//! many equal keys it runs at the speed of a bucket queue.
//!
//! Ties: entries with the key of the last pop are popped last in, first out,
//! so on a plateau of equal `f` A* continues from the cell it just opened.
//! The order depends only on the sequence of pushes and pops, so it is the
//! same on every run.

/// One frontier entry: the key and the padded cell index.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Entry {
    /// The priority (smaller first).
    pub key: u64,
    /// The padded cell index.
    pub index: u32,
}

/// A radix heap of [`Entry`].
#[derive(Debug, Clone)]
pub(crate) struct RadixHeap {
    /// `buckets[0]` holds keys equal to `last`; `buckets[b]` keys whose
    /// highest bit differing from `last` is bit `b − 1`.
    buckets: Vec<Vec<Entry>>,
    last: u64,
    len: usize,
}

impl Default for RadixHeap {
    fn default() -> Self {
        RadixHeap {
            buckets: vec![Vec::new(); 65],
            last: 0,
            len: 0,
        }
    }
}

impl RadixHeap {
    /// Empties the heap (keeping its buffers) and resets the key floor to 0.
    pub fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.last = 0;
        self.len = 0;
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    fn bucket(&self, key: u64) -> usize {
        64 - (key ^ self.last).leading_zeros() as usize
    }

    /// Adds an entry. Its key must not be below the last key popped (the
    /// monotone property); a smaller key is raised to it, keeping the heap
    /// valid.
    #[inline(always)]
    pub fn push(&mut self, key: u64, index: u32) {
        let key = key.max(self.last);
        let b = self.bucket(key);
        self.buckets[b].push(Entry { key, index });
        self.len += 1;
    }

    /// Removes an entry with the smallest key (see the module notes for ties).
    #[inline]
    pub fn pop(&mut self) -> Option<Entry> {
        if self.buckets[0].is_empty() {
            let i = (1..self.buckets.len()).find(|&i| !self.buckets[i].is_empty())?;
            let mut moving = std::mem::take(&mut self.buckets[i]);
            self.last = moving.iter().map(|e| e.key).min().unwrap_or(self.last);
            for e in moving.drain(..) {
                let b = self.bucket(e.key);
                self.buckets[b].push(e);
            }
            // Hand the emptied buffer back so its capacity is reused.
            self.buckets[i] = moving;
        }
        let e = self.buckets[0].pop()?;
        self.len -= 1;
        Some(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_lifo_among_equals() {
        let mut h = RadixHeap::default();
        for (k, i) in [(5, 0), (3, 1), (9, 2), (3, 3), (1 << 40, 4), (7, 5)] {
            h.push(k, i);
        }
        let mut out = Vec::new();
        while let Some(e) = h.pop() {
            out.push((e.key, e.index));
            if e.index == 1 {
                h.push(3, 6);
                h.push(8, 7);
            }
        }
        assert_eq!(
            out,
            vec![
                (3, 3),
                (3, 1),
                (3, 6),
                (5, 0),
                (7, 5),
                (8, 7),
                (9, 2),
                (1 << 40, 4)
            ]
        );
        assert_eq!(h.len(), 0);
    }

    #[test]
    fn matches_a_sort_on_monotone_random_use() {
        let mut h = RadixHeap::default();
        let mut x = 12345u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut floor = 0;
        let mut popped = Vec::new();
        for round in 0..2000u32 {
            for _ in 0..3 {
                h.push(floor + next() % 1000, round);
            }
            let e = h.pop().unwrap();
            assert!(e.key >= floor);
            floor = e.key;
            popped.push(e.key);
        }
        assert!(popped.windows(2).all(|w| w[0] <= w[1]));
    }
}
