//! What the harness feeds the binary: per file type, a base input made from
//! the shipped files (shortened so one case takes a second or so: the
//! harness looks for bad handling, not long runs), the mutation applied to
//! it and the command that reads it.

use std::path::{Path, PathBuf};

use super::mcap;
use super::mutate::{self, Stream, chance};
use rand::RngExt;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One case: the arguments, and the outputs to scan for NaN and inf.
pub struct Case {
    /// `navtwin` arguments (paths relative to the case's folder).
    pub args: Vec<String>,
    /// Output files or folders, relative to the case's folder.
    pub outputs: Vec<PathBuf>,
}

/// Inputs every case may start from, made once per harness run.
pub struct Bases {
    /// A survey readings file (a short random walk, 200-odd readings).
    pub readings: String,
    /// A map file of `magmap --out`.
    pub map: String,
    /// A map_server map exported from the TruckLab world: yaml and pgm.
    pub yaml: String,
    /// Its image.
    pub pgm: Vec<u8>,
    /// A short run's bag (`run --mcap`).
    pub bag: Vec<u8>,
    /// The scenario that bag replays through.
    pub replay_scenario: String,
}

/// Simulated seconds a fuzzed scenario runs at most.
const SHORT_S: f64 = 4.0;

/// A shipped scenario with absolute world and robot paths, cut to `SHORT_S`.
pub fn shipped_scenario(name: &str) -> toml::Table {
    let dir = root().join("scenarios");
    let text = std::fs::read_to_string(dir.join(name)).expect("shipped scenario");
    let mut table: toml::Table = text.parse().expect("shipped scenario parses");
    for key in ["world", "robot"] {
        let rel = table[key].as_str().expect("a path").to_string();
        let abs = dir.join(rel).canonicalize().expect("shipped file");
        table.insert(key.into(), abs.display().to_string().into());
    }
    let d = table
        .get("duration")
        .and_then(|d| d.as_float())
        .unwrap_or(SHORT_S);
    table.insert("duration".into(), d.min(SHORT_S).into());
    if let Some(survey) = table.get_mut("survey").and_then(|s| s.as_table_mut()) {
        survey.remove("duration");
    }
    table
}

