//! ROS-shaped messages, in the messages layer with [`crate::rosmsg`] (on the
//! base alone): the same fields, units (SI, tesla) and frames as
//! `sensor_msgs`, `nav_msgs` and `geometry_msgs`, so a bridge to a real robot
//! is a translation, not a redesign. Each type mirrors a vendored definition
//! (`assets/msg/`) field for field, which [`crate::rosmsg`] checks; serde
//! gives their rosbridge JSON shape.
//!
//! The sensor messages the robot publishes are here; the rest by package:
//! [`geometry`] (stamped poses and twists, transforms), [`nav`] (maps and
//! paths), [`system`] (clock, log, the twin's status).

pub mod geometry;
pub mod nav;
pub mod system;

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`: seconds and nanoseconds of the simulated clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// The time of a whole number of nanoseconds.
    pub fn from_nanos(nanos: u64) -> Time {
        Time {
            sec: (nanos / 1_000_000_000) as i32,
            nanosec: (nanos % 1_000_000_000) as u32,
        }
    }

    /// Seconds as a float.
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }

    /// Nanoseconds since zero (0 for a time before it).
    pub fn nanos(&self) -> u64 {
        (self.sec.max(0) as u64) * 1_000_000_000 + self.nanosec as u64
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame the data is expressed in.
    pub frame_id: String,
}

impl Header {
    /// A header for `frame` at `stamp`.
    pub fn new(stamp: Time, frame: &str) -> Header {
        Header {
            stamp,
            frame_id: frame.to_string(),
        }
    }
}

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
}

impl Vector3 {
    /// A vector from its components.
    pub const fn new(x: f64, y: f64, z: f64) -> Vector3 {
        Vector3 { x, y, z }
    }
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
    /// z component.
    pub z: f64,
    /// w component.
    pub w: f64,
}

impl Quaternion {
    /// A pure rotation about +z by `yaw` radians.
    pub fn from_yaw(yaw: f64) -> Quaternion {
        let (s, c) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// The rotation of roll, pitch and yaw (fixed axes x, y, z, as URDF's `rpy`).
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Quaternion {
        let (sr, cr) = (roll / 2.0).sin_cos();
        let (sp, cp) = (pitch / 2.0).sin_cos();
        let (sy, cy) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
            w: cr * cp * cy + sr * sp * sy,
        }
    }

    /// The rotation about +z (assumes roll and pitch are zero or small).
    pub fn yaw(&self) -> f64 {
        (2.0 * (self.w * self.z + self.x * self.y))
            .atan2(1.0 - 2.0 * (self.y * self.y + self.z * self.z))
    }
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion::from_yaw(0.0)
    }
}

/// `geometry_msgs/Twist`: linear in m/s, angular in rad/s, body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity.
    pub linear: Vector3,
    /// Angular velocity.
    pub angular: Vector3,
}

impl Twist {
    /// A planar twist: forward speed and turn rate.
    pub fn planar(linear_x: f64, angular_z: f64) -> Twist {
        Twist {
            linear: Vector3::new(linear_x, 0.0, 0.0),
            angular: Vector3::new(0.0, 0.0, angular_z),
        }
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Position in metres.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// A pose in the plane.
    pub fn planar(p: &crate::base::pose::Pose2) -> Pose {
        Pose {
            position: Vector3::new(p.x, p.y, 0.0),
            orientation: Quaternion::from_yaw(p.yaw),
        }
    }

    /// The planar part of this pose.
    pub fn to_pose2(&self) -> crate::base::pose::Pose2 {
        crate::base::pose::Pose2::new(self.position.x, self.position.y, self.orientation.yaw())
    }
}

/// `sensor_msgs/LaserScan`. Index `i` is the beam at `angle_min + i·angle_increment`
/// counter-clockwise from the sensor's +x; 0.0 marks "no return" as on the LDS-01.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LaserScan {
    /// Stamp (end of the sweep, as the LDS-01 driver) and frame `base_scan`.
    pub header: Header,
    /// Angle of the first beam, rad.
    pub angle_min: f32,
    /// Angle of the last beam, rad.
    pub angle_max: f32,
    /// Angle between beams, rad.
    pub angle_increment: f32,
    /// Time between measurements, s.
    pub time_increment: f32,
    /// Time between scans, s.
    pub scan_time: f32,
    /// Smallest valid range, m.
    pub range_min: f32,
    /// Largest valid range, m.
    pub range_max: f32,
    /// Ranges, m.
    pub ranges: Vec<f32>,
    /// Intensities (empty here).
    pub intensities: Vec<f32>,
}

/// `geometry_msgs/PoseWithCovariance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Row-major 6×6 covariance of (x, y, z, roll, pitch, yaw).
    #[serde(with = "fixed")]
    pub covariance: [f64; 36],
}

/// `geometry_msgs/TwistWithCovariance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Row-major 6×6 covariance.
    #[serde(with = "fixed")]
    pub covariance: [f64; 36],
}

