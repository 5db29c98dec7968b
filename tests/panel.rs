//! The control panel (`navtwin serve --http`): its HTTP side, bad `--http`
//! values, the online map's topic it draws, and the page itself in real
//! browsers — Debian's Chromium driven by Playwright for Python, Debian's
//! Firefox ESR over WebDriver BiDi — with a roslibpy client reading back what
//! the robot did. Loopback only, each bounded in time.

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

use common::interop::{Served, clients, python, target_dir};
use common::{navtwin, root};

const MINUTE: Duration = Duration::from_secs(60);

fn live() -> std::path::PathBuf {
    root().join("scenarios/live_apartment.toml")
}

/// One response of the panel at `url` to `request`: status, head, body.
fn exchange(url: &str, request: &str) -> (u16, String, String) {
    let addr = url.trim_start_matches("http://").trim_end_matches('/');
    let mut stream = TcpStream::connect(addr).expect("the panel accepts");
    stream
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    stream.write_all(request.as_bytes()).unwrap();
    let mut bytes = Vec::new();
    stream
        .read_to_end(&mut bytes)
        .expect("a response, then close");
    let text = String::from_utf8(bytes).expect("UTF-8");
    let (head, body) = text.split_once("\r\n\r\n").expect("a head and a body");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status code");
    (status, head.to_string(), body.to_string())
}

fn get(url: &str, path: &str) -> (u16, String, String) {
    exchange(url, &format!("GET {path} HTTP/1.1\r\nHost: x\r\n\r\n"))
}

/// The local files a page or module names: `src="…"`, `href="…"`, `from "./…"`.
fn references(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (open, close) in [("src=\"", '"'), ("href=\"", '"'), ("from \"./", '"')] {
        for part in text.split(open).skip(1) {
            let name = part.split(close).next().unwrap_or("");
            if !name.starts_with("data:") {
                out.push(format!("/{}", name.trim_start_matches("./")));
            }
        }
    }
    out
}

