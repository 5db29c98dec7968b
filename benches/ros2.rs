//! DDS benchmarks (`navtwin serve --ros2`, no rosbridge) against Cyclone
//! DDS readers (PyPI `cyclonedds`), all inside a private network namespace
//! the bench makes for itself (it runs itself again under
//! tests/interop/netns.sh), so no DDS packet leaves the machine:
//!
//! - `latency`: a scan's publication (the wall clock when the simulation
//!   hands it to the participant) to its arrival at a best-effort Cyclone
//!   reader, at `--speed 1`: p50 and p99 over 60 s of scans.
//! - `max`: `--speed max` with a Cyclone reader on every topic the twin
//!   writes: the real-time factor while it reads, against the same scenario
//!   headless in the same process (the reader at nice 19, as for rosbridge:
//!   on two shared cores a Python reader of everything at full speed would
//!   otherwise take the run's CPU); samples read per topic.
//! - `fanout`: 20 participants, each reading `/scan` (best effort) and
//!   `/odom` (reliable), at `--speed 10`: samples each received and gaps in
//!   the reliable `/odom` stamps (a sample lost).
//!
//! A timed harness rather than criterion, as for rosbridge. Run:
//! `cargo bench --bench ros2` (all) or `ROS2_BENCH=latency cargo bench --bench ros2`.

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

use navtwin::edges::dds::graph::GidLayout;
use navtwin::edges::dds::network::{DdsConfig, Reach};
use navtwin::edges::serve::ServeOptions;
use served::{around_headless, finish, print_latency, print_max, root, serve, subscribed};

/// Set in the bench's own run inside its network namespace.
const IN_NETNS: &str = "NAVTWIN_BENCH_IN_NETNS";

/// Served on DDS alone, on this machine's loopback (the namespace's).
fn options(speed: Option<f64>, duration: f64) -> ServeOptions {
    ServeOptions {
        rosbridge: false,
        ros2: Some(DdsConfig {
            domain: 0,
            reach: Reach::Localhost,
            gids: GidLayout::Humble,
            warnings: Vec::new(),
        }),
        ..served::options(speed, duration)
    }
}

/// A Cyclone reader process at `nice`, once its readers matched.
fn reader(args: &[&str], nice: u8) -> Child {
    let child = Command::new("nice")
        .args(["-n", &nice.to_string()])
        .arg(interop::clients().join("venv/bin/python"))
        .arg(root().join("benches/dds_bench_client.py"))
        .arg(root())
        .args(args)
        .stdout(Stdio::piped())
        .spawn()
        .expect("reader starts");
    subscribed(child)
}

fn latency() {
    let seconds: f64 = std::env::var("ROS2_LATENCY_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60.0);
    let (_, server) = serve(
        "scenarios/live_apartment.toml",
        options(Some(1.0), seconds + 15.0),
    );
    let arrivals = finish(reader(&["latency", &seconds.to_string()], 0));
    let (clock, _, _) = server.join().expect("server");
    let ms = clock.latencies_ms(&arrivals["arrivals"]);
    print_latency("a Cyclone DDS reader", &ms);
}

fn max_speed() {
    let path = "scenarios/station_to_table_amcl.toml";
    let duration = 3000.0;
    let (headless, (rtf, samples, (_, report, served_cpu))) =
        around_headless(path, duration, || {
            let (_, server) = serve(path, options(None, duration));
            let r = reader(&["everything", "6"], 19);
            let (from, to) = (Instant::now(), Instant::now() + Duration::from_secs(5));
            let samples = finish(r);
            let served = server.join().expect("server");
            (served.0.rate_between(from, to), samples, served)
        });
    print_max(
        "a Cyclone reader (nice 19)",
        rtf,
        &report,
        served_cpu,
        &headless,
    );
    println!("  samples read: {}", samples["samples"]);
}

fn fanout() {
    let (_, server) = serve(
        "scenarios/station_to_table_amcl.toml",
        options(Some(10.0), 400.0),
    );
    let r = finish(reader(&["fanout", "20", "15"], 0));
    let _ = server.join().expect("server");
    let counts = |key: &str| -> Vec<u64> {
        r[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect()
    };
    let (odom, scan) = (counts("odom"), counts("scan"));
    println!(
        "fan-out, 20 Cyclone participants on /scan (best effort) + /odom (reliable) at --speed 10: {} gaps in the reliable /odom stamps; /odom per reader {}..{}, /scan {}..{}",
        r["odom_gaps"],
        odom.iter().min().unwrap(),
        odom.iter().max().unwrap(),
        scan.iter().min().unwrap(),
        scan.iter().max().unwrap(),
    );
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    if std::env::var_os(IN_NETNS).is_none() {
        // Again, inside a private network namespace (DDS discovery is multicast).
        let status = Command::new(root().join("tests/interop/netns.sh"))
            .arg(std::env::current_exe().expect("the bench binary"))
            .args(std::env::args().skip(1))
            .env(IN_NETNS, "1")
            .status()
            .expect("netns.sh runs");
        std::process::exit(status.code().unwrap_or(1));
    }
    let which = std::env::var("ROS2_BENCH").unwrap_or_default();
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
