//! What every storage format gives, before decoding: connections (a topic
//! with its type and definition) and messages on them.

/// A message type's definition as a bag carries it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Definition {
    /// `ros2msg` (full text with `MSG:` dependencies) or `ros2idl`.
    pub encoding: String,
    /// The text.
    pub text: String,
}

/// A topic as a storage file declares it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// Its id within the file.
    pub id: u32,
    /// The topic's full name.
    pub topic: String,
    /// The message type (`pkg/msg/Type`).
    pub ty: String,
    /// How messages are serialized (`cdr`).
    pub encoding: String,
    /// The type's definition, when the file keeps it.
    pub definition: Option<Definition>,
}

/// One step of reading a storage file.
pub enum Event<'a> {
    /// A topic appears.
    Connection(Connection),
    /// A message on a connection seen before.
    Message {
        /// The connection's id.
        connection: u32,
        /// When it was recorded, ns.
        log_time: u64,
        /// Its serialized bytes.
        data: &'a [u8],
    },
}
