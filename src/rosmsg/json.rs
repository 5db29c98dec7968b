//! rosbridge JSON, in and out. In: whatever a client sends is made the
//! canonical (ROS 2) value of its type — missing fields get their defaults,
//! integers stand for floats, `secs/nsecs` and `sec/nanosec` both read as a
//! time (and `"now"` as the clock), `uint8[]` comes as base64 or a list,
//! `null` floats are NaN, unknown fields are ignored — or an error names the
//! field. Out: a canonical value is rendered in a flavour: ROS 1 times and
//! header `seq`, octet arrays as base64. NaN and ±inf are `null` always
//! (serde_json has no other way to write them).

use base64::Engine;
use serde_json::{Map, Number, Value};

use crate::msg::Time;
use crate::rosmsg::Flavor;
use crate::rosmsg::schema::{Arity, Field, FieldType, MessageDef, Primitive, Registry};

/// A value that does not fit its type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct JsonError {
    /// The field, dotted (`twist.linear.x`, `ranges[3]`); empty for the message.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

const TIME: &str = "builtin_interfaces/msg/Time";
const DURATION: &str = "builtin_interfaces/msg/Duration";
const HEADER: &str = "std_msgs/msg/Header";

fn describe(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

fn join(path: &str, name: &str) -> String {
    if path.is_empty() {
        name.to_string()
    } else {
        format!("{path}.{name}")
    }
}

/// Makes `value` the canonical value of `def`; `now` stands in for `"now"`
/// and for a header's missing stamp.
pub fn normalize(
    reg: &Registry,
    def: &MessageDef,
    value: &Value,
    now: Time,
) -> Result<Value, JsonError> {
    Normalizer { reg, now }.message(def, value, "")
}

struct Normalizer<'a> {
    reg: &'a Registry,
    now: Time,
}

impl Normalizer<'_> {
    fn message(&self, def: &MessageDef, value: &Value, path: &str) -> Result<Value, JsonError> {
        if def.name == TIME || def.name == DURATION {
            return self.time(value, path);
        }
        let empty = Map::new();
        let obj = match value {
            Value::Object(o) => o,
            Value::Null => &empty,
            other => {
                return Err(JsonError {
                    path: path.to_string(),
                    message: format!("expected an object, got {}", describe(other)),
                });
            }
        };
        let mut out = Map::new();
        for f in &def.fields {
            let fp = join(path, &f.name);
            let normalized = match obj.get(&f.name) {
                None | Some(Value::Null) if def.name == HEADER && f.name == "stamp" => {
                    time_value(self.now)
                }
                // Missing: the field's default (an explicit null float is NaN).
                None => self.field(f, &self.default(f), &fp)?,
                Some(v) => self.field(f, v, &fp)?,
            };
            out.insert(f.name.clone(), normalized);
        }
        Ok(Value::Object(out))
    }

    /// A missing field's value: its `.msg` default, else zero, empty or
    /// a message of defaults.
    fn default(&self, f: &Field) -> Value {
        let one = |ty: &FieldType| match ty {
            FieldType::Primitive(p) => match f.default.as_deref() {
                Some(d) => default_value(*p, d),
                None => zero(*p),
            },
            FieldType::Message(_) => Value::Null,
        };
        match f.arity {
            Arity::Single => one(&f.ty),
            Arity::Fixed(n) => Value::Array(vec![one(&f.ty); n]),
            Arity::Unbounded | Arity::Bounded(_) => Value::Array(Vec::new()),
        }
    }

    fn time(&self, value: &Value, path: &str) -> Result<Value, JsonError> {
        let bad = |message: String| JsonError {
            path: path.to_string(),
            message,
        };
        match value {
            Value::Null => Ok(time_value(Time::default())),
            Value::String(s) if s == "now" => Ok(time_value(self.now)),
            Value::Object(o) => {
                let part = |a: &str, b: &str| o.get(a).or_else(|| o.get(b)).unwrap_or(&Value::Null);
                let sec = integer(part("sec", "secs"), i32::MIN as i64, i32::MAX as i64)
                    .map_err(|m| bad(format!("sec: {m}")))?;
                let nanosec = integer(part("nanosec", "nsecs"), 0, u32::MAX as i64)
                    .map_err(|m| bad(format!("nanosec: {m}")))?;
                Ok(serde_json::json!({"sec": sec, "nanosec": nanosec}))
            }
            other => Err(bad(format!(
                "expected a time {{sec, nanosec}} (or {{secs, nsecs}}, or \"now\"), got {}",
                describe(other)
            ))),
        }
    }

    fn field(&self, f: &Field, v: &Value, path: &str) -> Result<Value, JsonError> {
        let bad = |message: String| JsonError {
            path: path.to_string(),
            message,
        };
        if f.arity == Arity::Single {
            return self.element(&f.ty, v, path);
        }
        let items: Vec<Value> = match (v, &f.ty) {
            (Value::Null, _) => match f.arity {
                Arity::Fixed(n) => vec![Value::Null; n],
                _ => Vec::new(),
            },
            (Value::String(s), FieldType::Primitive(p)) if p.is_octet() => {
                base64::engine::general_purpose::STANDARD
                    .decode(s)
                    .map_err(|e| bad(format!("not base64: {e}")))?
                    .into_iter()
                    .map(Value::from)
                    .collect()
            }
            (Value::Array(a), _) => a.clone(),
            (other, _) => return Err(bad(format!("expected a list, got {}", describe(other)))),
        };
        match f.arity {
            Arity::Fixed(n) if items.len() != n => {
                return Err(bad(format!("expected {n} elements, got {}", items.len())));
            }
            Arity::Bounded(n) if items.len() > n => {
                return Err(bad(format!("at most {n} elements, got {}", items.len())));
            }
            _ => {}
        }
        items
            .iter()
            .enumerate()
            .map(|(i, item)| self.element(&f.ty, item, &format!("{path}[{i}]")))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array)
    }

    fn element(&self, ty: &FieldType, v: &Value, path: &str) -> Result<Value, JsonError> {
        match ty {
            FieldType::Message(m) => self.message(self.reg.resolved(m), v, path),
            FieldType::Primitive(p) => primitive(*p, v).map_err(|message| JsonError {
                path: path.to_string(),
                message,
            }),
        }
    }
}

