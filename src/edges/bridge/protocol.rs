//! rosbridge v2 frames: what a client may send, read leniently (every
//! optional field may be missing, `null`, or of a near type), and the frames
//! the server sends back. Reference: ros-interop.md §1.2, §1.6.

use serde_json::{Value, json};

use crate::base::error::excerpt;

/// How a subscriber wants its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// JSON text frames (also the answer to `png`, which is legacy).
    #[default]
    None,
    /// The publish frame as CBOR, in a binary frame.
    Cbor,
    /// CBOR with the message as CDR bytes: `{bytes, secs, nsecs}`.
    CborRaw,
}

impl Compression {
    fn parse(v: Option<&Value>) -> Compression {
        match v.and_then(Value::as_str) {
            Some("cbor") => Compression::Cbor,
            Some("cbor-raw") => Compression::CborRaw,
            _ => Compression::None,
        }
    }
}

/// Status verbosity (`set_level`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum Level {
    /// Send nothing (the default: clients did not ask).
    #[default]
    None,
    /// Errors only.
    Error,
    /// Warnings and errors.
    Warning,
    /// Everything.
    Info,
}

impl Level {
    /// The level a `set_level` names.
    pub fn parse(name: &str) -> Option<Level> {
        Some(match name {
            "none" => Level::None,
            "error" => Level::Error,
            "warning" => Level::Warning,
            "info" => Level::Info,
            _ => return None,
        })
    }

    /// Its name on the wire.
    pub fn name(self) -> &'static str {
        match self {
            Level::None => "none",
            Level::Error => "error",
            Level::Warning => "warning",
            Level::Info => "info",
        }
    }
}

/// A subscription's options.
#[derive(Debug, Clone, PartialEq)]
pub struct SubscribeOptions {
    /// Minimum gap between messages sent, ms (0: every message).
    pub throttle_ms: u64,
    /// Messages buffered while throttled, newest kept (0: none).
    pub queue_length: usize,
    /// Frames longer than this are sent as fragments (none: never).
    pub fragment_size: Option<usize>,
    /// Encoding.
    pub compression: Compression,
}

impl SubscribeOptions {
    /// A `subscribe` frame's options, each missing or odd one its default.
    fn parse(frame: &Value) -> SubscribeOptions {
        // ROS# sends fragment_size 2147483647: "no fragments".
        let fragment_size = number(frame, "fragment_size")
            .filter(|n| *n >= 1.0 && *n < i32::MAX as f64)
            .map(|n| n as usize);
        SubscribeOptions {
            throttle_ms: number(frame, "throttle_rate").map_or(0, |n| n.max(0.0) as u64),
            queue_length: number(frame, "queue_length")
                .map_or(0, |n| n.clamp(0.0, 10_000.0) as usize),
            fragment_size,
            compression: Compression::parse(frame.get("compression")),
        }
    }
}

/// What a client asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum ClientOp {
    /// Become a publisher of `topic`.
    Advertise {
        /// Interaction id, echoed.
        id: Option<Value>,
        /// The topic as written.
        topic: String,
        /// Its type.
        ty: String,
    },
    /// Stop publishing `topic`.
    Unadvertise {
        /// Interaction id.
        id: Option<Value>,
        /// The topic as written.
        topic: String,
    },
    /// A message on `topic`.
    Publish {
        /// Interaction id.
        id: Option<Value>,
        /// The topic as written.
        topic: String,
        /// The message.
        msg: Value,
        /// Its type, if the client said (roslibrust does).
        ty: Option<String>,
    },
    /// Receive `topic`.
    Subscribe {
        /// Subscription id (each may be unsubscribed alone).
        id: Option<Value>,
        /// The topic as written.
        topic: String,
        /// Its type, if given.
        ty: Option<String>,
        /// Throttle, queue, fragments, compression.
        options: SubscribeOptions,
    },
    /// Stop receiving `topic` (one subscription with an id, all without).
    Unsubscribe {
        /// Subscription id.
        id: Option<Value>,
        /// The topic as written.
        topic: String,
    },
    /// Call a service.
    CallService {
        /// Interaction id, echoed in the response.
        id: Option<Value>,
        /// The service as written.
        service: String,
        /// Its arguments: an object, or a list in field order.
        args: Value,
    },
    /// A provider's answer to a call the server forwarded.
    ServiceResponse {
        /// The id the server gave the call.
        id: Option<Value>,
        /// Whether the call succeeded.
        result: bool,
        /// The response (or an error text).
        values: Value,
    },
    /// Become the provider of a service.
    AdvertiseService {
        /// The service as written.
        service: String,
        /// Its type.
        ty: String,
    },
    /// Stop providing a service.
    UnadvertiseService {
        /// The service as written.
        service: String,
    },
    /// Status verbosity.
    SetLevel {
        /// Interaction id.
        id: Option<Value>,
        /// The level.
        level: Level,
    },
    /// One piece of a fragmented frame.
    Fragment {
        /// The fragmented frame's id.
        id: Value,
        /// This piece.
        data: String,
        /// Its index.
        num: usize,
        /// How many pieces.
        total: usize,
    },
}

