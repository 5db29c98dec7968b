//! MCAP storage, read from start to end with bounded memory (chunk by
//! chunk). Each chunk's CRC is checked before any of its messages is used,
//! so a recording cut short yields exactly its whole chunks.

use std::collections::{HashMap, HashSet};
use std::io::Read;
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::base::error::{Error, Result};
use crate::edges::bag::raw::{Connection, Definition, Event};

/// How an MCAP file ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// With its footer.
    Complete,
    /// Cut short at this byte (read with recovery).
    CutAt(u64),
}

/// Reads `path`, showing every connection and message to `visit`. A file
/// cut short is an error unless `recover`, which reads what came before.
pub fn read(
    path: &Path,
    recover: bool,
    visit: &mut dyn FnMut(Event) -> Result<()>,
) -> Result<Ending> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let options = LinearReaderOptions::default().with_prevalidate_chunk_crcs(true);
    let mut reader = LinearReader::new_with_options(options);
    let mut schemas: HashMap<u16, (String, Definition)> = HashMap::new();
    let mut channels = HashSet::new();
    let mut offset = 0u64;
    let mut messages = 0u64;
    while let Some(event) = reader.next_event() {
        let event = match event {
            Ok(e) => e,
            Err(mcap::McapError::UnexpectedEof) if recover => return Ok(Ending::CutAt(offset)),
            Err(mcap::McapError::UnexpectedEof) => {
                return Err(Error::invalid(
                    path,
                    format!("byte {offset}"),
                    format!(
                        "the MCAP is cut short (no footer: a recording killed or still being written); \
                         the {messages} messages before the cut are whole and recovery reads them"
                    ),
                ));
            }
            Err(e) => {
                return Err(Error::invalid(
                    path,
                    format!("byte {offset}"),
                    e.to_string(),
                ));
            }
        };
        match event {
            LinearReadEvent::ReadRequest(n) => {
                let got = file
                    .read(reader.insert(n))
                    .map_err(|e| Error::io(path, e))?;
                reader.notify_read(got);
                offset += got as u64;
            }
            LinearReadEvent::Record { opcode, data } => {
                let record = mcap::parse_record(opcode, data)
                    .map_err(|e| Error::invalid(path, format!("byte {offset}"), e.to_string()))?;
                match record {
                    Record::Schema { header, data } => {
                        let definition = Definition {
                            encoding: header.encoding.clone(),
                            text: String::from_utf8_lossy(&data).into_owned(),
                        };
                        schemas.insert(header.id, (header.name.clone(), definition));
                    }
                    // The summary repeats the data section's channels.
                    Record::Channel(c) if channels.insert(c.id) => {
                        let schema = schemas.get(&c.schema_id);
                        visit(Event::Connection(Connection {
                            id: c.id.into(),
                            topic: c.topic.clone(),
                            ty: schema.map(|(n, _)| n.clone()).unwrap_or_default(),
                            encoding: c.message_encoding.clone(),
                            definition: schema.map(|(_, d)| d.clone()),
                        }))?;
                    }
                    Record::Message { header, data } => {
                        messages += 1;
                        visit(Event::Message {
                            connection: header.channel_id.into(),
                            log_time: header.log_time,
                            data: &data,
                        })?;
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(Ending::Complete)
}
