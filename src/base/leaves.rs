//! Every leaf of a serialisable value, with its dotted path: the numbers a
//! file or a report holds, found without a hand-written list per type.
//!
//! `sensors.lidar.beams`, `timeline[2].at`, `field.dipoles[0].moment[1]`;
//! `None` leaves nothing, a unit enum variant is its name.

use serde::ser::{self, Serialize};

/// One leaf value.
#[derive(Debug, Clone, PartialEq)]
pub enum Leaf {
    /// A floating-point number.
    Float(f64),
    /// An integer (any width that fits in 128 bits).
    Int(i128),
    /// A string, or a unit enum variant's name.
    Text(String),
    /// A boolean.
    Bool(bool),
}

impl Leaf {
    /// The leaf as a number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Leaf::Float(v) => Some(*v),
            Leaf::Int(v) => Some(*v as f64),
            _ => None,
        }
    }
}

/// The leaves of `value` in order, each with its dotted path.
pub fn of<T: Serialize + ?Sized>(value: &T) -> Vec<(String, Leaf)> {
    let mut out = Vec::new();
    // The collector itself never fails; a type's own `serialize` may, and then
    // the leaves found so far are all there is.
    let _ = value.serialize(Collector {
        path: String::new(),
        out: &mut out,
    });
    out
}

/// The leaves of `value` with `prefix.` before each path: a section of a file.
pub fn under<T: Serialize + ?Sized>(prefix: &str, value: &T) -> Vec<(String, Leaf)> {
    let mut out = Vec::new();
    let _ = value.serialize(Collector {
        path: prefix.to_string(),
        out: &mut out,
    });
    out
}

/// The first leaf of `value` that is a NaN or infinite number, by path.
pub fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<(String, f64)> {
    of(value).into_iter().find_map(|(path, leaf)| match leaf {
        Leaf::Float(v) if !v.is_finite() => Some((path, v)),
        _ => None,
    })
}

/// The error of the collector: never raised by it, only passed on.
#[derive(Debug)]
pub struct Never(String);

impl std::fmt::Display for Never {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Never {}

impl ser::Error for Never {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Never(msg.to_string())
    }
}

struct Collector<'a> {
    path: String,
    out: &'a mut Vec<(String, Leaf)>,
}

impl<'a> Collector<'a> {
    fn leaf(self, leaf: Leaf) -> Result<(), Never> {
        self.out.push((self.path, leaf));
        Ok(())
    }

    fn child(&mut self, key: &str) -> Collector<'_> {
        let path = if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        };
        Collector {
            path,
            out: self.out,
        }
    }

    /// The fields of an enum variant, under the variant's name.
    fn variant(mut self, name: &str) -> Compound<'a> {
        let path = self.child(name).path;
        Compound::new(Collector {
            path,
            out: self.out,
        })
    }

    fn item(&mut self, index: usize) -> Collector<'_> {
        Collector {
            path: format!("{}[{index}]", self.path),
            out: self.out,
        }
    }
}

/// A sequence, tuple, map or struct being walked.
struct Compound<'a> {
    parent: Collector<'a>,
    index: usize,
    key: Option<String>,
}

impl<'a> Compound<'a> {
    fn new(parent: Collector<'a>) -> Self {
        Compound {
            parent,
            index: 0,
            key: None,
        }
    }

    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Never> {
        let i = self.index;
        self.index += 1;
        value.serialize(self.parent.item(i))
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), Never> {
        value.serialize(self.parent.child(key))
    }
}

macro_rules! seq_like {
    ($($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Never;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Never> {
                self.element(value)
            }
            fn end(self) -> Result<(), Never> {
                Ok(())
            }
        }
    )*};
}
seq_like!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

macro_rules! struct_like {
    ($($trait:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Never;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), Never> {
                self.field(key, value)
            }
            fn end(self) -> Result<(), Never> {
                Ok(())
            }
        }
    )*};
}
struct_like!(SerializeStruct, SerializeStructVariant);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Never;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Never> {
        let mut found = Vec::new();
        let _ = key.serialize(Collector {
            path: String::new(),
            out: &mut found,
        });
        self.key = Some(match found.pop() {
            Some((_, Leaf::Text(s))) => s,
            Some((_, leaf)) => format!("{leaf:?}"),
            None => String::new(),
        });
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Never> {
        let key = self.key.take().unwrap_or_default();
        self.field(&key, value)
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

macro_rules! number {
    ($($method:ident: $ty:ty => $leaf:ident),*) => {$(
        fn $method(self, v: $ty) -> Result<(), Never> {
            self.leaf(Leaf::$leaf(v.into()))
        }
    )*};
}

impl<'a> ser::Serializer for Collector<'a> {
    type Ok = ();
    type Error = Never;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    number!(
        serialize_i8: i8 => Int, serialize_i16: i16 => Int, serialize_i32: i32 => Int,
        serialize_i64: i64 => Int, serialize_i128: i128 => Int,
        serialize_u8: u8 => Int, serialize_u16: u16 => Int, serialize_u32: u32 => Int,
        serialize_u64: u64 => Int, serialize_f32: f32 => Float, serialize_f64: f64 => Float
    );

    fn serialize_u128(self, v: u128) -> Result<(), Never> {
        self.leaf(Leaf::Int(i128::try_from(v).unwrap_or(i128::MAX)))
    }
    fn serialize_bool(self, v: bool) -> Result<(), Never> {
        self.leaf(Leaf::Bool(v))
    }
    fn serialize_char(self, v: char) -> Result<(), Never> {
        self.leaf(Leaf::Text(v.to_string()))
    }
    fn serialize_str(self, v: &str) -> Result<(), Never> {
        self.leaf(Leaf::Text(v.to_string()))
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Never> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<(), Never> {
        self.leaf(Leaf::Text(variant.to_string()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), Never> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        mut self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Never> {
        value.serialize(self.child(variant))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Never> {
        Ok(Compound::new(self))
    }
    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, Never> {
        Ok(Compound::new(self))
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Never> {
        Ok(Compound::new(self))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Never> {
        Ok(self.variant(variant))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Never> {
        Ok(Compound::new(self))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Never> {
        Ok(Compound::new(self))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Never> {
        Ok(self.variant(variant))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    struct Inner {
        beams: usize,
        gain: [f64; 2],
    }

    #[derive(serde::Serialize)]
    struct Outer {
        rate: f64,
        lidar: Inner,
        missing: Option<f64>,
        events: Vec<Option<f64>>,
        name: &'static str,
    }

    #[test]
    fn leaves_carry_dotted_paths_with_indices() {
        let v = Outer {
            rate: f64::NAN,
            lidar: Inner {
                beams: 360,
                gain: [1.0, 2.0],
            },
            missing: None,
            events: vec![None, Some(4.0)],
            name: "x",
        };
        let leaves = of(&v);
        let paths: Vec<&str> = leaves.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(
            paths,
            [
                "rate",
                "lidar.beams",
                "lidar.gain[0]",
                "lidar.gain[1]",
                "events[1]",
                "name"
            ]
        );
        assert_eq!(leaves[1].1, Leaf::Int(360));
        assert_eq!(first_non_finite(&v).map(|(p, _)| p), Some("rate".into()));
    }

    #[test]
    fn toml_tables_walk_by_key() {
        let t: toml::Table = toml::from_str("[a]\nb = [1, 2.5]\nc = 'x'").unwrap();
        let leaves = of(&t);
        assert_eq!(leaves[1], ("a.b[1]".to_string(), Leaf::Float(2.5)));
        assert_eq!(leaves[2], ("a.c".to_string(), Leaf::Text("x".into())));
    }
}
