//! CDR (XCDR1, little endian), the ROS 2 wire format, for canonical values
//! of any vendored type: a 4-byte encapsulation header `00 01 00 00`, then
//! the fields in order, each primitive aligned to its size counted from after
//! the header; a string is a u32 length counting its NUL, the bytes and the
//! NUL; `T[]` is a u32 count and the elements; `T[N]` has no count; nested
//! messages are inlined; an empty message is one `uint8` (ROS 2's
//! `structure_needs_at_least_one_member`). Written by hand rather than with
//! a serde CDR crate because it works on any definition, not only on Rust
//! types — relayed client topics and bags of types navtwin has no struct for
//! (reference: ros-interop.md §4.1).

use serde_json::{Map, Number, Value};

use crate::rosmsg::schema::{Arity, FieldType, MessageDef, Primitive, Registry};

/// The encapsulation header of little-endian plain CDR.
pub const HEADER: [u8; 4] = [0, 1, 0, 0];

/// CDR that does not decode as its type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct CdrError {
    /// The field being read or written (dotted).
    pub path: String,
    /// What went wrong.
    pub message: String,
}

fn err(path: &str, message: impl Into<String>) -> CdrError {
    CdrError {
        path: path.to_string(),
        message: message.into(),
    }
}

fn child(path: &str, name: &str) -> String {
    if path.is_empty() {
        name.to_string()
    } else {
        format!("{path}.{name}")
    }
}

/// Encodes a canonical value of `def` (see [`crate::rosmsg::json::normalize`]).
/// JSON has no NaN or ±inf, so a `null` float is written as NaN; a Rust
/// message keeps its exact floats through [`to_cdr`].
pub fn encode(reg: &Registry, def: &MessageDef, value: &Value) -> Result<Vec<u8>, CdrError> {
    let mut w = Writer {
        reg,
        out: Out::new(),
    };
    w.message(def, value, "")?;
    Ok(w.out.buf)
}

/// The bytes being written, with CDR's alignment (counted from after the
/// encapsulation header, which is at `body - 4`: a message may be appended
/// to other bytes).
struct Out {
    buf: Vec<u8>,
    body: usize,
}

impl Out {
    fn new() -> Out {
        Out::after(Vec::new())
    }

    /// A message appended to `buf`.
    fn after(mut buf: Vec<u8>) -> Out {
        buf.extend_from_slice(&HEADER);
        Out {
            body: buf.len(),
            buf,
        }
    }

    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - self.body;
        let pad = (n - pos % n) % n;
        self.buf.extend(std::iter::repeat_n(0, pad));
    }

    /// A primitive of `N` bytes, aligned to its size.
    fn put<const N: usize>(&mut self, bytes: [u8; N]) {
        self.align(N);
        self.buf.extend_from_slice(&bytes);
    }

    fn string(&mut self, s: &str) {
        self.put((s.len() as u32 + 1).to_le_bytes());
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }
}

struct Writer<'a> {
    reg: &'a Registry,
    out: Out,
}

