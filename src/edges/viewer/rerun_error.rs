//! Rerun's errors as ours.

use crate::base::error::Error;

/// Rerun's error `e` as ours.
pub(crate) fn rerun_error(e: impl std::fmt::Display) -> Error {
    Error::Request(format!("rerun: {e}"))
}
