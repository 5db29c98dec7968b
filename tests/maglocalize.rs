//! The magnetic localizer end to end: a lawnmower survey of the field, a
//! curl-free map from it (as `navtwin magmap --out` writes it), then the
//! particle filter on the magnetometer against that map while the robot
//! drives on worn odometry: tracking from a known start, and a kidnapped
//! robot with unknown heading.

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use navtwin::run::report::Report;
use navtwin::run::runner;
use navtwin::run::scenario::Scenario;
use navtwin::run::study::magnetic::scenarios::{self, CALIBRATION, Paths, magnetic};
use navtwin::services::magmap::readings;
use navtwin::sim::true_world::TrueWorld;

fn paths() -> Paths {
    Paths {
        root: common::root().to_path_buf(),
    }
}

fn world_path(world: &str) -> PathBuf {
    paths().world(world)
}

fn scenario(name: &str, text: &str) -> Scenario {
    paths().scenario(name, text).expect("scenario parses")
}

/// A survey of `world` and the curl-free map fitted on it.
struct Fixture {
    dir: PathBuf,
    map: PathBuf,
}

fn fixture(world: &'static str) -> &'static Fixture {
    static STRONG: OnceLock<Fixture> = OnceLock::new();
    static OWN: OnceLock<Fixture> = OnceLock::new();
    static WEAK: OnceLock<Fixture> = OnceLock::new();
    let cell = match world {
        "apartment_strong_floor.toml" => &STRONG,
        "apartment.toml" => &OWN,
        _ => &WEAK,
    };
    cell.get_or_init(|| {
        let dir = common::temp_dir(&format!("maglocalize-{world}"));
        let (map, _) = scenarios::field_map(&paths(), world, &dir).expect("survey and map");
        Fixture { dir, map }
    })
}

/// `loops` tours at 0.2 m/s on worn odometry, localized by the field
/// against `world`'s map (its `[localization.magnetic]` lines `extra`).
fn tour(world: &'static str, loops: usize, seed: u64, extra: &str) -> Report {
    let loc = magnetic(
        &fixture(world).map,
        "min_particles = 500\nmax_particles = 2000",
        extra,
    );
    let text = scenarios::tour(&paths(), world, loops, seed, &loc, "");
    runner::run(&scenario("tour.toml", &text), None).expect("tour runs")
}

fn localization(r: &Report) -> &navtwin::eval::report::LocalizationStats {
    &r.mission.as_ref().expect("a mission").localization
}

// The twin has a truth, so the evaluation's figures are all there.

/// The estimate's RMS error, m.
fn rmse(r: &Report) -> f64 {
    localization(r).rmse_m.expect("an RMSE")
}

/// The odometry's largest drift, m.
fn drift(r: &Report) -> f64 {
    let m = r.mission.as_ref().expect("a mission");
    m.odometry.as_ref().expect("odometry drift").max_m
}

/// Distance truly driven, m.
fn driven(r: &Report) -> f64 {
    r.distance_m.expect("distance driven")
}

/// The lock figures.
fn lock(r: &Report) -> navtwin::eval::lock::LockStats {
    localization(r).lock.expect("lock figures")
}

#[test]
fn tracking_on_the_strong_floor_holds_a_tenth_of_a_metre_where_worn_odometry_drifts() {
    let r = tour("apartment_strong_floor.toml", 20, 1, "");
    let l = localization(&r);
    let (drift, driven, rmse) = (drift(&r), driven(&r), rmse(&r));
    eprintln!(
        "{driven:.1} m: magnetic RMSE {rmse:.3} m (max {:.3}), odometry drift up to {drift:.2} m, {} updates at {:.3} ms",
        l.max_m.unwrap_or(f64::NAN),
        l.filter_updates,
        r.timing.filter_update_ms.unwrap_or(0.0)
    );
    assert!(driven >= 200.0, "{driven}");
    assert!(drift >= 1.0, "worn odometry drifts {drift} m");
    assert!(rmse <= 0.10, "RMSE {rmse}");
    assert_eq!(r.collisions, Some(0));
}

#[test]
fn the_same_seed_gives_the_same_track() {
    let a = tour("apartment_strong_floor.toml", 1, 4, "");
    let b = tour("apartment_strong_floor.toml", 1, 4, "");
    assert_eq!(localization(&a).rmse_m, localization(&b).rmse_m);
    let x = |r: &Report| r.final_truth.as_ref().expect("a truth").x;
    assert_eq!(x(&a), x(&b));
    let c = tour("apartment_strong_floor.toml", 1, 5, "");
    assert_ne!(localization(&a).rmse_m, localization(&c).rmse_m);
}

#[test]
fn magnitude_only_still_beats_worn_odometry() {
    let r = tour("apartment_strong_floor.toml", 4, 2, "magnitude_only = true");
    let (rmse, drift) = (rmse(&r), drift(&r));
    eprintln!("magnitude only: RMSE {rmse:.3} m, odometry drift {drift:.2} m");
    assert!(rmse < 0.25 * drift, "{rmse} vs {drift}");
}

/// A kidnapped robot with unknown heading on `world`'s map, from a start
/// drawn from `seed`, random-walking for `seconds`.
fn kidnapped(world: &'static str, seed: u64, seconds: f64) -> Report {
    let w = TrueWorld::load(&world_path(world)).expect("world");
    let start = scenarios::random_start(&paths(), &w, seed).expect("a start");
    let text = scenarios::kidnapped(&paths(), world, &fixture(world).map, start, seed, seconds);
    runner::run(&scenario("kidnapped.toml", &text), None).expect("kidnapped runs")
}

#[test]
fn a_kidnapped_robot_with_unknown_heading_locks_within_five_metres() {
    let mut locked = 0;
    for seed in 1..=10 {
        let r = kidnapped("apartment_strong_floor.toml", seed, 60.0);
        let lock = lock(&r);
        eprintln!(
            "seed {seed}: {:.1} m driven, locked after {:?} m, RMSE after {:?} m, longest false lock {:.1} s",
            driven(&r),
            lock.lock_distance_m,
            lock.rmse_after_lock_m,
            lock.longest_false_lock_s
        );
        assert!(
            lock.longest_false_lock_s < 10.0,
            "seed {seed}: a false lock held {} s",
            lock.longest_false_lock_s
        );
        if lock.lock_distance_m.is_some_and(|d| d <= 5.0) {
            locked += 1;
        }
    }
    assert!(locked >= 9, "{locked} of 10 seeds locked within 5 m");
}

#[test]
fn a_filter_sure_of_a_wrong_start_finds_itself_lost_and_relocks() {
    // Told with certainty (σ 2 cm, 1°) that it starts where it is not, the
    // filter claims a position the field contradicts: its lost test spreads
    // fresh particles over the map and it locks on the truth. Without the
    // test it holds the wrong place.
    let world = "apartment_strong_floor.toml";
    let w = TrueWorld::load(&world_path(world)).expect("world");
    let p = paths();
    for seed in [1, 2] {
        let truth = scenarios::random_start(&p, &w, seed).expect("a start");
        let told = scenarios::random_start(&p, &w, seed + 100).expect("another");
        assert!(truth.distance(&told) > 1.0, "{truth:?} vs {told:?}");
        let sure = format!(
            "initial_pose_x = {}\ninitial_pose_y = {}\ninitial_pose_a = {}\n\
             initial_cov_xx = 0.0004\ninitial_cov_yy = 0.0004\ninitial_cov_aa = 0.0003",
            told.x, told.y, told.yaw
        );
        let text = scenarios::kidnapped(&p, world, &fixture(world).map, truth, seed, 60.0)
            .replace("global_localization = true", &sure);
        let with = runner::run(&scenario("told.toml", &text), None).expect("runs");
        let off = text.replace(
            "[localization.magnetic]\n",
            "[localization.magnetic]\nlost_nis = 0.0\n",
        );
        let without = runner::run(&scenario("told.toml", &off), None).expect("runs");
        let (l, l0) = (lock(&with), lock(&without));
        let restarts = localization(&with).relocalizations;
        eprintln!(
            "seed {seed}: lost test: {restarts} restart(s), locked after {:?} m, false lock {:.1} s; without: false lock {:.1} s, {:?}",
            l.lock_distance_m, l.longest_false_lock_s, l0.longest_false_lock_s, l0.lock_distance_m
        );
        assert!(restarts >= 1, "seed {seed}: never found itself lost");
        assert!(
            l.lock_distance_m.is_some_and(|d| d <= 5.0),
            "seed {seed}: {l:?}"
        );
        assert!(l.longest_false_lock_s < 10.0, "seed {seed}: {l:?}");
        assert_eq!(localization(&without).relocalizations, 0);
        assert!(l0.longest_false_lock_s >= 10.0, "seed {seed}: {l0:?}");
    }
}

#[test]
fn a_bad_map_file_is_named_with_its_line_and_column() {
    let dir = &fixture("apartment_strong_floor.toml").dir;
    let bad = dir.join("bad_map.csv");
    std::fs::write(
        &bad,
        "x,y,bx,by,bz,bx_std,by_std,bz_std,b_norm\n0,0,1,2,3,0.1,0.1,0.1,4\n0.05,0,1,2,nan,0.1,0.1,0.1,4\n",
    )
    .unwrap();
    let err = navtwin::services::localize::magnetic::field_grid::FieldGrid::load(&bad)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad_map.csv") && err.contains("line 3") && err.contains("bz"),
        "{err}"
    );
    let text = format!(
        "world = \"{}\"\nrobot = \"../robots/turtlebot3_waffle_pi.urdf\"\nduration = 1.0\n{}\n[[goals]]\nto = \"desk\"\n",
        world_path("apartment.toml").display(),
        magnetic(&bad, "", "")
    );
    let err = runner::run(&scenario("bad.toml", &text), None)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad_map.csv") && err.contains("line 3"),
        "{err}"
    );
    let missing = "[localization]\nmethod = \"magnetic\"\n";
    let text = format!(
        "world = \"{}\"\nrobot = \"../robots/turtlebot3_waffle_pi.urdf\"\nduration = 1.0\n{missing}",
        world_path("apartment.toml").display()
    );
    let err = Scenario::from_text(&common::root().join("scenarios/x.toml"), &text)
        .unwrap_err()
        .to_string();
    assert!(err.contains("localization.magnetic"), "{err}");
    for (section, want) in [
        (
            "[localization.magnetic]\nmap = \"m.csv\"\nsigma_ut = -1.0\n",
            "[localization.magnetic] sigma_ut",
        ),
        (
            "[localization.slam]\nsigma_f = nan\n",
            "[localization.slam] sigma_f",
        ),
        (
            "[localization.slam]\nbasis = 5\n",
            "[localization.slam] basis",
        ),
    ] {
        let text = format!(
            "world = \"{}\"\nrobot = \"../robots/turtlebot3_waffle_pi.urdf\"\nduration = 1.0\n[localization]\nmethod = \"magnetic-slam\"\n{section}",
            world_path("apartment.toml").display()
        );
        let err = Scenario::from_text(&common::root().join("scenarios/x.toml"), &text)
            .unwrap_err()
            .to_string();
        assert!(err.contains("x.toml") && err.contains(want), "{err}");
    }
}