impl Writer<'_> {
    fn message(&mut self, def: &MessageDef, value: &Value, path: &str) -> Result<(), CdrError> {
        if def.fields.is_empty() {
            self.out.buf.push(0);
            return Ok(());
        }
        for f in &def.fields {
            let fp = child(path, &f.name);
            let v = value.get(&f.name).unwrap_or(&Value::Null);
            match f.arity {
                Arity::Single => self.element(&f.ty, v, &fp)?,
                arity => {
                    let empty = Vec::new();
                    let items = match v {
                        Value::Array(a) => a,
                        Value::Null => &empty,
                        _ => return Err(err(&fp, "expected a list")),
                    };
                    match arity {
                        Arity::Fixed(n) if items.len() != n => {
                            return Err(err(&fp, format!("expected {n} elements")));
                        }
                        Arity::Fixed(_) => {}
                        _ => self.out.put((items.len() as u32).to_le_bytes()),
                    }
                    for item in items {
                        self.element(&f.ty, item, &fp)?;
                    }
                }
            }
        }
        Ok(())
    }

    fn element(&mut self, ty: &FieldType, v: &Value, path: &str) -> Result<(), CdrError> {
        let p = match ty {
            FieldType::Message(m) => return self.message(self.reg.resolved(m), v, path),
            FieldType::Primitive(p) => *p,
        };
        let int = || -> Result<i64, CdrError> {
            match v {
                Value::Null => Ok(0),
                Value::Bool(b) => Ok(*b as i64),
                Value::Number(n) => n
                    .as_i64()
                    .or_else(|| n.as_u64().map(|u| u as i64))
                    .ok_or_else(|| err(path, "expected an integer")),
                _ => Err(err(path, "expected an integer")),
            }
        };
        let float = v.as_f64().unwrap_or(f64::NAN);
        let out = &mut self.out;
        match p {
            Primitive::String => out.string(v.as_str().unwrap_or("")),
            Primitive::Bool => out.put([v.as_bool().unwrap_or(false) as u8]),
            Primitive::Byte | Primitive::Char | Primitive::U8 => out.put([int()? as u8]),
            Primitive::I8 => out.put([int()? as i8 as u8]),
            Primitive::I16 => out.put((int()? as i16).to_le_bytes()),
            Primitive::U16 => out.put((int()? as u16).to_le_bytes()),
            Primitive::I32 => out.put((int()? as i32).to_le_bytes()),
            Primitive::U32 => out.put((int()? as u32).to_le_bytes()),
            Primitive::I64 => out.put(int()?.to_le_bytes()),
            Primitive::U64 => out.put((int()? as u64).to_le_bytes()),
            Primitive::F32 => out.put((float as f32).to_le_bytes()),
            Primitive::F64 => out.put(float.to_le_bytes()),
        }
        Ok(())
    }
}

/// Encodes a Rust message as CDR straight from its fields (their order and
/// widths are the definition's, which a test checks), keeping NaN and ±inf.
pub fn to_cdr<T: serde::Serialize>(msg: &T) -> Result<Vec<u8>, CdrError> {
    let mut buf = Vec::new();
    to_cdr_into(msg, &mut buf)?;
    Ok(buf)
}

/// [`to_cdr`] appended to `buf` (many messages in one buffer, no
/// allocation each); on an error `buf` is left as it was.
pub fn to_cdr_into<T: serde::Serialize>(msg: &T, buf: &mut Vec<u8>) -> Result<(), CdrError> {
    let start = buf.len();
    let mut s = Serializer {
        out: Out::after(std::mem::take(buf)),
    };
    let outcome = msg.serialize(&mut s);
    *buf = s.out.buf;
    if outcome.is_err() {
        buf.truncate(start);
    }
    outcome
}

impl serde::ser::Error for CdrError {
    fn custom<M: std::fmt::Display>(msg: M) -> Self {
        err("", msg.to_string())
    }
}

/// serde's view of CDR: sequences are counted, tuples (fixed arrays) are not.
struct Serializer {
    out: Out,
}

macro_rules! put_primitive {
    ($($method:ident: $ty:ty),* $(,)?) => {
        $(fn $method(self, v: $ty) -> Result<(), CdrError> {
            self.out.put(v.to_le_bytes());
            Ok(())
        })*
    };
}

impl serde::Serializer for &mut Serializer {
    type Ok = ();
    type Error = CdrError;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = serde::ser::Impossible<(), CdrError>;
    type SerializeMap = serde::ser::Impossible<(), CdrError>;
    type SerializeStruct = Self;
    type SerializeStructVariant = serde::ser::Impossible<(), CdrError>;

    put_primitive! {
        serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_u8: u8, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64,
        serialize_f32: f32, serialize_f64: f64,
    }

    fn serialize_bool(self, v: bool) -> Result<(), CdrError> {
        self.out.put([v as u8]);
        Ok(())
    }

    fn serialize_char(self, v: char) -> Result<(), CdrError> {
        self.out.put([v as u32 as u8]);
        Ok(())
    }