/// A frame that is not a valid operation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct FrameError {
    /// The interaction id, if the frame had one.
    pub id: Option<Value>,
    /// What is wrong.
    pub message: String,
}

fn text<'a>(v: &'a Value, key: &str) -> Option<&'a str> {
    v.get(key).and_then(Value::as_str)
}

fn number(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64).filter(|n| n.is_finite())
}

/// The longest topic, type, service or level name a frame may carry.
pub const MAX_NAME: usize = 256;

/// `op` itself, refused when it is longer than any op.
fn op_name(op: &str) -> Result<&str, String> {
    if op.chars().count() > MAX_NAME {
        return Err(format!("unknown op {:?}", excerpt(op)));
    }
    Ok(op)
}

/// Reads one frame's JSON.
pub fn parse(frame: &Value) -> Result<ClientOp, FrameError> {
    let id = frame.get("id").filter(|v| !v.is_null()).cloned();
    let fail = |message: String| FrameError {
        id: id.clone(),
        message,
    };
    let op = text(frame, "op").ok_or_else(|| fail("a frame needs a string \"op\"".into()))?;
    let op = op_name(op).map_err(&fail)?;
    let need = |key: &str| -> Result<String, FrameError> {
        text(frame, key)
            .map(str::to_string)
            .ok_or_else(|| fail(format!("{op} needs a string \"{key}\"")))
    };
    // A topic, type, service or level: a ROS name, bounded.
    let name = |key: &str| -> Result<String, FrameError> {
        let value = need(key)?;
        if value.chars().count() > MAX_NAME {
            return Err(fail(format!(
                "{op}: \"{key}\" is longer than a ROS name may be here ({MAX_NAME} characters): {}",
                excerpt(&value)
            )));
        }
        Ok(value)
    };
    Ok(match op {
        "advertise" => ClientOp::Advertise {
            id: id.clone(),
            topic: name("topic")?,
            ty: name("type")?,
        },
        "unadvertise" => ClientOp::Unadvertise {
            id: id.clone(),
            topic: name("topic")?,
        },
        "publish" => ClientOp::Publish {
            topic: name("topic")?,
            msg: frame.get("msg").cloned().unwrap_or(Value::Null),
            ty: text(frame, "type").map(str::to_string),
            id: id.clone(),
        },
        "subscribe" => ClientOp::Subscribe {
            topic: name("topic")?,
            ty: text(frame, "type").map(str::to_string),
            options: SubscribeOptions::parse(frame),
            id: id.clone(),
        },
        "unsubscribe" => ClientOp::Unsubscribe {
            id: id.clone(),
            topic: name("topic")?,
        },
        "call_service" => ClientOp::CallService {
            service: name("service")?,
            args: frame.get("args").cloned().unwrap_or(Value::Null),
            id: id.clone(),
        },
        "service_response" => ClientOp::ServiceResponse {
            result: frame.get("result").and_then(Value::as_bool).unwrap_or(true),
            values: frame.get("values").cloned().unwrap_or(Value::Null),
            id: id.clone(),
        },
        "advertise_service" => ClientOp::AdvertiseService {
            service: name("service")?,
            ty: name("type")?,
        },
        "unadvertise_service" => ClientOp::UnadvertiseService {
            service: name("service")?,
        },
        "set_level" => {
            let name = name("level")?;
            let level = Level::parse(&name).ok_or_else(|| {
                fail(format!(
                    "unknown level {name:?}: none, error, warning or info"
                ))
            })?;
            ClientOp::SetLevel {
                id: id.clone(),
                level,
            }
        }
        "fragment" => ClientOp::Fragment {
            id: id
                .clone()
                .ok_or_else(|| fail("a fragment needs an id".into()))?,
            data: need("data")?,
            num: number(frame, "num").map_or(0, |n| n as usize),
            total: number(frame, "total").map_or(0, |n| n as usize),
        },
        other => return Err(fail(format!("unknown op {:?}", excerpt(other)))),
    })
}

/// Writes a string as a JSON string literal.
pub fn quoted(s: &str) -> String {
    Value::from(s).to_string()
}

