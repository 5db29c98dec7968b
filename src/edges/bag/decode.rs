//! Bag messages into the twin's Rust types, by topic: each topic the
//! replay needs has one role and the types it may have; its definition in
//! the bag, when there is one, must lay out on the wire as navtwin's.

use crate::edges::bag::raw::Connection;
use crate::edges::ros::names::Names;
use crate::edges::ros::topics;
use crate::msg::geometry::{PoseStamped, TfMessage};
use crate::msg::{Imu, JointState, LaserScan, MagneticField, Message, Odometry};
use crate::rosmsg::cdr_de::from_cdr;
use crate::rosmsg::convert::RosMessage;
use crate::rosmsg::{Flavor, definition, registry};

/// What a needed topic carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// `/scan`.
    Scan,
    /// `/odom`.
    Odom,
    /// `/imu`.
    Imu,
    /// `/magnetic_field`.
    Mag,
    /// `/joint_states`.
    Joints,
    /// `/tf_static`: the sensor mounts.
    Mounts,
    /// The true pose (`/navtwin/truth`, or motion capture).
    Truth,
}

impl Role {
    /// The types a topic of this role may have.
    fn types(self) -> &'static [&'static str] {
        match self {
            Role::Scan => &[LaserScan::TYPE],
            Role::Odom => &[Odometry::TYPE],
            Role::Imu => &[Imu::TYPE],
            Role::Mag => &[MagneticField::TYPE],
            Role::Joints => &[JointState::TYPE],
            Role::Mounts => &[TfMessage::TYPE],
            Role::Truth => &[Odometry::TYPE, PoseStamped::TYPE],
        }
    }
}

/// A decoded message of a needed topic.
#[derive(Debug, Clone, PartialEq)]
pub enum Recorded {
    /// A sensor message of the robot (boxed: an IMU message is large).
    Sensor(Box<Message>),
    /// Fixed transforms (sensor mounts).
    Mounts(TfMessage),
    /// The true pose at the stamp (an Odometry truth keeps its pose only).
    Truth(PoseStamped),
}

impl Recorded {
    /// The message's own stamp (a mounts message: its first transform's).
    pub fn stamp(&self) -> crate::msg::Time {
        match self {
            Recorded::Sensor(m) => m.header().stamp,
            Recorded::Mounts(m) => m
                .transforms
                .first()
                .map(|t| t.header.stamp)
                .unwrap_or_default(),
            Recorded::Truth(m) => m.header.stamp,
        }
    }
}

/// Which topics a replay reads, and under what names.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Selection {
    /// The robot's namespace.
    pub names: Names,
    /// The truth topic (`nav_msgs/Odometry` or `geometry_msgs/PoseStamped`),
    /// `/navtwin/truth` unless given (motion capture, say).
    pub truth_topic: Option<String>,
}

impl Selection {
    /// The role of `topic`, if the replay needs it.
    pub fn role(&self, topic: &str) -> Option<Role> {
        let truth = match &self.truth_topic {
            Some(t) => t.clone(),
            None => self.names.topic(topics::TRUTH.name),
        };
        if topic == truth {
            return Some(Role::Truth);
        }
        [
            (topics::SCAN, Role::Scan),
            (topics::ODOM, Role::Odom),
            (topics::IMU, Role::Imu),
            (topics::MAGNETIC_FIELD, Role::Mag),
            (topics::JOINT_STATES, Role::Joints),
            (topics::TF_STATIC, Role::Mounts),
        ]
        .into_iter()
        .find(|(spec, _)| self.names.topic(spec.name) == topic)
        .map(|(_, role)| role)
    }
}

/// How one needed topic is decoded.
#[derive(Debug, Clone)]
pub struct Decoder {
    role: Role,
    ty: &'static str,
}

impl Decoder {
    /// The decoder of `conn` in `role`, or why its messages cannot be read.
    pub fn new(conn: &Connection, role: Role) -> Result<Decoder, String> {
        let written = Flavor::Ros2.type_name(&conn.ty);
        let Some(&ty) = role.types().iter().find(|t| **t == written) else {
            let shown = if conn.ty.is_empty() {
                "no type"
            } else {
                &conn.ty
            };
            return Err(format!(
                "{shown} cannot be read: expected {}",
                role.types().join(" or ")
            ));
        };
        if conn.encoding != "cdr" {
            return Err(format!(
                "{ty} messages encoded as {:?}; only cdr is read",
                conn.encoding
            ));
        }
        if let Some(d) = conn.definition.as_ref().filter(|d| d.encoding == "ros2msg") {
            let theirs = definition::parse_full_text(ty, &d.text)
                .map_err(|e| format!("the bag's definition of {ty} does not parse: {e}"))?;
            definition::same_layout(&theirs, ty, registry(), ty).map_err(|e| {
                format!("the bag's definition of {ty} differs from navtwin's on the wire: {e}")
            })?;
        }
        Ok(Decoder { role, ty })
    }

    /// The message type read.
    pub fn ty(&self) -> &'static str {
        self.ty
    }

    /// One message.
    pub fn decode(&self, data: &[u8]) -> Result<Recorded, String> {
        let e = |e: crate::rosmsg::cdr::CdrError| e.message;
        let sensor = |m: Message| Recorded::Sensor(Box::new(m));
        Ok(match self.role {
            Role::Scan => sensor(Message::Scan(from_cdr(data).map_err(e)?)),
            Role::Odom => sensor(Message::Odom(Box::new(from_cdr(data).map_err(e)?))),
            Role::Imu => sensor(Message::Imu(from_cdr(data).map_err(e)?)),
            Role::Mag => sensor(Message::Mag(from_cdr(data).map_err(e)?)),
            Role::Joints => sensor(Message::Joints(from_cdr(data).map_err(e)?)),
            Role::Mounts => Recorded::Mounts(from_cdr(data).map_err(e)?),
            Role::Truth if self.ty == PoseStamped::TYPE => {
                Recorded::Truth(from_cdr(data).map_err(e)?)
            }
            Role::Truth => {
                let o: Odometry = from_cdr(data).map_err(e)?;
                Recorded::Truth(PoseStamped {
                    header: o.header,
                    pose: o.pose.pose,
                })
            }
        })
    }
}