/// The value a `.msg` default literal stands for.
fn default_value(p: Primitive, literal: &str) -> Value {
    let literal = literal.trim().trim_matches('"').trim_matches('\'');
    match p {
        Primitive::String => Value::String(literal.to_string()),
        Primitive::Bool => Value::Bool(literal == "true" || literal == "True" || literal == "1"),
        _ => serde_json::from_str::<Value>(literal).unwrap_or(Value::Null),
    }
}

/// The zero of a primitive.
fn zero(p: Primitive) -> Value {
    match p {
        Primitive::Bool => Value::Bool(false),
        Primitive::String => Value::String(String::new()),
        Primitive::F32 | Primitive::F64 => Value::from(0.0),
        _ => Value::from(0),
    }
}

fn time_value(t: Time) -> Value {
    serde_json::json!({"sec": t.sec, "nanosec": t.nanosec})
}

/// An integer in `[lo, hi]` from a JSON number (a float with no fraction
/// counts); `null` is 0.
fn integer(v: &Value, lo: i64, hi: i64) -> Result<Value, String> {
    let n = match v {
        Value::Null => return Ok(Value::from(0)),
        Value::Bool(b) => return Ok(Value::from(*b as i64)),
        Value::Number(n) => n,
        other => return Err(format!("expected an integer, got {}", describe(other))),
    };
    if let Some(u) = n.as_u64()
        && u > i64::MAX as u64
    {
        return if hi == i64::MAX && lo == 0 {
            Ok(Value::from(u))
        } else {
            Err(format!("{u} is out of range [{lo}, {hi}]"))
        };
    }
    let i = match (n.as_i64(), n.as_f64()) {
        (Some(i), _) => i,
        (None, Some(f)) if f.fract() == 0.0 && f.abs() < 9.2e18 => f as i64,
        _ => return Err(format!("expected an integer, got {n}")),
    };
    if i < lo || i > hi {
        return Err(format!("{i} is out of range [{lo}, {hi}]"));
    }
    Ok(Value::from(i))
}

