//! URDF → `RobotModel` for the shipped robots against hand-computed numbers
//! (shared reference turtlebot3-facts.md §1), and clear errors for malformed
//! robot files.

use navtwin::robot::RobotModel;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(name)
}

fn load(name: &str) -> RobotModel {
    RobotModel::load(&shipped(name)).expect("the shipped robot loads")
}

fn close(actual: f64, expected: f64, tolerance: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{what}: {actual}, expected {expected} ± {tolerance}"
    );
}

#[test]
fn waffle_pi_wheels_footprint_and_limits_come_from_its_files() {
    let m = load("turtlebot3_waffle_pi.urdf");
    assert_eq!(m.name, "turtlebot3_waffle_pi");
    close(m.wheel_radius, 0.033, 1e-12, "wheel radius");
    // The wheel joints sit at y = ±0.144: 0.288 between the contact points.
    assert!(
        (0.287..=0.288 + 1e-12).contains(&m.wheel_separation),
        "separation {}",
        m.wheel_separation
    );
    // Base box 0.266 × 0.266 centred 0.064 behind base_link.
    let fp = m.footprint;
    close(fp.min_x, -0.197, 1e-9, "footprint min x");
    close(fp.max_x, 0.069, 1e-9, "footprint max x");
    close(fp.min_y, -0.133, 1e-9, "footprint min y");
    close(fp.max_y, 0.133, 1e-9, "footprint max y");
    // Drive limits and encoder from turtlebot3_waffle_pi.toml.
    assert_eq!(m.params.drive.max_linear, 0.26);
    assert_eq!(m.params.drive.max_angular, 1.82);
    assert_eq!(m.params.drive.firmware_wheel_separation, 0.287);
    assert_eq!(m.params.motor.encoder_ticks, 4096);
}

#[test]
fn waffle_pi_mass_and_yaw_inertia_are_the_links_summed_by_hand() {
    let m = load("turtlebot3_waffle_pi.urdf");
    // Facts §1.3: base 1.3729096, wheels 2 × 0.028498940, casters 2 × 0.005,
    // LiDAR 0.114 (the camera has no inertial).
    let parts: [(f64, f64, f64, f64); 6] = [
        // (mass, x, y, Izz about the link origin as seen from above)
        (1.3729096, 0.0, 0.0, 1.4612727e-2),
        // The wheels are rolled −1.57 rad about x, so their vertical axis is
        // (almost exactly) their local y: the vertical inertia is their Iyy.
        (2.8498940e-2, 0.0, 0.144, 1.1192413e-5),
        (2.8498940e-2, 0.0, -0.144, 1.1192413e-5),
        // Casters and LiDAR carry the 1e-3 placeholder on every axis.
        (0.005, -0.177, 0.064, 1e-3),
        (0.005, -0.177, -0.064, 1e-3),
        (0.114, -0.064, 0.0, 1e-3),
    ];
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    close(mass, 1.55390748, 1e-9, "sum of link masses");
    close(m.mass, mass, 1e-9, "model mass");
    close(m.mass, 1.554, 5e-4, "model mass against facts §1.3");
    // Centre of mass: the mass-weighted mean of the link origins (all
    // inertial origins are the link origins).
    let cx = parts.iter().map(|p| p.0 * p.1).sum::<f64>() / mass;
    let cy = parts.iter().map(|p| p.0 * p.2).sum::<f64>() / mass;
    close(m.center_of_mass.0, cx, 1e-9, "centre of mass x");
    close(m.center_of_mass.1, cy, 1e-9, "centre of mass y");
    close(cx, -5.8343e-3, 1e-6, "hand value of the centre of mass x");
    // Yaw inertia about the vertical through the centre of mass: each link's
    // own Izz plus m·d² to the centre of mass (parallel axes).
    let izz: f64 = parts
        .iter()
        .map(|&(m, x, y, i)| i + m * ((x - cx).powi(2) + (y - cy).powi(2)))
        .sum();
    // Worked: own terms 0.0146127 + 2·1.12e-5 + 3·1e-3 = 0.0176351; offsets
    // 1.3729·cx² + 2·0.0285·(cx² + 0.144²) + 2·0.005·((0.177+cx)² + 0.064²)
    // + 0.114·(0.064+cx)² = 0.0019502; total 0.0195853 kg·m².
    close(izz, 0.0195853, 1e-6, "hand-computed yaw inertia");
    close(m.yaw_inertia, izz, 1e-8, "model yaw inertia");
}

