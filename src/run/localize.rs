//! `navtwin localize`: a recorded readings file replayed through a
//! localizer, row by row, as the messages the robot published (its
//! odometry, then its magnetometer reading), so a log from a real robot or
//! another lab runs through the very code a scenario runs. The track is
//! scored with the file's `true_*` columns when it has them: RMSE of the
//! estimate and of dead reckoning, and when the estimate locked on.
//!
//! A row's dead-reckoned pose is its `odom_x, odom_y, odom_heading` (what
//! twin surveys write), or, with [`PoseSource::Odometry`], its `x, y,
//! heading` (a file with one pose). The file's `bx, by` are in the map
//! frame, rotated there by the row's `heading` (plus the mount's yaw); the
//! replay turns them back into the sensor frame by the same angle. They are
//! already calibrated, so the replay applies none.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Vector3;
use serde::Serialize;

use crate::base::error::{Error, Result};
use crate::base::pose::Pose2;
use crate::base::shapes::Bounds;
use crate::eval::lock::{LOCK_RADIUS, LockStats, LockTracker};
use crate::msg::{Header, MagneticField, Message, Odometry, Time, Vector3 as MsgVector3};
use crate::robot::Mount;
use crate::robot::calibration::Calibration;
use crate::services::localize::config::LocalizationConfig;
use crate::services::localize::factory::Setup;
use crate::services::localize::kind::LocalizerKind;
use crate::services::localize::localizer::Localizer;
use crate::services::localize::magnetic::lost::Challenge;
use crate::services::localize::params::AmclParams;
use crate::services::magmap::readings::SurveyReading;
use crate::world::grid::{FREE, OccupancyGrid};

/// Which columns hold the dead-reckoned pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum PoseSource {
    /// `odom_x, odom_y, odom_heading` (`x, y, heading` are an estimate).
    #[default]
    Estimate,
    /// `x, y, heading` are the odometry itself.
    Odometry,
}

/// What to replay and how.
#[derive(Debug, Clone)]
pub struct ReplayRequest<'a> {
    /// The localizer and its settings (a map path relative to `base`).
    pub config: LocalizationConfig,
    /// The floor plan (a world's raw occupancy grid), as a run has it;
    /// `None`: none.
    pub floor_plan: Option<&'a OccupancyGrid>,
    /// Folder a relative map path starts from.
    pub base: &'a Path,
    /// Where the dead reckoning is.
    pub pose: PoseSource,
    /// The start in the map; `None`: the first row's `x, y, heading`.
    pub initial: Option<Pose2>,
    /// The magnetometer's mount on the robot.
    pub mount: Mount,
    /// The run's seed.
    pub seed: u64,
    /// The box a SLAM map covers; `None`: the dead reckoning's, grown by
    /// [`DOMAIN_MARGIN`].
    pub domain: Option<Bounds>,
}

/// Metres added around the dead reckoning's box for a SLAM map.
pub const DOMAIN_MARGIN: f64 = 1.0;

/// One replayed row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackRow {
    /// Stamp, s.
    pub time: f64,
    /// The localizer's estimate, map frame.
    pub estimate: Pose2,
    /// Its position σ (worst axis), m.
    pub sigma: f64,
    /// Dead reckoning placed in the map at the start.
    pub dead_reckoning: Pose2,
    /// The file's true pose, if any.
    pub truth: Option<Pose2>,
}

/// The score of a replay against the file's truth.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayScore {
    /// RMS position error of the estimate, m.
    pub rmse_m: f64,
    /// RMS position error of dead reckoning, m.
    pub dead_reckoning_rmse_m: f64,
    /// Final position error of the estimate, m.
    pub final_error_m: f64,
    /// Final position error of dead reckoning, m.
    pub dead_reckoning_final_m: f64,
    /// When the estimate came within 0.3 m for good.
    pub lock: LockStats,
}

