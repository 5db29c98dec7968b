//! The LiDAR obstacle stop (thesis §3.4.4): when any valid beam in the front
//! cone is closer than the stop distance, command zero and wait; resume when
//! the cone is clear. Defaults from the thesis: ±20°, 0.5 m (derived there
//! from a 0.35 m corridor); its truck used 10° at 1.5 m.
//!
//! One refinement, on by default (`corridor = true`): a return counts only
//! when it lies in the strip the robot will sweep (its half-width plus
//! `corridor_margin` either side of its heading). The bare cone also stops
//! for door frames and walls beside the path; `corridor = false` restores it.

use serde::{Deserialize, Serialize};

use crate::msg::{LaserScan, Time};

/// Settings of the obstacle stop.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObstacleStopConfig {
    /// Whether the stop is active.
    pub enabled: bool,
    /// Half-angle of the front cone, degrees.
    pub cone_deg: f64,
    /// Ranges below this stop the robot, m (measured from the LiDAR).
    pub stop_distance: f64,
    /// Seconds to wait before replanning around the obstacle; none waits forever.
    pub replan_after: Option<f64>,
    /// Count only returns in the strip the robot sweeps.
    pub corridor: bool,
    /// Clearance either side of the robot's half-width that the strip adds, m.
    pub corridor_margin: f64,
    /// Hold a turn in place while any return is closer than this to the
    /// robot's centre, m (its turning radius: what the turn would sweep
    /// into), for at most `TURN_HOLD_S` (a wall or a standing robot does
    /// not move away). Default none; a fleet's run sets it to the robot's
    /// circumscribed radius, so a turning robot waits for another one
    /// passing by.
    pub turn_clearance: Option<f64>,
}

impl Default for ObstacleStopConfig {
    fn default() -> Self {
        ObstacleStopConfig {
            enabled: true,
            cone_deg: 20.0,
            stop_distance: 0.5,
            replan_after: None,
            corridor: true,
            corridor_margin: 0.05,
            turn_clearance: None,
        }
    }
}

/// The stop's state.
#[derive(Debug, Clone)]
pub struct ObstacleStop {
    config: ObstacleStopConfig,
    half_width: f64,
    blocked_since: Option<Time>,
    nearest: Option<f64>,
    turn_blocked: bool,
}

impl ObstacleStop {
    /// A stop with nothing seen yet, for a robot `half_width` metres wide either side.
    pub fn new(config: ObstacleStopConfig, half_width: f64) -> Self {
        let half_width = half_width + config.corridor_margin;
        ObstacleStop {
            config,
            half_width,
            blocked_since: None,
            nearest: None,
            turn_blocked: false,
        }
    }

    /// Takes a scan from a LiDAR at `mount` (forward, left of the robot's
    /// centre, m); returns whether the robot must stand still. Returns
    /// beyond `within` metres (the distance to where the robot is headed)
    /// are not in its way and do not stop it.
    pub fn update(&mut self, scan: &LaserScan, within: f64, mount: (f64, f64)) -> bool {
        let half = self.config.cone_deg.to_radians();
        let mut nearest: Option<f64> = None;
        let mut turn_blocked = false;
        for (i, &r) in scan.ranges.iter().enumerate() {
            let r = r as f64;
            if !(r.is_finite() && r >= scan.range_min as f64 && r <= scan.range_max as f64) {
                continue;
            }
            let angle = crate::base::pose::wrap_angle(
                scan.angle_min as f64 + i as f64 * scan.angle_increment as f64,
            );
            if let Some(clearance) = self.config.turn_clearance {
                let (x, y) = (mount.0 + r * angle.cos(), mount.1 + r * angle.sin());
                turn_blocked |= x.hypot(y) < clearance;
            }
            let in_strip = !self.config.corridor || (r * angle.sin()).abs() <= self.half_width;
            if angle.abs() <= half && in_strip {
                nearest = Some(nearest.map_or(r, |n: f64| n.min(r)));
            }
        }
        self.nearest = nearest;
        self.turn_blocked = self.config.enabled && turn_blocked;
        let limit = self.config.stop_distance.min(within);
        let blocked = self.config.enabled && nearest.is_some_and(|n| n < limit);
        self.blocked_since = match (blocked, self.blocked_since) {
            (true, None) => Some(scan.header.stamp),
            (true, since) => since,
            (false, _) => None,
        };
        blocked
    }

    /// Turns the stop on or off, from the next scan on.
    pub fn set_enabled(&mut self, enabled: bool) {
        self.config.enabled = enabled;
    }

    /// Changes the stop distance (m, from the LiDAR), from the next scan on.
    pub fn set_stop_distance(&mut self, distance: f64) {
        self.config.stop_distance = distance;
    }

    /// Whether the last scan had a return within the turn clearance: a
    /// turn in place now would sweep into it.
    pub fn turn_blocked(&self) -> bool {
        self.turn_blocked
    }

    /// Whether the last scan blocked the robot.
    pub fn blocked(&self) -> bool {
        self.blocked_since.is_some()
    }

    /// The nearest valid range in the cone of the last scan, m.
    pub fn nearest(&self) -> Option<f64> {
        self.nearest
    }

    /// Whether the robot has waited long enough at `now` to replan around the obstacle.
    pub fn should_replan(&self, now: Time) -> bool {
        match (self.blocked_since, self.config.replan_after) {
            (Some(since), Some(wait)) => now.seconds() - since.seconds() >= wait,
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 360-beam scan (1° apart, from 0) with one return of `range` at
    /// `degrees`, nothing else.
    fn one_return(degrees: usize, range: f32) -> LaserScan {
        let mut ranges = vec![0.0; 360];
        ranges[degrees] = range;
        LaserScan {
            angle_min: 0.0,
            angle_max: 359f32.to_radians(),
            angle_increment: 1f32.to_radians(),
            range_min: 0.12,
            range_max: 3.5,
            ranges,
            ..LaserScan::default()
        }
    }

    #[test]
    fn a_return_beside_the_robot_blocks_a_turn_only_within_the_clearance() {
        let guarded = ObstacleStopConfig {
            turn_clearance: Some(0.24),
            ..ObstacleStopConfig::default()
        };
        // The LiDAR 0.064 m behind the centre, as on the Waffle Pi: a return
        // 0.2 m to its left is 0.21 m from the centre; 0.3 m is 0.307 m.
        let mount = (-0.064, 0.0);
        let mut stop = ObstacleStop::new(guarded.clone(), 0.14);
        assert!(!stop.update(&one_return(90, 0.2), f64::INFINITY, mount));
        assert!(
            stop.turn_blocked(),
            "beside it, not ahead: a turn, not a drive, is held"
        );
        stop.update(&one_return(90, 0.3), f64::INFINITY, mount);
        assert!(!stop.turn_blocked());
        // Without the guard (a lone robot's default), or with the stop off,
        // nothing holds a turn.
        let mut plain = ObstacleStop::new(ObstacleStopConfig::default(), 0.14);
        plain.update(&one_return(90, 0.2), f64::INFINITY, mount);
        assert!(!plain.turn_blocked());
        let mut off = ObstacleStop::new(
            ObstacleStopConfig {
                enabled: false,
                ..guarded
            },
            0.14,
        );
        off.update(&one_return(90, 0.2), f64::INFINITY, mount);
        assert!(!off.turn_blocked());
    }
}
