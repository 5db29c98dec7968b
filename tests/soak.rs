//! The soak test: one simulated hour of random driving in the apartment,
//! localized by AMCL and mapped online, in one process: no NaN anywhere in
//! the report, no collision, and the resident memory grows by less than
//! 5 MB between the fifth minute and the end (under 60 s of wall time in a
//! release build).

use std::path::Path;

use navtwin::base::error::Result;
use navtwin::msg::Message;
use navtwin::run::observe::{RunObserver, RunView};
use navtwin::run::scenario::Scenario;

/// Sim time at which the baseline memory is taken, s.
const BASELINE_S: f64 = 300.0;

/// The process's resident set now, bytes (`VmRSS`).
fn resident_bytes() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kib: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .expect("VmRSS");
    kib * 1024.0
}

/// Takes the resident set at the baseline and at the end.
#[derive(Default)]
struct MemoryProbe {
    baseline: Option<f64>,
    end: Option<f64>,
}

impl RunObserver for MemoryProbe {
    fn step(&mut self, run: &RunView, _: &[Message]) -> Result<()> {
        if self.baseline.is_none() && run.seconds() >= BASELINE_S {
            self.baseline = Some(resident_bytes());
        }
        Ok(())
    }

    fn last_step(&mut self, _: &RunView) -> Result<()> {
        self.end = Some(resident_bytes());
        Ok(())
    }
}

#[test]
fn an_hour_of_random_driving_with_amcl_and_the_online_map_stays_sound() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("scenarios/survey_random_walk.toml");
    let mut table: toml::Table = std::fs::read_to_string(&path)
        .expect("scenario")
        .parse()
        .expect("toml");
    table.insert("duration".into(), 3600.0.into());
    table.remove("expect");
    let mapping: toml::Table =
        toml::from_str("model = \"reduced-rank\"\nbasis = 256\nsolve_every = 60.0").expect("toml");
    table.insert("mapping".into(), mapping.into());
    let scenario = Scenario::from_text(&path, &toml::to_string(&table).expect("toml"))
        .expect("the soak scenario");
    let mut probe = MemoryProbe::default();
    let report =
        navtwin::run::runner::run_observed(&scenario, &mut [&mut probe]).expect("an hour runs");
    assert!(report.simulated_s >= 3599.9, "ran {} s", report.simulated_s);
    assert_eq!(
        navtwin::base::leaves::first_non_finite(&report),
        None,
        "a NaN or inf in the report"
    );
    assert_eq!(report.collisions, Some(0), "collided");
    let mission = report.mission.as_ref().expect("a mission");
    assert!(mission.readings > 30_000, "{} readings", mission.readings);
    let growth = probe.end.expect("end") - probe.baseline.expect("baseline");
    assert!(
        growth < 5e6,
        "resident memory grew by {:.1} MB from {BASELINE_S} s to the end",
        growth / 1e6
    );
    println!(
        "soak: {:.0} s simulated in {:.1} s, {} readings, memory growth {:.2} MB",
        report.simulated_s,
        report.timing.wall_s,
        mission.readings,
        growth / 1e6
    );
}
