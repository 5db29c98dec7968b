//! The beams of one scan that the laser model uses: evenly subsampled as
//! amcl (`step = (count − 1) / (max_beams − 1)`), invalid readings dropped
//! (0.0 "no return", NaN, outside `[min, max)`), and turned into endpoints in
//! `base_footprint` at the scan's stamp, optionally corrected for the motion
//! during the sweep. Beam directions' cos/sin are cached until the scan
//! geometry changes; buffers are reused, so a scan allocates nothing.

use crate::base::pose::Pose2;
use crate::msg::{LaserScan, Time};
use crate::services::localize::history::OdomHistory;

/// The usable beams of the latest scan and their endpoints.
#[derive(Debug, Clone, Default)]
pub struct ScanBeams {
    geometry: Option<(f32, f32, usize, usize)>,
    index: Vec<usize>,
    cos: Vec<f64>,
    sin: Vec<f64>,
    ranges: Vec<f64>,
    beams: Vec<usize>,
    max_range: f64,
    stamp_ns: u64,
    time_increment: f64,
    pending: bool,
    x: Vec<f32>,
    y: Vec<f32>,
}

/// Nanoseconds since the clock's start of a message stamp.
pub fn stamp_ns(t: Time) -> u64 {
    t.sec.max(0) as u64 * 1_000_000_000 + t.nanosec as u64
}

impl ScanBeams {
    /// Takes the usable beams of `scan`; `min_range`/`max_range` ≤ 0 fall back
    /// to the scan's own limits. Marks the scan pending.
    pub fn load(&mut self, scan: &LaserScan, max_beams: usize, min_range: f64, max_range: f64) {
        let n = scan.ranges.len();
        let geometry = (scan.angle_min, scan.angle_increment, n, max_beams);
        if self.geometry != Some(geometry) {
            self.geometry = Some(geometry);
            self.index.clear();
            self.cos.clear();
            self.sin.clear();
            let step = (n.saturating_sub(1) / max_beams.saturating_sub(1).max(1)).max(1);
            for i in (0..n).step_by(step) {
                let a = scan.angle_min as f64 + i as f64 * scan.angle_increment as f64;
                self.index.push(i);
                self.cos.push(a.cos());
                self.sin.push(a.sin());
            }
        }
        let lo = if min_range > 0.0 {
            min_range
        } else {
            scan.range_min as f64
        };
        let hi = if max_range > 0.0 {
            max_range
        } else {
            scan.range_max as f64
        };
        self.ranges.clear();
        self.beams.clear();
        for (j, &i) in self.index.iter().enumerate() {
            let r = scan.ranges[i] as f64;
            if r.is_finite() && r > 0.0 && r >= lo && r < hi {
                self.ranges.push(r);
                self.beams.push(j);
            }
        }
        self.max_range = hi;
        self.stamp_ns = stamp_ns(scan.header.stamp);
        self.time_increment = scan.time_increment as f64;
        self.pending = true;
    }

    /// Whether a loaded scan waits to be used.
    pub fn pending(&self) -> bool {
        self.pending
    }

    /// The stamp of the loaded scan, ns.
    pub fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }

    /// The longest range used, m (the laser model's `z_rand` spreads over it).
    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// Marks the loaded scan used (or dropped).
    pub fn consume(&mut self) {
        self.pending = false;
    }

    /// Number of usable beams.
    pub fn len(&self) -> usize {
        self.ranges.len()
    }

    /// Whether no beam is usable.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }

    /// Computes the endpoints in `base_footprint` at the scan's stamp. The
    /// laser sits at `laser` on the base. With `history` (deskewing), beam
    /// `i` is taken where the robot was at `stamp − (i + 1)·time_increment`
    /// (the LDS-01 stamps the end of a clockwise sweep).
    pub fn compute_endpoints(&mut self, laser: &Pose2, history: Option<&OdomHistory>) {
        self.x.clear();
        self.y.clear();
        let at_stamp = history.and_then(|h| h.at(self.stamp_ns));
        let at_stamp_inv = at_stamp.map(|p| p.inverse());
        for (k, &r) in self.ranges.iter().enumerate() {
            let j = self.beams[k];
            let (lx, ly) = laser.transform_point(r * self.cos[j], r * self.sin[j]);
            let (bx, by) = match (history, at_stamp_inv) {
                (Some(h), Some(inv)) => {
                    let back = ((self.index[j] + 1) as f64 * self.time_increment * 1e9) as u64;
                    let t = self.stamp_ns.saturating_sub(back);
                    let then = h.at(t).unwrap_or_default();
                    inv.compose(&then).transform_point(lx, ly)
                }
                _ => (lx, ly),
            };
            self.x.push(bx as f32);
            self.y.push(by as f32);
        }
    }

    /// Endpoints' x in `base_footprint`, m.
    pub fn x(&self) -> &[f32] {
        &self.x
    }

    /// Endpoints' y in `base_footprint`, m.
    pub fn y(&self) -> &[f32] {
        &self.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::Header;

    fn scan(n: usize) -> LaserScan {
        LaserScan {
            header: Header::new(Time::from_nanos(1_000_000_000), "base_scan"),
            angle_min: 0.0,
            angle_max: 0.0,
            angle_increment: std::f32::consts::TAU / n as f32,
            time_increment: 0.2 / n as f32,
            scan_time: 0.2,
            range_min: 0.12,
            range_max: 3.5,
            ranges: (0..n)
                .map(|i| if i % 10 == 0 { 0.0 } else { 1.0 })
                .collect(),
            intensities: vec![],
        }
    }

    #[test]
    fn subsamples_as_amcl_and_skips_invalid_beams() {
        let mut b = ScanBeams::default();
        b.load(&scan(360), 60, -1.0, 3.5);
        // 359 / 59 = 6: beams 0, 6, ..., 354; those divisible by 10 read 0.0.
        assert_eq!(b.index.len(), 60);
        assert_eq!(b.len(), 60 - 60usize.div_ceil(5));
        b.compute_endpoints(&Pose2::new(-0.064, 0.0, 0.0), None);
        let k = b.beams.iter().position(|&j| b.index[j] == 6).unwrap();
        let a = 6.0 * std::f64::consts::TAU / 360.0;
        assert!((b.x()[k] as f64 - (a.cos() - 0.064)).abs() < 1e-5);
    }
}
