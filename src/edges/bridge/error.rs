//! The bridge's errors. Each variant's text is what a client reads (in a
//! status frame or a failed service response) and what the server logs,
//! word for word as rosbridge users of the twin have always seen it.

use crate::rosmsg::json::JsonError;

/// Why a client's message or call cannot reach the twin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum TwinUnavailable {
    /// No twin was connected to the hub.
    #[error("the twin is not running")]
    NotRunning,
    /// The twin's end of the channel is gone.
    #[error("the twin has stopped")]
    Stopped,
}

/// Why a service call failed: the text a failed `service_response`
/// carries as its values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CallError {
    /// No one provides the service.
    #[error("service {0} does not exist")]
    NoService(String),
    /// The arguments do not fit the service's request type.
    #[error("{service}: bad arguments: {source}")]
    BadArguments {
        /// The service (canonical name).
        service: String,
        /// What does not fit.
        source: JsonError,
    },
    /// The call is the twin's and the twin cannot take it.
    #[error("{service}: {source}")]
    Twin {
        /// The service (canonical name).
        service: String,
        /// Why.
        source: TwinUnavailable,
    },
    /// The twin stopped with the call unanswered.
    #[error("the twin stopped before answering")]
    TwinStopped,
    /// The twin did not answer in time (seconds).
    #[error("the twin did not answer within {0} s")]
    TwinTimeout(u64),
    /// A providing client's response does not fit the service's type.
    #[error("the provider's response does not fit: {0}")]
    ResponseMisfit(JsonError),
    /// The provider (the twin or a client) refused, in its own words.
    #[error("{0}")]
    Refused(String),
    /// A rosapi service the hub lists but rosapi does not answer.
    #[error("rosapi/{0} is not implemented")]
    NotImplemented(String),
}