/// What a replay gives.
#[derive(Debug, Clone, Serialize)]
pub struct ReplayReport {
    /// The localizer.
    pub method: String,
    /// Rows replayed.
    pub rows: usize,
    /// Rows whose reading had no x/y (used for odometry only).
    pub without_xy: usize,
    /// Distance along the truth (or the dead reckoning without it), m.
    pub distance_m: f64,
    /// Filter updates.
    pub updates: u64,
    /// Times a fresh cloud replaced the held one.
    pub relocalizations: u64,
    /// Each time the lost test fired: when, what the held cloud claimed,
    /// why, and how the fresh cloud's challenge ended (left out of the
    /// JSON when there were none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub challenges: Vec<Challenge>,
    /// The residual offset of the calibrated reading estimated by the end,
    /// sensor frame, µT (with `--bias-length`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field_bias_ut: Option<[f64; 3]>,
    /// Mean wall-clock time of an update, ms (not deterministic).
    pub update_ms: Option<f64>,
    /// The score, when the file has the truth.
    pub score: Option<ReplayScore>,
    /// The box a SLAM map covers.
    #[serde(skip)]
    pub domain: Bounds,
}

/// Cell centres of a `step` grid over `domain` (where a SLAM map is written
/// without a reference map's points).
pub fn grid_points(domain: &Bounds, step: f64) -> Vec<nalgebra::Vector2<f64>> {
    let nx = ((domain.max_x - domain.min_x) / step).floor() as usize;
    let ny = ((domain.max_y - domain.min_y) / step).floor() as usize;
    (0..ny)
        .flat_map(|j| {
            (0..nx).map(move |i| {
                nalgebra::Vector2::new(
                    domain.min_x + (i as f64 + 0.5) * step,
                    domain.min_y + (j as f64 + 0.5) * step,
                )
            })
        })
        .collect()
}

/// The odometry message of `pose` at `t` ns.
fn odometry(t: u64, pose: &Pose2) -> Message {
    Message::Odom(Box::new(Odometry::planar(
        Time::from_nanos(t),
        pose,
        0.0,
        0.0,
    )))
}

/// The magnetometer message of a sensor-frame field `b` (µT) at `t` ns.
fn magnetometer(t: u64, b: Vector3<f64>) -> Message {
    Message::Mag(MagneticField {
        header: Header::new(Time::from_nanos(t), "mag_link"),
        magnetic_field: MsgVector3::new(b.x * 1e-6, b.y * 1e-6, b.z * 1e-6),
        magnetic_field_covariance: [0.0; 9],
    })
}

/// Replays `readings` (read from `path`, named in errors); returns the
/// report, the track and the localizer (its learned map, for SLAM).
pub fn replay(
    path: &Path,
    readings: &[SurveyReading],
    req: &ReplayRequest,
) -> Result<(ReplayReport, Vec<TrackRow>, Box<dyn Localizer>)> {
    let first = readings
        .first()
        .ok_or_else(|| Error::invalid(path, "(rows)", "no readings to replay"))?;
    let odom_of = |i: usize, r: &SurveyReading| odometry_of(path, req.pose, i, r);
    let initial = req.initial.unwrap_or(first.pose);
    let odom0 = odom_of(0, first)?;
    let to_map = initial.compose(&odom0.inverse());
    let domain = match req.domain {
        Some(d) => d,
        None => {
            let poses = readings
                .iter()
                .enumerate()
                .map(|(i, r)| Ok(to_map.compose(&odom_of(i, r)?)))
                .collect::<Result<Vec<Pose2>>>()?;
            track_domain(initial, &poses)
        }
    };
    let (mut localizer, method) = localizer_for(req, initial, domain)?;
    let mut rows = Vec::with_capacity(readings.len());
    let mut without_xy = 0;
    for (i, r) in readings.iter().enumerate() {
        let t = (r.time * 1e9).round().max(0.0) as u64;
        let odom = odom_of(i, r)?;
        localizer.update(&odometry(t, &odom));
        match r.field() {
            Some(b) => {
                let (s, c) = (-(r.pose.yaw + req.mount.yaw)).sin_cos();
                let sensor = Vector3::new(c * b.x - s * b.y, s * b.x + c * b.y, b.z);
                localizer.update(&magnetometer(t, sensor));
            }
            None => without_xy += 1,
        }
        let e = localizer.estimate();
        rows.push(TrackRow {
            time: r.time,
            estimate: e.pose,
            sigma: e.position_sigma(),
            dead_reckoning: to_map.compose(&odom),
            truth: r.truth.map(|t| t.pose),
        });
    }
    let distance = rows
        .windows(2)
        .map(|w| match (w[0].truth, w[1].truth) {
            (Some(a), Some(b)) => a.distance(&b),
            _ => w[0].dead_reckoning.distance(&w[1].dead_reckoning),
        })
        .sum();
    let n = localizer.filter_updates();
    let report = ReplayReport {
        method: method.name().into(),
        rows: rows.len(),
        without_xy,
        distance_m: distance,
        updates: n,
        relocalizations: localizer.relocalizations(),
        challenges: localizer.challenges().to_vec(),
        field_bias_ut: localizer.field_bias().map(Into::into),
        update_ms: (n > 0).then(|| localizer.filter_update_time().as_secs_f64() * 1e3 / n as f64),
        score: score(&rows),
        domain,
    };
    Ok((report, rows, localizer))
}

