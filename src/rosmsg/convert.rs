//! Rust message types ⇄ canonical JSON values, by serde. Reading is
//! lenient where JSON cannot be exact: a `null` float is NaN (JSON's only
//! spelling of NaN and ±inf), and an integer reads as a float.

use serde::de::{self, DeserializeOwned, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserializer, Serialize};
use serde_json::Value;

use crate::msg::Time;
use crate::rosmsg::Flavor;
use crate::rosmsg::schema::Registry;

/// A Rust message type and the vendored definition it mirrors.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// The full type name, `pkg/msg/Name`.
    const TYPE: &'static str;
}

/// The canonical value of a Rust message.
pub fn to_value<T: Serialize>(msg: &T) -> Value {
    // Message types serialise to plain trees of numbers, strings and lists.
    serde_json::to_value(msg).unwrap_or(Value::Null)
}

/// A Rust message from a value as a client sent it: normalised against the
/// type's definition first (defaults, time spellings, base64), then read.
pub fn from_json<T: RosMessage>(
    reg: &Registry,
    value: &Value,
    now: Time,
) -> Result<T, crate::rosmsg::json::JsonError> {
    let def = reg
        .message(T::TYPE)
        .ok_or_else(|| crate::rosmsg::json::JsonError {
            path: String::new(),
            message: format!("{} is not a vendored type", T::TYPE),
        })?;
    let canonical = crate::rosmsg::json::normalize(reg, def, value, now)?;
    from_value(&canonical).map_err(|e| crate::rosmsg::json::JsonError {
        path: String::new(),
        message: e.to_string(),
    })
}

/// A Rust value from a canonical value.
pub fn from_value<T: DeserializeOwned>(value: &Value) -> Result<T, serde_json::Error> {
    T::deserialize(Lenient(value))
}

/// The JSON text of a Rust message in `flavor` (`seq` for ROS 1 headers).
pub fn to_json_text<T: RosMessage>(reg: &Registry, msg: &T, flavor: Flavor, seq: u32) -> String {
    let mut value = to_value(msg);
    if let Some(def) = reg.message(T::TYPE) {
        crate::rosmsg::json::render(reg, def, &mut value, flavor, seq);
    }
    value.to_string()
}

/// A serde deserializer over a JSON value that reads `null` as NaN where a
/// float is wanted.
struct Lenient<'a>(&'a Value);

impl<'de> Deserializer<'de> for Lenient<'de> {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(*b),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    visitor.visit_u64(u)
                } else if let Some(i) = n.as_i64() {
                    visitor.visit_i64(i)
                } else {
                    visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN))
                }
            }
            Value::String(s) => visitor.visit_borrowed_str(s),
            Value::Array(items) => visitor.visit_seq(Items(items.iter())),
            Value::Object(map) => visitor.visit_map(Fields {
                iter: map.iter(),
                value: None,
            }),
        }
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_f64(f64::NAN),
            Value::Number(n) => visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN)),
            _ => self.deserialize_any(visitor),
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_f32(f32::NAN),
            Value::Number(n) => visitor.visit_f32(n.as_f64().unwrap_or(f64::NAN) as f32),
            _ => self.deserialize_any(visitor),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::String(s) => visitor.visit_enum(s.as_str().into_deserializer()),
            _ => Err(de::Error::custom("expected a string for an enum")),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char str string
        bytes byte_buf unit unit_struct newtype_struct seq tuple
        tuple_struct map struct identifier ignored_any
    }
}

struct Items<'a>(std::slice::Iter<'a, Value>);

impl<'de> SeqAccess<'de> for Items<'de> {
    type Error = serde_json::Error;

    fn next_element_seed<T: de::DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Self::Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(Lenient(v)))
            .transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

struct Fields<'a> {
    iter: serde_json::map::Iter<'a>,
    value: Option<&'a Value>,
}

impl<'de> MapAccess<'de> for Fields<'de> {
    type Error = serde_json::Error;

    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        match self.iter.next() {
            Some((k, v)) => {
                self.value = Some(v);
                seed.deserialize(k.as_str().into_deserializer()).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, Self::Error> {
        let v = self
            .value
            .take()
            .ok_or_else(|| de::Error::custom("a value without a key"))?;
        seed.deserialize(Lenient(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use serde_json::json;

    #[derive(Debug, Deserialize, PartialEq)]
    struct Sample {
        a: f64,
        b: Vec<f32>,
        c: u32,
        d: Option<String>,
    }

    #[test]
    fn null_reads_as_nan_and_integers_as_floats() {
        let s: Sample = from_value(&json!({"a": null, "b": [1, null], "c": 3})).unwrap();
        assert!(s.a.is_nan());
        assert_eq!(s.b[0], 1.0);
        assert!(s.b[1].is_nan());
        assert_eq!((s.c, s.d), (3, None));
        assert!(from_value::<Sample>(&json!({"a": "x", "b": [], "c": 1})).is_err());
    }
}
