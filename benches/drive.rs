//! `navtwin drive` benchmarks against a served twin on loopback, at 1×
//! real time (`navtwin serve scenarios/robot_with_a_box.toml --clock wall`,
//! stamped by the wall clock as a robot's computer stamps):
//!
//! - control latency: a scan's stamp to the first `/cmd_vel` the drive
//!   sends after it, p50 and p99 over a 90 s drive to the table (the goal:
//!   p99 under 10 ms), as the drive's report measures it (on the robot's
//!   clock as estimated, so less the link's least delay, also printed);
//! - CPU: the drive's user + system time over its wall time, as a share of
//!   one core (the budget of a Raspberry Pi 3B+).
//!
//! A timed harness rather than criterion: the figures come from one live
//! drive. Run: `cargo bench --bench drive`.

#[path = "common/cpu.rs"]
#[allow(dead_code)]
mod cpu;
#[path = "../tests/common/interop.rs"]
#[allow(dead_code)]
mod interop;

use std::path::Path;
use std::time::Instant;

use navtwin::edges::drive::robot::LinkOptions;
use navtwin::edges::ros::names::Names;
use navtwin::rosmsg::Flavor;
use navtwin::run::scenario::Scenario;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn main() {
    let served = interop::Served::start(
        &root().join("scenarios/robot_with_a_box.toml"),
        &["--speed", "1", "--clock", "wall", "--duration", "150"],
    );
    let scenario = Scenario::load(&root().join("scenarios/drive_station_to_table.toml"))
        .expect("the drive scenario loads");
    let link = LinkOptions {
        url: served.url.clone(),
        ros2: None,
        flavor: Flavor::Ros2,
        names: Names::default(),
        stamped_cmd_vel: false,
        odom_stale: 0.5,
        scan_stale: 0.6,
        give_up: 10.0,
        truth_topic: None,
    };
    let (wall, cpu) = (Instant::now(), cpu::process());
    let driven = navtwin::edges::drive::drive(&scenario, link, Some(90.0), None, &mut [], |_| {})
        .expect("the drive runs");
    let (wall, cpu) = (wall.elapsed().as_secs_f64(), cpu::process() - cpu);
    let _ = served.stop();
    let link = driven.report.link.expect("a link report");
    let l = link.control_latency.expect("commands after scans");
    let goal = driven
        .report
        .mission
        .as_ref()
        .and_then(|m| m.goals.first())
        .map_or("no goal".to_string(), |g| {
            format!("reached: {}", g.outcome.reached)
        });
    println!(
        "drive/control latency: scan stamp → /cmd_vel sent, p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms \
         over {} scans (robot clock offset estimated at {:+.2} ms); goal p99 < 10 ms",
        l.p50_ms,
        l.p99_ms,
        l.max_ms,
        l.samples,
        link.clock_offset_s.unwrap_or(f64::NAN) * 1e3
    );
    println!(
        "drive/cpu: {cpu:.2} s of CPU over {wall:.1} s at 1× real time: {:.1} % of one core ({goal})",
        100.0 * cpu / wall
    );
}
