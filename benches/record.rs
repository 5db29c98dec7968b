//! `--mcap` benchmarks on the README's main job (`navtwin run
//! scenarios/station_to_table_amcl.toml`):
//!
//! - `overhead`: the run's wall time with `--mcap` against headless, both in
//!   this process, interleaved (median of several pairs); the target is at
//!   most 1.3×. Also the twin's publisher alone into a sink that drops
//!   everything, which splits the cost into building the messages and
//!   writing the bag; and the CPU time of the simulation's thread (what the
//!   bag costs the sim loop) apart from the whole process's (the bag's own
//!   thread compresses and writes). When every core is busy, the bag's
//!   thread takes its CPU from the run and the wall ratio tends to the
//!   process CPU ratio.
//! - the bag's bytes per simulated second.
//! - `replay`: a 10-minute AMCL survey's bag (`survey_lawnmower.toml`, cut
//!   to 600 s) through `navtwin replay`'s services, as simulated seconds per
//!   wall second (the target is at least 100×), median of three.
//!
//! A timed harness rather than criterion: each figure is a whole run. Run:
//! `cargo bench --bench record`.

#[path = "common/cpu.rs"]
#[allow(dead_code)]
mod cpu;

use std::path::Path;
use std::time::Instant;

use navtwin::base::error::Result;
use navtwin::edges::ros::names::Names;
use navtwin::edges::ros::publisher::{TopicSink, TwinPublisher};
use navtwin::edges::ros::topics::Capabilities;
use navtwin::rosmsg::convert::RosMessage;
use navtwin::run::observe::RunObserver;
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;

/// Rounds of the three runs timed; the median of each kind is reported.
const ROUNDS: usize = 7;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A sink that wants everything and keeps nothing: the publisher's own cost.
struct Discard;

impl TopicSink for Discard {
    fn wants(&self, _: &str) -> bool {
        true
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, _: &str, msg: T) {
        std::hint::black_box(msg);
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Wall, this thread's CPU and the process's CPU seconds of each run.
#[derive(Default)]
struct Times {
    wall: Vec<f64>,
    thread: Vec<f64>,
    process: Vec<f64>,
}

impl Times {
    fn time(&mut self, run: impl FnOnce() -> Result<()>) {
        let wall = Instant::now();
        let thread = cpu::thread();
        let process = cpu::process();
        run().expect("the run succeeds");
        self.wall.push(wall.elapsed().as_secs_f64());
        self.thread.push(cpu::thread() - thread);
        self.process.push(cpu::process() - process);
    }

    /// Medians: wall, thread CPU, process CPU.
    fn medians(mut self) -> [f64; 3] {
        [
            median(&mut self.wall),
            median(&mut self.thread),
            median(&mut self.process),
        ]
    }
}

fn main() {
    let scenario = Scenario::load(&root().join("scenarios/station_to_table_amcl.toml"))
        .expect("the README's main job loads");
    let bag = std::env::temp_dir().join(format!("navtwin-bench-{}.mcap", std::process::id()));
    let (mut headless, mut published, mut recorded) =
        (Times::default(), Times::default(), Times::default());
    for _ in 0..ROUNDS {
        headless.time(|| runner::run_observed(&scenario, &mut []).map(|_| ()));
        published.time(|| {
            let capabilities = Capabilities::of(&scenario, false);
            let mut publisher = TwinPublisher::new(Discard, Names::default(), &capabilities);
            runner::run_observed(&scenario, &mut [&mut publisher]).map(|_| ())
        });
        recorded.time(|| {
            navtwin::edges::record::with_bag(Some(&bag), &scenario, |recorder| {
                let mut observers: Vec<&mut dyn RunObserver> = recorder.into_iter().collect();
                runner::run_observed(&scenario, &mut observers).map(|_| ())
            })
        });
    }
    let bytes = std::fs::metadata(&bag).expect("the bag").len();
    let _ = std::fs::remove_file(&bag);
    let h = headless.medians();
    println!(
        "record/overhead ({}, {ROUNDS} rounds, medians)",
        scenario.name
    );
    println!("                            wall             sim thread CPU   process CPU");
    for (name, t) in [
        ("headless", h),
        ("publisher, nothing kept", published.medians()),
        ("--mcap", recorded.medians()),
    ] {
        println!(
            "  {name:24} {:6.3} s {:5.2}×  {:6.3} s {:5.2}×  {:6.3} s {:5.2}×",
            t[0],
            t[0] / h[0],
            t[1],
            t[1] / h[1],
            t[2],
            t[2] / h[2]
        );
    }
    println!("  target: --mcap wall ≤ 1.30× headless");
    println!(
        "record/size: {bytes} bytes, {:.0} bytes per simulated second",
        bytes as f64 / scenario.duration
    );
    replay_speed(&bag);
}

/// Records ten minutes of the AMCL survey into `bag` and times its replays.
fn replay_speed(bag: &Path) {
    let mut survey = Scenario::load(&root().join("scenarios/survey_lawnmower.toml"))
        .expect("the survey scenario loads");
    survey.duration = 600.0;
    navtwin::edges::record::with_bag(Some(bag), &survey, |recorder| {
        let mut observers: Vec<&mut dyn RunObserver> = recorder.into_iter().collect();
        runner::run_observed(&survey, &mut observers).map(|_| ())
    })
    .expect("the survey records");
    let bytes = std::fs::metadata(bag).expect("the bag").len();
    let mut speeds = Vec::new();
    let mut rate = 0.0;
    for _ in 0..3 {
        let wall = Instant::now();
        let replayed = navtwin::edges::replay::replay(&survey, bag, &Default::default(), &mut [])
            .expect("the bag replays");
        let simulated = replayed.report.simulated_s;
        speeds.push(simulated / wall.elapsed().as_secs_f64());
        rate = replayed.report.timing.filter_update_ms.unwrap_or(f64::NAN);
    }
    let _ = std::fs::remove_file(bag);
    println!(
        "record/replay: {} simulated s of AMCL survey ({bytes} bytes) at {:.0}× real time \
         (median of 3; AMCL update {rate:.2} ms); target ≥ 100×",
        survey.duration,
        median(&mut speeds)
    );
}
