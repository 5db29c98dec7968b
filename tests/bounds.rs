//! The bounds registry against the files and the README: every number of a
//! shipped file and of the defaults has a registered bound, the defaults and
//! the shipped files are within theirs, and the README's reference tables
//! are the registry's own (`NAVTWIN_BLESS=1 cargo test --release --test
//! bounds` rewrites them after a change).

use std::path::{Path, PathBuf};

use navtwin::base::bounds::{self, Source};
use navtwin::base::leaves::{self, Leaf};

const BEGIN: &str = "<!-- bounds:begin (generated from src/base/bounds/table.rs) -->\n";
const END: &str = "<!-- bounds:end -->";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .expect("folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

fn table(path: &Path) -> toml::Table {
    std::fs::read_to_string(path)
        .expect("read")
        .parse()
        .expect("toml")
}

/// The numeric leaves of `leaves` that have no bound in `source`.
fn unregistered(source: Source, found: &[(String, Leaf)]) -> Vec<String> {
    found
        .iter()
        .filter(|(_, l)| l.number().is_some())
        .filter(|(p, _)| bounds::find(source, p).is_none())
        .map(|(p, _)| p.clone())
        .collect()
}

#[test]
fn the_readme_tables_are_the_registry() {
    let path = root().join("README.md");
    let readme = std::fs::read_to_string(&path).expect("README");
    let start = readme
        .find(BEGIN)
        .expect("the README has the bounds markers")
        + BEGIN.len();
    let end = readme[start..].find(END).expect("end marker") + start;
    let generated = bounds::markdown();
    if std::env::var_os("NAVTWIN_BLESS").is_some() {
        let updated = format!("{}{generated}\n{}", &readme[..start], &readme[end..]);
        std::fs::write(&path, updated).expect("write README");
        return;
    }
    let stale = readme[start..end]
        .trim()
        .lines()
        .zip(generated.trim().lines())
        .find(|(a, b)| a != b);
    assert!(
        stale.is_none()
            && readme[start..end].trim().lines().count() == generated.trim().lines().count(),
        "README bounds tables are stale ({stale:?}): NAVTWIN_BLESS=1 cargo test --release --test bounds"
    );
}

#[test]
fn every_number_of_the_defaults_has_a_bound_and_is_within_it() {
    use navtwin::services::control::obstacle_stop::ObstacleStopConfig;
    use navtwin::services::control::pure_pursuit::PurePursuitConfig;
    use navtwin::services::control::rotate_then_drive::RotateThenDriveConfig;
    use navtwin::services::localize::params::AmclParams;
    use navtwin::services::mission::spec::PlannerSpec;
    use navtwin::sim::config::{PhysicsConfig, SensorConfig};
    let mut found = leaves::under("physics", &PhysicsConfig::default());
    found.extend(leaves::under("sensors", &SensorConfig::default()));
    // The optional worn-odometry overrides, given.
    let mut worn = SensorConfig::default();
    let errors = worn.odometry_errors();
    worn.odometry.wheel_radius_scale = Some(errors.wheel_radius_scale);
    worn.odometry.wheel_separation_scale = Some(errors.wheel_separation_scale);
    worn.imu.gyro_scale_error = Some(errors.gyro_scale_error);
    found.extend(leaves::under("sensors", &worn));
    found.extend(leaves::under("localization.amcl", &AmclParams::default()));
    found.extend(leaves::under(
        "localization.magnetic",
        &navtwin::services::localize::magnetic::MagneticParams {
            surveyed_std_ut: Some(1.0),
            calibration: Some(Default::default()),
            ..Default::default()
        },
    ));
    found.extend(leaves::under(
        "localization.slam",
        &navtwin::services::localize::slam::SlamParams {
            calibration: Some(Default::default()),
            ..Default::default()
        },
    ));
    found.extend(leaves::under("planner", &PlannerSpec::default()));
    found.extend(leaves::under(
        "follower.rotate_then_drive",
        &RotateThenDriveConfig::default(),
    ));
    found.extend(leaves::under(
        "follower.pure_pursuit",
        &PurePursuitConfig::default(),
    ));
    found.extend(leaves::under(
        "obstacle_stop",
        &ObstacleStopConfig::default(),
    ));
    assert_eq!(unregistered(Source::Scenario, &found), Vec::<String>::new());
    assert_eq!(
        bounds::check(Source::Scenario, &found, &[("world.half_size", 3.0)]),
        Ok(())
    );
}

/// Checks every TOML file of `dir` as a `source` file, leaving out the
/// leaves `skip` names.
fn check_folder(dir: &str, source: Source, skip: fn(&str) -> bool) {
    let context = bounds::memory_context();
    for file in toml_files(dir) {
        let found: Vec<(String, Leaf)> = leaves::of(&table(&file))
            .into_iter()
            .filter(|(p, _)| !skip(p))
            .collect();
        assert_eq!(
            unregistered(source, &found),
            Vec::<String>::new(),
            "{file:?}"
        );
        assert_eq!(bounds::check(source, &found, &context), Ok(()), "{file:?}");
    }
}

#[test]
fn every_number_of_the_shipped_files_has_a_bound_and_is_within_it() {
    check_folder("scenarios", Source::Scenario, |_| false);
    check_folder("worlds", Source::World, |_| false);
    check_folder("robots", Source::RobotParams, |_| false);
    // Axis values are values of scenario fields, checked as scenarios.
    check_folder("scenarios/sweeps", Source::Sweep, |p| {
        p.contains(".values[") || p.starts_with("figures")
    });
}
