//! The sweep's files: `sweep.json` (which columns are axes and which are
//! metrics, and the named figures), `runs.csv` (one row a run, sorted by run
//! id once the sweep ends), `summary.csv` (mean, std, min, max of each metric
//! over the seeds of each parameter point), and, when the sweep collects
//! wall-clock metrics (`timing.*`), `timing.csv` and `timing_summary.csv`
//! beside them: those differ from run to run, so they are kept out of the
//! files that compare byte for byte.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::run::report::Verdict;
use crate::run::sweep::{FigureSpec, Sweep, TIMING_PREFIX};

impl Sweep {
    /// The columns of this sweep's files: metrics under `timing.` apart.
    pub fn manifest(&self) -> Manifest {
        let (timing, metrics): (Vec<String>, Vec<String>) = self
            .metrics
            .iter()
            .cloned()
            .partition(|m| m.starts_with(TIMING_PREFIX));
        Manifest {
            axes: self.axes.iter().map(|a| a.name.clone()).collect(),
            metrics,
            timing,
            figures: self.figures.clone(),
        }
    }
}

/// The columns of a sweep's files, and its figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Axis names, in order.
    pub axes: Vec<String>,
    /// Deterministic metric paths, in order (`runs.csv`).
    pub metrics: Vec<String>,
    /// Wall-clock metric paths (`timing.*`), in order (`timing.csv`).
    #[serde(default)]
    pub timing: Vec<String>,
    /// Figures named by the sweep file; none means one a metric.
    #[serde(default)]
    pub figures: Vec<FigureSpec>,
}

/// One run's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run id.
    pub run: usize,
    /// Axis values as written.
    pub values: Vec<String>,
    /// Metric values (NaN where the report had none).
    pub metrics: Vec<f64>,
    /// Wall-clock metric values (NaN where the report had none).
    pub timing: Vec<f64>,
    /// The run's verdict, or the error that ended it.
    pub verdict: RunEnd,
}

/// How one run of a sweep ended: with a verdict, or an error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunEnd {
    /// It ran; did it pass?
    Verdict(Verdict),
    /// It could not run (the message).
    Error(String),
}

impl RunEnd {
    /// Whether it ran and passed.
    pub fn passed(&self) -> bool {
        *self == RunEnd::Verdict(Verdict::Pass)
    }

    /// Reads what [`RunEnd`]'s `Display` writes: `pass`, `fail` or `error: ...`.
    pub fn parse(text: &str) -> Option<RunEnd> {
        match text {
            "pass" => Some(RunEnd::Verdict(Verdict::Pass)),
            "fail" => Some(RunEnd::Verdict(Verdict::Fail)),
            _ => text
                .strip_prefix("error: ")
                .map(|m| RunEnd::Error(m.to_string())),
        }
    }
}

impl std::fmt::Display for RunEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunEnd::Verdict(v) => write!(f, "{v}"),
            RunEnd::Error(m) => write!(f, "error: {m}"),
        }
    }
}

/// Where a metric's values are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// `Row::metrics[i]`.
    Metric(usize),
    /// `Row::timing[i]`.
    Timing(usize),
}

impl Column {
    /// This column's value in `row`.
    pub fn of(self, row: &Row) -> f64 {
        match self {
            Column::Metric(i) => row.metrics[i],
            Column::Timing(i) => row.timing[i],
        }
    }
}