/// `nav_msgs/Odometry`: pose in `header.frame_id` (`odom`), twist in `child_frame_id`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and frame `odom`.
    pub header: Header,
    /// `base_footprint`.
    pub child_frame_id: String,
    /// Pose estimate.
    pub pose: PoseWithCovariance,
    /// Velocity estimate.
    pub twist: TwistWithCovariance,
}

impl Odometry {
    /// Planar odometry at `stamp`: `pose` in `odom`, forward speed `linear_x`
    /// (m/s) and turn rate `angular_z` (rad/s) in `base_footprint`, no
    /// covariance (the firmware publishes none).
    pub fn planar(
        stamp: Time,
        pose: &crate::base::pose::Pose2,
        linear_x: f64,
        angular_z: f64,
    ) -> Odometry {
        Odometry {
            header: Header::new(stamp, "odom"),
            child_frame_id: "base_footprint".into(),
            pose: PoseWithCovariance {
                pose: Pose::planar(pose),
                covariance: [0.0; 36],
            },
            twist: TwistWithCovariance {
                twist: Twist::planar(linear_x, angular_z),
                covariance: [0.0; 36],
            },
        }
    }
}

/// `sensor_msgs/Imu`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    /// Stamp and frame `imu_link`.
    pub header: Header,
    /// Orientation integrated on the board.
    pub orientation: Quaternion,
    /// Row-major 3×3 covariance.
    pub orientation_covariance: [f64; 9],
    /// Gyro, rad/s.
    pub angular_velocity: Vector3,
    /// Row-major 3×3 covariance.
    pub angular_velocity_covariance: [f64; 9],
    /// Accelerometer, m/s² (gravity included, +z up at rest).
    pub linear_acceleration: Vector3,
    /// Row-major 3×3 covariance.
    pub linear_acceleration_covariance: [f64; 9],
}

/// `sensor_msgs/MagneticField`, tesla, in the sensor frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MagneticField {
    /// Stamp and frame `mag_link`.
    pub header: Header,
    /// Field, tesla.
    pub magnetic_field: Vector3,
    /// Row-major 3×3 covariance, T².
    pub magnetic_field_covariance: [f64; 9],
}

/// `sensor_msgs/JointState` of the two wheels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Joint angles from the encoders, rad.
    pub position: Vec<f64>,
    /// Joint speeds, rad/s.
    pub velocity: Vec<f64>,
    /// Efforts (empty here).
    pub effort: Vec<f64>,
}

/// Any message the robot publishes (odometry boxed: its two 6×6
/// covariances would make every message as large).
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// `/scan`.
    Scan(LaserScan),
    /// `/odom`.
    Odom(Box<Odometry>),
    /// `/imu`.
    Imu(Imu),
    /// `/magnetic_field`.
    Mag(MagneticField),
    /// `/joint_states`.
    Joints(JointState),
}

impl Message {
    /// The message's header.
    pub fn header(&self) -> &Header {
        match self {
            Message::Scan(s) => &s.header,
            Message::Odom(o) => &o.header,
            Message::Imu(i) => &i.header,
            Message::Mag(b) => &b.header,
            Message::Joints(j) => &j.header,
        }
    }

    /// The message's header, to change (a stamp put on another clock).
    pub fn header_mut(&mut self) -> &mut Header {
        match self {
            Message::Scan(s) => &mut s.header,
            Message::Odom(o) => &mut o.header,
            Message::Imu(i) => &mut i.header,
            Message::Mag(b) => &mut b.header,
            Message::Joints(j) => &mut j.header,
        }
    }

    /// Which stream it is: `scan`, `odom`, `imu`, `mag` or `joints`.
    pub fn kind(&self) -> &'static str {
        match self {
            Message::Scan(_) => "scan",
            Message::Odom(_) => "odom",
            Message::Imu(_) => "imu",
            Message::Mag(_) => "mag",
            Message::Joints(_) => "joints",
        }
    }
}

/// serde for fixed arrays longer than serde's 32: a list of exactly N.
pub(crate) mod fixed {
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::{Deserializer, Serializer};

    /// Writes the array as a tuple: a list in JSON, no count in CDR.
    pub fn serialize<S: Serializer, const N: usize>(a: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut t = s.serialize_tuple(N)?;
        for v in a {
            t.serialize_element(v)?;
        }
        t.end()
    }

    /// Reads a tuple of exactly N numbers (a list in JSON, no count in CDR).
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<[f64; N], D::Error> {
        d.deserialize_tuple(N, Numbers::<N>)
    }

    struct Numbers<const N: usize>;

    impl<'de, const N: usize> Visitor<'de> for Numbers<N> {
        type Value = [f64; N];

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "{N} numbers")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            let mut out = [0.0; N];
            for (i, slot) in out.iter_mut().enumerate() {
                *slot = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::custom(format!("expected {N} numbers, got {i}")))?;
            }
            if seq.next_element::<f64>()?.is_some() {
                return Err(A::Error::custom(format!("expected {N} numbers, got more")));
            }
            Ok(out)
        }
    }
}
