//! The frontier of breadth-first search: a FIFO queue in a power-of-two
//! ring buffer (a `VecDeque` without the generality: push and pop are a
//! store or load and a mask).

/// A FIFO queue of padded cell indices in a power-of-two ring.
#[derive(Debug, Clone, Default)]
pub(crate) struct Fifo {
    ring: Vec<u32>,
    /// Position of the oldest entry (wrapping, masked on use).
    head: usize,
    /// Position after the newest entry.
    tail: usize,
}

impl Fifo {
    /// Empties the queue, keeping its buffer.
    pub fn clear(&mut self) {
        self.head = 0;
        self.tail = 0;
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.tail - self.head
    }

    #[cold]
    fn grow(&mut self) {
        let mut ring = vec![0; (2 * self.ring.len()).max(64)];
        for (slot, p) in ring.iter_mut().zip(self.head..self.tail) {
            *slot = self.ring[p & (self.ring.len() - 1)];
        }
        self.tail = self.len();
        self.head = 0;
        self.ring = ring;
    }

    /// Appends `index`.
    #[inline(always)]
    pub fn push(&mut self, index: u32) {
        if self.len() == self.ring.len() {
            self.grow();
        }
        let mask = self.ring.len() - 1;
        self.ring[self.tail & mask] = index;
        self.tail += 1;
    }

    /// Removes the oldest entry.
    #[inline(always)]
    pub fn pop(&mut self) -> Option<u32> {
        if self.head == self.tail {
            return None;
        }
        let v = self.ring[self.head & (self.ring.len() - 1)];
        self.head += 1;
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_in_first_out_across_growth_and_wrap() {
        let mut q = Fifo::default();
        let mut expect = std::collections::VecDeque::new();
        for i in 0..1000u32 {
            for j in 0..1 + i % 3 {
                q.push(i * 3 + j);
                expect.push_back(i * 3 + j);
            }
            assert_eq!(q.pop(), expect.pop_front());
            assert_eq!(q.len(), expect.len());
        }
        while let Some(v) = expect.pop_front() {
            assert_eq!(q.pop(), Some(v));
        }
        assert_eq!(q.pop(), None);
    }
}
