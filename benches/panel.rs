//! The control panel's figures, in headless Chromium against `navtwin serve
//! --http` at `--speed 1` (the robot's own rates: scans at 5 Hz, odometry at
//! 30 Hz) with AMCL at 500 particles updating at every scan, while a
//! roslibpy client sends the robot from destination to destination:
//!
//! - page load to first map drawn (ms, five fresh loads);
//! - frames drawn, animation frames and messages a second, and long tasks,
//!   over 30 s at the start and at the end;
//! - the tab's memory (JS heap, DOM nodes, renderer RSS) at the start and
//!   after `PANEL_BENCH_MINUTES` minutes (10 by default).
//!
//! A timed harness rather than criterion: the figures come from one live
//! run. Run: `cargo bench --bench panel`.

#[path = "../tests/common/interop.rs"]
#[allow(dead_code)]
mod interop;

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn main() {
    let minutes = std::env::var("PANEL_BENCH_MINUTES").unwrap_or_else(|_| "10".into());
    let dir = std::env::temp_dir().join(format!("navtwin-panel-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let scenario = interop::scenario_with(
        &dir,
        "live_apartment.toml",
        "[localization.amcl]\nmin_particles = 500\nmax_particles = 500\nupdate_min_d = 0.0\nupdate_min_a = 0.0",
    );
    let served = interop::Served::start(&scenario, &["--speed", "1", "--http", "0"]);
    let panel = served.panel.clone().expect("the panel's URL");
    let out = Command::new(interop::clients().join("venv/bin/python"))
        .arg(root().join("benches/panel_client.py"))
        .args([&panel, &served.port.to_string(), &minutes])
        .output()
        .expect("the bench client runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value =
        serde_json::from_str(text.lines().last().unwrap_or("{}")).expect("the client's JSON");
    let loads = &r["first_map_ms"];
    println!(
        "page load to first map drawn: median {} ms (of {loads})",
        loads[2]
    );
    for at in ["start", "end"] {
        let s = &r[at];
        println!(
            "{at}: {:.1} frames drawn/s, {:.1} animation frames/s, {:.0} messages/s, {} long tasks in 30 s, {} particles; JS heap {:.1} MB used of {:.1} MB, {} DOM nodes, renderer RSS {} MB",
            s["drawn_per_s"].as_f64().unwrap(),
            s["animation_frames_per_s"].as_f64().unwrap(),
            s["messages_per_s"].as_f64().unwrap(),
            s["long_tasks"],
            s["particles"],
            s["js_heap_used_mb"].as_f64().unwrap(),
            s["js_heap_total_mb"].as_f64().unwrap(),
            s["dom_nodes"],
            s["renderer_rss_mb"]
        );
    }
    println!("(after {minutes} minutes at --speed 1)");
    let _ = std::fs::remove_dir_all(&dir);
}
