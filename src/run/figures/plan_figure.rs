//! The thesis's planner figure: the map, the expanded cells shaded, the path
//! and its corners, one panel per algorithm.

use plotters::prelude::*;
use std::path::Path;

use crate::base::error::Result;
use crate::run::figures::figure::{draw_error, draw_grid, fill_cells, map_chart, render_png};
use crate::run::plan::compare::Compared;
use crate::world::grid::OccupancyGrid;

/// Colour of expanded cells.
const EXPANDED: RGBColor = RGBColor(170, 205, 240);
/// Colour of the path.
const PATH: RGBColor = RGBColor(220, 40, 40);

/// Draws one panel per compared plan into `path`.
pub fn draw(path: &Path, grid: &OccupancyGrid, plans: &[Compared]) -> Result<()> {
    let columns = plans.len().clamp(1, 2);
    let rows = plans.len().div_ceil(columns).max(1);
    let panel_w = 560u32;
    let aspect = grid.height() as f64 / grid.width().max(1) as f64;
    let panel_h = (panel_w as f64 * aspect) as u32 + 60;
    render_png(
        path,
        (panel_w * columns as u32, panel_h * rows as u32),
        |root| {
            let panels = root.split_evenly((rows, columns));
            for (panel, compared) in panels.iter().zip(plans) {
                let s = &compared.summary;
                let caption = format!(
                    "{}: {:.2} m, {} expanded, {:.0} µs, {:.0} KiB",
                    s.algorithm, s.length_m, s.expanded, s.time_us, s.memory_kib
                );
                let mut chart = map_chart(panel, grid, &caption)?;
                fill_cells(
                    &mut chart,
                    grid,
                    compared.expanded_cells.iter().map(|&c| (c, EXPANDED)),
                )?;
                draw_grid(&mut chart, grid)?;
                chart
                    .draw_series(LineSeries::new(
                        compared.plan.points.iter().copied(),
                        PATH.stroke_width(2),
                    ))
                    .map_err(|e| draw_error(e.to_string()))?;
                chart
                    .draw_series(
                        s.corner_points
                            .iter()
                            .map(|&p| Circle::new(p, 4, BLACK.filled())),
                    )
                    .map_err(|e| draw_error(e.to_string()))?;
            }
            Ok(())
        },
    )
}
