//! What the studies read from a navigation run besides its goals: how often
//! the filter updated while the robot moved, what a consumer of the published
//! estimate saw, how odometry drifted against time, and how far the robot
//! braked after each obstacle stop. Evaluation only: the truth comes from the
//! runner, the services never see it.

use serde::Serialize;

use crate::base::pose::Pose2;
use crate::eval::ground_truth::GroundTruth;
use crate::msg::Message;
use crate::services::control::event::{EventKind, NavEvent};

/// The robot counts as moving at or above this forward speed, m/s...
const MOVING_SPEED: f64 = 0.01;
/// ...or this turn rate, rad/s.
const MOVING_TURN: f64 = 0.02;
/// A braking robot has come to a standstill below this speed, m/s.
const STANDSTILL_SPEED: f64 = 0.005;
/// Odometry error is sampled this often, s.
const DRIFT_PERIOD: f64 = 10.0;

/// Odometry against the truth over the run.
#[derive(Debug, Clone, Serialize)]
pub struct OdometryDrift {
    /// Largest position error of odometry (put in the map through the start), m.
    pub max_m: f64,
    /// Position error every 10 s of simulated time, the first at 10 s, m.
    pub every_10s_m: Vec<f64>,
    /// Odometry distance minus true distance, m: wheel slip, since the
    /// encoders count a slipping wheel's turns.
    pub slip_m: f64,
}

/// One obstacle stop and the braking after it.
#[derive(Debug, Clone, Serialize)]
pub struct Braking {
    /// When the navigator stopped for the obstacle, s.
    pub time_s: f64,
    /// True forward speed then, m/s.
    pub speed_mps: f64,
    /// Distance truly driven from the stop to standstill, m; none when the
    /// run ended first.
    pub braking_m: Option<f64>,
    /// Time from the stop to standstill, s.
    pub duration_s: Option<f64>,
}

/// Filter updates against motion, and the published estimate's error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UpdateRate {
    /// Filter updates per second of motion, Hz (updates while the robot
    /// moved, over the time it moved).
    pub hz: f64,
    /// Seconds the robot moved (forward ≥ 0.01 m/s or turning ≥ 0.02 rad/s).
    pub moving_s: f64,
    /// RMSE of the last *published* estimate against the truth at each
    /// control tick, m: what a consumer of the topic saw (for `amcl`, the
    /// pose of the last filter update, stale between updates).
    pub published_rmse_m: f64,
}

/// The running tallies, fed at every message and control tick.
#[derive(Debug, Clone)]
pub struct DriveMetrics {
    start: Pose2,
    odom: Option<Pose2>,
    odom_distance: f64,
    drift_max: f64,
    drift: Vec<f64>,
    slip: f64,
    last_tick: Option<f64>,
    moving_s: f64,
    moving_updates: u64,
    updates_seen: u64,
    published: Pose2,
    published_sq: f64,
    ticks: u64,
    events_seen: usize,
    braking: Vec<Braking>,
    braking_from: Option<f64>,
}

impl DriveMetrics {
    /// Tallies for a run from `start` (the odometry frame's place in the
    /// map), the localizer's first estimate `initial`.
    pub fn new(start: Pose2, initial: Pose2) -> DriveMetrics {
        DriveMetrics {
            start,
            odom: None,
            odom_distance: 0.0,
            drift_max: 0.0,
            drift: Vec::new(),
            slip: 0.0,
            last_tick: None,
            moving_s: 0.0,
            moving_updates: 0,
            updates_seen: 0,
            published: initial,
            published_sq: 0.0,
            ticks: 0,
            events_seen: 0,
            braking: Vec::new(),
            braking_from: None,
        }
    }

    /// Takes a message and the estimate the localizer published on it, if any.
    pub fn on_message(&mut self, m: &Message, published: Option<Pose2>) {
        if let Some(p) = published {
            self.published = p;
        }
        if let Message::Odom(o) = m {
            let pose = o.pose.pose.to_pose2();
            if let Some(last) = self.odom {
                self.odom_distance += pose.distance(&last);
            }
            self.odom = Some(pose);
        }
    }

