//! A short history of odometry poses, to look up the `odom` pose at any
//! recent instant (the scan's stamp, each beam's instant) by interpolation,
//! as tf does. A fixed ring: pushing never allocates.

use crate::base::pose::{Pose2, angle_diff, wrap_angle};

/// Odometry poses stamped in nanoseconds, oldest first.
#[derive(Debug, Clone)]
pub struct OdomHistory {
    ring: Vec<(u64, Pose2)>,
    start: usize,
    len: usize,
}

impl OdomHistory {
    /// A history of the last `capacity` poses.
    pub fn new(capacity: usize) -> OdomHistory {
        OdomHistory {
            ring: vec![(0, Pose2::default()); capacity.max(2)],
            start: 0,
            len: 0,
        }
    }

    /// Appends a pose (stamps must not decrease; an older one is ignored).
    pub fn push(&mut self, t_ns: u64, pose: Pose2) {
        if let Some((last, _)) = self.latest()
            && t_ns < last
        {
            return;
        }
        let cap = self.ring.len();
        if self.len < cap {
            self.ring[(self.start + self.len) % cap] = (t_ns, pose);
            self.len += 1;
        } else {
            self.ring[self.start] = (t_ns, pose);
            self.start = (self.start + 1) % cap;
        }
    }

    fn get(&self, i: usize) -> (u64, Pose2) {
        self.ring[(self.start + i) % self.ring.len()]
    }

    /// The newest pose and its stamp.
    pub fn latest(&self) -> Option<(u64, Pose2)> {
        (self.len > 0).then(|| self.get(self.len - 1))
    }

    /// The pose at `t_ns`, interpolated between the poses around it; clamped
    /// to the oldest or newest pose outside the history. `None` when empty.
    pub fn at(&self, t_ns: u64) -> Option<Pose2> {
        let (t_last, p_last) = self.latest()?;
        if t_ns >= t_last {
            return Some(p_last);
        }
        let (t0, p0) = self.get(0);
        if t_ns <= t0 {
            return Some(p0);
        }
        // Binary search for the first stamp after t_ns.
        let (mut lo, mut hi) = (0, self.len - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if self.get(mid).0 <= t_ns {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (ta, a) = self.get(lo);
        let (tb, b) = self.get(hi);
        let s = if tb > ta {
            (t_ns - ta) as f64 / (tb - ta) as f64
        } else {
            0.0
        };
        Some(Pose2::new(
            a.x + s * (b.x - a.x),
            a.y + s * (b.y - a.y),
            wrap_angle(a.yaw + s * angle_diff(b.yaw, a.yaw)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_forgets_the_oldest() {
        let mut h = OdomHistory::new(3);
        assert!(h.at(5).is_none());
        h.push(10, Pose2::new(0.0, 0.0, 3.0));
        h.push(20, Pose2::new(1.0, 0.0, -3.0));
        let mid = h.at(15).unwrap();
        assert!((mid.x - 0.5).abs() < 1e-12);
        assert!(
            mid.yaw.abs() > 3.1,
            "interpolates the short way round: {mid:?}"
        );
        h.push(30, Pose2::new(2.0, 0.0, 0.0));
        h.push(40, Pose2::new(3.0, 0.0, 0.0));
        assert_eq!(h.at(0).unwrap().x, 1.0);
        assert_eq!(h.at(99).unwrap().x, 3.0);
        assert!((h.at(35).unwrap().x - 2.5).abs() < 1e-12);
    }
}