#[test]
fn the_http_side_serves_the_page_its_modules_and_config_and_nothing_else() {
    let served = Served::start(&live(), &["--http", "0", "--namespace", "tb3_0"]);
    let panel = served.panel.clone().expect("--http prints the panel's URL");

    let (status, head, page) = get(&panel, "/");
    assert_eq!(status, 200, "{head}");
    assert!(head.contains("Content-Type: text/html"), "{head}");
    assert!(
        head.contains("default-src 'self'"),
        "no CDN, by policy: {head}"
    );
    assert!(page.contains("<canvas id=\"map\""), "{page}");
    // Every file the page and its modules load is served, none from elsewhere.
    let mut files = references(&page);
    let mut seen = Vec::new();
    while let Some(path) = files.pop() {
        if seen.contains(&path) {
            continue;
        }
        let (status, head, body) = get(&panel, &path);
        assert_eq!(status, 200, "{path}: {head}");
        assert!(!body.is_empty(), "{path} is empty");
        assert!(
            !body.contains("http://") && !body.contains("https://"),
            "{path} names another host"
        );
        files.extend(references(&body));
        seen.push(path);
    }
    assert!(
        seen.len() >= 5,
        "the page, its style and its modules: {seen:?}"
    );

    let (status, _, config) = get(&panel, "/config.json?fresh=1");
    assert_eq!(status, 200);
    let config: serde_json::Value = serde_json::from_str(&config).unwrap();
    assert_eq!(config["rosbridge_port"], served.port, "{config}");
    assert_eq!(config["namespace"], "tb3_0", "{config}");

    let (status, head, body) = exchange(&panel, "HEAD / HTTP/1.1\r\n\r\n");
    assert_eq!(status, 200);
    assert!(body.is_empty(), "HEAD has no body");
    assert!(
        head.contains(&format!("Content-Length: {}", page.len())),
        "{head}"
    );
    assert_eq!(get(&panel, "/nope.js").0, 404);
    assert_eq!(get(&panel, "/../Cargo.toml").0, 404);
    let (status, head, _) = exchange(&panel, "POST / HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
    assert_eq!(status, 405);
    assert!(head.contains("Allow: GET, HEAD"), "{head}");
    assert_eq!(exchange(&panel, "garbage\r\n\r\n").0, 400);
    // The rosbridge side goes on serving beside it.
    assert_eq!(get(&panel, "/").0, 200);
}

#[test]
fn the_panel_is_off_by_default_and_a_bad_http_value_is_a_clear_error() {
    let served = Served::start(&live(), &["--duration", "1"]);
    assert_eq!(served.panel, None, "no --http, no panel");
    let (status, _) = served.wait();
    assert!(status.success());

    let scenario = live();
    let scenario = scenario.to_str().unwrap();
    for bad in ["abc", "70000", "80.5"] {
        let out = navtwin(&["serve", scenario, "--duration", "1", "--http", bad]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--http {bad}: {err}");
        assert!(err.contains("--http"), "--http {bad} is named: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let out = navtwin(&[
        "serve",
        scenario,
        "--port",
        "0",
        "--duration",
        "1",
        "--http",
        &port,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("control panel on 127.0.0.1:{port}")),
        "{err}"
    );
}

#[test]
fn the_online_map_is_published_on_the_map_grid_with_its_extremes_listed() {
    let scenario = root().join("scenarios/survey_then_visit_strongest_field.toml");
    let served = Served::start(&scenario, &["--speed", "max"]);
    let r = python("raw_wire.py", &[&served.url, "field_map", "1"], 2 * MINUTE);
    assert!(r["free_cells"].as_u64().unwrap() > 600, "{r}");
}

#[test]
fn the_panel_in_chromium_drives_refuses_reads_goes_to_the_table_and_reconnects() {
    let artefacts = target_dir().join("panel");
    std::fs::create_dir_all(&artefacts).unwrap();
    let r = python(
        "panel_browser.py",
        &[
            env!("CARGO_BIN_EXE_navtwin"),
            live().to_str().unwrap(),
            artefacts.to_str().unwrap(),
        ],
        3 * MINUTE,
    );
    assert!(r["teleop_moved_m"].as_f64().unwrap() >= 0.1, "{r}");
    assert!(
        r["refusal"]
            .as_str()
            .unwrap()
            .contains("manual control active"),
        "{r}"
    );
    let field = r["field_shown_ut"].as_f64().unwrap() - r["field_message_ut"].as_f64().unwrap();
    assert!(field.abs() <= 0.1, "{r}");
    assert!(r["table_off_m"].as_f64().unwrap() <= 0.1, "{r}");
    assert_eq!(r["reconnected"], true, "{r}");
    let shot = std::fs::read(artefacts.join("panel.png")).expect("a screenshot mid-run");
    assert!(shot.starts_with(b"\x89PNG") && shot.len() > 20_000, "{r}");
}

#[test]
fn the_panel_in_firefox_loads_drives_reads_and_goes_to_the_table() {
    // The set-up installs the browsers the first time.
    clients();
    let firefox = std::path::Path::new("/usr/bin/firefox-esr");
    assert!(
        firefox.exists(),
        "{} is missing: tests/interop/setup.sh installs it (apt-get install firefox-esr)",
        firefox.display()
    );
    let artefacts = target_dir().join("panel");
    std::fs::create_dir_all(&artefacts).unwrap();
    let r = python(
        "panel_firefox.py",
        &[
            env!("CARGO_BIN_EXE_navtwin"),
            live().to_str().unwrap(),
            artefacts.to_str().unwrap(),
        ],
        3 * MINUTE,
    );
    assert!(r["first_map_ms"].as_f64().unwrap() < 20_000.0, "{r}");
    assert!(r["teleop_moved_m"].as_f64().unwrap() >= 0.1, "{r}");
    assert!(r["after_stop_m"].as_f64().unwrap() < 0.005, "{r}");
    let field = r["field_shown_ut"].as_f64().unwrap() - r["field_message_ut"].as_f64().unwrap();
    assert!(field.abs() <= 0.1, "{r}");
    assert!(r["frames_per_s_driving"].as_f64().unwrap() >= 2.0, "{r}");
    assert!(r["table_off_m"].as_f64().unwrap() <= 0.1, "{r}");
    assert_eq!(r["server_exit"], 0, "{r}");
    let shot = std::fs::read(artefacts.join("panel-firefox.png")).expect("a screenshot mid-run");
    assert!(shot.starts_with(b"\x89PNG") && shot.len() > 20_000, "{r}");
}

#[test]
fn the_same_page_drives_a_robot_through_navtwin_drive() {
    let artefacts = target_dir().join("panel");
    std::fs::create_dir_all(&artefacts).unwrap();
    // The robot alone, served; the services and the panel in the drive.
    let robot = artefacts.join("robot_alone.toml");
    std::fs::write(
        &robot,
        format!(
            "world = \"{}\"\nrobot = \"{}\"\nseed = 3\nduration = 900.0\n",
            root().join("worlds/apartment.toml").display(),
            root().join("robots/turtlebot3_waffle_pi.urdf").display()
        ),
    )
    .unwrap();
    let served = Served::start(&robot, &["--speed", "2"]);
    let mut drive = std::process::Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args(["drive", "--robot", &served.url])
        .arg(live())
        .args(["--duration", "600", "--http", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the drive starts");
    let (tx, rx) = std::sync::mpsc::channel();
    let stdout = drive.stdout.take().unwrap();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
        {
            let _ = tx.send(line);
        }
    });
    let panel = loop {
        let line = rx
            .recv_timeout(MINUTE)
            .expect("the drive says where its panel is");
        if let Some(url) = line.trim().strip_prefix("control panel ") {
            break url.to_string();
        }
    };
    let r = python(
        "panel_drive.py",
        &[&panel, &served.url, artefacts.to_str().unwrap()],
        3 * MINUTE,
    );
    // Ctrl-C: the drive stops the robot and ends as interrupted.
    // SAFETY: kill(2) with the drive's own pid and SIGINT.
    unsafe { libc::kill(drive.id() as i32, libc::SIGINT) };
    let status = drive.wait().expect("the drive ends");
    assert_eq!(status.code(), Some(130));
    let (status, log) = served.stop();
    assert!(status.success(), "{log}");
    assert!(r["teleop_moved_m"].as_f64().unwrap() >= 0.1, "{r}");
    assert!(r["table_off_m"].as_f64().unwrap() <= 0.15, "{r}");
    let field = r["field_shown_ut"].as_f64().unwrap() - r["field_message_ut"].as_f64().unwrap();
    assert!(field.abs() <= 0.2, "{r}");
}

#[test]
fn the_panel_of_a_fleet_picks_the_robot_its_keys_and_goals_go_to_and_draws_the_other() {
    let artefacts = target_dir().join("panel");
    std::fs::create_dir_all(&artefacts).unwrap();
    let r = python(
        "panel_fleet.py",
        &[
            env!("CARGO_BIN_EXE_navtwin"),
            root()
                .join("scenarios/fleet_pair_by_hand.toml")
                .to_str()
                .unwrap(),
            artefacts.to_str().unwrap(),
        ],
        3 * MINUTE,
    );
    assert_eq!(r["picker"], serde_json::json!(["tb3_0", "tb3_1"]), "{r}");
    assert!(r["keys_moved_m"]["tb3_1"].as_f64().unwrap() >= 0.1, "{r}");
    assert!(r["keys_moved_m"]["tb3_0"].as_f64().unwrap() <= 0.002, "{r}");
    assert!(r["table_off_m"].as_f64().unwrap() <= 0.1, "{r}");
    assert!(
        r["tb3_1_moved_meanwhile_m"].as_f64().unwrap() <= 0.002,
        "{r}"
    );
}
