//! The magnetic map figure (the thesis's Figures 34 and 36): for each axis
//! and for |B|, the readings as coloured points ("data collected"), the
//! predicted mean over the map ("extrapolated field") and the predictive
//! standard deviation. Colours run from dark blue (low) to yellow (high)
//! (viridis); the data and the field of a row share one scale, named in the
//! captions.

use plotters::prelude::*;
use std::path::Path;

use crate::base::error::Result;
use crate::run::figures::figure::{XyChart, draw_error, draw_grid, extent_chart, render_png};
use crate::run::magmap::FieldMap;
use crate::services::magmap::readings::SurveyReading;

/// Viridis at five stops, interpolated linearly.
const VIRIDIS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// The colour of `t` in [0, 1] (clamped) on the viridis scale.
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The range of finite values (a unit range around a constant).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// One row of the figure: a component's readings, mean and standard deviation.
struct Component {
    name: &'static str,
    data: Vec<((f64, f64), f64)>,
    mean: Vec<f64>,
    std: Vec<f64>,
}

fn components(readings: &[SurveyReading], map: &FieldMap) -> Vec<Component> {
    let pred = &map.prediction;
    let mut rows: Vec<Component> = ["Bx", "By", "Bz"]
        .iter()
        .enumerate()
        .map(|(c, name)| Component {
            name,
            data: readings
                .iter()
                .filter_map(|r| {
                    let v = [r.bx, r.by, Some(r.bz)][c]?;
                    Some(((r.sensor.x, r.sensor.y), v))
                })
                .collect(),
            mean: pred.mean.iter().map(|m| m[c]).collect(),
            std: pred.variance.iter().map(|v| v[c].sqrt()).collect(),
        })
        .collect();
    let (mean, std) = (0..pred.mean.len()).map(|i| pred.magnitude(i)).unzip();
    rows.push(Component {
        name: "|B|",
        data: readings
            .iter()
            .filter_map(|r| Some(((r.sensor.x, r.sensor.y), r.field()?.norm())))
            .collect(),
        mean,
        std,
    });
    rows
}

/// Draws values at the map's points: grid cells as filled squares, other
/// points as dots.
fn draw_values<'a, 'b: 'a>(
    chart: &mut XyChart<'a, 'b>,
    map: &FieldMap,
    values: &[f64],
    (lo, hi): (f64, f64),
) -> Result<()> {
    let colour = |v: f64| viridis((v - lo) / (hi - lo));
    let drawn = match &map.grid {
        Some(grid) => {
            let h = 0.5 * grid.resolution();
            chart.draw_series(map.points.iter().zip(values).map(|(p, &v)| {
                Rectangle::new([(p.x - h, p.y - h), (p.x + h, p.y + h)], colour(v).filled())
            }))
        }
        None => chart.draw_series(
            map.points
                .iter()
                .zip(values)
                .map(|(p, &v)| Circle::new((p.x, p.y), 3, colour(v).filled())),
        ),
    };
    drawn.map_err(|e| draw_error(e.to_string()))?;
    if let Some(grid) = &map.grid {
        draw_grid(chart, grid)?;
    }
    Ok(())
}

/// Draws the figure for `readings` and the predicted `map` of `model` into
/// `path` (PNG).
pub fn draw(path: &Path, model: &str, readings: &[SurveyReading], map: &FieldMap) -> Result<()> {
    let rows = components(readings, map);
    let (xs, ys) = match &map.grid {
        Some(g) => crate::run::figures::figure::grid_extent(g),
        None => {
            let pts = map
                .points
                .iter()
                .map(|p| (p.x, p.y))
                .chain(readings.iter().map(|r| (r.sensor.x, r.sensor.y)));
            let (xs, ys): (Vec<f64>, Vec<f64>) = pts.unzip();
            let (x0, x1) = range(xs.into_iter());
            let (y0, y1) = range(ys.into_iter());
            (x0 - 0.1..x1 + 0.1, y0 - 0.1..y1 + 0.1)
        }
    };
    let panel_w = 520u32;
    let aspect = (ys.end - ys.start) / (xs.end - xs.start).max(1e-9);
    let panel_h = ((panel_w as f64 - 50.0) * aspect) as u32 + 70;
    render_png(path, (3 * panel_w, panel_h * rows.len() as u32), |root| {
        let panels = root.split_evenly((rows.len(), 3));
        for (k, row) in rows.iter().enumerate() {
            let scale = range(row.data.iter().map(|d| d.1).chain(row.mean.iter().copied()));
            let (lo, hi) = scale;
            let mut data = extent_chart(
                &panels[3 * k],
                xs.clone(),
                ys.clone(),
                &format!("{}: data collected ({lo:.1} … {hi:.1} µT)", row.name),
            )?;
            if let Some(grid) = &map.grid {
                draw_grid(&mut data, grid)?;
            }
            data.draw_series(
                row.data
                    .iter()
                    .map(|&(p, v)| Circle::new(p, 2, viridis((v - lo) / (hi - lo)).filled())),
            )
            .map_err(|e| draw_error(e.to_string()))?;
            let mut field = extent_chart(
                &panels[3 * k + 1],
                xs.clone(),
                ys.clone(),
                &format!("{}: extrapolated field, {model}", row.name),
            )?;
            draw_values(&mut field, map, &row.mean, scale)?;
            let (_, smax) = range(row.std.iter().copied().chain([0.0]));
            let mut sd = extent_chart(
                &panels[3 * k + 2],
                xs.clone(),
                ys.clone(),
                &format!("{}: predictive std (0 … {smax:.2} µT)", row.name),
            )?;
            draw_values(&mut sd, map, &row.std, (0.0, smax))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Half-way is the middle stop.
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
    }
}
