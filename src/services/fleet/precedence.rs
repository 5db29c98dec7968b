//! Keeping a fleet's plan in order when its robots keep their own time.
//! Robots do not drive a timed route to the tick: they turn at corners,
//! start late, stop for the LiDAR. What the plan guarantees is the order in
//! which robots pass each place, so that is what execution keeps (Hönig et
//! al. 2019, "Persistent and robust execution of MAPF schedules in
//! warehouses", IEEE RA-L 4(2), their action dependency graph): wherever
//! two routes come within the separation, the robot planned there later
//! may not enter its step before the other has left its own. The plan is
//! checked at every tick, so the dependencies run one way in time; that
//! they close no circle (and wait on no robot's last step, which it never
//! leaves) is checked all the same, and such a plan is refused.

use crate::services::fleet::route::{TimedRoute, distance};

/// Robot `j`'s step `step` waits until robot `on` is past its step `past`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Dependency {
    step: usize,
    on: usize,
    past: usize,
}

/// Why a plan cannot be driven in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stuck {
    /// Robot `robot` would wait for robot `on` to leave its goal, which it
    /// never does.
    OnParked {
        /// The robot that would wait.
        robot: usize,
        /// The robot parked.
        on: usize,
    },
    /// The robots would wait on each other in a circle.
    Circle,
}

/// Every robot's dependencies, by step.
#[derive(Debug, Clone)]
pub struct Precedence {
    deps: Vec<Vec<Dependency>>,
}

impl Precedence {
    /// The dependencies between `routes` whose steps come within
    /// `separation`; why not when some robot would wait for ever.
    pub fn new(routes: &[TimedRoute], separation: f64) -> Result<Precedence, Stuck> {
        let mut deps: Vec<Vec<Dependency>> = vec![Vec::new(); routes.len()];
        for (i, ri) in routes.iter().enumerate() {
            for (j, rj) in routes.iter().enumerate().skip(i + 1) {
                for (a, sa) in ri.steps().iter().enumerate() {
                    for (b, sb) in rj.steps().iter().enumerate() {
                        if distance(sa.at, sb.at) >= separation {
                            continue;
                        }
                        // The later of the two waits for the earlier.
                        let (w, step, on, past) = if sa.enter <= sb.enter {
                            (j, b, i, a)
                        } else {
                            (i, a, j, b)
                        };
                        deps[w].push(Dependency { step, on, past });
                    }
                }
            }
        }
        for d in &mut deps {
            // One per step and robot waited on: the latest step of it.
            d.sort_by_key(|d| (d.step, d.on, std::cmp::Reverse(d.past)));
            d.dedup_by_key(|d| (d.step, d.on));
        }
        let p = Precedence { deps };
        p.check(routes)?;
        Ok(p)
    }

    /// Whether every step can be entered: no dependency on a robot's last
    /// step, and no circle (Kahn's topological sort over every robot's
    /// steps, each after its own previous one and after what it waits for).
    fn check(&self, routes: &[TimedRoute]) -> Result<(), Stuck> {
        let offset: Vec<usize> = routes
            .iter()
            .scan(0, |n, r| {
                let at = *n;
                *n += r.steps().len();
                Some(at)
            })
            .collect();
        let total = routes.iter().map(|r| r.steps().len()).sum::<usize>();
        let mut after: Vec<Vec<usize>> = vec![Vec::new(); total];
        let mut waits = vec![0usize; total];
        for (r, route) in routes.iter().enumerate() {
            for k in 1..route.steps().len() {
                after[offset[r] + k - 1].push(offset[r] + k);
                waits[offset[r] + k] += 1;
            }
        }
        for (w, deps) in self.deps.iter().enumerate() {
            for d in deps {
                if d.past + 1 >= routes[d.on].steps().len() {
                    return Err(Stuck::OnParked { robot: w, on: d.on });
                }
                after[offset[d.on] + d.past + 1].push(offset[w] + d.step);
                waits[offset[w] + d.step] += 1;
            }
        }
        let mut ready: Vec<usize> = (0..total).filter(|&n| waits[n] == 0).collect();
        let mut done = 0;
        while let Some(n) = ready.pop() {
            done += 1;
            for &m in &after[n] {
                waits[m] -= 1;
                if waits[m] == 0 {
                    ready.push(m);
                }
            }
        }
        if done < total {
            return Err(Stuck::Circle);
        }
        Ok(())
    }

    /// The first step after `progress[robot]` that robot may not enter yet,
    /// `progress` being each robot's step now.
    pub fn first_blocked(&self, robot: usize, progress: &[usize]) -> Option<usize> {
        let now = progress[robot];
        self.deps[robot]
            .iter()
            .find(|d| d.step > now && progress[d.on] <= d.past)
            .map(|d| d.step)
    }

    /// How many dependencies robot `robot` has.
    pub fn count(&self, robot: usize) -> usize {
        self.deps[robot].len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight route from `from` to `to` in `n` steps, `every` ticks
    /// apart, starting at `start`.
    fn line(from: (f64, f64), to: (f64, f64), n: usize, start: u32) -> TimedRoute {
        let states: Vec<((f64, f64), u32)> = (0..=n)
            .map(|k| {
                let f = k as f64 / n as f64;
                (
                    (from.0 + f * (to.0 - from.0), from.1 + f * (to.1 - from.1)),
                    start + 5 * k as u32,
                )
            })
            .collect();
        TimedRoute::from_states(&states, &[n])
    }

    #[test]
    fn the_later_robot_at_a_crossing_waits_for_the_earlier_to_be_past_it() {
        // Robot 0 crosses (0, 0) at tick 50, robot 1 at tick 100.
        let r0 = line((-1.0, 0.0), (1.0, 0.0), 20, 0);
        let r1 = line((0.0, -2.0), (0.0, 2.0), 40, 0);
        let p = Precedence::new(&[r0, r1], 0.3).unwrap();
        assert_eq!(p.count(0), 0);
        // Robot 1 reaches within 0.3 m of robot 0's path at its step 18
        // (y = -0.2) and must wait there until robot 0 is past x = 0.2
        // (its step 12).
        let blocked = p.first_blocked(1, &[0, 0]).unwrap();
        assert_eq!(blocked, 18);
        assert_eq!(p.first_blocked(1, &[12, 17]), Some(18));
        assert_eq!(p.first_blocked(1, &[13, 17]), None);
    }

    #[test]
    fn robots_that_would_wait_on_each_other_or_on_a_parked_one_are_refused() {
        // Each passes the other's place after the other was there: the
        // first waits at (0, 0) for the second to leave (0, 1), which waits
        // there for the first to leave (0, 0).
        let a = TimedRoute::from_states(&[((0.0, 0.0), 0), ((0.0, 1.0), 20)], &[1]);
        let b =
            TimedRoute::from_states(&[((0.0, 1.0), 5), ((0.0, 0.0), 10), ((5.0, 5.0), 30)], &[2]);
        assert_eq!(Precedence::new(&[a, b], 0.5).unwrap_err(), Stuck::Circle);
        // One parks where the other comes later.
        let parked = TimedRoute::standing((0.0, 0.0));
        let late = line((-1.0, 0.0), (1.0, 0.0), 20, 0);
        assert_eq!(
            Precedence::new(&[parked, late], 0.3).unwrap_err(),
            Stuck::OnParked { robot: 1, on: 0 }
        );
    }
}