/// Mean, sample standard deviation, min and max of some values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The statistics of the values that are not NaN; none if there are none.
    pub fn of(values: impl Iterator<Item = f64>) -> Option<Stats> {
        let v: Vec<f64> = values.filter(|v| !v.is_nan()).collect();
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = if v.len() > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Some(Stats {
            mean,
            std,
            min: v.iter().cloned().fold(f64::INFINITY, f64::min),
            max: v.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// The runs of one parameter point (every axis but `seed`).
#[derive(Debug, Clone)]
pub struct Group<'a> {
    /// The values of the kept axes ([`Manifest::kept_axes`]).
    pub key: Vec<String>,
    /// Its runs, by run id.
    pub rows: Vec<&'a Row>,
}

impl Manifest {
    /// Whether `other` has the same columns (the figures may differ).
    pub fn same_columns(&self, other: &Manifest) -> bool {
        (&self.axes, &self.metrics, &self.timing) == (&other.axes, &other.metrics, &other.timing)
    }

    /// The `runs.csv` header's fields.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string()];
        h.extend(self.axes.iter().cloned());
        h.extend(self.metrics.iter().cloned());
        h.push("verdict".into());
        h
    }

    fn timing_header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string()];
        h.extend(self.axes.iter().cloned());
        h.extend(self.timing.iter().cloned());
        h
    }

    /// Where the metric `name` is kept.
    pub fn column(&self, name: &str) -> Option<Column> {
        self.metrics
            .iter()
            .position(|m| m == name)
            .map(Column::Metric)
            .or_else(|| {
                self.timing
                    .iter()
                    .position(|m| m == name)
                    .map(Column::Timing)
            })
    }

    /// Indices of the axes a parameter point is made of: all but `seed`.
    pub fn kept_axes(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&i| self.axes[i] != "seed")
            .collect()
    }

    /// The runs grouped by parameter point, in the order of each point's first run.
    pub fn groups<'a>(&self, rows: &'a [Row]) -> Vec<Group<'a>> {
        let keep = self.kept_axes();
        let mut groups: BTreeMap<usize, Group<'a>> = BTreeMap::new();
        let mut first_of: BTreeMap<Vec<String>, usize> = BTreeMap::new();
        let mut sorted: Vec<&Row> = rows.iter().collect();
        sorted.sort_by_key(|r| r.run);
        for r in sorted {
            let key: Vec<String> = keep.iter().map(|&i| r.values[i].clone()).collect();
            let id = *first_of.entry(key.clone()).or_insert(r.run);
            groups
                .entry(id)
                .or_insert_with(|| Group {
                    key,
                    rows: Vec::new(),
                })
                .rows
                .push(r);
        }
        groups.into_values().collect()
    }

    /// Reads `dir/sweep.json`.
    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join("sweep.json");
        serde_json::from_str(&crate::base::error::read_text(&path)?)
            .map_err(|e| Error::invalid(&path, "sweep.json", e.to_string()))
    }

    /// Writes `dir/sweep.json`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let json = serde_json::to_string_pretty(self).map_err(|e| Error::Request(e.to_string()))?;
        crate::base::error::write_atomic(&dir.join("sweep.json"), json.as_bytes())
    }
}

/// Numbers as CSV fields: NaN (no value), or anything not finite, as an empty field.
fn number_fields(values: &[f64]) -> impl Iterator<Item = String> + '_ {
    values.iter().map(|m| {
        if m.is_finite() {
            m.to_string()
        } else {
            String::new()
        }
    })
}

/// Records as CSV text (quoted where a field needs it), each ending in a newline.
pub fn encode<I, R>(records: I) -> String
where
    I: IntoIterator<Item = R>,
    R: IntoIterator,
    R::Item: AsRef<[u8]>,
{
    let mut w = ::csv::WriterBuilder::new()
        .terminator(::csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    for record in records {
        // Writing into a Vec cannot fail.
        let _ = w.write_record(record);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

impl Row {
    /// The row's `runs.csv` fields.
    pub fn record(&self) -> Vec<String> {
        let mut r = vec![self.run.to_string()];
        r.extend(self.values.iter().cloned());
        r.extend(number_fields(&self.metrics));
        r.push(self.verdict.to_string());
        r
    }

    /// The row's `timing.csv` fields.
    pub fn timing_record(&self) -> Vec<String> {
        let mut r = vec![self.run.to_string()];
        r.extend(self.values.iter().cloned());
        r.extend(number_fields(&self.timing));
        r
    }

    /// The row as a `runs.csv` line, with its newline.
    pub fn line(&self) -> String {
        encode([self.record()])
    }

    /// The row as a `timing.csv` line, with its newline.
    pub fn timing_line(&self) -> String {
        encode([self.timing_record()])
    }
}

/// A record of a CSV file and the line it starts on.
struct Record {
    line: u64,
    fields: Vec<String>,
}

impl Record {
    fn at(&self) -> String {
        format!("line {}", self.line)
    }
}

/// The records of a CSV file after its header, read strictly: a record
/// that does not parse or has another number of fields is an error naming
/// its line. Only a last line without its newline is left out: a run cut
/// short while it was being appended.
fn records(path: &Path, header: &[String]) -> Result<Vec<Record>> {
    let text = crate::base::error::read_text(path)?;
    let finished = match text.rfind('\n') {
        Some(end) => &text[..=end],
        None => "",
    };
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(finished.as_bytes());
    let mut out = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = |e: &::csv::Error| e.position().map_or(0, |p| p.line());
        let record = record
            .map_err(|e| Error::invalid(path, format!("line {}", line(&e)), e.to_string()))?;
        let fields: Vec<String> = record.iter().map(str::to_string).collect();
        let line = record.position().map_or(0, |p| p.line());
        if i == 0 {
            if fields != header {
                return Err(Error::invalid(
                    path,
                    "line 1",
                    format!("expected the header {}", header.join(",")),
                ));
            }
            continue;
        }
        if fields.len() != header.len() {
            return Err(Error::invalid(
                path,
                format!("line {line}"),
                format!("{} fields, expected {}", fields.len(), header.len()),
            ));
        }
        out.push(Record { line, fields });
    }
    if out.is_empty() && finished.is_empty() && !text.is_empty() {
        return Err(Error::invalid(path, "line 1", "the header is cut short"));
    }
    Ok(out)
}

fn numbers(path: &Path, r: &Record, fields: &[String]) -> Result<Vec<f64>> {
    fields
        .iter()
        .map(|v| {
            if v.is_empty() {
                Ok(f64::NAN)
            } else {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        Error::invalid(
                            path,
                            r.at(),
                            format!("a metric is not a finite number: {v}"),
                        )
                    })
            }
        })
        .collect()
}

