//! A sweep's figures: each metric's mean ± std over the seeds against a
//! numeric axis, one line per combination of the other axes that vary (and
//! per metric when a figure shows several). The sweep file may name its
//! figures; without any, each metric gets one against the first numeric axis
//! that varies (`seed` aside), written as `<metric>.png`.

use std::path::Path;

use crate::base::error::Result;
use crate::run::figures::chart::{Series, xy_chart_with_errors};
use crate::run::sweep::FigureSpec;
use crate::run::sweep::csv::{Manifest, Row, Stats};

/// One line of a figure: its name and (x, mean, std) points, sorted by x.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Legend name.
    pub name: String,
    /// (axis value, mean, standard deviation).
    pub points: Vec<(f64, f64, f64)>,
}

/// Distinct values of kept axis `k` over the groups' keys.
fn distinct<'a>(keys: impl Iterator<Item = &'a Vec<String>>, k: usize) -> Vec<&'a str> {
    let mut seen: Vec<&str> = Vec::new();
    for key in keys {
        if !seen.contains(&key[k].as_str()) {
            seen.push(&key[k]);
        }
    }
    seen
}

/// The figures to draw: those the sweep named, or one a metric against the
/// first numeric axis (but `seed`) with two values or more in `rows`.
pub fn figures(manifest: &Manifest, rows: &[Row]) -> Vec<FigureSpec> {
    if !manifest.figures.is_empty() {
        return manifest.figures.clone();
    }
    let groups = manifest.groups(rows);
    let kept = manifest.kept_axes();
    let x = (0..kept.len()).find(|&k| {
        let values = distinct(groups.iter().map(|g| &g.key), k);
        values.len() > 1 && values.iter().all(|v| v.parse::<f64>().is_ok())
    });
    let Some(x) = x else {
        return Vec::new();
    };
    let x = &manifest.axes[kept[x]];
    manifest
        .metrics
        .iter()
        .chain(&manifest.timing)
        .map(|m| FigureSpec {
            x: x.clone(),
            y: vec![m.clone()],
            file: default_file(m),
            title: format!("{m} against {x}"),
            only: Vec::new(),
        })
        .collect()
}

/// The file of a metric's figure when the sweep names none.
fn default_file(metric: &str) -> String {
    format!("{metric}.png")
}

/// Every figure file a sweep with `manifest` may have written.
pub fn file_names(manifest: &Manifest) -> Vec<String> {
    if manifest.figures.is_empty() {
        manifest
            .metrics
            .iter()
            .chain(&manifest.timing)
            .map(|m| default_file(m))
            .collect()
    } else {
        manifest.figures.iter().map(|f| f.file.clone()).collect()
    }
}

