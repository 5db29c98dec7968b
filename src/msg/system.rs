//! The clock, the log and the twin's status.

use serde::{Deserialize, Serialize};

use crate::msg::{Header, Time};

/// `rosgraph_msgs/Clock` on `/clock`: simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// Now.
    pub clock: Time,
}

/// Severity of a [`Log`] (`rcl_interfaces/Log` constants).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogLevel {
    /// Pedantic detail.
    Debug = 10,
    /// Expected events.
    Info = 20,
    /// Something refused or unexpected.
    Warn = 30,
    /// Something this node cannot resolve.
    Error = 40,
}

/// `rcl_interfaces/Log` on `/rosout`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Log {
    /// When.
    pub stamp: Time,
    /// [`LogLevel`] as its number.
    pub level: u8,
    /// The logger (node) name.
    pub name: String,
    /// The message.
    pub msg: String,
    /// Source file (empty here).
    pub file: String,
    /// Function (empty here).
    pub function: String,
    /// Line (0 here).
    pub line: u32,
}

/// `navtwin_msgs/Status` on `/navtwin/status`: the services at a glance.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Status {
    /// Stamp.
    pub header: Header,
    /// `manual` or `auto`.
    pub mode: String,
    /// The navigator's state.
    pub state: String,
    /// Where it is going, empty when nowhere.
    pub destination: String,
    /// The last commanded forward speed, m/s.
    pub linear: f64,
    /// The last commanded turn rate, rad/s.
    pub angular: f64,
    /// The last event.
    pub last_event: String,
}
