//! One published message and its encodings, each made at most once and
//! only when a subscriber asks for it: the publisher (the simulation loop)
//! only wraps the message, and the first client writer that needs JSON,
//! CBOR or CDR pays for it, off the simulation thread.

use std::sync::OnceLock;

use serde_json::Value;

use crate::msg::Time;
use crate::rosmsg::convert::{RosMessage, to_value};
use crate::rosmsg::schema::MessageDef;
use crate::rosmsg::{Flavor, cdr, json, registry};

/// A message that can become its canonical JSON value.
trait Canonical: Send + Sync {
    fn value(&self) -> Value;
    fn cdr(&self) -> Result<Vec<u8>, cdr::CdrError>;
}

impl<T: RosMessage + Send + Sync> Canonical for T {
    fn value(&self) -> Value {
        to_value(self)
    }

    fn cdr(&self) -> Result<Vec<u8>, cdr::CdrError> {
        cdr::to_cdr(self)
    }
}

enum Source {
    Rust(Box<dyn Canonical>),
    Value(Value),
}

/// A message on a topic, with its encodings cached.
pub struct Payload {
    def: &'static MessageDef,
    source: Source,
    value: OnceLock<Value>,
    seq: u32,
    stamp: Time,
    json: [OnceLock<String>; 2],
    cdr: OnceLock<Result<Vec<u8>, cdr::CdrError>>,
}

impl Payload {
    /// A Rust message, the `seq`-th on its topic, received at `stamp`.
    /// None when `T` names no vendored type (a test checks they all do).
    pub fn from_message<T: RosMessage + Send + Sync + 'static>(
        msg: T,
        seq: u32,
        stamp: Time,
    ) -> Option<Payload> {
        Some(Payload::new(
            registry().message(T::TYPE)?,
            Source::Rust(Box::new(msg)),
            seq,
            stamp,
        ))
    }

    /// A canonical value of `def` (a client's message, normalised).
    pub fn from_value(def: &'static MessageDef, value: Value, seq: u32, stamp: Time) -> Payload {
        Payload::new(def, Source::Value(value), seq, stamp)
    }

    fn new(def: &'static MessageDef, source: Source, seq: u32, stamp: Time) -> Payload {
        Payload {
            def,
            source,
            value: OnceLock::new(),
            seq,
            stamp,
            json: [OnceLock::new(), OnceLock::new()],
            cdr: OnceLock::new(),
        }
    }

    /// The type's definition.
    pub fn def(&self) -> &'static MessageDef {
        self.def
    }

    /// When the message was published (the sim clock).
    pub fn stamp(&self) -> Time {
        self.stamp
    }

    /// The canonical (ROS 2) value.
    pub fn value(&self) -> &Value {
        self.value.get_or_init(|| match &self.source {
            Source::Rust(m) => m.value(),
            Source::Value(v) => v.clone(),
        })
    }

    /// The message's JSON text in `flavor`.
    pub fn json(&self, flavor: Flavor) -> &str {
        let slot = &self.json[flavor as usize];
        slot.get_or_init(|| {
            let reg = registry();
            if json::needs_render(reg, self.def, flavor) {
                let mut v = self.value().clone();
                json::render(reg, self.def, &mut v, flavor, self.seq);
                v.to_string()
            } else {
                self.value().to_string()
            }
        })
    }

    /// The rendered value in `flavor` (for CBOR).
    pub fn rendered(&self, flavor: Flavor) -> Value {
        let mut v = self.value().clone();
        json::render(registry(), self.def, &mut v, flavor, self.seq);
        v
    }

    /// The message as CDR (with its encapsulation header); a Rust
    /// message keeps its exact floats (NaN, ±inf).
    pub fn cdr(&self) -> Result<&[u8], &cdr::CdrError> {
        self.cdr
            .get_or_init(|| match &self.source {
                Source::Rust(m) => m.cdr(),
                Source::Value(v) => cdr::encode(registry(), self.def, v),
            })
            .as_ref()
            .map(Vec::as_slice)
    }
}
