//! What a recording holds, read back with Rerun's own decoder: rows per
//! entity on the timeline, and the static entities. For checking a
//! recording headless (in tests and CI) without a viewer.

use std::collections::{BTreeMap, BTreeSet};
use std::io::BufReader;
use std::path::Path;

use re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

use crate::base::error::{Error, Result};

/// The entities of a recording (its blueprint left out).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Contents {
    /// Rows logged on a timeline, per entity path (without the leading `/`).
    pub rows: BTreeMap<String, usize>,
    /// Entities logged as static.
    pub statics: BTreeSet<String>,
}

impl Contents {
    /// Timeline rows of `entity` (0 when it never appears).
    pub fn rows_of(&self, entity: &str) -> usize {
        self.rows.get(entity).copied().unwrap_or(0)
    }

    /// Entities on the timeline whose path starts with `prefix`.
    pub fn count_under(&self, prefix: &str) -> usize {
        self.rows.keys().filter(|k| k.starts_with(prefix)).count()
    }
}

/// Decodes the `.rrd` at `path`.
pub fn read(path: &Path) -> Result<Contents> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let bad = |e: &dyn std::fmt::Display| {
        Error::io(
            path,
            std::io::Error::other(format!("not a readable recording: {e}")),
        )
    };
    let mut contents = Contents::default();
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        let LogMsg::ArrowMsg(store, arrow) = msg.map_err(|e| bad(&e))? else {
            continue;
        };
        if store.is_blueprint() {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| bad(&e))?;
        let entity = chunk.entity_path().to_string();
        let entity = entity.trim_start_matches('/').to_string();
        if chunk.is_static() {
            contents.statics.insert(entity);
        } else {
            *contents.rows.entry(entity).or_default() += chunk.num_rows();
        }
    }
    Ok(contents)
}
