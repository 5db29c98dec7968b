//! The run summary figure (`navtwin run ... --png`): the map with the planned
//! path and its corners, the true, odometry and estimated trajectories and
//! the obstacle stops; beside it the position error against time.

use plotters::prelude::*;
use std::path::Path;

use crate::base::error::Result;
use crate::run::figures::figure::palette;
use crate::run::figures::figure::{
    draw_error, draw_grid, draw_legend, error_panel, grid_extent, labelled_line, map_chart,
    render_png,
};
use crate::run::report::Report;
use crate::run::track::{Recording, TrackSample};
use crate::world::grid::OccupancyGrid;

/// Picks one trajectory's point out of a track sample.
type Pick = fn(&TrackSample) -> Option<(f64, f64)>;

/// Draws the summary of one run into `path`.
pub fn draw(path: &Path, grid: &OccupancyGrid, report: &Report, run: &Recording) -> Result<()> {
    let (xs, ys) = grid_extent(grid);
    let map_w = 640u32;
    let map_h = ((ys.end - ys.start) / (xs.end - xs.start) * map_w as f64) as u32 + 60;
    render_png(path, (map_w * 2, map_h.max(420)), |root| {
        let (left, right) = root.split_horizontally(map_w);
        let mut chart = map_chart(&left, grid, &format!("{}: trajectories", report.scenario))?;
        draw_grid(&mut chart, grid)?;
        let err = |e: DrawingAreaErrorKind<_>| draw_error(e.to_string());
        if let Some(crate::services::mission::outcome::PlannedPath { points, corners }) = &run.plan
        {
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    RGBColor(160, 160, 160).stroke_width(3),
                ))
                .map_err(err)?
                .label("plan")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 14, y)], RGBColor(160, 160, 160)));
            chart
                .draw_series(corners.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))
                .map_err(err)?;
        }
        let tracks: [(&str, Pick); 3] = [
            ("truth", |s| s.truth.map(|t| (t.x, t.y))),
            ("odometry", |s| Some((s.odometry.x, s.odometry.y))),
            ("estimate", |s| s.estimate.map(|e| (e.x, e.y))),
        ];
        for (i, (name, pick)) in tracks.iter().enumerate() {
            let points: Vec<(f64, f64)> = run.track.iter().filter_map(pick).collect();
            if points.is_empty() {
                continue;
            }
            labelled_line(&mut chart, points, palette(i + 2), name)?;
        }
        let stops: Vec<f64> = report
            .mission
            .iter()
            .flat_map(|m| {
                m.events
                    .iter()
                    .filter(|e| {
                        matches!(
                            e.kind,
                            crate::services::control::event::EventKind::ObstacleStop { .. }
                        )
                    })
                    .map(|e| e.time)
            })
            .collect();
        let stop_points = stops.iter().filter_map(|&t| {
            run.track
                .iter()
                .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
                .map(|s| s.truth.map_or((s.odometry.x, s.odometry.y), |t| (t.x, t.y)))
        });
        chart
            .draw_series(stop_points.map(|p| Cross::new(p, 6, RED.stroke_width(2))))
            .map_err(err)?;
        draw_legend(&mut chart)?;

        let error = |f: &dyn Fn(&TrackSample) -> Option<f64>| -> Vec<(f64, f64)> {
            run.track
                .iter()
                .filter_map(|s| f(s).map(|e| (s.time, e)))
                .collect()
        };
        let odometry = error(&|s| s.truth.map(|t| s.odometry.distance(&t)));
        let estimate = error(&|s| s.estimate.zip(s.truth).map(|(e, t)| e.distance(&t)));
        let t_max = run.track.last().map_or(1.0, |s| s.time.max(1e-3));
        error_panel(
            &right,
            (0.0, t_max),
            vec![("odometry", odometry), ("estimate", estimate)],
        )
    })
}