/// The lines of `figure` over `rows`: mean ± std per parameter point.
pub fn lines(manifest: &Manifest, rows: &[Row], figure: &FigureSpec) -> Vec<Line> {
    let kept = manifest.kept_axes();
    let wanted = |key: &[String]| {
        figure.only.iter().all(|(axis, value)| {
            kept.iter()
                .position(|&i| &manifest.axes[i] == axis)
                .is_none_or(|k| &key[k] == value)
        })
    };
    let mut groups = manifest.groups(rows);
    groups.retain(|g| wanted(&g.key));
    let Some(x) = kept.iter().position(|&i| manifest.axes[i] == figure.x) else {
        return Vec::new();
    };
    let others: Vec<usize> = (0..kept.len())
        .filter(|&k| k != x && distinct(groups.iter().map(|g| &g.key), k).len() > 1)
        .collect();
    let mut lines: Vec<Line> = Vec::new();
    for metric in &figure.y {
        let Some(column) = manifest.column(metric) else {
            continue;
        };
        for g in &groups {
            let (Ok(xv), Some(st)) = (
                g.key[x].parse::<f64>(),
                Stats::of(g.rows.iter().map(|r| column.of(r))),
            ) else {
                continue;
            };
            let mut parts: Vec<String> = Vec::new();
            if figure.y.len() > 1 || others.is_empty() {
                parts.push(metric.clone());
            }
            parts.extend(
                others
                    .iter()
                    .map(|&k| format!("{}={}", manifest.axes[kept[k]], g.key[k])),
            );
            let name = parts.join(", ");
            let point = (xv, st.mean, st.std);
            match lines.iter_mut().find(|l| l.name == name) {
                Some(l) => l.points.push(point),
                None => lines.push(Line {
                    name,
                    points: vec![point],
                }),
            }
        }
    }
    for l in &mut lines {
        l.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    lines
}

/// Draws `lines` as mean ± std error bars into `path`.
pub fn draw(path: &Path, figure: &FigureSpec, lines: &[Line]) -> Result<()> {
    let series: Vec<Series> = lines
        .iter()
        .map(|l| Series {
            name: l.name.clone(),
            points: l.points.iter().map(|&(x, m, _)| (x, m)).collect(),
            line: true,
        })
        .collect();
    let errors: Vec<Vec<f64>> = lines
        .iter()
        .map(|l| l.points.iter().map(|p| p.2).collect())
        .collect();
    let y_label = match figure.y.as_slice() {
        [one] => format!("{one} (mean ± std over seeds)"),
        _ => "mean ± std over seeds".to_string(),
    };
    xy_chart_with_errors(path, &figure.title, &figure.x, &y_label, &series, &errors)
}

/// Writes every figure of the sweep that has data into `dir`; returns their
/// file names.
pub fn write_all(dir: &Path, manifest: &Manifest, rows: &[Row]) -> Result<Vec<String>> {
    let mut written = Vec::new();
    for figure in figures(manifest, rows) {
        let lines = lines(manifest, rows, &figure);
        if lines.is_empty() {
            continue;
        }
        draw(&dir.join(&figure.file), &figure, &lines)?;
        written.push(figure.file);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::report::Verdict;
    use crate::run::sweep::csv::RunEnd;

    fn row(run: usize, values: [&str; 3], metric: f64) -> Row {
        Row {
            run,
            values: values.iter().map(|s| s.to_string()).collect(),
            metrics: vec![metric],
            timing: vec![],
            verdict: RunEnd::Verdict(Verdict::Pass),
        }
    }

    #[test]
    fn a_line_per_value_of_the_second_axis_with_mean_and_std_over_seeds() {
        let manifest = Manifest {
            axes: vec!["speed".into(), "method".into(), "seed".into()],
            metrics: vec!["error_m".into()],
            timing: vec![],
            figures: vec![],
        };
        let rows = vec![
            row(0, ["0.2", "amcl", "1"], 1.0),
            row(1, ["0.2", "amcl", "2"], 3.0),
            row(2, ["0.2", "fused", "1"], 5.0),
            row(3, ["0.2", "fused", "2"], 5.0),
            row(4, ["0.1", "amcl", "1"], 2.0),
            row(5, ["0.1", "amcl", "2"], 2.0),
        ];
        let figures = figures(&manifest, &rows);
        assert_eq!(figures.len(), 1);
        assert_eq!(
            (figures[0].x.as_str(), figures[0].file.as_str()),
            ("speed", "error_m.png")
        );
        let lines = lines(&manifest, &rows, &figures[0]);
        assert_eq!(
            lines,
            vec![
                Line {
                    name: "method=amcl".into(),
                    points: vec![(0.1, 2.0, 0.0), (0.2, 2.0, 2f64.sqrt())],
                },
                Line {
                    name: "method=fused".into(),
                    points: vec![(0.2, 5.0, 0.0)],
                },
            ]
        );
    }

    #[test]
    fn no_default_figure_without_a_varying_numeric_axis() {
        let manifest = Manifest {
            axes: vec!["speed".into(), "method".into(), "seed".into()],
            metrics: vec!["error_m".into()],
            timing: vec![],
            figures: vec![],
        };
        let rows = vec![
            row(0, ["0.2", "amcl", "1"], 1.0),
            row(1, ["0.2", "fused", "2"], 3.0),
        ];
        assert!(figures(&manifest, &rows).is_empty());
    }
}
