//! Plain x–y charts (scatter and line series with a legend, optionally with
//! error bars) for studies.

use plotters::prelude::*;
use std::path::Path;

use crate::base::error::Result;
use crate::run::figures::figure::{draw_error, draw_legend, palette, render_png};

/// One named series of points.
pub struct Series {
    /// Legend name.
    pub name: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Draw as a line through the points instead of markers.
    pub line: bool,
}

fn span(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad)..(hi + pad)
}

/// The size of every x–y chart, pixels.
pub const XY_CHART_SIZE: (u32, u32) = (900, 600);

/// Draws the series as an x–y chart into `path` (PNG).
pub fn xy_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    xy_chart_with_errors(path, title, x_label, y_label, series, &[])
}

/// A tick label without trailing zeros: 2000, 0.05, 1.5.
fn tick(v: f64) -> String {
    let s = format!("{v:.3}");
    match s.trim_end_matches('0').trim_end_matches('.') {
        "-0" => "0".to_string(),
        t => t.to_string(),
    }
}

/// Draws the series as an x–y chart into `path` (PNG), with an error bar of
/// ± `errors[i][k]` about point `k` of series `i` (e.g. mean ± std) where
/// given; series beyond `errors` have none.
pub fn xy_chart_with_errors(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    errors: &[Vec<f64>],
) -> Result<()> {
    let bar = |i: usize, k: usize| errors.get(i).and_then(|e| e.get(k)).copied();
    let xs = span(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let ys = span(series.iter().enumerate().flat_map(|(i, s)| {
        s.points.iter().enumerate().flat_map(move |(k, p)| {
            let e = bar(i, k).unwrap_or(0.0);
            [p.1 - e, p.1 + e]
        })
    }));
    let cap = (xs.end - xs.start) * 0.006;
    render_png(path, XY_CHART_SIZE, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(xs, ys)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|v| tick(*v))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(draw_error)?;
        for (i, s) in series.iter().enumerate() {
            let colour = palette(i);
            let drawn = if s.line {
                chart.draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    colour.stroke_width(2),
                ))
            } else {
                chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 2, colour.filled())))
            };
            drawn
                .map_err(|e| draw_error(e.to_string()))?
                .label(s.name.clone())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 4), (x + 12, y + 4)], colour.filled())
                });
            let bars = s.points.iter().enumerate().filter_map(|(k, &(x, y))| {
                let e = bar(i, k)?;
                Some([
                    vec![(x, y - e), (x, y + e)],
                    vec![(x - cap, y - e), (x + cap, y - e)],
                    vec![(x - cap, y + e), (x + cap, y + e)],
                ])
            });
            chart
                .draw_series(
                    bars.flatten()
                        .map(|segment| PathElement::new(segment, colour.stroke_width(1))),
                )
                .map_err(|e| draw_error(e.to_string()))?;
            if s.line && errors.get(i).is_some() {
                // Mark the points a line with error bars goes through.
                chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(|e| draw_error(e.to_string()))?;
            }
        }
        draw_legend(&mut chart)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_drop_trailing_zeros() {
        assert_eq!(tick(2000.0), "2000");
        assert_eq!(tick(0.05), "0.05");
        assert_eq!(tick(1.5), "1.5");
        assert_eq!(tick(-0.0001), "0");
        assert_eq!(tick(-2.25), "-2.25");
    }
}
