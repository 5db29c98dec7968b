//! Sample instants of a fixed-rate source on the simulated clock, in whole
//! nanoseconds, computed from the sample count so they never drift.

/// The k-th instant of a source at `rate` Hz is round(k · 1e9 / rate) ns.
#[derive(Debug, Clone)]
pub struct Schedule {
    period_ns: f64,
    count: u64,
}

impl Schedule {
    /// A source at `rate_hz`, first sample at time 0.
    pub fn new(rate_hz: f64) -> Schedule {
        Schedule {
            period_ns: 1e9 / rate_hz,
            count: 0,
        }
    }

    /// The time of the next sample, ns.
    pub fn next_ns(&self) -> u64 {
        (self.count as f64 * self.period_ns).round() as u64
    }

    /// If the next sample is due at or before `now_ns`, consumes it and returns
    /// its index.
    pub fn take_due(&mut self, now_ns: u64) -> Option<u64> {
        if self.next_ns() <= now_ns {
            self.count += 1;
            Some(self.count - 1)
        } else {
            None
        }
    }

    /// The period, seconds.
    pub fn period(&self) -> f64 {
        self.period_ns * 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::Schedule;

    #[test]
    fn thirty_hertz_has_thirty_samples_a_second() {
        let mut s = Schedule::new(30.0);
        let n = (0..=500)
            .filter(|k| s.take_due(k * 2_000_000).is_some())
            .count();
        // Samples at 0, 1/30, ..., 30/30 s: 31 in the closed second.
        assert_eq!(n, 31);
    }
}
