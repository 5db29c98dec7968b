//! Magnetic surveys: the driving services (random walk, lawnmower), the
//! readings they take (calibrated, pose ⊕ mount, map frame), online mapping
//! and the `[survey]` and `[mapping]` sections.
//!
//! They see only messages (the localizer's estimate, `/scan`,
//! `/magnetic_field`), never the truth: the recorder that adds the true
//! pose to the survey file is the run's (`crate::run::survey::recorder`),
//! the map's score the evaluation's (`crate::eval::map_score`).

pub mod lawnmower; // boustrophedon lanes driven by the navigator
pub mod online; // the streaming GP map fed while driving
pub mod random_walk; // straight lines, random turns at obstacles
pub mod reading; // message → survey row: calibrate, pose ⊕ mount, map frame
pub mod spec; // the [survey] and [mapping] sections

use serde::Serialize;

use crate::base::pose::Pose2;
use crate::msg::{LaserScan, Time, Twist};
use crate::robot::RobotModel;
use crate::services::control::mode::Mode;
use crate::services::control::navigator::{Navigator, NavigatorConfig};
use crate::world::World;
use crate::world::grid::OccupancyGrid;
use lawnmower::Lawnmower;
use random_walk::RandomWalk;
use spec::{SurveyMode, SurveySpec};

/// Clearance kept around the robot's circumscribed circle by the random
/// walk, m: the LiDAR's 2σ range error near 0.3 m (15 mm) with a margin.
pub const WALK_CLEARANCE_MARGIN: f64 = 0.05;

/// The survey service of `spec` for a robot starting at `start`: the random
/// walk draws its turns from `seed`; the lawnmower plans on `grid` (the
/// navigator's, inflated) with a navigator like the goals' (`config`) at the
/// survey's speed.
pub fn build(
    spec: &SurveySpec,
    start: Pose2,
    seed: u64,
    world: &World,
    robot: &RobotModel,
    grid: &OccupancyGrid,
    config: &NavigatorConfig,
) -> Survey {
    let scan_mount = (robot.scan_mount.x, robot.scan_mount.y);
    match spec.mode {
        SurveyMode::RandomWalk => Survey::random_walk(
            RandomWalk::new(
                spec.speed,
                spec.min_turn_deg.to_radians(),
                robot.footprint.circumscribed_radius() + WALK_CLEARANCE_MARGIN,
                config.obstacle_stop.clone(),
                config.half_width,
                scan_mount,
                seed,
            ),
            spec.duration,
        ),
        SurveyMode::Lawnmower => {
            let area = spec.area_or(world.bounds);
            let mut config = config.clone();
            config.rotate_then_drive.speed = spec.speed;
            config.pure_pursuit.speed = spec.speed;
            let navigator = Navigator::new(grid.clone(), config, Mode::Auto);
            // A fleet's robot keeps to its part of the floor.
            let grid = spec.region.as_ref().unwrap_or(grid);
            let runs = lawnmower::order(
                grid,
                (start.x, start.y),
                lawnmower::lanes(grid, &area, spec.lane_spacing, spec.margin, spec.crosshatch),
            );
            Survey::lawnmower(Lawnmower::new(navigator, runs), spec.duration)
        }
    }
}

/// Which survey drives.
enum Driver {
    RandomWalk(Box<RandomWalk>),
    Lawnmower(Box<Lawnmower>),
}

/// The survey service: drives until its lanes are done or its time is up.
pub struct Survey {
    driver: Driver,
    mode: SurveyMode,
    until: Option<f64>,
    finished_at: Option<f64>,
}

/// What the report says of the survey drive.
#[derive(Debug, Clone, Serialize)]
pub struct SurveyReport {
    /// `random_walk` or `lawnmower`.
    pub mode: &'static str,
    /// When the survey ended, s (`None`: still going at the end of the run).
    pub finished_at_s: Option<f64>,
    /// Random walk: turns made.
    pub turns: Option<usize>,
    /// Lawnmower: runs driven end to end.
    pub runs_done: Option<usize>,
    /// Lawnmower: runs skipped (a goal not reached).
    pub runs_skipped: Option<usize>,
    /// Lawnmower: runs planned.
    pub runs: Option<usize>,
}

impl Survey {
    /// A random-walk survey, ending at `until` seconds if given.
    pub fn random_walk(walk: RandomWalk, until: Option<f64>) -> Survey {
        Survey {
            driver: Driver::RandomWalk(Box::new(walk)),
            mode: SurveyMode::RandomWalk,
            until,
            finished_at: None,
        }
    }

    /// A lawnmower survey, ending when its runs are done or at `until`.
    pub fn lawnmower(mower: Lawnmower, until: Option<f64>) -> Survey {
        Survey {
            driver: Driver::Lawnmower(Box::new(mower)),
            mode: SurveyMode::Lawnmower,
            until,
            finished_at: None,
        }
    }

    /// Whether the survey is over.
    pub fn finished(&self) -> bool {
        self.finished_at.is_some()
    }

    /// The lawnmower's navigator (its plans and target), for display.
    pub fn navigator(&self) -> Option<&Navigator> {
        match &self.driver {
            Driver::Lawnmower(m) => Some(m.navigator()),
            Driver::RandomWalk(_) => None,
        }
    }

    /// One control tick; `None` once the survey is over (it ends now if
    /// its time is up or its lanes are done).
    pub fn update(
        &mut self,
        now: Time,
        pose: &Pose2,
        scan: Option<&LaserScan>,
        scan_mount: (f64, f64),
    ) -> Option<Twist> {
        if self.finished_at.is_some() {
            return None;
        }
        let over = self.until.is_some_and(|t| now.seconds() >= t)
            || matches!(&self.driver, Driver::Lawnmower(m) if m.finished());
        if over {
            self.finished_at = Some(now.seconds());
            return None;
        }
        Some(match &mut self.driver {
            Driver::RandomWalk(w) => w.update(pose, scan),
            Driver::Lawnmower(m) => m.update(now, pose, scan, scan_mount),
        })
    }

    /// The survey's figures.
    pub fn report(&self) -> SurveyReport {
        let (turns, progress) = match &self.driver {
            Driver::RandomWalk(w) => (Some(w.turns()), None),
            Driver::Lawnmower(m) => (None, Some(m.progress())),
        };
        SurveyReport {
            mode: self.mode.name(),
            finished_at_s: self.finished_at,
            turns,
            runs_done: progress.map(|p| p.0),
            runs_skipped: progress.map(|p| p.1),
            runs: progress.map(|p| p.2),
        }
    }
}