#[test]
fn navtwin_localize_on_a_recorded_survey_reproduces_the_in_run_track() {
    let f = fixture("apartment_strong_floor.toml");
    let text = format!(
        r#"
world = "{}"
robot = "../robots/turtlebot3_waffle_pi.urdf"
seed = 7
duration = 200.0
[start]
x = 0.0
y = 0.0
yaw = 0.0
{}
[sensors.odometry]
wear = "worn"
[survey]
mode = "random_walk"
speed = 0.2
[survey.calibration]
{CALIBRATION}"#,
        world_path("apartment_strong_floor.toml").display(),
        magnetic(&f.map, "min_particles = 500\nmax_particles = 5000", "").replace(
            &format!("[localization.magnetic.calibration]\n{CALIBRATION}"),
            ""
        ),
    );
    let run =
        navtwin::run::survey::survey(&scenario("record.toml", &text), &mut []).expect("recorded");
    let in_run = rmse(&run.report);
    assert!(run.readings.iter().all(|r| r.odom.is_some()));
    let file = f.dir.join("recorded.csv");
    readings::write_readings(&file, &run.readings).expect("written");
    let (track, png) = (f.dir.join("track.csv"), f.dir.join("track.png"));
    let out = common::navtwin(&[
        "localize",
        file.to_str().unwrap(),
        "--map",
        f.map.to_str().unwrap(),
        "--world",
        world_path("apartment_strong_floor.toml").to_str().unwrap(),
        "--seed",
        "7",
        "--initial",
        "0,0,0",
        "--particles",
        "5000",
        "--json",
        "--out",
        track.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let score = &v["score"];
    let offline = score["rmse_m"].as_f64().unwrap();
    let dead = score["dead_reckoning_rmse_m"].as_f64().unwrap();
    eprintln!("in-run RMSE {in_run:.4} m, replayed {offline:.4} m, dead reckoning {dead:.4} m");
    assert!(
        (offline - in_run).abs() <= 0.1 * in_run,
        "{offline} vs {in_run}"
    );
    assert!(offline < 0.5 * dead);
    // Row by row, the replay's estimate is the run's (the file's x, y).
    let rows: Vec<Vec<String>> = std::fs::read_to_string(&track)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), run.readings.len());
    let mut off: Vec<f64> = rows
        .iter()
        .zip(&run.readings)
        .map(|(row, r)| {
            let (x, y): (f64, f64) = (row[1].parse().unwrap(), row[2].parse().unwrap());
            (x - r.pose.x).hypot(y - r.pose.y)
        })
        .collect();
    off.sort_by(f64::total_cmp);
    assert!(off[off.len() / 2] < 0.005, "median {}", off[off.len() / 2]);
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    assert!(
        v.get("challenges").is_none(),
        "the lost test holds at the defaults: {v}"
    );
    // Every [localization.magnetic] knob is a flag: a lost test far too
    // strict fires, and each challenge says when, what it held, why, and
    // how it ended; a held cloud on the truth is never replaced.
    let strict = |error_length: &str, extra: &[&str]| {
        let mut args = vec![
            "localize",
            file.to_str().unwrap(),
            "--map",
            f.map.to_str().unwrap(),
            "--initial",
            "0,0,0",
            "--lost-nis",
            "0.05",
            "--lost-window",
            "3",
            "--error-length",
            error_length,
            "--update-min-d",
            "0.04",
            "--max-inflation",
            "2",
            "--challenge-log-ratio",
            "8",
            "--challenge-window",
            "30",
        ];
        args.extend_from_slice(extra);
        common::navtwin(&args)
    };
    let out = strict("0.4", &["--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let challenges = v["challenges"].as_array().expect("challenges listed");
    assert!(!challenges.is_empty(), "{v}");
    let replaced = challenges
        .iter()
        .filter(|c| c["outcome"] == "replaced")
        .count();
    assert_eq!(v["relocalizations"].as_u64().unwrap() as usize, replaced);
    assert!(
        v["score"]["rmse_m"].as_f64().unwrap() < 0.5 * dead,
        "a strict test cannot make it worse: {v}"
    );
    for c in challenges {
        assert_eq!(
            (c["threshold"].as_f64(), c["window"].as_u64()),
            (Some(0.05), Some(3))
        );
        assert!(c["nis"].as_f64().unwrap() > 0.05, "{c}");
        assert!(c["held_sigma_m"].as_f64().unwrap() <= 0.3, "{c}");
        let inflation = c["inflation"].as_f64().unwrap();
        assert!((1.0..=2.0).contains(&inflation), "{c}");
        let ended = c["outcome"] != "running";
        assert!(!ended || c["updates"].as_u64().unwrap() <= 30, "{c}");
    }
    let text = String::from_utf8_lossy(&strict("0.4", &[]).stdout).into_owned();
    assert!(
        text.contains("lost test at ")
            && text.contains("above --lost-nis 0.05")
            && text.contains("ln Bayes factor"),
        "{text}"
    );
    let out = strict("-1", &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--error-length"), "{err}");
    // A file without odometry columns is refused unless told its pose is odometry.
    let bare = f.dir.join("bare.csv");
    let text = std::fs::read_to_string(&file).unwrap();
    let cut: String = text
        .lines()
        .map(|l| l.rsplitn(4, ',').last().unwrap().to_string() + "\n")
        .collect();
    std::fs::write(&bare, cut).unwrap();
    let out = common::navtwin(&[
        "localize",
        bare.to_str().unwrap(),
        "--map",
        f.map.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        err.contains("bare.csv") && err.contains("odom_x") && err.contains("--pose odometry"),
        "{err}"
    );
    let out = common::navtwin(&[
        "localize",
        bare.to_str().unwrap(),
        "--map",
        f.map.to_str().unwrap(),
        "--pose",
        "odometry",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The shipped kidnapped scenario with 3,000 particles, fused with the
/// apartment's own field map when `fused`.
fn kidnapped_amcl(seed: u64, laser_model: &str, fused: bool) -> Report {
    let map = fused.then(|| fixture("apartment.toml").map.as_path());
    let s = scenarios::kidnapped_amcl(&paths(), seed, laser_model, map).expect("parses");
    runner::run(&s, None).expect("runs")
}

#[test]
fn the_field_breaks_the_lidar_look_alikes_of_the_kidnapped_scenario() {
    for model in ["likelihood_field_product", "likelihood_field"] {
        let mut locked = [0, 0];
        for seed in 1..=8 {
            for (k, fused) in [false, true].into_iter().enumerate() {
                let r = kidnapped_amcl(seed, model, fused);
                let lock = lock(&r);
                eprintln!(
                    "{model} seed {seed} fused {fused}: RMSE {:.3} m, locked at {:?} s, {}",
                    rmse(&r),
                    lock.lock_time_s,
                    r.verdict
                );
                if lock.lock_time_s.is_some() && r.passed() {
                    locked[k] += 1;
                }
            }
        }
        eprintln!(
            "{model}: LiDAR alone {} of 8, with the field {} of 8",
            locked[0], locked[1]
        );
        assert_eq!(locked[1], 8, "{model}: fused");
        assert!(locked[0] < 8, "{model}: LiDAR alone {}", locked[0]);
    }
}

#[test]
fn the_robots_own_motors_and_a_moved_cabinet_at_most_double_the_error() {
    let base = tour("apartment_strong_floor.toml", 6, 3, "");
    // The motors: 1.5 µT in z and 0.6 µT in x at cruising speed (wheels at
    // 75 % of full speed), 0.45 µT in y turning in place at full speed.
    let loc = magnetic(
        &fixture("apartment_strong_floor.toml").map,
        "min_particles = 500\nmax_particles = 2000",
        "",
    );
    let p = paths();
    let motor = "[sensors.magnetometer]\nmotor_field = [0.4e-6, 0.45e-6, 1.0e-6]";
    let text = scenarios::tour(&p, "apartment_strong_floor.toml", 6, 3, &loc, motor);
    let motors = runner::run(&scenario("motors.toml", &text), None).expect("runs");
    // The cabinet: the map was made without it.
    let world = "apartment_strong_floor_moved_cabinet.toml";
    let text = scenarios::tour(&p, world, 6, 3, &loc, "");
    let moved = runner::run(&scenario("moved.toml", &text), None).expect("runs");
    eprintln!(
        "RMSE undisturbed {:.3} m, motors {:.3} m, moved cabinet {:.3} m",
        rmse(&base),
        rmse(&motors),
        rmse(&moved)
    );
    assert!(rmse(&motors) <= 2.0 * rmse(&base));
    assert!(rmse(&moved) <= 2.0 * rmse(&base));
    // The cabinet does change the field along the route by microtesla.
    let with = TrueWorld::load(&world_path("apartment_strong_floor_moved_cabinet.toml")).unwrap();
    let without = TrueWorld::load(&world_path("apartment_strong_floor.toml")).unwrap();
    let at = nalgebra::Vector3::new(1.8, 1.2, 0.2);
    let change = (with.field.at(at) - without.field.at(at)).norm() * 1e6;
    assert!(change > 2.0, "{change} µT");
}

#[test]
fn an_online_model_becomes_a_grid_on_every_other_free_cell() {
    use navtwin::services::localize::magnetic::field_grid::FieldGrid;
    use navtwin::services::magmap::reduced::{ReducedOptions, ReducedRankGp};
    use navtwin::services::magmap::{FieldModel, Sample};
    // A gently sloping field sampled densely over a 2 m square.
    let field = |x: f64, y: f64| nalgebra::Vector3::new(20.0 + 2.0 * x, 1.0 - y, -45.0 + x * y);
    let mut samples = Vec::new();
    for i in 0..41 {
        for j in 0..41 {
            let (x, y) = (i as f64 * 0.05, j as f64 * 0.05);
            samples.push(Sample {
                position: nalgebra::Vector2::new(x, y),
                field: field(x, y),
            });
        }
    }
    let (lo, hi) = (
        nalgebra::Vector2::new(0.0, 0.0),
        nalgebra::Vector2::new(2.0, 2.0),
    );
    let opt = ReducedOptions {
        basis: 200,
        ..ReducedOptions::default()
    };
    let model = ReducedRankGp::fit(&samples, lo, hi, &opt).expect("fits");
    let grid = navtwin::world::grid::OccupancyGrid::new(40, 40, 0.05, 0.0, 0.0, 0).unwrap();
    let map = FieldGrid::from_model(&model, &grid, 2);
    assert!((map.step() - 0.1).abs() < 1e-12);
    assert_eq!(map.known_cells().count(), 20 * 20);
    let p = nalgebra::Vector2::new(0.83, 1.37);
    let (got, want) = (map.at(p), model.predict(&[p]));
    for c in 0..3 {
        assert!(
            (got.mean[c] - want.mean[0][c]).abs() < 0.05,
            "{got:?} {want:?}"
        );
        assert!((got.mean[c] - field(p.x, p.y)[c]).abs() < 0.1);
    }
}

/// The false alarm the lost test raised on the twin's own data, kept as a
/// regression: the strong floor's lawnmower survey, with the
/// real-magnetometer preset, replayed at the defaults on the curl-free map
/// made from the clean survey's estimated poses. Its window's NIS passes 1
/// while the held estimate is on the truth; the plain restart then threw
/// that cloud away. Now the misfit inflates σ and a fresh cloud challenges
/// the held one, which is never replaced while it is on the truth.
#[test]
fn a_misfit_on_the_truth_never_replaces_the_held_cloud() {
    let dir = common::temp_dir("maglocalize-false-alarm");
    let (clean, real, map) = (
        dir.join("clean.csv"),
        dir.join("real.csv"),
        dir.join("map.csv"),
    );
    let run = common::navtwin_ok;
    common::strong_floor_survey(&clean);
    let preset = dir.join("survey_real.toml");
    let text = common::strong_floor_survey_text() + "\n[sensors.magnetometer]\npreset = \"real\"\n";
    std::fs::write(&preset, text).unwrap();
    run(&[
        "survey",
        preset.to_str().unwrap(),
        "--out",
        real.to_str().unwrap(),
    ]);
    run(&[
        "magmap",
        clean.to_str().unwrap(),
        "--world",
        "worlds/apartment_strong_floor.toml",
        "--model",
        "curl-free",
        "--out",
        map.to_str().unwrap(),
    ]);
    let replay = |survey: &PathBuf, extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "localize",
            survey.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
            "--json",
        ];
        args.extend_from_slice(extra);
        serde_json::from_slice(&run(&args).stdout).expect("JSON")
    };
    for (survey, strict) in [(&clean, false), (&real, false), (&real, true)] {
        // A stricter test fires far more often: still no harm.
        let v = replay(survey, if strict { &["--lost-nis", "0.5"] } else { &[] });
        let rmse = v["score"]["rmse_m"].as_f64().unwrap();
        eprintln!(
            "{} (strict {strict}): RMSE {rmse:.3} m, {} challenge(s), {} replaced",
            survey.display(),
            v["challenges"].as_array().map_or(0, |c| c.len()),
            v["relocalizations"]
        );
        assert!(rmse < 0.05, "tracking: {v}");
        let readings =
            readings::read_readings(survey, nalgebra::Vector2::new(-0.18, 0.0)).expect("readings");
        let truth_at = |t: f64| {
            let r = readings
                .iter()
                .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
                .unwrap();
            r.truth.expect("the survey has the truth").pose
        };
        let empty = Vec::new();
        let challenges = v["challenges"].as_array().unwrap_or(&empty);
        // The alarm the plain restart acted on still fires at the defaults
        // (once, at 955 s, NIS 1.01): now it does no harm.
        let least = if strict { 2 } else { 1 };
        assert!(challenges.len() >= least, "the test fired: {v}");
        for c in challenges {
            let held = (
                c["held"]["x"].as_f64().unwrap(),
                c["held"]["y"].as_f64().unwrap(),
            );
            let truth = truth_at(c["at_s"].as_f64().unwrap());
            let on_truth = (held.0 - truth.x).hypot(held.1 - truth.y) < 0.3;
            assert!(
                !(on_truth && c["outcome"] == "replaced"),
                "a held cloud on the truth was replaced: {c}"
            );
        }
    }
    // The real sensor's mount, 1° off in roll, pitch and yaw, turns the
    // vertical field into an offset the online estimate takes up; told the
    // misalignment, the localizer undoes it. Either beats neither.
    let scored = |extra: &[&str]| {
        let v = replay(&real, extra);
        (v["score"]["rmse_m"].as_f64().unwrap(), v)
    };
    let (neither, v) = scored(&["--bias-length", "0"]);
    assert!(v.get("field_bias_ut").is_none(), "{v}");
    let (learnt, v) = scored(&[]);
    let offset = &v["field_bias_ut"];
    let size = (0..3)
        .map(|k| offset[k].as_f64().unwrap().powi(2))
        .sum::<f64>()
        .sqrt();
    let (told, _) = scored(&["--misalignment", "1,1,1", "--bias-length", "0"]);
    eprintln!(
        "real preset: RMSE {neither:.3} m plain, {learnt:.3} m with the offset learnt ({size:.2} µT), {told:.3} m told the misalignment"
    );
    assert!((0.3..3.0).contains(&size), "{offset}");
    assert!(learnt <= 0.9 * neither, "{learnt} vs {neither}");
    assert!(told <= 0.9 * neither, "{told} vs {neither}");
    for (flag, value) in [("--outlier-fraction", "1.5"), ("--misalignment", "1,2")] {
        let out = common::navtwin(&[
            "localize",
            real.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
            flag,
            value,
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag}: {err}");
        assert!(err.contains(flag), "{err}");
    }
}

/// The survey's readings carry the poses the robot believed, not the
/// truth, so its map has the errors a real survey's has: surveyed on worn
/// odometry alone, the readings sit a few decimetres off and the map is
/// far worse against the true field than the same survey on AMCL's poses.
#[test]
fn a_map_from_a_surveys_believed_poses_carries_their_error() {
    let dir = common::temp_dir("maglocalize-believed-poses");
    let (amcl, odom) = (dir.join("amcl.csv"), dir.join("odom.csv"));
    common::strong_floor_survey(&amcl);
    let text = common::strong_floor_survey_text()
        .replace("method = \"amcl\"", "method = \"odom\"")
        .replace("max_localization_error_m = 0.1", "")
        + "\n[sensors.odometry]\nwear = \"worn\"\n";
    let scenario = dir.join("survey_odom.toml");
    std::fs::write(&scenario, text).unwrap();
    common::navtwin_ok(&[
        "survey",
        scenario.to_str().unwrap(),
        "--out",
        odom.to_str().unwrap(),
    ]);
    let mount = nalgebra::Vector2::new(-0.18, 0.0);
    let median_offset = |file: &PathBuf| {
        let rows = readings::read_readings(file, mount).expect("readings");
        let mut off: Vec<f64> = rows
            .iter()
            .map(|r| (r.sensor - r.truth.expect("truth").sensor).norm())
            .collect();
        off.sort_by(f64::total_cmp);
        off[off.len() / 2]
    };
    let truth_mse = |file: &PathBuf| {
        let out = common::navtwin_ok(&[
            "magmap",
            file.to_str().unwrap(),
            "--world",
            "worlds/apartment_strong_floor.toml",
            "--model",
            "curl-free",
            "--force",
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        (0..3)
            .map(|k| common::number(&v["truth"]["mse"][k]))
            .sum::<f64>()
    };
    let (off_amcl, off_odom) = (median_offset(&amcl), median_offset(&odom));
    let (mse_amcl, mse_odom) = (truth_mse(&amcl), truth_mse(&odom));
    eprintln!(
        "believed poses: AMCL median {off_amcl:.3} m off, map MSE {mse_amcl:.1} µT²; odometry {off_odom:.3} m off, map MSE {mse_odom:.1} µT²"
    );
    assert!(off_amcl > 0.001 && off_amcl < 0.05, "{off_amcl}");
    assert!(off_odom > 0.1, "{off_odom}");
    assert!(mse_odom > 3.0 * mse_amcl, "{mse_odom} vs {mse_amcl}");
}

/// Twenty minutes on worn odometry with the real magnetometer preset, on
/// the strong floor as surveyed and with a cabinet moved since: the lost
/// test may fire, but no fresh cloud replaces a held one on the truth, the
/// tracking stays within a decimetre and the lock is never lost for 10 s.
/// (`navtwin localize --study` runs 20 seeds of each.)
#[test]
fn twenty_minutes_with_a_real_magnetometer_keep_the_lock() {
    let loc = magnetic(
        &fixture("apartment_strong_floor.toml").map,
        "min_particles = 500\nmax_particles = 2000",
        "",
    );
    let real = "[sensors.magnetometer]\npreset = \"real\"";
    for world in navtwin::run::study::magnetic::REAL_WORLDS {
        for seed in [1, 2] {
            let text = scenarios::timed_tour(&paths(), world, 16, 1200.0, seed, &loc, real);
            let r = runner::run(&scenario("real.toml", &text), None).expect("runs");
            let l = localization(&r);
            let loss = lock(&r).longest_loss_s;
            eprintln!(
                "{world} seed {seed}: {:.0} m, RMSE {:.3} m, {} alarm(s) ({} on the truth), {} replaced ({} on the truth), longest loss {loss:.1} s",
                driven(&r),
                rmse(&r),
                l.challenges.len(),
                l.false_alarms,
                l.relocalizations,
                l.false_replacements
            );
            assert!(driven(&r) > 100.0, "{world} seed {seed}");
            assert_eq!(
                l.false_replacements, 0,
                "{world} seed {seed}: {:?}",
                l.challenges
            );
            assert!(rmse(&r) <= 0.10, "{world} seed {seed}: RMSE {}", rmse(&r));
            assert!(loss <= 10.0, "{world} seed {seed}: lost for {loss} s");
        }
    }
}
