//! rosbridge server benchmarks, with real clients on loopback:
//!
//! - `latency`: a scan's publication (the wall clock when the simulation
//!   hands it to the hub) to its arrival at a roslibpy client, at
//!   `--speed 1`: p50 and p99 over 60 s of scans.
//! - `max`: `--speed max` with three clients subscribed to every topic:
//!   the real-time factor while all three are connected, against the same
//!   scenario headless, measured in the same process. The clients run at
//!   nice 19 (on two shared cores, three Python clients reading everything
//!   at full speed would otherwise take the run's CPU; a real client sits on
//!   another machine); the simulation thread's CPU per simulated second is
//!   printed too, which no client's CPU touches.
//! - `fanout`: 20 clients on `/scan` + `/odom` at `--speed 10`: messages
//!   each received, gaps in their stamps (a lost message), and the server's
//!   CPU per client (this process's CPU time with 20 clients minus with none).
//!
//! A timed harness rather than criterion: each figure comes from one live
//! run against external client processes. Run: `cargo bench --bench bridge`
//! (all) or `BRIDGE_BENCH=latency cargo bench --bench bridge`.

#[path = "common/cpu.rs"]
#[allow(dead_code)]
mod cpu;
#[path = "../tests/common/interop.rs"]
#[allow(dead_code)]
mod interop;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use navtwin::base::error::Result;
use navtwin::edges::serve::{self, ServeOptions};
use navtwin::msg::Message;
use navtwin::rosmsg::Flavor;
use navtwin::run::observe::{RunObserver, RunView};
use navtwin::run::scenario::Scenario;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn options(speed: Option<f64>, duration: f64) -> ServeOptions {
    ServeOptions {
        bind: "127.0.0.1:0".parse().expect("address"),
        speed,
        duration: Some(duration),
        flavor: Flavor::Ros2,
        namespace: None,
        stamped_cmd_vel: false,
        record_inputs: None,
        queue_capacity: navtwin::edges::bridge::queue::DEFAULT_CAPACITY,
        stamps: navtwin::edges::serve::Stamps::Sim,
        clock_offset: 0.0,
        panel: None,
        mcap: None,
        rosbridge: true,
        ros2: None,
    }
}

/// Notes the wall clock at each scan's publication and the run's progress.
#[derive(Default)]
struct Clock {
    scans: Vec<(u64, u128)>,
    progress: Vec<(Instant, f64)>,
}

impl RunObserver for Clock {
    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        for m in messages {
            if let Message::Scan(s) = m {
                let wall = SystemTime::now()
                    .duration_since(UNIX_EPOCH)
                    .unwrap()
                    .as_nanos();
                self.scans.push((s.header.stamp.nanos(), wall));
                self.progress.push((Instant::now(), run.seconds()));
            }
        }
        Ok(())
    }
}

/// What a served run gave back: the observer, the report, and the CPU
/// seconds of its simulation thread.
type ServedRun = (Clock, navtwin::run::report::Report, f64);

/// Serves `scenario` on a thread; returns its URL and the thread.
fn serve(
    scenario: &'static str,
    options: ServeOptions,
) -> (String, std::thread::JoinHandle<ServedRun>) {
    let (tx, rx) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        let scenario = Scenario::load(&root().join(scenario)).expect("scenario");
        let mut clock = Clock::default();
        let cpu = cpu::thread();
        let served = serve::serve(&scenario, &options, &mut [&mut clock], |r| {
            let _ = tx.send(r.url.clone().unwrap_or_default());
        })
        .expect("served");
        (clock, served.report, cpu::thread() - cpu)
    });
    let url = rx.recv_timeout(Duration::from_secs(60)).expect("listening");
    (url, handle)
}

/// Starts a bench client and waits until it has subscribed.
fn client(args: &[&str]) -> Child {
    client_niced(args, 0)
}

/// A bench client at `nice` (19: it takes only the CPU the run leaves, as
/// a client on another machine would; on two shared cores three clients
/// reading everything at full speed otherwise starve the run).
fn client_niced(args: &[&str], nice: u8) -> Child {
    let mut child = Command::new("nice")
        .args(["-n", &nice.to_string()])
        .arg(interop::clients().join("venv/bin/python"))
        .arg(root().join("benches/bridge_client.py"))
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("client starts");
    let mut line = String::new();
    BufReader::new(child.stdout.as_mut().expect("stdout"))
        .read_line(&mut line)
        .expect("client speaks");
    assert!(line.starts_with("subscribed"), "client: {line}");
    child
}