/// The odometry pose of row `i` (`r`) of `path`, as `source` takes it.
fn odometry_of(path: &Path, source: PoseSource, i: usize, r: &SurveyReading) -> Result<Pose2> {
    match source {
        PoseSource::Odometry => Ok(r.pose),
        PoseSource::Estimate => r.odom.ok_or_else(|| {
            Error::invalid(
                path,
                format!("line {}, column odom_x", i + 2),
                "no odometry: the file needs odom_x, odom_y, odom_heading (or --pose odometry to take x, y, heading as the odometry)",
            )
        }),
    }
}

/// The box of the dead-reckoned track `poses` and the start, with
/// [`DOMAIN_MARGIN`] on every side.
fn track_domain(initial: Pose2, poses: &[Pose2]) -> Bounds {
    let mut b = Bounds {
        min_x: initial.x,
        min_y: initial.y,
        max_x: initial.x,
        max_y: initial.y,
    };
    for p in poses {
        b.min_x = b.min_x.min(p.x);
        b.min_y = b.min_y.min(p.y);
        b.max_x = b.max_x.max(p.x);
        b.max_y = b.max_y.max(p.y);
    }
    Bounds {
        min_x: b.min_x - DOMAIN_MARGIN,
        min_y: b.min_y - DOMAIN_MARGIN,
        max_x: b.max_x + DOMAIN_MARGIN,
        max_y: b.max_y + DOMAIN_MARGIN,
    }
}

/// The localizer `req` asks for, started at `initial` over `domain`, the
/// readings' calibration taken as already applied; and which it is.
fn localizer_for(
    req: &ReplayRequest,
    initial: Pose2,
    domain: Bounds,
) -> Result<(Box<dyn Localizer>, LocalizerKind)> {
    let mut params: AmclParams = req.config.amcl.clone();
    (
        params.initial_pose_x,
        params.initial_pose_y,
        params.initial_pose_a,
    ) = (initial.x, initial.y, initial.yaw);
    let mut config = req.config.clone();
    if let Some(m) = config.magnetic.as_mut() {
        m.calibration = Some(Calibration::default());
    }
    if let Some(s) = config.slam.as_mut() {
        s.calibration = Some(Calibration::default());
    }
    // The magnetic filter draws its particles from the map, not a grid; the
    // grid is only its floor plan (none: one free cell).
    let open = OccupancyGrid::new(1, 1, 0.05, initial.x, initial.y, FREE)?;
    let setup = Setup {
        grid: req.floor_plan.unwrap_or(&open),
        mag_mount: req.mount,
        base: req.base,
        calibration: Calibration::default(),
        domain,
    };
    let localizer =
        crate::services::localize::factory::create_configured(&config, &params, req.seed, &setup)?;
    Ok((localizer, config.method))
}

