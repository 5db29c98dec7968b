//! The studies: many runs or fits, their tables and figures.

pub mod fleet_survey; // a fleet's cooperative survey against its size
pub mod magmap; // map models against training size (the thesis's Figures 48–50)
pub mod magnetic; // navtwin localize --study: tracking, kidnapped, fusion, SLAM
pub mod planners; // random-pair planner study (the thesis's Figures 43–47)