    fn serialize_str(self, v: &str) -> Result<(), CdrError> {
        self.out.string(v);
        Ok(())
    }

    fn serialize_bytes(self, v: &[u8]) -> Result<(), CdrError> {
        self.out.put((v.len() as u32).to_le_bytes());
        self.out.buf.extend_from_slice(v);
        Ok(())
    }

    fn serialize_none(self) -> Result<(), CdrError> {
        Err(err("", "CDR has no optional fields"))
    }

    fn serialize_some<T: serde::Serialize + ?Sized>(self, v: &T) -> Result<(), CdrError> {
        v.serialize(self)
    }

    fn serialize_unit(self) -> Result<(), CdrError> {
        Ok(())
    }

    fn serialize_unit_struct(self, _: &'static str) -> Result<(), CdrError> {
        self.out.buf.push(0);
        Ok(())
    }

    fn serialize_unit_variant(
        self,
        _: &'static str,
        i: u32,
        _: &'static str,
    ) -> Result<(), CdrError> {
        self.out.put(i.to_le_bytes());
        Ok(())
    }

    fn serialize_newtype_struct<T: serde::Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), CdrError> {
        v.serialize(self)
    }

    fn serialize_newtype_variant<T: serde::Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), CdrError> {
        Err(err("", "CDR has no tagged unions here"))
    }

    fn serialize_seq(self, len: Option<usize>) -> Result<Self, CdrError> {
        let n = len.ok_or_else(|| err("", "a sequence of unknown length"))?;
        self.out.put((n as u32).to_le_bytes());
        Ok(self)
    }

    fn serialize_tuple(self, _: usize) -> Result<Self, CdrError> {
        Ok(self)
    }

    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, CdrError> {
        Ok(self)
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, CdrError> {
        Err(err("", "CDR has no tagged unions here"))
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, CdrError> {
        Err(err("", "CDR has no maps"))
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, CdrError> {
        Ok(self)
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, CdrError> {
        Err(err("", "CDR has no tagged unions here"))
    }
}

macro_rules! compound {
    ($($trait:ident, $method:ident);* $(;)?) => {
        $(impl serde::ser::$trait for &mut Serializer {
            type Ok = ();
            type Error = CdrError;
            fn $method<T: serde::Serialize + ?Sized>(&mut self, v: &T) -> Result<(), CdrError> {
                v.serialize(&mut **self)
            }
            fn end(self) -> Result<(), CdrError> {
                Ok(())
            }
        })*
    };
}

compound! {
    SerializeSeq, serialize_element;
    SerializeTuple, serialize_element;
    SerializeTupleStruct, serialize_field;
}

impl serde::ser::SerializeStruct for &mut Serializer {
    type Ok = ();
    type Error = CdrError;
    fn serialize_field<T: serde::Serialize + ?Sized>(
        &mut self,
        _: &'static str,
        v: &T,
    ) -> Result<(), CdrError> {
        v.serialize(&mut **self)
    }
    fn end(self) -> Result<(), CdrError> {
        Ok(())
    }
}

/// Decodes CDR bytes (with their encapsulation header) as a canonical
/// value of `def`. NaN and ±inf become `null`, as JSON writes them.
pub fn decode(reg: &Registry, def: &MessageDef, bytes: &[u8]) -> Result<Value, CdrError> {
    let mut r = Reader {
        reg,
        cur: Cursor::after_header(bytes)?,
    };
    r.message(def, "")
}

/// CDR bytes being read, with the alignment rule (counted from after the
/// encapsulation header).
pub(super) struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    /// The body of `bytes` after a little-endian encapsulation header.
    pub(super) fn after_header(bytes: &'a [u8]) -> Result<Cursor<'a>, CdrError> {
        match bytes.get(..4) {
            Some([0, 1, _, _]) => Ok(Cursor {
                data: &bytes[4..],
                pos: 0,
            }),
            Some([0, 0, _, _]) => Err(err("", "big-endian CDR is not supported")),
            _ => Err(err("", "not CDR: no little-endian encapsulation header")),
        }
    }

    /// The next `n` bytes.
    pub(super) fn take(&mut self, n: usize, path: &str) -> Result<&'a [u8], CdrError> {
        let end = self.pos.checked_add(n).filter(|e| *e <= self.data.len());
        let end = end.ok_or_else(|| err(path, "the message ends early"))?;
        let s = &self.data[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    /// The next primitive of `N` bytes, aligned to its size.
    pub(super) fn primitive<const N: usize>(&mut self, path: &str) -> Result<[u8; N], CdrError> {
        let pad = (N - self.pos % N) % N;
        self.take(pad, path)?;
        let b = self.take(N, path)?;
        Ok(std::array::from_fn(|i| b[i]))
    }

    /// A count or length.
    pub(super) fn u32(&mut self, path: &str) -> Result<u32, CdrError> {
        self.primitive(path).map(u32::from_le_bytes)
    }

    /// An element count, refused when it cannot fit what is left (every
    /// element takes at least a byte): a corrupt message, not a reason to
    /// allocate.
    pub(super) fn count(&mut self, path: &str) -> Result<usize, CdrError> {
        let n = self.u32(path)? as usize;
        self.fits(n, path)?;
        Ok(n)
    }

    /// Fails unless `n` elements could still fit.
    pub(super) fn fits(&self, n: usize, path: &str) -> Result<(), CdrError> {
        if n > self.data.len() - self.pos {
            return Err(err(path, format!("{n} elements do not fit the message")));
        }
        Ok(())
    }

    /// A string: a length counting the NUL, the bytes, the NUL.
    pub(super) fn string(&mut self, path: &str) -> Result<String, CdrError> {
        let n = self.u32(path)? as usize;
        let bytes = self.take(n, path)?;
        let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
        String::from_utf8(text.to_vec()).map_err(|_| err(path, "a string that is not UTF-8"))
    }
}

struct Reader<'a> {
    reg: &'a Registry,
    cur: Cursor<'a>,
}

impl Reader<'_> {
    fn message(&mut self, def: &MessageDef, path: &str) -> Result<Value, CdrError> {
        if def.fields.is_empty() {
            self.cur.take(1, path)?;
            return Ok(Value::Object(Map::new()));
        }
        let mut obj = Map::new();
        for f in &def.fields {
            let fp = child(path, &f.name);
            let v = match f.arity {
                Arity::Single => self.element(&f.ty, &fp)?,
                arity => {
                    let n = match arity {
                        Arity::Fixed(n) => n,
                        _ => self.cur.u32(&fp)? as usize,
                    };
                    if let Arity::Bounded(max) = arity
                        && n > max
                    {
                        return Err(err(&fp, format!("{n} elements, at most {max} allowed")));
                    }
                    self.cur.fits(n, &fp)?;
                    let mut items = Vec::with_capacity(n);
                    for _ in 0..n {
                        items.push(self.element(&f.ty, &fp)?);
                    }
                    Value::Array(items)
                }
            };
            obj.insert(f.name.clone(), v);
        }
        Ok(Value::Object(obj))
    }

    fn element(&mut self, ty: &FieldType, path: &str) -> Result<Value, CdrError> {
        let p = match ty {
            FieldType::Message(m) => return self.message(self.reg.resolved(m), path),
            FieldType::Primitive(p) => *p,
        };
        let cur = &mut self.cur;
        let float = |f: f64| Number::from_f64(f).map_or(Value::Null, Value::Number);
        Ok(match p {
            Primitive::String => Value::String(cur.string(path)?),
            Primitive::Bool => Value::Bool(cur.primitive::<1>(path)?[0] != 0),
            Primitive::Byte | Primitive::Char | Primitive::U8 => {
                Value::from(cur.primitive::<1>(path)?[0])
            }
            Primitive::I8 => Value::from(cur.primitive::<1>(path)?[0] as i8),
            Primitive::I16 => Value::from(i16::from_le_bytes(cur.primitive(path)?)),
            Primitive::U16 => Value::from(u16::from_le_bytes(cur.primitive(path)?)),
            Primitive::I32 => Value::from(i32::from_le_bytes(cur.primitive(path)?)),
            Primitive::U32 => Value::from(u32::from_le_bytes(cur.primitive(path)?)),
            Primitive::I64 => Value::from(i64::from_le_bytes(cur.primitive(path)?)),
            Primitive::U64 => Value::from(u64::from_le_bytes(cur.primitive(path)?)),
            Primitive::F32 => float(f32::from_le_bytes(cur.primitive(path)?) as f64),
            Primitive::F64 => float(f64::from_le_bytes(cur.primitive(path)?)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rosmsg::registry;
    use serde_json::json;

    fn def(name: &str) -> &'static MessageDef {
        registry().message(name).unwrap()
    }

    #[test]
    fn a_header_is_laid_out_by_hand() {
        let v = json!({"stamp": {"sec": 1, "nanosec": 2}, "frame_id": "ab"});
        let bytes = encode(registry(), def("std_msgs/Header"), &v).unwrap();
        let expected: Vec<u8> = [
            &HEADER[..],
            &1i32.to_le_bytes(),
            &2u32.to_le_bytes(),
            &3u32.to_le_bytes(),
            b"ab\0",
        ]
        .concat();
        assert_eq!(bytes, expected);
        assert_eq!(
            decode(registry(), def("std_msgs/Header"), &bytes).unwrap(),
            v
        );
    }

    #[test]
    fn doubles_align_to_eight_after_the_header() {
        // Header "x" (4+4+4+2 = 14 bytes) then a pose: the first float64
        // starts at 16, two bytes of padding.
        let v = json!({"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "x"},
                       "pose": {"position": {"x": 1.5, "y": 0.0, "z": 0.0},
                                "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}});
        let bytes = encode(registry(), def("geometry_msgs/PoseStamped"), &v).unwrap();
        assert_eq!(&bytes[4 + 14..4 + 16], &[0, 0]);
        assert_eq!(&bytes[4 + 16..4 + 24], &1.5f64.to_le_bytes());
        assert_eq!(bytes.len(), 4 + 16 + 7 * 8);
        assert_eq!(
            decode(registry(), def("geometry_msgs/PoseStamped"), &bytes).unwrap(),
            v
        );
    }

    #[test]
    fn truncated_or_inflated_messages_are_errors() {
        let v = json!({"name": ["left", "right"], "position": [1.0, 2.0]});
        let bytes = encode(registry(), def("sensor_msgs/JointState"), &v).unwrap();
        for cut in 0..bytes.len() {
            assert!(decode(registry(), def("sensor_msgs/JointState"), &bytes[..cut]).is_err());
        }
        let mut huge = HEADER.to_vec();
        huge.extend_from_slice(&[0; 12]);
        huge.extend_from_slice(&u32::MAX.to_le_bytes());
        let e = decode(registry(), def("sensor_msgs/JointState"), &huge).unwrap_err();
        assert!(e.message.contains("do not fit"), "{e}");
    }

    #[test]
    fn nan_decodes_as_null() {
        let v = json!({"ranges": [1.0, null]});
        let bytes = encode(registry(), def("sensor_msgs/LaserScan"), &v).unwrap();
        let back = decode(registry(), def("sensor_msgs/LaserScan"), &bytes).unwrap();
        assert_eq!(back["ranges"], json!([1.0, null]));
    }

    #[test]
    fn messages_appended_to_one_buffer_align_each_from_its_own_header() {
        let v = json!({"stamp": {"sec": 1, "nanosec": 2}, "frame_id": "abc"});
        let header: crate::msg::Header = crate::rosmsg::convert::from_value(&v).unwrap();
        let alone = to_cdr(&header).unwrap();
        let mut buf = vec![7u8; 3];
        to_cdr_into(&header, &mut buf).unwrap();
        to_cdr_into(&header, &mut buf).unwrap();
        assert_eq!(buf[..3], [7, 7, 7]);
        assert_eq!(buf[3..3 + alone.len()], alone[..]);
        assert_eq!(buf[3 + alone.len()..], alone[..]);
    }
}