fn write(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) {
    std::fs::write(dir.join(name), bytes).expect("write case input");
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

fn abs(rel: &str) -> String {
    root().join(rel).display().to_string()
}

/// The scenarios the harness mutates.
const SCENARIOS: [&str; 8] = [
    "station_to_kitchen.toml",
    "fleet_face_to_face.toml",
    "fleet_door_swap.toml",
    "station_to_table_amcl.toml",
    "replan_around_a_box.toml",
    "survey_random_walk.toml",
    "survey_then_visit_strongest_field.toml",
    "station_to_table_pure_pursuit.toml",
];

/// A target's case builder: the case's inputs go into the folder given.
pub type Build = fn(&mut Stream, &Bases, &Path) -> Case;

/// The targets, by name.
pub const TARGETS: [(&str, Build); 12] = [
    ("run scenario", run_scenario),
    ("run world", run_world),
    ("plan world", plan_world),
    ("robot urdf+toml", robot),
    ("map_server yaml/pgm", map_server),
    ("sweep", sweep),
    ("magmap readings", magmap_readings),
    ("magmap --at / map csv", magmap_points),
    ("survey --calibration", survey_calibration),
    ("flags", flags),
    ("replay bag", replay_bag),
    ("localize map csv", localize_map),
];

fn run_scenario(rng: &mut Stream, _: &Bases, dir: &Path) -> Case {
    let base = shipped_scenario(mutate::pick_str(rng, &SCENARIOS));
    let text = mutate::toml_text(rng, &toml::to_string(&base).expect("toml"));
    write(dir, "s.toml", text);
    Case {
        args: args(&["run", "s.toml", "--report", "report.json", "--log", "log"]),
        outputs: vec!["report.json".into(), "log".into()],
    }
}

/// A short raw-timeline run in the world file `w.toml`.
fn scenario_in(dir: &Path, world: &str, robot: &str) {
    let mut s = shipped_scenario("station_to_table_amcl.toml");
    s.insert("world".into(), world.into());
    s.insert("robot".into(), robot.into());
    s.insert("duration".into(), 2.0.into());
    s.remove("goals");
    s.insert("goals".into(), toml::Value::Array(vec![]));
    s.insert("mode".into(), "auto".into());
    s.remove("expect");
    write(dir, "s.toml", toml::to_string(&s).expect("toml"));
}

fn mutated_world(rng: &mut Stream, dir: &Path) {
    let name = if chance(rng, 0.5) {
        "worlds/apartment.toml"
    } else {
        "worlds/empty_6x6.toml"
    };
    let text = std::fs::read_to_string(root().join(name)).expect("world");
    write(dir, "w.toml", mutate::toml_text(rng, &text));
}

fn run_world(rng: &mut Stream, _: &Bases, dir: &Path) -> Case {
    mutated_world(rng, dir);
    scenario_in(dir, "w.toml", &abs("robots/turtlebot3_waffle_pi.urdf"));
    Case {
        args: args(&["run", "s.toml", "--report", "report.json"]),
        outputs: vec!["report.json".into()],
    }
}

fn plan_world(rng: &mut Stream, _: &Bases, dir: &Path) -> Case {
    mutated_world(rng, dir);
    let robot = abs("robots/turtlebot3_waffle_pi.urdf");
    let mut a = args(&[
        "plan", "--world", "w.toml", "--from", "0,0", "--to", "1.5,0.5",
    ]);
    a.extend(args(&["--repeats", "1", "--json", "--robot", &robot]));
    if chance(rng, 0.3) {
        a = args(&["map", "w.toml", "--out", "map", "--robot", &robot]);
    }
    Case {
        args: a,
        outputs: vec!["map".into()],
    }
}

fn robot(rng: &mut Stream, _: &Bases, dir: &Path) -> Case {
    let stem = if chance(rng, 0.5) {
        "turtlebot3_waffle_pi"
    } else {
        "turtlebot3_burger"
    };
    let urdf = std::fs::read_to_string(root().join(format!("robots/{stem}.urdf"))).expect("urdf");
    let params = std::fs::read_to_string(root().join(format!("robots/{stem}.toml"))).expect("toml");
    if chance(rng, 0.5) {
        write(dir, "r.urdf", mutate::numbers_text(rng, &urdf));
        write(dir, "r.toml", params);
    } else {
        write(dir, "r.urdf", urdf);
        write(dir, "r.toml", mutate::toml_text(rng, &params));
    }
    if chance(rng, 0.5) {
        return Case {
            args: args(&["robot", "r.urdf"]),
            outputs: vec![],
        };
    }
    scenario_in(dir, &abs("worlds/apartment.toml"), "r.urdf");
    Case {
        args: args(&["run", "s.toml", "--report", "report.json"]),
        outputs: vec!["report.json".into()],
    }
}

fn map_server(rng: &mut Stream, bases: &Bases, dir: &Path) -> Case {
    if chance(rng, 0.5) {
        write(dir, "m.yaml", mutate::bytes_text(rng, &bases.yaml));
        write(dir, "m.pgm", &bases.pgm);
    } else {
        write(dir, "m.yaml", &bases.yaml);
        write(dir, "m.pgm", mutate::bytes(rng, &bases.pgm));
    }
    let robot = abs("robots/turtlebot3_waffle_pi.urdf");
    let mut a = args(&[
        "plan", "--world", "m.yaml", "--from", "0.5,0.5", "--to", "2,2",
    ]);
    a.extend(args(&["--repeats", "1", "--robot", &robot]));
    if chance(rng, 0.4) {
        a = args(&["map", "m.yaml", "--out", "out", "--robot", &robot]);
    }
    Case {
        args: a,
        outputs: vec!["out".into()],
    }
}

fn sweep(rng: &mut Stream, _: &Bases, dir: &Path) -> Case {
    let mut base = shipped_scenario("station_to_table_amcl.toml");
    base.insert("duration".into(), 1.0.into());
    let sweep = "scenario = \"base.toml\"\n\
        metrics = [\"odometry_error.position_m\", \"mission.localization.rmse_m\", \"timing.wall_s\"]\n\
        [[axes]]\npath = \"follower.rotate_then_drive.speed\"\nvalues = [0.05, 0.1]\n\
        [[axes]]\nname = \"alpha\"\npath = [\"localization.amcl.odom_alpha1\", \"localization.amcl.odom_alpha3\"]\nvalues = [0.1]\n\
        [[axes]]\npath = \"seed\"\nrange = { from = 1, to = 2, step = 1 }\n";
    let base = toml::to_string(&base).expect("toml");
    if chance(rng, 0.7) {
        write(dir, "sweep.toml", mutate::toml_text(rng, sweep));
        write(dir, "base.toml", base);
    } else {
        write(dir, "sweep.toml", sweep);
        write(dir, "base.toml", mutate::toml_text(rng, &base));
    }
    let jobs = if chance(rng, 0.5) { "1" } else { "2" };
    Case {
        args: args(&["sweep", "sweep.toml", "--out", "out", "--jobs", jobs]),
        outputs: vec!["out".into()],
    }
}

const MODELS: [&str; 4] = ["reduced-rank", "curl-free", "individual", "joint"];

fn magmap_readings(rng: &mut Stream, bases: &Bases, dir: &Path) -> Case {
    write(dir, "r.csv", mutate::csv_text(rng, &bases.readings));
    let world = abs("worlds/apartment.toml");
    let robot = abs("robots/turtlebot3_waffle_pi.urdf");
    let model = mutate::pick_str(rng, &MODELS);
    let mut a = args(&["magmap", "r.csv", "--world", &world, "--robot", &robot]);
    if chance(rng, 0.25) {
        a.extend(args(&[
            "--study", "--sizes", "20,40", "--basis", "32", "--out", "out",
        ]));
        if chance(rng, 0.5) {
            a.extend(args(&["--model", model]));
        }
    } else {
        a.extend(args(&[
            "--model",
            model,
            "--basis",
            "64",
            "--out",
            "out/map.csv",
            "--json",
        ]));
        std::fs::create_dir_all(dir.join("out")).expect("out");
    }
    Case {
        args: a,
        outputs: vec!["out".into()],
    }
}

fn magmap_points(rng: &mut Stream, bases: &Bases, dir: &Path) -> Case {
    if chance(rng, 0.5) {
        write(dir, "r.csv", &bases.readings);
        write(dir, "p.csv", mutate::csv_text(rng, &bases.map));
        return Case {
            args: args(&[
                "magmap",
                "r.csv",
                "--model",
                "reduced-rank",
                "--basis",
                "32",
                "--at",
                "p.csv",
                "--out",
                "map.csv",
            ]),
            outputs: vec!["map.csv".into()],
        };
    }
    write(dir, "m.csv", mutate::csv_text(rng, &bases.map));
    let mut s = shipped_scenario("station_to_table_amcl.toml");
    s.insert("duration".into(), 2.0.into());
    let goal: toml::Table = toml::from_str("to = \"max_field@m.csv\"").expect("goal");
    s.insert("goals".into(), toml::Value::Array(vec![goal.into()]));
    s.remove("expect");
    write(dir, "s.toml", toml::to_string(&s).expect("toml"));
    Case {
        args: args(&["run", "s.toml", "--report", "report.json"]),
        outputs: vec!["report.json".into()],
    }
}

/// A replay of `bag.mcap` through `s.toml`, its report to `report.json`.
pub const REPLAY: [&str; 6] = [
    "replay",
    "bag.mcap",
    "--scenario",
    "s.toml",
    "--report",
    "report.json",
];

fn replay_bag(rng: &mut Stream, bases: &Bases, dir: &Path) -> Case {
    let (bag, _) = mcap::damage(rng, &bases.bag);
    write(dir, "bag.mcap", bag);
    write(dir, "s.toml", &bases.replay_scenario);
    let mut a = args(&REPLAY);
    if chance(rng, 0.5) {
        a.push("--recover".into());
    }
    Case {
        args: a,
        outputs: vec!["report.json".into()],
    }
}

fn localize_map(rng: &mut Stream, bases: &Bases, dir: &Path) -> Case {
    write(dir, "r.csv", &bases.readings);
    let map = if chance(rng, 0.5) {
        mutate::csv_text(rng, &bases.map)
    } else {
        mutate::numbers_text(rng, &bases.map)
    };
    write(dir, "m.csv", map);
    Case {
        args: args(&[
            "localize",
            "r.csv",
            "--map",
            "m.csv",
            "--world",
            &abs("worlds/apartment.toml"),
            "--particles",
            "500",
            "--min-particles",
            "100",
            "--out",
            "track.csv",
        ]),
        outputs: vec!["track.csv".into()],
    }
}

fn survey_calibration(rng: &mut Stream, _: &Bases, dir: &Path) -> Case {
    let mut s = shipped_scenario("survey_random_walk.toml");
    s.insert("duration".into(), 3.0.into());
    s.remove("expect");
    write(dir, "s.toml", toml::to_string(&s).expect("toml"));
    let cal = "offset_ut = [-1.4775, 0.8166, 0.0]\ngain = [1.0021, 0.9979, 1.0]\n";
    write(dir, "cal.toml", mutate::toml_text(rng, cal));
    Case {
        args: args(&[
            "survey",
            "s.toml",
            "--out",
            "r.csv",
            "--calibration",
            "cal.toml",
            "--report",
            "report.json",
        ]),
        outputs: vec!["r.csv".into(), "report.json".into()],
    }
}

/// Edge values for command-line numbers.
const FLAG_VALUES: [&str; 12] = [
    "0",
    "-1",
    "1e308",
    "nan",
    "inf",
    "100000",
    "1e-300",
    "100",
    "abc",
    "-0",
    "4097",
    "18446744073709551616",
];

fn flags(rng: &mut Stream, bases: &Bases, dir: &Path) -> Case {
    let v = mutate::pick_str(rng, &FLAG_VALUES);
    let world = abs("worlds/apartment.toml");
    let robot = abs("robots/turtlebot3_waffle_pi.urdf");
    write(dir, "r.csv", &bases.readings);
    let magmap = ["magmap", "r.csv", "--model", "reduced-rank", "--world"];
    let plan = [
        "plan",
        "--from",
        "station",
        "--to",
        "bed",
        "--repeats",
        "1",
        "--world",
    ];
    let study = [
        "plan",
        "--study",
        "--repeats",
        "1",
        "--out",
        "out",
        "--world",
    ];
    let (command, flag): (&[&str], &str) = match rng.random_range(0..7) {
        0 => (&magmap, "--basis"),
        1 => (&magmap, "--spacing"),
        2 => (&plan, "--inflation"),
        3 => (&plan, "--resolution"),
        4 => (&plan, "--margin"),
        5 => (&study, "--pairs"),
        _ => {
            let mut s = shipped_scenario("station_to_kitchen.toml");
            s.insert("duration".into(), 1.0.into());
            write(dir, "base.toml", toml::to_string(&s).expect("toml"));
            write(
                dir,
                "sweep.toml",
                "scenario = \"base.toml\"\nmetrics = [\"distance_m\"]\n[[axes]]\npath = \"seed\"\nvalues = [1, 2]\n",
            );
            return Case {
                args: args(&["sweep", "sweep.toml", "--out", "out", "--jobs", v]),
                outputs: vec!["out".into()],
            };
        }
    };
    let mut a = args(command);
    a.extend([world, "--robot".into(), robot, flag.into(), v.into()]);
    Case {
        args: a,
        outputs: vec!["out".into()],
    }
}

/// A short run's bag (made in `work` by the binary) and the scenario it
/// replays through.
pub fn bag_base(work: &Path) -> (Vec<u8>, String) {
    let mut replayed = shipped_scenario("station_to_table_amcl.toml");
    replayed.remove("expect");
    let scenario = toml::to_string(&replayed).expect("toml");
    std::fs::write(work.join("replayed.toml"), &scenario).expect("write");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_navtwin"))
        .args(["run", "replayed.toml", "--mcap", "bag.mcap"])
        .current_dir(work)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("navtwin runs");
    assert!(status.success(), "recording the base bag");
    (std::fs::read(work.join("bag.mcap")).expect("bag"), scenario)
}

/// Makes the base inputs with the binary itself: a short survey, a map fit
/// on it, and a map_server export.
pub fn bases(work: &Path) -> Bases {
    let run = |args: &[&str]| {
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_navtwin"))
            .args(args)
            .current_dir(work)
            .stdout(std::process::Stdio::null())
            .status()
            .expect("navtwin runs");
        assert!(status.success(), "making a base input: {args:?}");
    };
    let mut s = shipped_scenario("survey_random_walk.toml");
    s.insert("duration".into(), 25.0.into());
    s.remove("expect");
    std::fs::write(work.join("survey.toml"), toml::to_string(&s).expect("toml")).expect("write");
    run(&["survey", "survey.toml", "--out", "readings.csv"]);
    let world = abs("worlds/apartment.toml");
    let robot = abs("robots/turtlebot3_waffle_pi.urdf");
    run(&[
        "magmap",
        "readings.csv",
        "--world",
        &world,
        "--robot",
        &robot,
        "--model",
        "reduced-rank",
        "--basis",
        "32",
        "--out",
        "map.csv",
    ]);
    run(&[
        "map",
        &abs("worlds/empty_6x6.toml"),
        "--out",
        "exported",
        "--robot",
        &robot,
    ]);
    let exported = work.join("exported");
    let yaml_file = std::fs::read_dir(&exported)
        .expect("exported")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "yaml"))
        .expect("a yaml");
    let yaml = std::fs::read_to_string(&yaml_file).expect("yaml");
    let image = yaml
        .lines()
        .find_map(|l| l.strip_prefix("image:"))
        .expect("image key")
        .trim()
        .to_string();
    let (bag, replay_scenario) = bag_base(work);
    Bases {
        bag,
        replay_scenario,
        readings: std::fs::read_to_string(work.join("readings.csv")).expect("readings"),
        map: std::fs::read_to_string(work.join("map.csv")).expect("map"),
        yaml: yaml.replace(&image, "m.pgm"),
        pgm: std::fs::read(exported.join(&image)).expect("pgm"),
    }
}