    /// One control tick at `now` (s): the truth, the distance truly driven so
    /// far (m), the localizer's filter updates so far and the navigator's events.
    pub fn on_tick(
        &mut self,
        now: f64,
        truth: &GroundTruth,
        distance: f64,
        filter_updates: u64,
        events: &[NavEvent],
    ) {
        let moving = truth.linear.abs() >= MOVING_SPEED || truth.angular.abs() >= MOVING_TURN;
        if moving {
            self.moving_s += now - self.last_tick.unwrap_or(now);
            self.moving_updates += filter_updates.saturating_sub(self.updates_seen);
        }
        self.updates_seen = filter_updates;
        self.last_tick = Some(now);

        let e = self.published.distance(&truth.pose);
        self.published_sq += e * e;
        self.ticks += 1;

        if let Some(odom) = self.odom {
            let error = self.start.compose(&odom).distance(&truth.pose);
            self.drift_max = self.drift_max.max(error);
            while now >= (self.drift.len() + 1) as f64 * DRIFT_PERIOD - 1e-9 {
                self.drift.push(error);
            }
        }
        self.slip = self.odom_distance - distance;

        for event in &events[self.events_seen.min(events.len())..] {
            if matches!(event.kind, EventKind::ObstacleStop { .. }) {
                self.braking.push(Braking {
                    time_s: event.time,
                    speed_mps: truth.linear,
                    braking_m: None,
                    duration_s: None,
                });
                self.braking_from = Some(distance);
            }
        }
        self.events_seen = events.len();
        if let (Some(from), Some(b)) = (self.braking_from, self.braking.last_mut())
            && truth.linear.abs() < STANDSTILL_SPEED
        {
            b.braking_m = Some(distance - from);
            b.duration_s = Some(now - b.time_s);
            self.braking_from = None;
        }
    }

    /// The odometry drift so far.
    pub fn drift(&self) -> OdometryDrift {
        OdometryDrift {
            max_m: self.drift_max,
            every_10s_m: self.drift.clone(),
            slip_m: self.slip,
        }
    }

    /// The obstacle stops so far.
    pub fn braking(&self) -> &[Braking] {
        &self.braking
    }

    /// The update rate so far.
    pub fn update_rate(&self) -> UpdateRate {
        UpdateRate {
            hz: if self.moving_s > 0.0 {
                self.moving_updates as f64 / self.moving_s
            } else {
                0.0
            },
            moving_s: self.moving_s,
            published_rmse_m: if self.ticks > 0 {
                (self.published_sq / self.ticks as f64).sqrt()
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(x: f64, linear: f64) -> GroundTruth {
        GroundTruth {
            pose: Pose2::new(x, 0.0, 0.0),
            linear,
            lateral: 0.0,
            angular: 0.0,
            distance: 0.0,
        }
    }

    #[test]
    fn braking_runs_from_the_stop_event_to_standstill() {
        let mut d = DriveMetrics::new(Pose2::default(), Pose2::default());
        let stop = NavEvent {
            time: 1.0,
            kind: EventKind::ObstacleStop { distance_m: 0.48 },
        };
        d.on_tick(0.9, &truth(0.0, 0.2), 0.50, 0, &[]);
        d.on_tick(1.0, &truth(0.0, 0.2), 0.52, 0, std::slice::from_ref(&stop));
        d.on_tick(1.1, &truth(0.0, 0.1), 0.53, 0, std::slice::from_ref(&stop));
        assert_eq!(d.braking()[0].braking_m, None, "still rolling");
        d.on_tick(
            1.2,
            &truth(0.0, 0.001),
            0.535,
            0,
            std::slice::from_ref(&stop),
        );
        let b = &d.braking()[0];
        assert!((b.braking_m.unwrap() - 0.015).abs() < 1e-12, "{b:?}");
        assert!((b.duration_s.unwrap() - 0.2).abs() < 1e-12);
        assert_eq!(b.speed_mps, 0.2);
        assert_eq!(d.braking().len(), 1, "an event is counted once");
    }

    #[test]
    fn updates_count_only_while_moving() {
        let mut d = DriveMetrics::new(Pose2::default(), Pose2::default());
        d.on_tick(0.0, &truth(0.0, 0.0), 0.0, 1, &[]); // the forced first update, at rest
        for k in 1..=10 {
            d.on_tick(k as f64, &truth(0.0, 0.1), 0.0, 1 + k / 5, &[]);
        }
        let r = d.update_rate();
        assert!((r.moving_s - 10.0).abs() < 1e-12);
        assert!((r.hz - 0.2).abs() < 1e-12, "{r:?}");
    }
}
