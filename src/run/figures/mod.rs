//! Figures (PNG, plotters) and, later, Rerun logging: what a person looks at.

pub mod chart;
pub mod field_figure;
pub mod figure;
pub mod plan_figure;
pub mod run_figure;
pub mod track_figure;
