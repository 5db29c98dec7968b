//! The LDS-01 LiDAR (facts §3): 360 beams a revolution, each cast at its own
//! instant of the sweep from the pose the robot has then, so motion distorts
//! the scan as on the real sensor.
//!
//! The head turns clockwise; the driver stores raw sample k at index 359 − k,
//! so index i (angle i° CCW from forward) is sampled at
//! `start + (beams − 1 − i) · scan_time / beams`. The scan is stamped at the
//! end of the sweep, as the ROS 2 driver does (facts §10).
//!
//! Each beam also reads an intensity: 0 with no return, else falling with
//! the square of the range and with the incidence on the surface hit
//! ([`LidarConfig::intensity_at_1m`]). It draws no noise, so the ranges'
//! noise stream is the same with or without it.

use crate::base::noise::NoiseStream;
use crate::base::pose::Pose2;
use crate::msg::{Header, LaserScan, Time};
use crate::robot::Mount;
use crate::sim::config::LidarConfig;
use crate::sim::physics::Physics;
use crate::sim::schedule::Schedule;

/// The LiDAR's state between beams.
pub struct Lidar {
    config: LidarConfig,
    mount: Mount,
    beams: Schedule,
    ranges: Vec<f32>,
    intensities: Vec<f32>,
    noise: NoiseStream,
}

/// The raw intensity of a return at `range` (m) whose surface faces the
/// beam by `facing` (cos of the incidence): `at_1m` × facing / range²,
/// rounded and held to the driver's 1…65535 (0 stays 0 when `at_1m` is 0).
fn intensity(at_1m: f64, range: f64, facing: f64) -> f32 {
    if at_1m <= 0.0 {
        return 0.0;
    }
    (at_1m * facing / (range * range))
        .round()
        .clamp(1.0, 65535.0) as f32
}

impl Lidar {
    /// A LiDAR on `mount`, drawing noise from `noise`.
    pub fn new(config: &LidarConfig, mount: Mount, noise: NoiseStream) -> Lidar {
        Lidar {
            beams: Schedule::new(config.rate * config.beams as f64),
            ranges: vec![0.0; config.beams],
            intensities: vec![0.0; config.beams],
            config: config.clone(),
            mount,
            noise,
        }
    }

    /// Casts every beam due by `now_ns` from `pose` of robot `own` (whose
    /// body the beams pass through; every other robot's they hit); returns
    /// a scan when a sweep ends.
    pub fn sample(
        &mut self,
        now_ns: u64,
        pose: &Pose2,
        physics: &Physics,
        own: usize,
    ) -> Option<LaserScan> {
        let n = self.config.beams as u64;
        let mut done = None;
        let origin = pose.transform_point(self.mount.x, self.mount.y);
        while let Some(k) = self.beams.take_due(now_ns) {
            let in_sweep = (k % n) as usize;
            let index = self.config.beams - 1 - in_sweep;
            (self.ranges[index], self.intensities[index]) =
                self.measure(index, origin, pose.yaw, physics, own);
            if in_sweep + 1 == self.config.beams {
                done = Some(self.scan(Time::from_nanos(self.beams.next_ns())));
            }
        }
        done
    }

    /// One beam's range and intensity.
    fn measure(
        &mut self,
        index: usize,
        (x, y): (f64, f64),
        yaw: f64,
        physics: &Physics,
        own: usize,
    ) -> (f32, f32) {
        let angle = yaw + self.mount.yaw + self.angle_increment() * index as f64;
        let c = &self.config;
        let none = (c.no_return.range(), 0.0);
        let Some((range, facing)) = physics.cast_ray(own, (x, y), angle, c.range_max) else {
            return none;
        };
        if self.noise.uniform() < c.dropout {
            return none;
        }
        let sigma = if range < 0.5 {
            c.sigma_near
        } else {
            c.sigma_far_fraction * range
        };
        let noisy = ((range + self.noise.gaussian(sigma)) / c.resolution).round() * c.resolution;
        if noisy < c.range_min || noisy > c.range_max {
            none
        } else {
            (noisy as f32, intensity(c.intensity_at_1m, noisy, facing))
        }
    }

    fn angle_increment(&self) -> f64 {
        std::f64::consts::TAU / self.config.beams as f64
    }

    fn scan(&self, stamp: Time) -> LaserScan {
        let scan_time = 1.0 / self.config.rate;
        LaserScan {
            header: Header::new(stamp, "base_scan"),
            angle_min: 0.0,
            angle_max: (self.angle_increment() * (self.config.beams - 1) as f64) as f32,
            angle_increment: self.angle_increment() as f32,
            time_increment: (scan_time / self.config.beams as f64) as f32,
            scan_time: scan_time as f32,
            range_min: self.config.range_min as f32,
            range_max: self.config.range_max as f32,
            ranges: self.ranges.clone(),
            intensities: self.intensities.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::intensity;

    #[test]
    fn intensity_falls_with_the_square_of_range_and_with_incidence() {
        assert_eq!(intensity(800.0, 1.0, 1.0), 800.0);
        assert_eq!(intensity(800.0, 2.0, 1.0), 200.0);
        // 60° incidence halves it.
        assert_eq!(intensity(800.0, 2.0, 0.5), 100.0);
        // Held to the driver's 16-bit word, and never 0 for a return.
        assert_eq!(intensity(800.0, 0.1, 1.0), 65535.0);
        assert_eq!(intensity(800.0, 3.5, 0.0), 1.0);
        assert_eq!(intensity(0.0, 1.0, 1.0), 0.0);
    }
}
