//! Keeping a run to the wall clock: after each step the loop sleeps until
//! the wall time that step's simulated time is due at (`--speed` simulated
//! seconds per wall second), or goes on at once when behind.

use std::time::{Duration, Instant};

/// A run more than this far behind its clock starts counting again from
/// now, rather than racing to catch up, s of wall time.
const GIVE_UP_BEHIND: f64 = 1.0;

/// The pace of a run.
#[derive(Debug, Clone)]
pub struct Pacer {
    speed: Option<f64>,
    wall0: Instant,
    sim0: f64,
}

impl Pacer {
    /// Pacing at `speed` (none: as fast as it goes) from simulated time `sim0`.
    pub fn new(speed: Option<f64>, sim0: f64) -> Pacer {
        Pacer {
            speed,
            wall0: Instant::now(),
            sim0,
        }
    }

    /// How long after the start simulated time `sim` is due, wall seconds.
    pub fn due(&self, sim: f64) -> Option<f64> {
        self.speed.map(|k| (sim - self.sim0) / k)
    }

    /// Sleeps until simulated time `sim` is due.
    pub fn wait(&mut self, sim: f64) {
        let Some(due) = self.due(sim) else { return };
        let ahead = due - self.wall0.elapsed().as_secs_f64();
        if ahead > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(ahead));
        } else if ahead < -GIVE_UP_BEHIND {
            self.wall0 = Instant::now();
            self.sim0 = sim;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn due_times_scale_with_speed() {
        let p = Pacer::new(Some(5.0), 2.0);
        assert_eq!(p.due(12.0), Some(2.0));
        assert_eq!(Pacer::new(None, 0.0).due(10.0), None);
    }
}
