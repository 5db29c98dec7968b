//! A robot's route in space and time, as the fleet's planner makes it: the
//! grid positions it passes, each with the ticks it enters and leaves, and
//! where each of its legs (one per goal) ends. Time runs in ticks: a
//! straight step takes [`STRAIGHT_TICKS`], a diagonal one
//! [`DIAGONAL_TICKS`] (5 : 7 ≈ 1 : √2), a wait a straight step's.

/// Ticks a straight (or waiting) step takes.
pub const STRAIGHT_TICKS: u32 = 5;
/// Ticks a diagonal step takes.
pub const DIAGONAL_TICKS: u32 = 7;

/// One position of a route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Where, map frame, m.
    pub at: (f64, f64),
    /// The tick it gets there.
    pub enter: u32,
    /// The tick it moves on (a route's last step is held for ever).
    pub leave: u32,
}

/// A robot's route: its steps (no two in a row at one place) and the index
/// of the step each leg ends at.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedRoute {
    steps: Vec<Step>,
    leg_ends: Vec<usize>,
}

/// The distance between two points, m.
pub fn distance(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

impl TimedRoute {
    /// A robot standing at `at` for ever.
    pub fn standing(at: (f64, f64)) -> TimedRoute {
        TimedRoute {
            steps: vec![Step {
                at,
                enter: 0,
                leave: 0,
            }],
            leg_ends: Vec::new(),
        }
    }

    /// The route through `states` (position and tick, ticks rising), whose
    /// legs end at the state indices `leg_ends`; a run of states at one
    /// place becomes one step.
    pub fn from_states(states: &[((f64, f64), u32)], leg_ends: &[usize]) -> TimedRoute {
        let mut steps: Vec<Step> = Vec::with_capacity(states.len());
        let mut ends = Vec::with_capacity(leg_ends.len());
        let mut next_end = leg_ends.iter().peekable();
        for (k, &(at, tick)) in states.iter().enumerate() {
            match steps.last_mut() {
                Some(last) if last.at == at => last.leave = tick,
                _ => steps.push(Step {
                    at,
                    enter: tick,
                    leave: tick,
                }),
            }
            while next_end.next_if(|&&e| e == k).is_some() {
                ends.push(steps.len() - 1);
            }
        }
        TimedRoute {
            steps,
            leg_ends: ends,
        }
    }

    /// Its steps, in order.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// The index of the step leg `k` ends at (its goal's).
    pub fn leg_end(&self, k: usize) -> usize {
        self.leg_ends[k]
    }

    /// How many legs it has.
    pub fn legs(&self) -> usize {
        self.leg_ends.len()
    }

    /// The tick it reaches its last step.
    pub fn end_tick(&self) -> u32 {
        self.steps.last().map_or(0, |s| s.enter)
    }

    /// Where it is at `tick`: at a step between entering and leaving it, on
    /// the straight line between two steps in between, at its last step
    /// after the end.
    pub fn position_at(&self, tick: u32) -> (f64, f64) {
        let k = self.steps.partition_point(|s| s.enter <= tick);
        let Some(now) = k.checked_sub(1).map(|k| self.steps[k]) else {
            return self.steps[0].at;
        };
        match self.steps.get(k) {
            Some(next) if tick > now.leave => {
                let f = f64::from(tick - now.leave) / f64::from(next.enter - now.leave);
                (
                    now.at.0 + f * (next.at.0 - now.at.0),
                    now.at.1 + f * (next.at.1 - now.at.1),
                )
            }
            _ => now.at,
        }
    }

    /// The last tick it is within `d` of `p`; `None` when never, and
    /// `u32::MAX` when it ends there.
    pub fn last_within(&self, p: (f64, f64), d: f64) -> Option<u32> {
        let last = self.steps.last()?;
        if distance(last.at, p) < d {
            return Some(u32::MAX);
        }
        self.steps
            .windows(2)
            .filter(|w| distance(w[0].at, p) < d || distance(w[1].at, p) < d)
            .map(|w| w[1].enter)
            .max()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn route() -> TimedRoute {
        // (0,0) waits a step, then two straight steps east; legs end at
        // the second state and the last.
        let states = [
            ((0.0, 0.0), 0),
            ((0.0, 0.0), 5),
            ((1.0, 0.0), 10),
            ((2.0, 0.0), 15),
        ];
        TimedRoute::from_states(&states, &[1, 3])
    }

    #[test]
    fn a_wait_is_one_step_held_and_legs_end_where_their_states_do() {
        let r = route();
        assert_eq!(r.steps().len(), 3);
        assert_eq!(
            r.steps()[0],
            Step {
                at: (0.0, 0.0),
                enter: 0,
                leave: 5
            }
        );
        assert_eq!(r.legs(), 2);
        assert_eq!((r.leg_end(0), r.leg_end(1)), (0, 2));
        assert_eq!(r.end_tick(), 15);
    }

    #[test]
    fn positions_between_steps_are_on_the_line_and_the_end_is_held() {
        let r = route();
        assert_eq!(r.position_at(3), (0.0, 0.0));
        assert_eq!(r.position_at(6), (0.2, 0.0));
        assert_eq!(r.position_at(10), (1.0, 0.0));
        assert_eq!(r.position_at(12), (1.4, 0.0));
        assert_eq!(r.position_at(1000), (2.0, 0.0));
    }

    #[test]
    fn the_last_tick_near_a_point_is_for_ever_at_the_end() {
        let r = route();
        assert_eq!(r.last_within((0.0, 0.5), 0.6), Some(10));
        assert_eq!(r.last_within((2.0, 0.5), 0.6), Some(u32::MAX));
        assert_eq!(r.last_within((0.0, 5.0), 0.6), None);
        assert_eq!(TimedRoute::standing((1.0, 1.0)).position_at(9), (1.0, 1.0));
    }
}