/// A `publish` frame: the topic exactly as the subscriber wrote it.
pub fn publish_text(topic: &str, msg_json: &str) -> String {
    format!(
        "{{\"op\":\"publish\",\"topic\":{},\"msg\":{msg_json}}}",
        quoted(topic)
    )
}

/// A `status` frame.
pub fn status(level: Level, msg: &str, id: Option<&Value>) -> String {
    let mut v = json!({"op": "status", "level": level.name(), "msg": msg});
    if let Some(id) = id {
        v["id"] = id.clone();
    }
    v.to_string()
}

/// A `service_response` frame: `values` an object on success, an error
/// text on failure.
pub fn service_response(service: &str, id: Option<&Value>, result: bool, values: Value) -> String {
    let mut v =
        json!({"op": "service_response", "service": service, "result": result, "values": values});
    if let Some(id) = id {
        v["id"] = id.clone();
    }
    v.to_string()
}

/// A `call_service` frame forwarded to the client that provides `service`.
pub fn call_service(service: &str, id: &str, args: &Value) -> String {
    json!({"op": "call_service", "service": service, "id": id, "args": args}).to_string()
}

/// Splits a frame into `fragment` frames of at most `size` characters of
/// data each (on character boundaries).
pub fn fragments(frame: &str, id: &Value, size: usize) -> Vec<String> {
    let mut pieces = Vec::new();
    let mut rest = frame;
    while !rest.is_empty() {
        let mut cut = size.min(rest.len());
        while !rest.is_char_boundary(cut) {
            cut -= 1;
        }
        if cut == 0 {
            cut = rest.chars().next().map_or(rest.len(), char::len_utf8);
        }
        pieces.push(&rest[..cut]);
        rest = &rest[cut..];
    }
    let total = pieces.len();
    pieces
        .iter()
        .enumerate()
        .map(|(num, data)| {
            json!({"op": "fragment", "id": id, "data": data, "num": num, "total": total})
                .to_string()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_names_and_ops_are_refused_quoting_at_most_an_excerpt() {
        let long = "x".repeat(5000);
        for frame in [
            json!({"op": "subscribe", "topic": long}),
            json!({"op": "call_service", "service": long, "id": 1}),
            json!({"op": long}),
        ] {
            let e = parse(&frame).expect_err("refused");
            assert!(e.message.len() < 400, "{}", e.message.len());
            assert!(
                e.message.contains("5000 characters in all"),
                "{}",
                e.message
            );
        }
        let fragment = json!({"op": "fragment", "id": "f", "data": long, "num": 0, "total": 2});
        assert!(parse(&fragment).is_ok(), "fragment data is not a name");
    }

    #[test]
    fn subscribe_reads_every_option_leniently() {
        let op = parse(
            &json!({"op": "subscribe", "id": 7, "topic": "scan", "throttle_rate": 200.0,
            "queue_length": 1, "fragment_size": 2147483647, "compression": "cbor-raw"}),
        )
        .unwrap();
        let ClientOp::Subscribe {
            id, topic, options, ..
        } = op
        else {
            panic!("{op:?}")
        };
        assert_eq!(id, Some(json!(7)));
        assert_eq!(topic, "scan");
        assert_eq!(options.throttle_ms, 200);
        assert_eq!(options.queue_length, 1);
        assert_eq!(options.fragment_size, None, "ROS#'s huge size means none");
        assert_eq!(options.compression, Compression::CborRaw);
        let plain = parse(&json!({"op": "subscribe", "topic": "/odom", "id": null,
            "throttle_rate": null, "compression": "png"}))
        .unwrap();
        assert!(matches!(
            plain,
            ClientOp::Subscribe {
                id: None,
                options: SubscribeOptions {
                    throttle_ms: 0,
                    compression: Compression::None,
                    ..
                },
                ..
            }
        ));
    }

    #[test]
    fn bad_frames_say_why_and_keep_the_id() {
        let e = parse(&json!({"op": "subscribe", "id": "s1"})).unwrap_err();
        assert_eq!(e.id, Some(json!("s1")));
        assert!(e.message.contains("topic"), "{e}");
        assert!(
            parse(&json!({"op": "dance"}))
                .unwrap_err()
                .message
                .contains("dance")
        );
        assert!(parse(&json!({"topic": "/x"})).is_err());
    }

    #[test]
    fn fragments_join_back_to_the_frame() {
        let frame = publish_text("/a", "{\"data\":\"héllo wörld\"}");
        let parts = fragments(&frame, &json!("f1"), 5);
        assert!(parts.len() > 3);
        let joined: String = parts
            .iter()
            .map(|p| {
                serde_json::from_str::<Value>(p).unwrap()["data"]
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect();
        assert_eq!(joined, frame);
    }
}