/// The score of the rows that have the truth (`None` if none has).
fn score(rows: &[TrackRow]) -> Option<ReplayScore> {
    let mut lock = LockTracker::new(LOCK_RADIUS);
    let (mut sq, mut dr_sq, mut n, mut distance) = (0.0, 0.0, 0usize, 0.0);
    let mut last: Option<(Pose2, f64, f64)> = None;
    let mut prev_truth: Option<Pose2> = None;
    for r in rows {
        let Some(t) = r.truth else { continue };
        if let Some(p) = prev_truth {
            distance += p.distance(&t);
        }
        prev_truth = Some(t);
        let e = r.estimate.distance(&t);
        let d = r.dead_reckoning.distance(&t);
        sq += e * e;
        dr_sq += d * d;
        n += 1;
        lock.push(r.time, distance, e, r.sigma);
        last = Some((t, e, d));
    }
    let (_, final_error_m, dead_reckoning_final_m) = last?;
    Some(ReplayScore {
        rmse_m: (sq / n as f64).sqrt(),
        dead_reckoning_rmse_m: (dr_sq / n as f64).sqrt(),
        final_error_m,
        dead_reckoning_final_m,
        lock: lock.stats(),
    })
}

/// Writes the track as CSV (whole or not at all, never a NaN): `time, x, y, heading,
/// sigma` (the estimate), `dr_x, dr_y, dr_heading` (dead reckoning in the
/// map) and `true_x, true_y, true_heading, error` when known.
pub fn write_track(path: &Path, rows: &[TrackRow]) -> Result<()> {
    let mut s = String::from(
        "time,x,y,heading,sigma,dr_x,dr_y,dr_heading,true_x,true_y,true_heading,error\n",
    );
    for r in rows {
        let (e, d) = (r.estimate, r.dead_reckoning);
        let _ = write!(
            s,
            "{},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}",
            r.time, e.x, e.y, e.yaw, r.sigma, d.x, d.y, d.yaw
        );
        match r.truth {
            Some(t) => {
                let _ = writeln!(
                    s,
                    ",{:.5},{:.5},{:.5},{:.5}",
                    t.x,
                    t.y,
                    t.yaw,
                    e.distance(&t)
                );
            }
            None => s.push_str(",,,,\n"),
        }
    }
    crate::base::error::write_numbers(path, &s)
}

impl ReplayReport {
    /// A few lines for the terminal.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{}: {} rows ({} without x/y), {:.1} m, {} filter updates",
            self.method, self.rows, self.without_xy, self.distance_m, self.updates
        );
        if let Some(ms) = self.update_ms {
            let _ = write!(s, " ({ms:.3} ms each)");
        }
        if !self.challenges.is_empty() {
            let _ = write!(
                s,
                "; the lost test fired {} time(s), a fresh cloud replaced the held one {} time(s)",
                self.challenges.len(),
                self.relocalizations
            );
        }
        for r in &self.challenges {
            let _ = write!(s, "\n  {}", r.describe());
        }
        if let Some([x, y, z]) = self.field_bias_ut {
            let _ = write!(
                s,
                "\n  residual offset estimated {x:+.3} / {y:+.3} / {z:+.3} µT (sensor x / y / z)"
            );
        }
        match &self.score {
            Some(sc) => {
                let _ = write!(
                    s,
                    "\n  RMSE {:.3} m (dead reckoning {:.3} m), final error {:.3} m (dead reckoning {:.3} m)",
                    sc.rmse_m,
                    sc.dead_reckoning_rmse_m,
                    sc.final_error_m,
                    sc.dead_reckoning_final_m
                );
                let l = &sc.lock;
                match (l.lock_time_s, l.lock_distance_m) {
                    (Some(t), Some(d)) => {
                        let _ = write!(
                            s,
                            "\n  locked within {} m at {t:.1} s after {d:.2} m of travel (RMSE after {:.3} m)",
                            l.radius_m,
                            l.rmse_after_lock_m.unwrap_or(0.0)
                        );
                    }
                    _ => {
                        let _ = write!(s, "\n  not within {} m at the end", l.radius_m);
                    }
                }
                if l.longest_false_lock_s > 0.0 {
                    let _ = write!(s, "; longest false lock {:.1} s", l.longest_false_lock_s);
                }
            }
            None => s.push_str("\n  (no true_* columns: no score)"),
        }
        s
    }
}
