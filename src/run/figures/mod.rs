//! Figures (PNG, plotters): what a person looks at on paper. Rerun
//! recordings are the edges' (`crate::edges::viewer`).

pub mod chart;
pub mod field_figure;
pub mod figure;
pub mod plan_figure;
pub mod run_figure;
pub mod track_figure;
