//! What a rosbridge link did during a drive, for the report: messages by
//! topic, those dropped as late or out of order, those that never came
//! (inferred from gaps in the stamps), outages, reconnections, and the
//! robot clock's offset from ours.

use std::collections::BTreeMap;

use serde::Serialize;

/// Gaps a topic's period is estimated from (their median).
const PERIOD_FROM: usize = 20;

/// One stretch without fresh odometry or scans.
#[derive(Debug, Clone, Serialize)]
pub struct Outage {
    /// When it began, s after the link started.
    pub at_s: f64,
    /// How long it lasted, s.
    pub duration_s: f64,
}

/// A topic's stamps so far: its period and the messages missing.
#[derive(Debug, Clone, Default)]
struct Gaps {
    first: Vec<u64>,
    period: Option<u64>,
    missing: u64,
}

/// The link's account.
#[derive(Debug, Clone, Serialize)]
pub struct LinkReport {
    /// The robot's rosbridge URL.
    pub url: String,
    /// Messages received, by topic.
    pub received: BTreeMap<String, u64>,
    /// Dropped because their stamp was not newer than the last one's.
    pub dropped_late: BTreeMap<String, u64>,
    /// Never arrived, by topic: inferred from gaps in the stamps longer than
    /// the topic's period (the median of its first gaps).
    pub missing: BTreeMap<String, u64>,
    /// Messages that did not read as their type.
    pub unreadable: BTreeMap<String, u64>,
    /// Times the robot was held for stale data, and for how long.
    pub outages: Vec<Outage>,
    /// Times the connection was lost (and tried again).
    pub reconnects: u64,
    /// Velocity commands sent.
    pub commands: u64,
    /// The robot's clock minus ours, s (the least delayed message's stamp
    /// minus its arrival, so a little under the true offset).
    pub clock_offset_s: Option<f64>,
    /// Whether the mounts came from `/tf_static` (else from the URDF).
    pub mounts_from_tf_static: bool,
    /// From a scan's stamp to the first command sent after it, on the
    /// robot's clock as estimated (so less the link's least delay).
    pub control_latency: Option<Latency>,
    #[serde(skip)]
    gaps: BTreeMap<String, Gaps>,
    #[serde(skip)]
    latencies: Vec<f64>,
}

/// Percentiles of a latency, ms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Latency {
    /// How many were measured.
    pub samples: usize,
    /// The median.
    pub p50_ms: f64,
    /// The 99th percentile.
    pub p99_ms: f64,
    /// The largest.
    pub max_ms: f64,
}

/// An offset this large (a year, s) is not a clock set wrong but another
/// time base: a served twin stamps simulated time from 0.
const OTHER_TIME_BASE_S: f64 = 3.15e7;

impl LinkReport {
    /// The robot's clock as the drive's summary says it.
    pub fn clock_summary(&self) -> String {
        match self.clock_offset_s {
            None => "unknown".into(),
            Some(o) if o.abs() >= OTHER_TIME_BASE_S => {
                format!(
                    "{o:+.0} s from ours: its own time base (simulated time?), not the wall clock"
                )
            }
            Some(o) => format!("{o:+.3} s from ours"),
        }
    }

    /// An empty account of the link to `url`.
    pub fn new(url: &str) -> LinkReport {
        LinkReport {
            url: url.to_string(),
            received: BTreeMap::new(),
            dropped_late: BTreeMap::new(),
            missing: BTreeMap::new(),
            unreadable: BTreeMap::new(),
            outages: Vec::new(),
            reconnects: 0,
            commands: 0,
            clock_offset_s: None,
            mounts_from_tf_static: false,
            control_latency: None,
            gaps: BTreeMap::new(),
            latencies: Vec::new(),
        }
    }

    /// A command sent `seconds` after the stamp of the scan before it.
    pub fn note_control(&mut self, seconds: f64) {
        if seconds.is_finite() {
            self.latencies.push(seconds * 1e3);
        }
    }

    /// The account with the control latency's percentiles worked out.
    pub fn summarized(&self) -> LinkReport {
        let mut r = self.clone();
        let mut sorted = std::mem::take(&mut r.latencies);
        sorted.sort_by(f64::total_cmp);
        r.control_latency = (!sorted.is_empty()).then(|| {
            let at = |q: f64| sorted[((sorted.len() - 1) as f64 * q).round() as usize];
            Latency {
                samples: sorted.len(),
                p50_ms: at(0.5),
                p99_ms: at(0.99),
                max_ms: at(1.0),
            }
        });
        r
    }

    /// A message on `topic` stamped `ns`, after one stamped `last`.
    pub fn note_gap(&mut self, topic: &str, last: Option<u64>, ns: u64) {
        let Some(last) = last else { return };
        let gap = ns.saturating_sub(last);
        let g = self.gaps.entry(topic.to_string()).or_default();
        match g.period {
            None => {
                g.first.push(gap);
                if g.first.len() == PERIOD_FROM {
                    g.first.sort_unstable();
                    g.period = Some(g.first[PERIOD_FROM / 2].max(1));
                }
            }
            Some(p) => {
                let skipped = ((gap as f64 / p as f64).round() as u64).saturating_sub(1);
                if skipped > 0 {
                    g.missing += skipped;
                    *self.missing.entry(topic.to_string()).or_default() += skipped;
                }
            }
        }
    }

    /// Messages missing on `topic`.
    pub fn missing_on(&self, topic: &str) -> u64 {
        self.missing.get(topic).copied().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_clock_years_off_is_named_another_time_base() {
        let mut r = LinkReport::new("ws://x");
        assert_eq!(r.clock_summary(), "unknown");
        r.clock_offset_s = Some(3.7004);
        assert_eq!(r.clock_summary(), "+3.700 s from ours");
        r.clock_offset_s = Some(-1.8e9);
        assert!(
            r.clock_summary()
                .starts_with("-1800000000 s from ours: its own time base")
        );
    }

    #[test]
    fn missing_messages_are_counted_from_the_stamps() {
        let mut r = LinkReport::new("ws://x");
        let period = 33_333_333;
        let mut last = None;
        for k in (0..60u64).filter(|k| *k != 40 && *k != 41 && *k != 50) {
            r.note_gap("/odom", last, k * period);
            last = Some(k * period);
        }
        assert_eq!(r.missing_on("/odom"), 3);
    }

    #[test]
    fn control_latency_percentiles_are_of_every_command_after_a_scan() {
        let mut r = LinkReport::new("ws://x");
        assert_eq!(r.summarized().control_latency, None);
        // 1..=100 ms, shuffled; one NaN (a clock not yet estimated) left out.
        for k in (1..=100).map(|k| (k * 37) % 100 + 1) {
            r.note_control(k as f64 * 1e-3);
        }
        r.note_control(f64::NAN);
        let l = r.summarized().control_latency.unwrap();
        assert_eq!(l.samples, 100);
        assert!((l.p50_ms - 51.0).abs() < 1e-9, "{l:?}");
        assert!((l.p99_ms - 99.0).abs() < 1e-9, "{l:?}");
        assert!((l.max_ms - 100.0).abs() < 1e-9, "{l:?}");
    }
}
