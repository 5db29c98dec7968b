//! Behaviour pinned byte for byte: every scenario in `scenarios/` run with
//! its own seed (its report with the wall-clock figures set aside, its
//! `--log` CSVs and its `--mcap` bag), a survey's readings, a magnetic map
//! and a localization on them, and a small sweep. Each output's SHA-256 is
//! compared with `tests/goldens/manifest.txt`; a change that is meant to
//! change behaviour rewrites it with `NAVTWIN_BLESS_GOLDENS=1`.
//!
//! The hashes hold for one build on one kind of machine: the linear algebra
//! picks its SIMD kernels at run time (AVX2 + FMA here).

mod common;

use common::root;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Keys whose values are wall-clock figures (or depend on them), dropped from
/// JSON outputs before hashing.
const WALL_CLOCK_KEYS: [&str; 5] = ["timing", "seconds", "fit_seconds", "update_ms", "wall_s"];

/// Files whose contents are wall-clock figures, not hashed.
const WALL_CLOCK_FILES: [&str; 2] = ["timing.csv", "timing_summary.csv"];

/// One command and the folder it writes into.
struct Case {
    name: String,
    args: Vec<String>,
}

fn case(name: &str, args: &[&str]) -> Case {
    Case {
        name: name.to_string(),
        args: args.iter().map(|a| a.to_string()).collect(),
    }
}

/// Every case, in the order they must run (later ones read earlier outputs).
fn cases() -> Vec<Vec<Case>> {
    let mut scenarios: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenarios.sort();
    let runs = scenarios
        .iter()
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().to_string();
            let rel = format!("scenarios/{stem}.toml");
            case(
                &format!("run/{stem}"),
                &[
                    "run",
                    &rel,
                    "--report",
                    "{out}/report.json",
                    "--log",
                    "{out}/log",
                    "--mcap",
                    "{out}/run.mcap",
                ],
            )
        })
        .collect();
    let survey = vec![
        case(
            "survey",
            &[
                "survey",
                "scenarios/survey_lawnmower.toml",
                "--out",
                "{out}/readings.csv",
                "--report",
                "{out}/report.json",
            ],
        ),
        case(
            "sweep",
            &[
                "sweep",
                "tests/goldens/sweep.toml",
                "--out",
                "{out}/sweep",
                "--jobs",
                "2",
            ],
        ),
    ];
    let maps = ["curl-free", "reduced-rank"]
        .iter()
        .map(|model| {
            case(
                &format!("magmap/{model}"),
                &[
                    "magmap",
                    "{root}/survey/readings.csv",
                    "--world",
                    "worlds/apartment.toml",
                    "--model",
                    model,
                    "--score",
                    "--out",
                    "{out}/map.csv",
                    "--json",
                ],
            )
        })
        .collect();
    let localize = vec![case(
        "localize",
        &[
            "localize",
            "{root}/survey/readings.csv",
            "--map",
            "{root}/magmap/curl-free/map.csv",
            "--world",
            "worlds/apartment.toml",
            "--out",
            "{out}/track.csv",
            "--json",
        ],
    )];
    vec![runs, survey, maps, localize]
}

/// `text` without the lines of the keys in [`WALL_CLOCK_KEYS`] (pretty-printed
/// JSON: one key a line, an object or array value closed at its own depth).
fn without_wall_clock(text: &str) -> String {
    let mut kept = String::new();
    let mut skipping: Option<i64> = None;
    for line in text.lines() {
        if let Some(depth) = skipping.as_mut() {
            *depth += line.matches(['{', '[']).count() as i64;
            *depth -= line.matches(['}', ']']).count() as i64;
            if *depth <= 0 {
                skipping = None;
            }
            continue;
        }
        let key = line.trim_start();
        if WALL_CLOCK_KEYS
            .iter()
            .any(|k| key.starts_with(&format!("\"{k}\":")))
        {
            let open = line.matches(['{', '[']).count() as i64;
            let close = line.matches(['}', ']']).count() as i64;
            if open > close {
                skipping = Some(open - close);
            }
            continue;
        }
        kept.push_str(line);
        kept.push('\n');
    }
    kept
}

/// Every file under `dir` (relative path → SHA-256), wall-clock parts aside.
fn hashes(dir: &Path, base: &Path, out: &mut BTreeMap<String, String>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("output folder")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            hashes(&path, base, out);
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if WALL_CLOCK_FILES.contains(&name.as_str()) {
            continue;
        }
        let bytes = std::fs::read(&path).expect("output file");
        let bytes = if name.ends_with(".json") || name == "stdout" {
            without_wall_clock(&String::from_utf8_lossy(&bytes)).into_bytes()
        } else {
            bytes
        };
        let rel = path
            .strip_prefix(base)
            .unwrap()
            .to_string_lossy()
            .to_string();
        out.insert(rel, format!("{:x}", Sha256::digest(&bytes)));
    }
}

/// Runs one case into `work/<name>`; its exit code and, for a `--json`
/// command, its standard output are outputs too.
fn run_case(case: &Case, work: &Path) {
    let out = work.join(&case.name);
    std::fs::create_dir_all(&out).expect("case folder");
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| {
            a.replace("{out}", &out.to_string_lossy())
                .replace("{root}", &work.to_string_lossy())
        })
        .collect();
    let output = Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .current_dir(root())
        .args(&args)
        .output()
        .expect("navtwin runs");
    let code = output.status.code().unwrap_or(-1);
    std::fs::write(out.join("exit"), format!("{code}\n")).expect("exit code");
    if args.iter().any(|a| a == "--json") {
        std::fs::write(out.join("stdout"), &output.stdout).expect("stdout");
    }
    assert!(
        code == 0 || code == 1,
        "{}: exit {code}\n{}",
        case.name,
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn every_output_matches_its_golden() {
    let work = common::temp_dir("goldens");
    for stage in cases() {
        // Two at a time: the machine's two cores.
        for pair in stage.chunks(2) {
            std::thread::scope(|s| {
                for c in pair {
                    let work = &work;
                    s.spawn(move || run_case(c, work));
                }
            });
        }
    }
    let mut found = BTreeMap::new();
    hashes(&work, &work, &mut found);
    let manifest_path = root().join("tests/goldens/manifest.txt");
    let text: String = found.iter().map(|(k, v)| format!("{v}  {k}\n")).collect();
    if std::env::var_os("NAVTWIN_BLESS_GOLDENS").is_some() {
        std::fs::write(&manifest_path, &text).expect("write the manifest");
        return;
    }
    let expected: BTreeMap<String, String> = std::fs::read_to_string(&manifest_path)
        .expect("tests/goldens/manifest.txt")
        .lines()
        .filter_map(|l| l.split_once("  "))
        .map(|(h, k)| (k.to_string(), h.to_string()))
        .collect();
    let mut differ = Vec::new();
    for (k, h) in &expected {
        match found.get(k) {
            Some(f) if f == h => {}
            Some(_) => differ.push(format!("changed: {k}")),
            None => differ.push(format!("missing: {k}")),
        }
    }
    for k in found.keys().filter(|k| !expected.contains_key(*k)) {
        differ.push(format!("new: {k}"));
    }
    assert!(
        differ.is_empty(),
        "{} of {} outputs differ from tests/goldens/manifest.txt (outputs kept in {}):\n{}",
        differ.len(),
        expected.len(),
        work.display(),
        differ.join("\n")
    );
    let _ = std::fs::remove_dir_all(&work);
}
