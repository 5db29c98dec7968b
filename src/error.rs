//! One error type for everything a user can get wrong: a file, a field, a value.
//!
//! Every message names the file and, where there is one, the field, so a user
//! can fix the input without reading the source.

use std::path::{Path, PathBuf};

/// An error from user input (a file, a flag) or from the run itself.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file was read but its contents are wrong.
    #[error("{path}: {field}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field (a dotted path such as `walls[2].size`), or the section.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A request that cannot be carried out (an unknown name, a bad flag value).
    #[error("{0}")]
    Request(String),
}

impl Error {
    /// A read or write failure of `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Bad contents in `path` at `field`.
    pub fn invalid(path: &Path, field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid {
            path: path.to_path_buf(),
            field: field.into(),
            message: message.into(),
        }
    }
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Reads a whole text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// Writes a file whole or not at all: to a temporary name beside it, then a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".partial");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(path, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Parses a TOML document into `T`, naming the file and the line of any error.
pub fn parse_toml<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|span| text[..span.start.min(text.len())].lines().count().max(1));
        let field = line.map_or_else(|| "document".to_string(), |l| format!("line {l}"));
        Error::invalid(path, field, e.message().trim().to_string())
    })
}

/// Fails early, before a long run, when `path` could not be written: its
/// folder is missing or is not a folder.
pub fn check_writable(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if dir.is_dir() {
        Ok(())
    } else {
        Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "its folder does not exist"),
        ))
    }
}

/// Fails unless every number is finite, naming `field` of `path`.
pub fn check_finite(path: &Path, field: impl Into<String>, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(
            path,
            field,
            format!("every number must be finite, got {values:?}"),
        ))
    }
}
