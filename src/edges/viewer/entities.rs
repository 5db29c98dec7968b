//! The entity paths of a recording, in one place so the recorder, the
//! blueprint, the README and the tests agree. Map-frame entities sit under
//! the [`MAP_ROOTS`]; time series under `series/`; events under `events`.

/// Walls and static solids as outlines.
pub const WALLS: &str = "world/walls";
/// Obstacles placed by the timeline, one child per name.
pub const OBSTACLES: &str = "world/obstacles";
/// The occupancy grid (0.05 m) as an image.
pub const GRID: &str = "world/grid";
/// Named places with their names.
pub const LANDMARKS: &str = "world/landmarks";
/// The footprint at the true pose (ground truth: for display only).
pub const TRUTH: &str = "robot/truth";
/// The footprint at the firmware odometry pose (put in the map through the start).
pub const ODOM: &str = "robot/odom";
/// The footprint at the localizer's estimate.
pub const ESTIMATE: &str = "robot/estimate";
/// The LiDAR returns placed from the true pose (what is there).
pub const SCAN_TRUTH: &str = "lidar/scan/truth";
/// The LiDAR returns placed from the estimated pose (what the robot believes).
pub const SCAN_ESTIMATE: &str = "lidar/scan/estimate";
/// The planned path.
pub const PLAN_PATH: &str = "plan/path";
/// The path's corners (the rotate-then-drive waypoints).
pub const PLAN_CORNERS: &str = "plan/corners";
/// The cells the search expanded.
pub const PLAN_EXPANDED: &str = "plan/expanded";
/// The waypoint or look-ahead point being driven to.
pub const PLAN_TARGET: &str = "plan/target";
/// AMCL's particles, subsampled.
pub const PARTICLES: &str = "localization/particles";
/// The estimate's 2σ position ellipse.
pub const COVARIANCE: &str = "localization/covariance";
/// The true field magnitude at the magnetometer height, as an image.
pub const FIELD_MAGNITUDE: &str = "field/magnitude";
/// Each magnetometer reading as a point at the estimated sensor position,
/// coloured by |B|, in pieces of 10 s (`field/readings/<n>`).
pub const FIELD_READINGS: &str = "field/readings";
/// The online GP map's mean |B|, µT, as an image on the grid's free cells
/// (logged at each solve, at most every 30 s of simulated time).
pub const FIELD_GP_MEAN: &str = "field/gp_mean";
/// The online GP map's standard deviation (RMS over the axes), µT, as an image.
pub const FIELD_GP_STD: &str = "field/gp_std";
/// The root of the time series.
pub const SERIES_ROOT: &str = "series";
/// Wheel speeds as reported in `/joint_states` (left, right), rad/s, 10 Hz.
pub const SERIES_WHEELS: &str = "series/wheels";
/// Velocity commands sent on `/cmd_vel` (linear m/s, angular rad/s), at
/// each change and at 10 Hz while one holds.
pub const SERIES_COMMAND: &str = "series/cmd_vel";
/// Position (m) and heading (rad) error of the estimate against the truth, 10 Hz.
pub const SERIES_ERROR: &str = "series/error";
/// Magnetometer components (bx, by, bz) in the sensor frame, µT, 10 Hz.
pub const SERIES_FIELD: &str = "series/field";
/// Navigation events, expectations and the verdict.
pub const EVENTS: &str = "events";

/// The map-frame roots: each carries the flip from the map's y-up to the 2D
/// view's y-down.
pub const MAP_ROOTS: [&str; 6] = ["world", "robot", "lidar", "plan", "localization", "field"];
