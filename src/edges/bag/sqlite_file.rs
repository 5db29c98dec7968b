//! SQLite 3 storage (`.db3`): the `topics` and `messages` tables of every
//! rosbag2 version, and `message_definitions` where the bag has it (Iron on).

use std::path::Path;

use rusqlite::{Connection as Db, OpenFlags};

use crate::base::error::{Error, Result};
use crate::edges::bag::raw::{Connection, Definition, Event};

/// Reads `path`, showing every connection and then every message (in
/// recording order) to `visit`.
pub fn read(path: &Path, visit: &mut dyn FnMut(Event) -> Result<()>) -> Result<()> {
    let bad = |e: rusqlite::Error| Error::invalid(path, "sqlite", e.to_string());
    let db = Db::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(bad)?;
    let definitions = definitions(&db).map_err(bad)?;
    let mut topics = db
        .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
        .map_err(bad)?;
    let rows = topics
        .query_map([], |r| {
            Ok((
                r.get::<_, i64>(0)?,
                r.get::<_, String>(1)?,
                r.get::<_, String>(2)?,
                r.get::<_, String>(3)?,
            ))
        })
        .map_err(bad)?;
    for row in rows {
        let (id, topic, ty, encoding) = row.map_err(bad)?;
        let definition = definitions
            .iter()
            .find(|(t, _)| *t == ty)
            .map(|(_, d)| d.clone());
        visit(Event::Connection(Connection {
            id: id as u32,
            topic,
            ty,
            encoding,
            definition,
        }))?;
    }
    let mut messages = db
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .map_err(bad)?;
    let mut rows = messages.query([]).map_err(bad)?;
    while let Some(row) = rows.next().map_err(bad)? {
        let connection = row.get::<_, i64>(0).map_err(bad)? as u32;
        let log_time = row.get::<_, i64>(1).map_err(bad)?.max(0) as u64;
        let rusqlite::types::ValueRef::Blob(data) = row.get_ref(2).map_err(bad)? else {
            return Err(Error::invalid(
                path,
                "messages.data",
                "a message that is not a blob",
            ));
        };
        visit(Event::Message {
            connection,
            log_time,
            data,
        })?;
    }
    Ok(())
}

/// The definitions the bag keeps, by type (none before rosbag2's schema 4).
fn definitions(db: &Db) -> rusqlite::Result<Vec<(String, Definition)>> {
    let has_table: bool = db.query_row(
        "SELECT count(*) > 0 FROM sqlite_master WHERE type = 'table' AND name = 'message_definitions'",
        [],
        |r| r.get(0),
    )?;
    if !has_table {
        return Ok(Vec::new());
    }
    let mut stmt = db.prepare(
        "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions",
    )?;
    let rows = stmt.query_map([], |r| {
        Ok((
            r.get::<_, String>(0)?,
            Definition {
                encoding: r.get(1)?,
                text: r.get(2)?,
            },
        ))
    })?;
    rows.collect()
}
