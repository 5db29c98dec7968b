//! Where a bag's messages are: a bare `.mcap` or `.db3` file, or a rosbag2
//! folder whose `metadata.yaml` lists its storage files.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::base::error::{Error, Result};

/// How a storage file keeps its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// MCAP (rosbag2's default since Iron).
    Mcap,
    /// SQLite 3 (`.db3`, rosbag2's default before Iron).
    Sqlite,
}

/// One storage file of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StorageFile {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub storage: Storage,
}

const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";
const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";
/// The first bytes of a ROS 1 bag (format 2.0).
const ROS1_MAGIC: &[u8] = b"#ROSBAG V";

#[derive(Deserialize)]
struct MetadataFile {
    rosbag2_bagfile_information: Metadata,
}

#[derive(Deserialize)]
struct Metadata {
    storage_identifier: String,
    relative_file_paths: Vec<String>,
    #[serde(default)]
    compression_mode: String,
}

/// The storage files of the bag at `path` (a file, a rosbag2 folder, or
/// its `metadata.yaml`), in order.
pub fn storage_files(path: &Path) -> Result<Vec<StorageFile>> {
    if path.is_dir() {
        return from_metadata(&path.join("metadata.yaml"));
    }
    if path.file_name().is_some_and(|n| n == "metadata.yaml") {
        return from_metadata(path);
    }
    Ok(vec![StorageFile {
        path: path.to_path_buf(),
        storage: sniff(path)?,
    }])
}

/// The format of a storage file, by its first bytes.
fn sniff(path: &Path) -> Result<Storage> {
    use std::io::Read;
    let mut head = [0u8; 16];
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let n = file.read(&mut head).map_err(|e| Error::io(path, e))?;
    let head = &head[..n];
    if head.starts_with(MCAP_MAGIC) {
        Ok(Storage::Mcap)
    } else if head.starts_with(SQLITE_MAGIC) {
        Ok(Storage::Sqlite)
    } else if head.starts_with(ROS1_MAGIC) {
        Err(Error::invalid(
            path,
            "file",
            "a ROS 1 bag: navtwin reads ROS 2 bags; convert it first, e.g. with \
             rosbags-convert --src FILE.bag --dst FOLDER (pip install rosbags)",
        ))
    } else {
        Err(Error::invalid(
            path,
            "file",
            "not a bag: expected an MCAP or SQLite 3 (.db3) file, or a rosbag2 folder with metadata.yaml",
        ))
    }
}

fn from_metadata(yaml: &Path) -> Result<Vec<StorageFile>> {
    let text = std::fs::read_to_string(yaml).map_err(|e| Error::io(yaml, e))?;
    let meta: MetadataFile = serde_path_to_error::deserialize(
        serde_yaml_ng::Deserializer::from_str(&text),
    )
    .map_err(|e| {
        let field = e.path().to_string();
        // serde_yaml puts the path in front of its message too.
        let inner = e.inner().to_string();
        let message = inner.strip_prefix(&format!("{field}: ")).unwrap_or(&inner);
        Error::invalid(yaml, &field, message)
    })?;
    let meta = meta.rosbag2_bagfile_information;
    let field = |f: &str| format!("rosbag2_bagfile_information.{f}");
    if !meta.compression_mode.is_empty() {
        return Err(Error::invalid(
            yaml,
            field("compression_mode"),
            format!(
                "{} compression is not read; decompress first (ros2 bag convert)",
                meta.compression_mode
            ),
        ));
    }
    let storage = match meta.storage_identifier.as_str() {
        "mcap" => Storage::Mcap,
        "sqlite3" => Storage::Sqlite,
        other => {
            return Err(Error::invalid(
                yaml,
                field("storage_identifier"),
                format!("{other:?}: expected mcap or sqlite3"),
            ));
        }
    };
    if meta.relative_file_paths.is_empty() {
        return Err(Error::invalid(
            yaml,
            field("relative_file_paths"),
            "lists no storage file",
        ));
    }
    let dir = yaml.parent().unwrap_or(Path::new("."));
    meta.relative_file_paths
        .iter()
        .enumerate()
        .map(|(i, rel)| {
            let path = dir.join(rel);
            if !path.is_file() {
                return Err(Error::invalid(
                    yaml,
                    field(&format!("relative_file_paths[{i}]")),
                    format!("{} does not exist", path.display()),
                ));
            }
            Ok(StorageFile { path, storage })
        })
        .collect()
}
