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
#[path = "common/served.rs"]
#[allow(dead_code)]
mod served;

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use served::{around_headless, finish, options, print_latency, print_max, root, serve, subscribed};

/// The rosbridge URL of a served twin.
fn url(ready: &navtwin::edges::serve::Ready) -> String {
    ready.url.clone().expect("rosbridge served")
}

/// Starts a bench client and waits until it has subscribed.
fn client(args: &[&str]) -> Child {
    client_niced(args, 0)
}

/// A bench client at `nice` (19: it takes only the CPU the run leaves, as
/// a client on another machine would; on two shared cores three clients
/// reading everything at full speed otherwise starve the run).
fn client_niced(args: &[&str], nice: u8) -> Child {
    let child = Command::new("nice")
        .args(["-n", &nice.to_string()])
        .arg(interop::clients().join("venv/bin/python"))
        .arg(root().join("benches/bridge_client.py"))
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("client starts");
    subscribed(child)
}

fn latency() {
    let seconds: f64 = std::env::var("BRIDGE_LATENCY_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let (ready, server) = serve(
        "scenarios/live_apartment.toml",
        options(Some(1.0), seconds + 15.0),
    );
    let port = url(&ready)
        .trim_end_matches('/')
        .rsplit(':')
        .next()
        .unwrap()
        .to_string();
    let c = client(&["latency", "127.0.0.1", &port, &seconds.to_string()]);
    let arrivals = finish(c);
    let (clock, _, _) = server.join().expect("server");
    let ms = clock.latencies_ms(&arrivals["arrivals"]);
    print_latency("roslibpy", &ms);
}

fn max_speed() {
    let path = "scenarios/station_to_table_amcl.toml";
    let duration = 3000.0;
    let (headless, (rtf, frames, (_, report, served_cpu))) =
        around_headless(path, duration, || {
            let (ready, server) = serve(path, options(None, duration));
            let clients: Vec<Child> = (0..3)
                .map(|_| client_niced(&["everything", &url(&ready), "6"], 19))
                .collect();
            let (from, to) = (Instant::now(), Instant::now() + Duration::from_secs(5));
            let frames: Vec<u64> = clients
                .into_iter()
                .map(|c| finish(c)["frames"].as_u64().unwrap_or(0))
                .collect();
            let served = server.join().expect("server");
            (served.0.rate_between(from, to), frames, served)
        });
    print_max("3 clients (nice 19)", rtf, &report, served_cpu, &headless);
    println!("  frames read per client {frames:?}");
}

fn fanout() {
    let (ready, server) = serve(
        "scenarios/station_to_table_amcl.toml",
        options(Some(10.0), 700.0),
    );
    let url = url(&ready);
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
