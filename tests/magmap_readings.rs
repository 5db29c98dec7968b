//! The survey readings file: a round trip keeps every value, a minimal real
//! log (x, y, heading, bx, by, bz) reads with sensor positions from the
//! mount, empty x/y cells stay empty, and each kind of bad input names the
//! file, the line and the column.

mod common;

use common::temp_dir;
use nalgebra::Vector2;
use navtwin::base::pose::Pose2;
use navtwin::services::magmap::readings::{
    SurveyReading, TruePose, read_readings, sensor_position, write_readings,
};
use std::path::{Path, PathBuf};

const MOUNT: Vector2<f64> = Vector2::new(-0.18, 0.0);

fn reading(i: usize) -> SurveyReading {
    let h = -3.0 + 0.7 * i as f64;
    let pose = Pose2::new(0.1 * i as f64, -0.37 / (i as f64 + 1.0), h);
    let truth = Pose2::new(pose.x + 0.01, pose.y - 0.02, h + 0.003);
    SurveyReading {
        time: 0.1 * i as f64,
        pose,
        sensor: sensor_position(&pose, MOUNT),
        bx: (i % 3 != 1).then_some(19.4 + 1.0 / 3.0 * i as f64),
        by: (i % 3 != 1).then_some(-0.96 - 1e-7 * i as f64),
        bz: -45.33 + std::f64::consts::PI * i as f64,
        truth: (i != 4).then_some(TruePose {
            pose: truth,
            sensor: sensor_position(&truth, MOUNT),
        }),
        odom: (i != 2).then_some(Pose2::new(0.3 * i as f64, 1.0 / 7.0, h - 0.01)),
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn round_trip_keeps_every_value() {
    let dir = temp_dir("readings-round-trip");
    let path = dir.join("survey.csv");
    let readings: Vec<SurveyReading> = (0..9).map(reading).collect();
    write_readings(&path, &readings).expect("write");
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "time,x,y,heading,sensor_x,sensor_y,bx,by,bz,true_x,true_y,true_heading,true_sensor_x,true_sensor_y,odom_x,odom_y,odom_heading"
    );
    assert!(!dir.join("survey.csv.partial").exists());
    // A different mount on reading: the file's sensor columns win.
    let back = read_readings(&path, Vector2::new(0.5, 0.5)).expect("read");
    assert_eq!(back, readings);
    // Row 3 (i = 2) has no odometry: its three cells are empty.
    assert!(text.lines().nth(3).unwrap().ends_with(",,,"));
    assert!(back[2].odom.is_none() && back[3].odom.is_some());
    // Row 1 (i = 1) keeps z only: its x and y cells are empty.
    assert!(text.lines().nth(2).unwrap().contains(",,,-42.")); // bx, by empty
    assert!(back[1].sample().is_none() && back[0].sample().is_some());
}

#[test]
fn minimal_log_in_any_order_gets_sensor_positions_from_the_mount() {
    let dir = temp_dir("readings-minimal");
    // heading π/2: the sensor 0.18 m behind base_link is 0.18 m below it in y.
    let path = write(
        &dir,
        "log.csv",
        "bz,heading,by,x,bx,y,extra\n-45.0,1.5707963267948966,1.0,2.0,19.0,3.0,hello\n-44.0,0,,1.0,,1.0,x\n",
    );
    let r = read_readings(&path, MOUNT).expect("read");
    assert_eq!(r.len(), 2);
    assert!((r[0].sensor - Vector2::new(2.0, 3.0 - 0.18)).norm() < 1e-12);
    assert!((r[1].sensor - Vector2::new(1.0 - 0.18, 1.0)).norm() < 1e-12);
    assert_eq!((r[0].bx, r[0].by, r[0].bz), (Some(19.0), Some(1.0), -45.0));
    assert_eq!((r[1].bx, r[1].by), (None, None));
    // No time column: the rows are numbered in file order.
    assert_eq!((r[0].time, r[1].time), (0.0, 1.0));
    assert!(r[0].truth.is_none());
}

fn error_of(dir: &Path, name: &str, text: &str) -> String {
    let path = write(dir, name, text);
    read_readings(&path, MOUNT)
        .expect_err("bad input is an error")
        .to_string()
}

#[test]
fn bad_input_names_the_file_line_and_column() {
    let dir = temp_dir("readings-bad");
    let cases = [
        (
            "missing.csv",
            "x,y,heading,bx,by\n0,0,0,1,2\n",
            "line 1, column bz: required column missing",
        ),
        (
            "nan.csv",
            "x,y,heading,bx,by,bz\n0,0,0,1,2,3\n0,0,0,NaN,2,3\n",
            "line 3, column bx: \"NaN\" is not a finite number",
        ),
        (
            "word.csv",
            "x,y,heading,bx,by,bz\n0,0,0,1,2,3\n0,0,0,1,2,3\n0,0,north,1,2,3\n",
            "line 4, column heading: \"north\" is not a number",
        ),
        (
            "short.csv",
            "x,y,heading,bx,by,bz\n0,0,0,1,2,3\n0,0,0,1,2\n",
            "line 3: 5 cells, but the header has 6 columns",
        ),
        (
            "long.csv",
            "x,y,heading,bx,by,bz\n0,0,0,1,2,3,4\n",
            "line 2: 7 cells, but the header has 6 columns",
        ),
        (
            "empty_z.csv",
            "x,y,heading,bx,by,bz\n0,0,0,1,2,\n",
            "line 2, column bz: empty cell",
        ),
        (
            "half_truth.csv",
            "x,y,heading,bx,by,bz,true_x,true_y,true_heading\n0,0,0,1,2,3,1,,\n",
            "line 2, column true_x: true_x, true_y and true_heading must be all given",
        ),
        (
            "half_odom.csv",
            "x,y,heading,bx,by,bz,odom_x,odom_y,odom_heading\n0,0,0,1,2,3,0.1,0.2,\n",
            "line 2, column odom_x: odom_x, odom_y and odom_heading must be all given",
        ),
        (
            "half_sensor.csv",
            "x,y,heading,sensor_x,sensor_y,bx,by,bz\n0,0,0,1,,1,2,3\n",
            "line 2, column sensor_y: empty while sensor_x is given",
        ),
        (
            "twice.csv",
            "x,y,heading,bx,by,bz,x\n0,0,0,1,2,3,0\n",
            "line 1, column x: the column appears twice",
        ),
        ("blank.csv", "", "line 1: no header"),
    ];
    for (name, text, want) in cases {
        let e = error_of(&dir, name, text);
        assert!(e.contains(name), "{name}: {e}");
        assert!(e.contains(want), "{name}: got {e:?}, want {want:?}");
    }
}

#[test]
fn writing_a_non_finite_value_fails_and_leaves_no_file() {
    let dir = temp_dir("readings-write-nan");
    let path = dir.join("s.csv");
    let mut r = reading(0);
    r.bz = f64::NAN;
    let e = write_readings(&path, &[reading(1), r])
        .unwrap_err()
        .to_string();
    assert!(e.contains("bz"), "{e}");
    assert!(!path.exists());
}
