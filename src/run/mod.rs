//! The run layer: scenario files, the robot a run drives (the twin, a link,
//! a recording), the runner that steps it and its services, what observers
//! see, reports, logs and figures, and the applications built on runs —
//! surveys, sweeps, studies, offline maps and localization.

pub mod batch; // navtwin run --jobs: scenarios with overrides on a pool of workers
pub mod figures; // figures (PNG, plotters)
pub mod fleet; // [[robots]]: a fleet's run in one world
pub mod fleet_report; // what a fleet's run adds to the report
pub mod inflation_flag; // --inflation robot|RADIUS parsed
pub mod initial_pose; // --initial x,y,yaw parsed
pub mod link; // what a link to a remote robot did, for the report
pub mod localize; // navtwin localize: a readings file through a localizer, scored
pub mod localize_config; // navtwin localize flags: their rules and the config they make
pub mod log; // --log DIR: the message streams as CSV
pub mod magmap; // navtwin magmap: fit, predict and score a field map
pub mod magmap_flags; // navtwin magmap flags: their rules
pub mod observe; // what observers of a run see
pub mod odometry_tally; // messages counted, odometry's distance
pub mod plan; // navtwin plan: a planning request and the comparison table
pub mod preflight; // a scenario checked against its world and robot
pub mod report; // the JSON run report
pub mod robot; // the robot a run drives: the twin, a link, a recording
pub mod runner; // the stepping loop
pub mod scenario; // scenario files
pub mod study; // the planner, map and magnetic-localization studies
pub mod summary_figure; // a run's --png on its world
pub mod survey; // navtwin survey and survey calibrate
pub mod sweep; // parameter sweeps: product, workers, shards, CSV
pub mod timeline; // what a timeline action does to the services and the world
pub mod track; // the run's track for figures
