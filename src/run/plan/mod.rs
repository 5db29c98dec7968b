//! `navtwin plan`: a planning request as the command line makes it and the
//! comparison of the planners on it.

pub mod compare; // the planner comparison table
pub mod request; // a planning request: load, resolve goals, compare
