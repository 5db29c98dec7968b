//! The evaluation layer: a run against the truth, apart from the services —
//! the robot's true state, the localization error and lock, odometry drift
//! and braking, the true figures of each goal, the maps' scores, the true
//! field's answer to field goals, the mission report and the expectations a
//! scenario passes or fails. It sees the simulator and the services both,
//! and exists only where a truth does (the twin, a served twin's truth
//! topic, a recording's).

pub mod coverage; // how much of the free floor a survey's readings truly came near
pub mod drive_metrics; // odometry drift, braking, update rate against the truth
pub mod evaluation; // the run's truth figures, filled into the report
pub mod expect; // the navigation expectations
pub mod ground_truth; // the robot's true state, from the twin, a truth topic or a recording
pub mod lock; // when a localizer locks on, and its false locks
pub mod map_score; // a field map's error per axis against a reference
pub mod oracle; // the true field's answer to field goals on it
pub mod report; // the mission report: the services' outcome and the truth figures
pub mod survey_expect; // the survey's and field goals' expectations