#[test]
fn waffle_pi_sensor_mounts_are_the_frame_tree_composed() {
    let m = load("turtlebot3_waffle_pi.urdf");
    // base_link is 0.010 above base_footprint; each sensor joint adds its offset.
    let mounts = [
        ("base_scan", m.scan_mount, (-0.064, 0.0, 0.010 + 0.122)),
        ("imu_link", m.imu_mount, (0.0, 0.0, 0.010 + 0.068)),
        ("mag_link", m.mag_mount, (-0.18, 0.0, 0.010 + 0.19)),
    ];
    for (name, mount, (x, y, z)) in mounts {
        close(mount.x, x, 1e-12, &format!("{name} x"));
        close(mount.y, y, 1e-12, &format!("{name} y"));
        close(mount.z, z, 1e-12, &format!("{name} z"));
        close(mount.yaw, 0.0, 1e-12, &format!("{name} yaw"));
    }
    close(m.scan_mount.z, 0.132, 1e-12, "LiDAR height");
    close(m.imu_mount.z, 0.078, 1e-12, "IMU height");
    close(m.mag_mount.z, 0.20, 1e-12, "magnetometer height");
    // Two casters at x = −0.177.
    close(m.caster_x, -0.177, 1e-12, "caster x");
}

#[test]
fn burger_loads_with_its_own_numbers() {
    let m = load("turtlebot3_burger.urdf");
    assert_eq!(m.name, "turtlebot3_burger");
    close(m.wheel_radius, 0.033, 1e-12, "wheel radius");
    // Wheel joints at y = ±0.08.
    close(m.wheel_separation, 0.160, 1e-12, "separation");
    // Base box 0.140 × 0.140 centred 0.032 behind base_link.
    close(m.footprint.min_x, -0.102, 1e-9, "footprint min x");
    close(m.footprint.max_x, 0.038, 1e-9, "footprint max x");
    close(m.footprint.max_y, 0.070, 1e-9, "footprint max y");
    // Base 0.82573504, wheels 2 × 0.028498940, one caster 0.005, LiDAR 0.114.
    close(
        m.mass,
        0.82573504 + 2.0 * 0.02849894 + 0.005 + 0.114,
        1e-9,
        "mass",
    );
    close(m.scan_mount.x, -0.032, 1e-12, "LiDAR x");
    close(m.scan_mount.z, 0.182, 1e-12, "LiDAR height");
    close(m.imu_mount.x, -0.032, 1e-12, "IMU x");
    close(m.imu_mount.z, 0.078, 1e-12, "IMU height");
    close(m.mag_mount.x, -0.18, 1e-12, "magnetometer x");
    close(m.mag_mount.z, 0.20, 1e-12, "magnetometer height");
    assert_eq!(m.params.drive.max_linear, 0.22);
    assert_eq!(m.params.drive.max_angular, 2.84);
    assert!(
        m.yaw_inertia > 0.0 && m.yaw_inertia < 0.01,
        "yaw inertia {}",
        m.yaw_inertia
    );
}

// ---- malformed robot files ----

/// A fresh directory under the system temp dir, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> TempDir {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("navtwin-robot-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn waffle_urdf() -> String {
    std::fs::read_to_string(shipped("turtlebot3_waffle_pi.urdf")).unwrap()
}

fn waffle_params() -> String {
    std::fs::read_to_string(shipped("turtlebot3_waffle_pi.toml")).unwrap()
}

/// Removes the text from `start` to the first `end` after it (just `start`
/// when `end` is empty).
fn cut(text: &str, start: &str, end: &str) -> String {
    let from = text
        .find(start)
        .unwrap_or_else(|| panic!("{start} not in the URDF"));
    let to = if end.is_empty() {
        from + start.len()
    } else {
        from + text[from..]
            .find(end)
            .unwrap_or_else(|| panic!("{end} not after {start}"))
            + end.len()
    };
    format!("{}{}", &text[..from], &text[to..])
}

/// Replaces the first `old` after `anchor` by `new`.
fn replace_after(text: &str, anchor: &str, old: &str, new: &str) -> String {
    let at = text
        .find(anchor)
        .unwrap_or_else(|| panic!("{anchor} not in the URDF"));
    let rel = text[at..]
        .find(old)
        .unwrap_or_else(|| panic!("{old} not after {anchor}"));
    format!(
        "{}{}{}",
        &text[..at + rel],
        new,
        &text[at + rel + old.len()..]
    )
}

/// Writes `robot.urdf` (and `robot.toml` if given) and loads them; returns the
/// error message and the URDF path.
fn load_err(urdf: &str, params: Option<&str>) -> (String, PathBuf) {
    let dir = TempDir::new();
    let path = dir.0.join("robot.urdf");
    std::fs::write(&path, urdf).unwrap();
    if let Some(p) = params {
        std::fs::write(dir.0.join("robot.toml"), p).unwrap();
    }
    match RobotModel::load(&path) {
        Ok(m) => panic!("a malformed robot loaded as {}", m.name),
        Err(e) => (e.to_string(), path),
    }
}

fn assert_names(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "error {message:?} does not mention {part:?}"
        );
    }
}

#[test]
fn the_unmodified_copy_loads_from_a_temp_dir() {
    // The mutations below start from this file; it must be good as it is.
    let dir = TempDir::new();
    let path = dir.0.join("robot.urdf");
    std::fs::write(&path, waffle_urdf()).unwrap();
    std::fs::write(dir.0.join("robot.toml"), waffle_params()).unwrap();
    let m = RobotModel::load(&path).expect("the copy loads");
    assert_eq!(m.wheel_radius, 0.033);
}

