//! A robot on the same ROS 2 graph, as a drive sees it: readers of the
//! robot's topics (each with the QoS its real node publishes with, so they
//! match), a writer of `/cmd_vel`, what arrives as the same [`LinkEvent`]s
//! a rosbridge link gives.

use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

use crate::base::error::{Error, Result};
use crate::edges::bridge::client::LinkEvent;
use crate::edges::dds::network::DdsConfig;
use crate::edges::dds::participant::{
    Answer, AnswerState, Endpoint, GraphSpec, Handler, Participant,
};
use crate::edges::dds::qos;
use crate::edges::dds::raw::RawCdr;
use crate::edges::ros::topics::{TWIN_NODE, TopicSpec};
use crate::rosmsg::{cdr, registry};

/// The drive's participant and what it has received.
pub struct DdsLink {
    participant: Participant,
    events: Receiver<LinkEvent>,
}

impl DdsLink {
    /// Joins the graph of `config`, reading each of `read` and writing
    /// each of `write`: (the topic's spec, its full name).
    pub fn connect(
        config: &DdsConfig,
        read: &[(TopicSpec, String)],
        write: &[(TopicSpec, String)],
    ) -> Result<DdsLink> {
        let node = format!("/{TWIN_NODE}");
        let endpoint = |(spec, topic): &(TopicSpec, String)| Endpoint {
            topic: topic.clone(),
            ty: spec.ty.to_string(),
            qos: qos::of(spec),
            node: node.clone(),
        };
        let spec = GraphSpec {
            writers: write.iter().map(endpoint).collect(),
            readers: read.iter().map(endpoint).collect(),
            services: Vec::new(),
        };
        let types = read
            .iter()
            .map(|(spec, topic)| (topic.clone(), spec.ty.to_string()))
            .collect();
        let (to_drive, events) = channel();
        let handler = LinkHandler { types, to_drive };
        let participant =
            Participant::start(config, spec, Box::new(handler)).map_err(Error::Request)?;
        Ok(DdsLink {
            participant,
            events,
        })
    }

    /// The next event, waiting at most `timeout`.
    pub fn next_event(&self, timeout: Duration) -> Option<LinkEvent> {
        self.events.recv_timeout(timeout).ok()
    }

    /// Sends `msg` on `topic` (one of those written), once a reader matched.
    pub fn publish<T: serde::Serialize + Send + 'static>(&self, topic: &str, msg: T) {
        self.participant.write_message(topic, msg);
    }
}

/// Decodes what arrives into the drive's events.
struct LinkHandler {
    /// Topic → its ROS type.
    types: std::collections::HashMap<String, String>,
    to_drive: Sender<LinkEvent>,
}

impl Handler for LinkHandler {
    fn sample(&mut self, topic: &str, sample: RawCdr) {
        let reg = registry();
        let Some(def) = self.types.get(topic).and_then(|ty| reg.message(ty)) else {
            return;
        };
        let event = match cdr::decode(reg, def, &sample.0) {
            Ok(value) => LinkEvent::Message {
                topic: topic.to_string(),
                value,
                at: Instant::now(),
            },
            Err(e) => LinkEvent::Unreadable {
                topic: topic.to_string(),
                reason: e.to_string(),
            },
        };
        let _ = self.to_drive.send(event);
    }

    fn call(&mut self, _service: &str, _request: RawCdr) -> Answer {
        // The drive offers no services over DDS.
        Box::new(|| AnswerState::Failed)
    }
}
