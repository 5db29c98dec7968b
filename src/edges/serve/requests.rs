//! Clients' messages and calls read as [`Input`]s, and the services'
//! answers: the thesis GUI's buttons (manual/auto, go to, read field,
//! reset) and cancel, over `std_srvs` and `navtwin_msgs` types.

use serde_json::{Value, json};

use crate::base::error::Result;
use crate::edges::ros::names::Names;
use crate::edges::ros::topics;
use crate::edges::serve::input::{Applied, Input};
use crate::msg::MagneticField;
use crate::msg::Twist;
use crate::msg::geometry::{PoseStamped, PoseWithCovarianceStamped, TwistStamped};
use crate::rosmsg::convert::{from_value, to_value};

/// One of the twin's services.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Service {
    /// `navtwin/set_auto_mode`.
    SetAutoMode,
    /// `navtwin/go_to`.
    GoTo,
    /// `navtwin/cancel`.
    Cancel,
    /// `navtwin/read_field`.
    ReadField,
    /// `navtwin/destinations`.
    Destinations,
    /// `navtwin/reset`.
    Reset,
}

impl Service {
    /// The service a canonical name calls.
    pub fn named(names: &Names, service: &str) -> Option<Service> {
        [
            (topics::SET_AUTO_MODE, Service::SetAutoMode),
            (topics::GO_TO, Service::GoTo),
            (topics::CANCEL, Service::Cancel),
            (topics::READ_FIELD, Service::ReadField),
            (topics::DESTINATIONS, Service::Destinations),
            (topics::RESET, Service::Reset),
        ]
        .into_iter()
        .find(|(spec, _)| names.topic(spec.name) == service)
        .map(|(_, s)| s)
    }

    /// The input a call carries (none for a question).
    pub fn input(self, request: &Value) -> Option<Input> {
        Some(match self {
            Service::SetAutoMode => Input::SetMode {
                auto: request["data"].as_bool().unwrap_or(false),
            },
            Service::GoTo => Input::GoTo {
                destination: request["destination"]
                    .as_str()
                    .unwrap_or("")
                    .trim()
                    .to_string(),
            },
            Service::Cancel => Input::Cancel,
            Service::ReadField => Input::ReadField,
            Service::Reset => Input::Reset,
            Service::Destinations => return None,
        })
    }

    /// The response to a call whose input did `applied`.
    pub fn answer(self, applied: &Result<Applied>, field: Option<&MagneticField>) -> Value {
        let failed =
            |e: &crate::base::error::Error| json!({"success": false, "message": e.to_string()});
        match (self, applied) {
            (Service::GoTo, Ok(Applied::GoTo(a))) => json!({
                "accepted": a.accepted, "message": a.message, "x": a.point.0, "y": a.point.1,
            }),
            (Service::GoTo, Err(e)) => {
                json!({"accepted": false, "message": e.to_string(), "x": 0.0, "y": 0.0})
            }
            (Service::ReadField, _) => read_field(field),
            (Service::Cancel, Ok(Applied::Taken(taken))) => json!({
                "success": taken,
                "message": if *taken { "goal cancelled" } else { "no goal to cancel" },
            }),
            (Service::SetAutoMode, Ok(_)) => json!({"success": true, "message": "mode set"}),
            (Service::Reset, Ok(_)) => json!({"success": true, "message": "run restarted"}),
            (_, Err(e)) => failed(e),
            (_, Ok(_)) => json!({"success": true, "message": ""}),
        }
    }
}

/// `navtwin_msgs/ReadField`'s response: the reading in tesla and µT.
fn read_field(field: Option<&MagneticField>) -> Value {
    match field {
        Some(b) => {
            let v = b.magnetic_field;
            let ut = [v.x * 1e6, v.y * 1e6, v.z * 1e6];
            json!({
                "valid": true,
                "message": "",
                "reading": to_value(b),
                "x_ut": ut[0], "y_ut": ut[1], "z_ut": ut[2],
                "magnitude_ut": (ut[0] * ut[0] + ut[1] * ut[1] + ut[2] * ut[2]).sqrt(),
            })
        }
        None => json!({"valid": false, "message": "no magnetometer reading yet"}),
    }
}

/// `navtwin_msgs/ListDestinations`' response.
pub fn destinations(list: &[(String, (f64, f64))]) -> Value {
    json!({
        "names": list.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "x": list.iter().map(|(_, p)| p.0).collect::<Vec<_>>(),
        "y": list.iter().map(|(_, p)| p.1).collect::<Vec<_>>(),
    })
}

/// The input a client's message on one of the twin's topics carries.
pub fn topic_input(names: &Names, topic: &str, value: &Value, stamped: bool) -> Option<Input> {
    let is = |spec: topics::TopicSpec| names.topic(spec.name) == topic;
    if is(topics::CMD_VEL) {
        let twist: Twist = if stamped {
            from_value::<TwistStamped>(value).ok()?.twist
        } else {
            from_value(value).ok()?
        };
        return Some(Input::CmdVel {
            linear: twist.linear.x,
            angular: twist.angular.z,
        });
    }
    if is(topics::GOAL_POSE) {
        let goal: PoseStamped = from_value(value).ok()?;
        let p = goal.pose.position;
        return Some(Input::GoTo {
            destination: format!("{},{}", p.x, p.y),
        });
    }
    if is(topics::INITIAL_POSE) {
        let pose: PoseWithCovarianceStamped = from_value(value).ok()?;
        let c = &pose.pose.covariance;
        let p = pose.pose.pose.to_pose2();
        return Some(Input::InitialPose {
            x: p.x,
            y: p.y,
            yaw: p.yaw,
            variance: [c[0], c[7], c[35]],
        });
    }
    None
}