#[test]
fn a_missing_wheel_joint_is_named() {
    let urdf = cut(
        &waffle_urdf(),
        r#"<joint name="wheel_left_joint""#,
        "</joint>",
    );
    let (msg, path) = load_err(&urdf, Some(&waffle_params()));
    assert_names(
        &msg,
        &[&path.display().to_string(), "wheel_left_joint", "missing"],
    );
}

#[test]
fn a_wheel_without_a_cylinder_collision_is_named() {
    let urdf = replace_after(
        &waffle_urdf(),
        r#"<link name="wheel_right_link">"#,
        r#"<collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.018" radius="0.033"/></geometry>"#,
        r#"<collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.066 0.066 0.018"/></geometry>"#,
    );
    let (msg, path) = load_err(&urdf, Some(&waffle_params()));
    assert_names(
        &msg,
        &[&path.display().to_string(), "wheel_right_link", "cylinder"],
    );
}

#[test]
fn each_missing_sensor_frame_is_named() {
    let cases = [
        (
            "base_scan",
            r#"<joint name="scan_joint""#,
            "</joint>",
            r#"<link name="base_scan">"#,
            "</link>",
        ),
        (
            "imu_link",
            r#"<joint name="imu_joint""#,
            "</joint>",
            r#"<link name="imu_link"/>"#,
            "",
        ),
        (
            "mag_link",
            r#"<joint name="mag_joint""#,
            "</joint>",
            r#"<link name="mag_link"/>"#,
            "",
        ),
    ];
    for (name, joint_start, joint_end, link_start, link_end) in cases {
        let urdf = cut(
            &cut(&waffle_urdf(), joint_start, joint_end),
            link_start,
            link_end,
        );
        let (msg, path) = load_err(&urdf, Some(&waffle_params()));
        assert_names(&msg, &[&path.display().to_string(), name, "missing"]);
        // The link declared but its joint gone: it is not connected.
        let urdf = cut(&waffle_urdf(), joint_start, joint_end);
        let (msg, _) = load_err(&urdf, Some(&waffle_params()));
        assert_names(&msg, &[name, "not connected"]);
    }
}

#[test]
fn a_joint_to_an_undeclared_link_does_not_stand_in_for_the_link() {
    // The IMU joint kept, its link element gone: the frame is not in the robot.
    let urdf = cut(&waffle_urdf(), r#"<link name="imu_link"/>"#, "");
    let (msg, path) = load_err(&urdf, Some(&waffle_params()));
    assert_names(
        &msg,
        &[
            &path.display().to_string(),
            "imu_joint",
            "imu_link",
            "missing",
        ],
    );
}

#[test]
fn a_missing_root_frame_is_named() {
    let urdf = cut(&waffle_urdf(), r#"<link name="base_footprint"/>"#, "");
    let urdf = cut(&urdf, r#"<joint name="base_joint""#, "</joint>");
    let (msg, path) = load_err(&urdf, Some(&waffle_params()));
    assert_names(
        &msg,
        &[&path.display().to_string(), "base_footprint", "missing"],
    );
}

#[test]
fn text_that_is_not_xml_is_an_error_naming_the_file() {
    let (msg, path) = load_err("this is not a robot { at all", Some(&waffle_params()));
    assert_names(&msg, &[&path.display().to_string(), "not a readable URDF"]);
}

#[test]
fn a_missing_parameters_file_is_named() {
    let (msg, path) = load_err(&waffle_urdf(), None);
    let params = path.with_extension("toml");
    assert_names(&msg, &[&params.display().to_string()]);
}

#[test]
fn a_bad_or_missing_parameter_is_named() {
    let bad = waffle_params().replace("max_linear = 0.26 ", "max_linear = -0.26");
    assert!(bad.contains("max_linear = -0.26"));
    let (msg, path) = load_err(&waffle_urdf(), Some(&bad));
    assert_names(
        &msg,
        &[
            &path.with_extension("toml").display().to_string(),
            "[drive] max_linear",
            "> 0",
        ],
    );

    let missing = cut(&waffle_params(), "max_angular = 1.82", "\n");
    let (msg, path) = load_err(&waffle_urdf(), Some(&missing));
    assert_names(
        &msg,
        &[
            &path.with_extension("toml").display().to_string(),
            "max_angular",
        ],
    );

    let not_a_number = waffle_params().replace("encoder_ticks = 4096", "encoder_ticks = \"many\"");
    let (msg, _) = load_err(&waffle_urdf(), Some(&not_a_number));
    assert_names(&msg, &["robot.toml", "line"]);
}

#[test]
fn a_negative_mass_is_named() {
    let urdf = replace_after(
        &waffle_urdf(),
        r#"<link name="base_scan">"#,
        r#"<mass value="0.114"/>"#,
        r#"<mass value="-0.114"/>"#,
    );
    let (msg, path) = load_err(&urdf, Some(&waffle_params()));
    assert_names(
        &msg,
        &[&path.display().to_string(), "base_scan", "mass", "positive"],
    );
}
