//! A robot's progress along its route, measured along the corners it
//! follows. Each planned step is placed at its arc length on the corners'
//! polyline (a step between two kept corners on the leg between them), and
//! the robot's own arc length moves along one leg at a time, on to the next
//! only at its corner. So a route that steps aside and comes back the same
//! way is followed in order: the way back is another leg, reached only
//! after the turn; and a small bend the corners cut is passed on the cut.

use crate::base::shapes::segment_distance;
use crate::services::fleet::route::distance;

/// A robot this near a leg's end corner is on the next leg, m (the
/// rotate-then-drive follower reaches a corner within 0.03 m).
const CORNER_REACH: f64 = 0.05;

/// A step counts as reached this far before the robot's arc length gets
/// to it, m (half a 0.05 m cell).
const STEP_SLACK: f64 = 0.025;

/// Where `p` projects on the segment `a`–`b`, as a fraction of it
/// (unclamped; 1 for a segment of no length).
fn fraction(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    if len2 > 0.0 {
        ((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2
    } else {
        1.0
    }
}

/// A robot's progress along its corners.
#[derive(Debug, Clone)]
pub struct Track {
    corners: Vec<(f64, f64)>,
    /// Arc length at each corner, m.
    at_corner: Vec<f64>,
    /// Arc length of each planned step, m (never decreasing).
    at_step: Vec<f64>,
    /// The leg (corner `leg` to `leg + 1`) the robot is on.
    leg: usize,
    /// How far along the robot is, m (never back).
    along: f64,
}

impl Track {
    /// The track of a route whose steps are at `steps`, followed along
    /// `corners`, corner `j` standing for step `corner_steps[j]` (rising;
    /// the first step 0, the last the route's last).
    pub fn new(steps: &[(f64, f64)], corners: Vec<(f64, f64)>, corner_steps: &[usize]) -> Track {
        let mut at_corner = Vec::with_capacity(corners.len());
        let mut total = 0.0;
        for (j, &c) in corners.iter().enumerate() {
            if j > 0 {
                total += distance(corners[j - 1], c);
            }
            at_corner.push(total);
        }
        let mut at_step = Vec::with_capacity(steps.len());
        let mut leg = 0;
        let mut last = 0.0_f64;
        for (k, &p) in steps.iter().enumerate() {
            while leg + 2 < corners.len() && corner_steps[leg + 1] < k {
                leg += 1;
            }
            let along = match (corners.get(leg), corners.get(leg + 1)) {
                (Some(&a), Some(&b)) => {
                    at_corner[leg] + fraction(p, a, b).clamp(0.0, 1.0) * distance(a, b)
                }
                _ => 0.0,
            };
            last = last.max(along);
            at_step.push(last);
        }
        Track {
            corners,
            at_corner,
            at_step,
            leg: 0,
            along: 0.0,
        }
    }

    /// Takes the robot's position: on to the next leg when at the end
    /// corner of this one, past it, or (a follower that cuts corners) past
    /// its middle and nearer the next; then along the leg it is on.
    pub fn observe(&mut self, p: (f64, f64)) {
        let c = &self.corners;
        while self.leg + 2 < c.len() {
            let (a, b, next) = (c[self.leg], c[self.leg + 1], c[self.leg + 2]);
            let t = fraction(p, a, b);
            let cut = t > 0.5 && segment_distance(p, b, next) < segment_distance(p, a, b);
            if distance(p, b) <= CORNER_REACH || t >= 1.0 || cut {
                self.leg += 1;
            } else {
                break;
            }
        }
        if let (Some(&a), Some(&b)) = (c.get(self.leg), c.get(self.leg + 1)) {
            let here =
                self.at_corner[self.leg] + fraction(p, a, b).clamp(0.0, 1.0) * distance(a, b);
            self.along = self.along.max(here);
        }
    }

    /// The last step the robot has reached.
    pub fn step(&self) -> usize {
        self.at_step
            .partition_point(|&s| s <= self.along + STEP_SLACK)
            .saturating_sub(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// East 0.3 m, north 0.2 m and back, east 0.3 m: a step aside.
    fn step_aside() -> Track {
        let mut steps: Vec<(f64, f64)> = (0..=6).map(|k| (0.05 * k as f64, 0.0)).collect();
        steps.extend((1..=4).map(|k| (0.3, 0.05 * k as f64)));
        steps.extend((0..=3).rev().map(|k| (0.3, 0.05 * k as f64)));
        steps.extend((1..=6).map(|k| (0.3 + 0.05 * k as f64, 0.0)));
        // Corners: the start, the turn north, the far point, back at the
        // turn, the end.
        let corner_steps = [0, 6, 10, 14, steps.len() - 1];
        let corners = corner_steps.iter().map(|&k| steps[k]).collect();
        Track::new(&steps, corners, &corner_steps)
    }

    #[test]
    fn a_step_aside_is_counted_only_as_it_is_driven() {
        let mut t = step_aside();
        t.observe((0.3, 0.0));
        assert_eq!(t.step(), 6);
        // Half way out: the way back's steps at the same place are not yet.
        t.observe((0.3, 0.1));
        assert_eq!(t.step(), 8);
        t.observe((0.3, 0.2));
        assert_eq!(t.step(), 10);
        t.observe((0.3, 0.1));
        assert_eq!(t.step(), 12);
        t.observe((0.3, 0.0));
        t.observe((0.45, 0.0));
        assert_eq!(t.step(), 17);
        // Never back.
        t.observe((0.0, 0.0));
        assert_eq!(t.step(), 17);
    }

    #[test]
    fn a_bend_the_corners_cut_is_passed_on_the_cut() {
        // A staircase of cells driven as one diagonal leg.
        let steps = [
            (0.0, 0.0),
            (0.05, 0.0),
            (0.05, 0.05),
            (0.1, 0.05),
            (0.1, 0.1),
        ];
        let corners = vec![steps[0], steps[4]];
        let mut t = Track::new(&steps, corners, &[0, 4]);
        t.observe((0.05, 0.05));
        assert_eq!(t.step(), 2);
        t.observe((0.1, 0.1));
        assert_eq!(t.step(), 4);
    }
}