fn verdict(path: &Path, r: &Record, text: &str) -> Result<RunEnd> {
    RunEnd::parse(text).ok_or_else(|| {
        Error::invalid(
            path,
            r.at(),
            format!("the verdict is pass, fail or error: ..., not {text}"),
        )
    })
}

fn run_id(path: &Path, r: &Record) -> Result<usize> {
    r.fields[0]
        .parse()
        .map_err(|_| Error::invalid(path, r.at(), "run id is not a number"))
}

/// Reads the runs of `dir` (`runs.csv`, and `timing.csv` when the manifest
/// has wall-clock metrics) written for `manifest`; missing files are no rows.
/// Each row keeps the line it came from, for messages.
pub fn read_runs(dir: &Path, manifest: &Manifest) -> Result<Vec<(u64, Row)>> {
    let path = dir.join("runs.csv");
    if !path.exists() {
        return Ok(Vec::new());
    }
    let (na, nm, nt) = (
        manifest.axes.len(),
        manifest.metrics.len(),
        manifest.timing.len(),
    );
    let timing_path = dir.join("timing.csv");
    let mut timing: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    if nt > 0 && timing_path.exists() {
        for r in records(&timing_path, &manifest.timing_header())? {
            let run = run_id(&timing_path, &r)?;
            timing.insert(run, numbers(&timing_path, &r, &r.fields[1 + na..])?);
        }
    }
    let mut rows: Vec<(u64, Row)> = Vec::new();
    for r in records(&path, &manifest.header())? {
        let run = run_id(&path, &r)?;
        if rows.iter().any(|(_, row)| row.run == run) {
            return Err(Error::invalid(
                &path,
                r.at(),
                format!("run {run} appears twice"),
            ));
        }
        rows.push((
            r.line,
            Row {
                run,
                values: r.fields[1..1 + na].to_vec(),
                metrics: numbers(&path, &r, &r.fields[1 + na..1 + na + nm])?,
                timing: timing.remove(&run).unwrap_or_else(|| vec![f64::NAN; nt]),
                verdict: verdict(&path, &r, &r.fields[1 + na + nm])?,
            },
        ));
    }
    Ok(rows)
}

/// Removes a file an earlier sweep with wall-clock metrics left in the folder.
fn remove_stale(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io(path, e)),
        _ => Ok(()),
    }
}

/// Writes `runs.csv` (and `timing.csv`) into `dir`, sorted by run id, whole.
pub fn write_runs(dir: &Path, manifest: &Manifest, rows: &[Row]) -> Result<()> {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.run);
    let runs = encode(std::iter::once(manifest.header()).chain(sorted.iter().map(|r| r.record())));
    crate::base::error::write_atomic(&dir.join("runs.csv"), runs.as_bytes())?;
    if manifest.timing.is_empty() {
        return remove_stale(&dir.join("timing.csv"));
    }
    let timing = encode(
        std::iter::once(manifest.timing_header()).chain(sorted.iter().map(|r| r.timing_record())),
    );
    crate::base::error::write_atomic(&dir.join("timing.csv"), timing.as_bytes())
}

/// Writes `summary.csv` (and `timing_summary.csv`) into `dir`: runs grouped
/// by every axis but `seed`.
pub fn write_summary(dir: &Path, manifest: &Manifest, rows: &[Row]) -> Result<()> {
    let groups = manifest.groups(rows);
    let table = |names: &[String], column: fn(usize) -> Column| -> String {
        let mut header: Vec<String> = manifest
            .kept_axes()
            .iter()
            .map(|&i| manifest.axes[i].clone())
            .collect();
        header.push("runs".into());
        for m in names {
            for stat in ["mean", "std", "min", "max"] {
                header.push(format!("{m}.{stat}"));
            }
        }
        let lines = groups.iter().map(|g| {
            let mut line = g.key.clone();
            line.push(g.rows.len().to_string());
            for k in 0..names.len() {
                match Stats::of(g.rows.iter().map(|r| column(k).of(r))) {
                    Some(st) => line.extend(number_fields(&[st.mean, st.std, st.min, st.max])),
                    None => line.extend(["", "", "", ""].map(String::from)),
                }
            }
            line
        });
        encode(std::iter::once(header).chain(lines))
    };
    let summary = table(&manifest.metrics, Column::Metric);
    crate::base::error::write_atomic(&dir.join("summary.csv"), summary.as_bytes())?;
    if manifest.timing.is_empty() {
        return remove_stale(&dir.join("timing_summary.csv"));
    }
    let timing = table(&manifest.timing, Column::Timing);
    crate::base::error::write_atomic(&dir.join("timing_summary.csv"), timing.as_bytes())
}
