//! Every Rust message type against its vendored definition: its JSON value
//! has exactly the definition's fields (normalising it changes nothing), its
//! CDR straight from the struct equals the definition-driven encoding (same
//! field order and widths), it reads straight back from that CDR, and it
//! survives JSON and CDR round trips.

use navtwin::msg::geometry::{
    PoseArray, PoseStamped, PoseWithCovarianceStamped, TfMessage, Transform, TransformStamped,
    TwistStamped,
};
use navtwin::msg::nav::{FieldMap, MapMetaData, OccupancyGrid, Path};
use navtwin::msg::system::{Clock, Log, Status};
use navtwin::msg::*;
use navtwin::rosmsg::convert::{RosMessage, from_json, from_value, to_value};
use navtwin::rosmsg::{Flavor, cdr, cdr_de, definition, json, registry};

fn t(sec: i32, nanosec: u32) -> Time {
    Time { sec, nanosec }
}

fn header(frame: &str) -> Header {
    Header::new(t(12, 345_000_000), frame)
}

fn pose(x: f64) -> Pose {
    Pose {
        position: Vector3::new(x, x + 0.25, x + 0.5),
        orientation: Quaternion {
            x: 0.1,
            y: 0.2,
            z: 0.3,
            w: 0.9,
        },
    }
}

fn cov36() -> [f64; 36] {
    std::array::from_fn(|i| i as f64 * 0.5 - 3.0)
}

fn twist() -> Twist {
    Twist {
        linear: Vector3::new(0.1, -0.2, 0.3),
        angular: Vector3::new(-0.4, 0.5, 1.25),
    }
}

fn conforms<T: RosMessage + PartialEq + std::fmt::Debug>(msg: T) {
    let reg = registry();
    let def = reg
        .message(T::TYPE)
        .unwrap_or_else(|| panic!("{} is vendored", T::TYPE));
    let value = to_value(&msg);
    let normalized = json::normalize(reg, def, &value, Time::default()).expect("normalizes");
    assert_eq!(
        normalized,
        value,
        "{}: fields or kinds differ from the definition",
        T::TYPE
    );
    let from_struct = cdr::to_cdr(&msg).expect("CDR from the struct");
    let from_def = cdr::encode(reg, def, &value).expect("CDR from the definition");
    assert_eq!(
        from_struct,
        from_def,
        "{}: field order or widths differ",
        T::TYPE
    );
    let decoded = cdr::decode(reg, def, &from_struct).expect("decodes");
    assert_eq!(decoded, value, "{}: CDR round trip", T::TYPE);
    let direct: T = cdr_de::from_cdr(&from_struct).expect("CDR into the struct");
    assert_eq!(direct, msg, "{}: CDR straight into the struct", T::TYPE);
    let back: T = from_value(&decoded).expect("reads back");
    assert_eq!(back, msg, "{}: value round trip", T::TYPE);
    let text = serde_json::from_str(&value.to_string()).expect("JSON text");
    let parsed: T = from_json(reg, &text, Time::default()).expect("from JSON text");
    assert_eq!(parsed, msg, "{}: JSON text round trip", T::TYPE);
    for flavor in [Flavor::Ros1, Flavor::Ros2] {
        let text = definition::full_text(reg, &def.name, flavor);
        assert!(!text.is_empty());
    }
}

#[test]
fn sensor_messages_conform() {
    conforms(LaserScan {
        header: header("base_scan"),
        angle_min: 0.0,
        angle_max: 6.2657,
        angle_increment: 0.0174533,
        time_increment: 0.000556,
        scan_time: 0.2,
        range_min: 0.12,
        range_max: 3.5,
        ranges: vec![1.5, 0.0, 2.25],
        intensities: vec![7.0],
    });
    conforms(Imu {
        header: header("imu_link"),
        orientation: pose(0.0).orientation,
        orientation_covariance: std::array::from_fn(|i| i as f64),
        angular_velocity: Vector3::new(0.01, 0.02, 0.3),
        angular_velocity_covariance: std::array::from_fn(|i| -(i as f64)),
        linear_acceleration: Vector3::new(0.1, 0.0, 9.81),
        linear_acceleration_covariance: [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5],
    });
    conforms(MagneticField {
        header: header("mag_link"),
        magnetic_field: Vector3::new(2.1e-5, -4.0e-6, 4.3e-5),
        magnetic_field_covariance: std::array::from_fn(|i| i as f64 * 1e-14),
    });
    conforms(JointState {
        header: header(""),
        name: vec!["wheel_left_joint".into(), "wheel_right_joint".into()],
        position: vec![1.5, -2.5],
        velocity: vec![0.25, 0.5],
        effort: vec![],
    });
}

#[test]
fn geometry_and_navigation_messages_conform() {
    conforms(Odometry {
        header: header("odom"),
        child_frame_id: "base_footprint".into(),
        pose: PoseWithCovariance {
            pose: pose(1.0),
            covariance: cov36(),
        },
        twist: TwistWithCovariance {
            twist: twist(),
            covariance: cov36(),
        },
    });
    conforms(twist());
    conforms(TwistStamped {
        header: header("base_link"),
        twist: twist(),
    });
    conforms(PoseStamped {
        header: header("map"),
        pose: pose(2.0),
    });
    conforms(PoseWithCovarianceStamped {
        header: header("map"),
        pose: PoseWithCovariance {
            pose: pose(3.0),
            covariance: cov36(),
        },
    });
    conforms(PoseArray {
        header: header("map"),
        poses: vec![pose(1.0), pose(-1.0)],
    });
    conforms(TfMessage {
        transforms: vec![TransformStamped {
            header: header("odom"),
            child_frame_id: "base_footprint".into(),
            transform: Transform {
                translation: Vector3::new(1.0, 2.0, 0.0),
                rotation: pose(0.0).orientation,
            },
        }],
    });
    let info = MapMetaData {
        map_load_time: t(1, 2),
        resolution: 0.05,
        width: 3,
        height: 2,
        origin: pose(-1.0),
    };
    conforms(OccupancyGrid {
        header: header("map"),
        info: info.clone(),
        data: vec![-1, 0, 100, 0, 99, 0],
    });
    conforms(Path {
        header: header("map"),
        poses: vec![PoseStamped {
            header: header("map"),
            pose: pose(0.5),
        }],
    });
    conforms(FieldMap {
        header: header("map"),
        info,
        magnitude_ut: vec![48.5, 51.0],
        std_ut: vec![0.5, 0.25],
    });
}

#[test]
fn system_messages_conform() {
    conforms(Clock { clock: t(5, 6) });
    conforms(Log {
        stamp: t(7, 8),
        level: 30,
        name: "navtwin".into(),
        msg: "manual control active".into(),
        file: "".into(),
        function: "".into(),
        line: 0,
    });
    conforms(Status {
        header: header("map"),
        mode: "auto".into(),
        state: "following".into(),
        destination: "table".into(),
        linear: 0.1,
        angular: -0.2,
        last_event: "planned 3.9 m".into(),
    });
}

#[test]
fn cdr_from_the_struct_keeps_inf_and_nan() {
    let scan = LaserScan {
        ranges: vec![f32::INFINITY, f32::NAN, 1.0],
        ..LaserScan::default()
    };
    let bytes = cdr::to_cdr(&scan).expect("CDR");
    // … the ranges (three floats), then the intensities' count (0).
    let ranges_at = bytes.len() - 4 - 4 * 3;
    let floats: Vec<f32> = bytes[ranges_at..ranges_at + 12]
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert!(floats[0].is_infinite() && floats[1].is_nan() && floats[2] == 1.0);
}