fn finish(child: Child) -> serde_json::Value {
    let out = child.wait_with_output().expect("client ends");
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.lines().last().unwrap_or("{}")).expect("client JSON")
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn latency() {
    let seconds: f64 = std::env::var("BRIDGE_LATENCY_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let (url, server) = serve(
        "scenarios/live_apartment.toml",
        options(Some(1.0), seconds + 15.0),
    );
    let port = url
        .trim_end_matches('/')
        .rsplit(':')
        .next()
        .unwrap()
        .to_string();
    let c = client(&["latency", "127.0.0.1", &port, &seconds.to_string()]);
    let arrivals = finish(c);
    let (clock, _, _) = server.join().expect("server");
    let published: std::collections::HashMap<u64, u128> = clock.scans.into_iter().collect();
    let mut ms: Vec<f64> = arrivals["arrivals"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| {
            let (stamp, at) = (a[0].as_u64()?, a[1].as_u64()? as u128);
            published.get(&stamp).map(|p| (at as f64 - *p as f64) / 1e6)
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    assert!(
        !ms.is_empty(),
        "no scan matched: {} published, arrivals {}",
        published.len(),
        arrivals
    );
    println!(
        "latency /scan → roslibpy at --speed 1: {} scans, p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        ms.len(),
        percentile(&ms, 0.5),
        percentile(&ms, 0.99),
        ms.last().unwrap()
    );
}

fn max_speed() {
    let path = "scenarios/station_to_table_amcl.toml";
    let duration = 3000.0;
    let mut headless = Scenario::load(&root().join(path)).expect("scenario");
    headless.duration = duration;
    let cpu = cpu::thread();
    let alone = navtwin::run::runner::run(&headless, None).expect("runs");
    let alone_cpu = cpu::thread() - cpu;
    let (url, server) = serve(path, options(None, duration));
    let clients: Vec<Child> = (0..3)
        .map(|_| client_niced(&["everything", &url, "6"], 19))
        .collect();
    let (from, to) = (Instant::now(), Instant::now() + Duration::from_secs(5));
    let frames: Vec<u64> = clients
        .into_iter()
        .map(|c| finish(c)["frames"].as_u64().unwrap_or(0))
        .collect();
    let (clock, report, served_cpu) = server.join().expect("server");
    let window: Vec<&(Instant, f64)> = clock
        .progress
        .iter()
        .filter(|(t, _)| *t >= from && *t <= to)
        .collect();
    let (first, last) = (window.first().unwrap(), window.last().unwrap());
    let rtf = (last.1 - first.1) / last.0.duration_since(first.0).as_secs_f64();
    println!(
        "--speed max, 3 clients (nice 19) on every topic: real-time factor {:.0}× while they read ({:.0}× over the whole served run) vs {:.0}× headless: {:.2} of headless; frames read per client {:?}",
        rtf,
        report.timing.real_time_factor,
        alone.timing.real_time_factor,
        rtf / alone.timing.real_time_factor,
        frames
    );
    // Apart from the clients' own CPU (on two cores they starve the run):
    // simulated seconds per CPU second of the simulation thread.
    let (served_rate, alone_rate) = (
        report.simulated_s / served_cpu,
        alone.simulated_s / alone_cpu,
    );
    println!(
        "  simulation thread: {served_rate:.0} simulated s per CPU s served with 3 clients vs {alone_rate:.0} headless: {:.2} of headless",
        served_rate / alone_rate
    );
}

fn fanout() {
    let (url, server) = serve(
        "scenarios/station_to_table_amcl.toml",
        options(Some(10.0), 700.0),
    );
    let (c0, w0) = (cpu::process(), Instant::now());
    std::thread::sleep(Duration::from_secs(8));
    let idle = (cpu::process() - c0) / w0.elapsed().as_secs_f64();
    let clients: Vec<Child> = (0..20).map(|_| client(&["fanout", &url, "20"])).collect();
    let (c1, w1) = (cpu::process(), Instant::now());
    std::thread::sleep(Duration::from_secs(15));
    let busy = (cpu::process() - c1) / w1.elapsed().as_secs_f64();
    let results: Vec<serde_json::Value> = clients.into_iter().map(finish).collect();
    let _ = server.join().expect("server");
    let gaps: u64 = results.iter().map(|r| r["gaps"].as_u64().unwrap()).sum();
    let odom: Vec<u64> = results
        .iter()
        .map(|r| r["counts"]["/odom"].as_u64().unwrap())
        .collect();
    println!(
        "fan-out, 20 clients on /scan + /odom at --speed 10: {gaps} stamp gaps in all; /odom received per client {}..{}; server CPU {:.1} % of a core idle, {:.1} % with 20 clients: {:.2} % per client",
        odom.iter().min().unwrap(),
        odom.iter().max().unwrap(),
        idle * 100.0,
        busy * 100.0,
        (busy - idle) * 100.0 / 20.0
    );
}

fn main() {
    let which = std::env::var("BRIDGE_BENCH").unwrap_or_default();
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    for (name, bench) in [
        ("latency", latency as fn()),
        ("max", max_speed),
        ("fanout", fanout),
    ] {
        if which.is_empty() || which == name {
            bench();
        }
    }
}
