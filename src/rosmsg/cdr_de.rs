//! CDR straight into a Rust message, the inverse of [`crate::rosmsg::cdr::to_cdr`]:
//! the struct's fields are read in their order and widths (a test checks
//! them against the definitions), so NaN and ±inf come back exact and no
//! JSON value is built on the way. Used to read bags.

use serde::de::{self, DeserializeOwned, DeserializeSeed, SeqAccess, Visitor};

use crate::rosmsg::cdr::{CdrError, Cursor};

/// Decodes CDR bytes (with their encapsulation header) as the Rust message `T`.
pub fn from_cdr<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    let mut d = Deserializer {
        cur: Cursor::after_header(bytes)?,
    };
    T::deserialize(&mut d)
}

impl de::Error for CdrError {
    fn custom<M: std::fmt::Display>(msg: M) -> Self {
        CdrError {
            path: String::new(),
            message: msg.to_string(),
        }
    }
}

struct Deserializer<'a> {
    cur: Cursor<'a>,
}

fn unsupported(what: &str) -> CdrError {
    de::Error::custom(format!("CDR cannot carry {what}"))
}

macro_rules! read_primitive {
    ($($method:ident: $ty:ty => $visit:ident),* $(,)?) => {
        $(fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
            visitor.$visit(<$ty>::from_le_bytes(self.cur.primitive("")?))
        })*
    };
}

impl<'de> de::Deserializer<'de> for &mut Deserializer<'_> {
    type Error = CdrError;

    read_primitive! {
        deserialize_i8: i8 => visit_i8, deserialize_i16: i16 => visit_i16,
        deserialize_i32: i32 => visit_i32, deserialize_i64: i64 => visit_i64,
        deserialize_u8: u8 => visit_u8, deserialize_u16: u16 => visit_u16,
        deserialize_u32: u32 => visit_u32, deserialize_u64: u64 => visit_u64,
        deserialize_f32: f32 => visit_f32, deserialize_f64: f64 => visit_f64,
    }

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, CdrError> {
        Err(unsupported(
            "a value of unknown type (it is not self-describing)",
        ))
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        visitor.visit_bool(self.cur.primitive::<1>("")?[0] != 0)
    }

    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        visitor.visit_char(self.cur.primitive::<1>("")?[0] as char)
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        visitor.visit_string(self.cur.string("")?)
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        visitor.visit_string(self.cur.string("")?)
    }

    fn deserialize_bytes<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        let n = self.cur.count("")?;
        visitor.visit_byte_buf(self.cur.take(n, "")?.to_vec())
    }

    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        self.deserialize_bytes(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, _: V) -> Result<V::Value, CdrError> {
        Err(unsupported("optional fields"))
    }

    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        visitor.visit_unit()
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, CdrError> {
        // An empty message is one uint8 on the wire.
        self.cur.take(1, "")?;
        visitor.visit_unit()
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, CdrError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, CdrError> {
        let left = self.cur.count("")?;
        visitor.visit_seq(Items { de: self, left })
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, CdrError> {
        visitor.visit_seq(Items {
            de: self,
            left: len,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, CdrError> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(self, _: V) -> Result<V::Value, CdrError> {
        Err(unsupported("maps"))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, CdrError> {
        if fields.is_empty() {
            self.cur.take(1, "")?;
        }
        visitor.visit_seq(Items {
            de: self,
            left: fields.len(),
        })
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, CdrError> {
        Err(unsupported("tagged unions"))
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, _: V) -> Result<V::Value, CdrError> {
        Err(unsupported("field names"))
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, CdrError> {
        Err(unsupported("a value to skip"))
    }
}

/// The elements of a sequence, a fixed array or a struct, read in order.
struct Items<'d, 'a> {
    de: &'d mut Deserializer<'a>,
    left: usize,
}

impl<'de> SeqAccess<'de> for Items<'_, '_> {
    type Error = CdrError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, CdrError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(&mut *self.de).map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Header, LaserScan, Time};
    use crate::rosmsg::cdr::to_cdr;

    #[test]
    fn a_scan_comes_back_exact_with_inf_and_nan() {
        let scan = LaserScan {
            header: Header::new(Time { sec: 3, nanosec: 7 }, "base_scan"),
            angle_increment: 0.25,
            ranges: vec![1.5, f32::INFINITY, 0.0, f32::NEG_INFINITY],
            intensities: vec![f32::NAN],
            ..LaserScan::default()
        };
        let back: LaserScan = from_cdr(&to_cdr(&scan).unwrap()).unwrap();
        assert_eq!(back.header, scan.header);
        assert_eq!(back.ranges, scan.ranges);
        assert!(back.intensities[0].is_nan());
        assert_eq!(back.angle_increment, 0.25);
    }

    #[test]
    fn a_cut_message_is_an_error_at_every_length() {
        let scan = LaserScan {
            ranges: vec![1.0; 4],
            ..LaserScan::default()
        };
        let bytes = to_cdr(&scan).unwrap();
        for cut in 0..bytes.len() {
            assert!(
                from_cdr::<LaserScan>(&bytes[..cut]).is_err(),
                "cut at {cut}"
            );
        }
        let mut huge = bytes.clone();
        // The ranges count (after header 4+4+4+1 "\0"-string, padded, and 7 floats).
        let at = bytes.len() - 4 * 4 - 4 - 4;
        huge[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = from_cdr::<LaserScan>(&huge).unwrap_err();
        assert!(e.message.contains("do not fit"), "{e}");
    }
}
