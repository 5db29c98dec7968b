//! The figure of `navtwin localize --png`: the truth, the dead reckoning and
//! the estimate over the field map's |B| (viridis, named in the caption),
//! and beside it the position error of both against time.

use plotters::prelude::*;
use std::path::Path;

use crate::base::error::Result;
use crate::run::figures::field_figure::viridis;
use crate::run::figures::figure::palette;
use crate::run::figures::figure::{
    draw_error, draw_legend, error_panel, extent_chart, labelled_line, render_png,
};
use crate::run::localize::TrackRow;

/// Picks one trajectory's point out of a track row.
type Pick = fn(&TrackRow) -> Option<(f64, f64)>;

/// The box holding every track and map point (the unit square when there
/// are none).
fn extent(map: &[((f64, f64), f64)], rows: &[TrackRow]) -> ((f64, f64), (f64, f64)) {
    let points = rows
        .iter()
        .flat_map(|r| [r.estimate, r.dead_reckoning].into_iter().chain(r.truth))
        .map(|p| (p.x, p.y))
        .chain(map.iter().map(|m| m.0));
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for (x, y) in points {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    if !lo.0.is_finite() {
        (lo, hi) = ((0.0, 0.0), (1.0, 1.0));
    }
    (lo, hi)
}

/// Draws `rows` over the map cells `(x, y, |B|)` (cell size `step`, m) into `path`.
pub fn draw(
    path: &Path,
    title: &str,
    map: &[((f64, f64), f64)],
    step: f64,
    rows: &[TrackRow],
) -> Result<()> {
    let (lo, hi) = extent(map, rows);
    let pad = 0.2;
    let (xs, ys) = (lo.0 - pad..hi.0 + pad, lo.1 - pad..hi.1 + pad);
    let map_w = 640u32;
    let map_h = ((ys.end - ys.start) / (xs.end - xs.start) * map_w as f64) as u32 + 60;
    let (b_lo, b_hi) = map
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| {
            (a.min(m.1), b.max(m.1))
        });
    render_png(path, (map_w * 2, map_h.clamp(420, 1400)), |root| {
        let (left, right) = root.split_horizontally(map_w);
        let caption = if map.is_empty() {
            format!("{title}: trajectories")
        } else {
            format!("{title}: trajectories over |B| {b_lo:.0}–{b_hi:.0} µT")
        };
        let mut chart = extent_chart(&left, xs, ys, &caption)?;
        let err = |e: DrawingAreaErrorKind<_>| draw_error(e.to_string());
        let span = (b_hi - b_lo).max(1e-9);
        let h = step / 2.0;
        chart
            .draw_series(map.iter().map(|&((x, y), b)| {
                Rectangle::new(
                    [(x - h, y - h), (x + h, y + h)],
                    viridis((b - b_lo) / span).mix(0.55).filled(),
                )
            }))
            .map_err(err)?;
        let lines: [(&str, Pick); 3] = [
            ("truth", |r| r.truth.map(|t| (t.x, t.y))),
            ("dead reckoning", |r| {
                Some((r.dead_reckoning.x, r.dead_reckoning.y))
            }),
            ("estimate", |r| Some((r.estimate.x, r.estimate.y))),
        ];
        for (i, (name, pick)) in lines.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows.iter().filter_map(pick).collect();
            if !pts.is_empty() {
                labelled_line(&mut chart, pts, palette(i + 2), name)?;
            }
        }
        draw_legend(&mut chart)?;

        let errors = |f: fn(&TrackRow) -> Pose| -> Vec<(f64, f64)> {
            rows.iter()
                .filter_map(|r| r.truth.map(|t| (r.time, f(r).distance(&t))))
                .collect()
        };
        type Pose = crate::base::pose::Pose2;
        let dead = errors(|r| r.dead_reckoning);
        let est = errors(|r| r.estimate);
        let t0 = rows.first().map_or(0.0, |r| r.time);
        let t1 = rows.last().map_or(1.0, |r| r.time).max(t0 + 1e-3);
        error_panel(
            &right,
            (t0, t1),
            vec![("dead reckoning", dead), ("estimate", est)],
        )
    })
}