/// A primitive's canonical value.
fn primitive(p: Primitive, v: &Value) -> Result<Value, String> {
    let range = |lo: i64, hi: i64| integer(v, lo, hi);
    match p {
        Primitive::Bool => match v {
            Value::Null => Ok(Value::Bool(false)),
            Value::Bool(b) => Ok(Value::Bool(*b)),
            Value::Number(n) if n.as_u64() == Some(0) || n.as_u64() == Some(1) => {
                Ok(Value::Bool(n.as_u64() == Some(1)))
            }
            other => Err(format!("expected a boolean, got {}", describe(other))),
        },
        Primitive::String => match v {
            Value::Null => Ok(Value::String(String::new())),
            Value::String(s) => Ok(Value::String(s.clone())),
            other => Err(format!("expected a string, got {}", describe(other))),
        },
        Primitive::F32 | Primitive::F64 => match v {
            // null is how JSON writes NaN and ±inf; it stays null (NaN).
            Value::Null => Ok(Value::Null),
            Value::Number(n) => Ok(n
                .as_f64()
                .and_then(Number::from_f64)
                .map_or(Value::Null, Value::Number)),
            other => Err(format!("expected a number, got {}", describe(other))),
        },
        Primitive::I8 => range(i8::MIN as i64, i8::MAX as i64),
        Primitive::U8 | Primitive::Byte | Primitive::Char => range(0, u8::MAX as i64),
        Primitive::I16 => range(i16::MIN as i64, i16::MAX as i64),
        Primitive::U16 => range(0, u16::MAX as i64),
        Primitive::I32 => range(i32::MIN as i64, i32::MAX as i64),
        Primitive::U32 => range(0, u32::MAX as i64),
        Primitive::I64 => range(i64::MIN, i64::MAX),
        Primitive::U64 => range(0, i64::MAX),
    }
}

/// Renders a canonical value of `def` in `flavor`, in place: ROS 1 times
/// become `secs/nsecs` and headers get `seq`; octet arrays become base64.
pub fn render(reg: &Registry, def: &MessageDef, value: &mut Value, flavor: Flavor, seq: u32) {
    let Value::Object(obj) = value else { return };
    if def.name == TIME || def.name == DURATION {
        if flavor == Flavor::Ros1 {
            if let Some(s) = obj.remove("sec") {
                obj.insert("secs".into(), s);
            }
            if let Some(n) = obj.remove("nanosec") {
                obj.insert("nsecs".into(), n);
            }
        }
        return;
    }
    if def.name == HEADER && flavor == Flavor::Ros1 {
        obj.insert("seq".into(), Value::from(seq));
    }
    for f in &def.fields {
        let Some(v) = obj.get_mut(&f.name) else {
            continue;
        };
        match (&f.ty, f.arity, v) {
            (
                FieldType::Primitive(p),
                Arity::Unbounded | Arity::Bounded(_) | Arity::Fixed(_),
                v,
            ) if p.is_octet() => {
                if let Value::Array(items) = v {
                    let bytes: Vec<u8> = items
                        .iter()
                        .map(|i| i.as_u64().unwrap_or(0) as u8)
                        .collect();
                    *v = Value::String(base64::engine::general_purpose::STANDARD.encode(bytes));
                }
            }
            (FieldType::Message(m), Arity::Single, v) => {
                render(reg, reg.resolved(m), v, flavor, seq)
            }
            (FieldType::Message(m), _, Value::Array(items)) => {
                let inner = reg.resolved(m);
                for item in items {
                    render(reg, inner, item, flavor, seq);
                }
            }
            _ => {}
        }
    }
}

/// Whether rendering `def` in `flavor` changes anything (so a canonical
/// value can be written as it is).
pub fn needs_render(reg: &Registry, def: &MessageDef, flavor: Flavor) -> bool {
    def.fields.iter().any(|f| match &f.ty {
        FieldType::Primitive(p) => p.is_octet() && f.arity != Arity::Single,
        FieldType::Message(m) => {
            (flavor == Flavor::Ros1 && (m == TIME || m == DURATION || m == HEADER))
                || needs_render(reg, reg.resolved(m), flavor)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosmsg::registry;
    use serde_json::json;

    fn norm(ty: &str, v: Value) -> Result<Value, JsonError> {
        let reg = registry();
        normalize(
            reg,
            reg.message(ty).unwrap(),
            &v,
            Time { sec: 7, nanosec: 5 },
        )
    }

    #[test]
    fn missing_fields_take_defaults_and_ints_stand_for_floats() {
        let v = norm("geometry_msgs/msg/Twist", json!({"linear": {"x": 1}})).unwrap();
        assert_eq!(v["linear"]["x"], json!(1.0));
        assert_eq!(v["angular"]["z"], json!(0.0));
        let q = norm("geometry_msgs/Quaternion", json!({})).unwrap();
        assert_eq!(q["w"], json!(1.0), "the .msg default");
    }

    #[test]
    fn both_time_spellings_and_now_read() {
        let a = norm(
            "std_msgs/Header",
            json!({"stamp": {"secs": 3, "nsecs": 4}, "frame_id": "odom", "seq": 9}),
        )
        .unwrap();
        assert_eq!(
            a,
            json!({"stamp": {"sec": 3, "nanosec": 4}, "frame_id": "odom"})
        );
        let b = norm("std_msgs/Header", json!({"stamp": "now"})).unwrap();
        assert_eq!(b["stamp"], json!({"sec": 7, "nanosec": 5}));
        let c = norm("std_msgs/Header", json!({})).unwrap();
        assert_eq!(
            c["stamp"],
            json!({"sec": 7, "nanosec": 5}),
            "a missing stamp is now"
        );
    }

    #[test]
    fn octets_read_as_base64_or_list_and_write_as_base64() {
        let reg =
            Registry::from_files(&[("p/msg/B.msg", "uint8[] data\nint8[] signed\n")]).unwrap();
        let def = reg.message("p/B").unwrap();
        let t = Time::default();
        let a = normalize(&reg, def, &json!({"data": "AQID", "signed": [-1]}), t).unwrap();
        let b = normalize(&reg, def, &json!({"data": [1, 2, 3], "signed": [-1]}), t).unwrap();
        assert_eq!(a, b);
        assert!(needs_render(&reg, def, Flavor::Ros2));
        let mut out = a;
        render(&reg, def, &mut out, Flavor::Ros2, 0);
        assert_eq!(
            out,
            json!({"data": "AQID", "signed": [-1]}),
            "int8[] stays a list"
        );
        let bad = norm("sensor_msgs/Imu", json!({"orientation_covariance": [1, 2]})).unwrap_err();
        assert_eq!(bad.path, "orientation_covariance");
        assert!(bad.message.contains("expected 9 elements"), "{bad}");
    }

    #[test]
    fn a_value_of_the_wrong_kind_is_named() {
        let e = norm("geometry_msgs/Twist", json!({"linear": {"x": "fast"}})).unwrap_err();
        assert_eq!(e.path, "linear.x");
        let e = norm("sensor_msgs/JointState", json!({"name": "wheel"})).unwrap_err();
        assert_eq!(e.path, "name");
        let e = norm("rcl_interfaces/msg/Log", json!({"level": 300})).unwrap_err();
        assert!(e.message.contains("out of range"), "{e}");
    }

    #[test]
    fn null_floats_stay_null_and_ros1_renders_secs_and_seq() {
        let reg = registry();
        let def = reg.message("sensor_msgs/LaserScan").unwrap();
        let mut v = norm(
            "sensor_msgs/LaserScan",
            json!({"header": {"stamp": {"sec": 1, "nanosec": 2}}, "ranges": [1.5, null, 0]}),
        )
        .unwrap();
        assert_eq!(v["ranges"], json!([1.5, null, 0.0]));
        render(reg, def, &mut v, Flavor::Ros1, 42);
        assert_eq!(
            v["header"],
            json!({"seq": 42, "stamp": {"secs": 1, "nsecs": 2}, "frame_id": ""})
        );
    }
}
