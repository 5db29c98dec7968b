//! A client's bounded send queue: the simulation (or another client) puts
//! frames in without ever waiting; when a client reads too slowly, the
//! oldest messages make way and are counted by topic. Control frames
//! (service responses, status) are never dropped.

use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};

use tokio::sync::Notify;

use crate::edges::bridge::payload::Payload;
use crate::edges::bridge::protocol::Compression;

/// Messages a client may have waiting before the oldest is dropped.
pub const DEFAULT_CAPACITY: usize = 256;

/// Something to send to a client.
pub enum Outgoing {
    /// A message on a topic, to encode as the subscription asked.
    Publish {
        /// The message.
        payload: Arc<Payload>,
        /// The topic exactly as the subscriber wrote it.
        topic: String,
        /// The subscription's encoding.
        compression: Compression,
        /// Fragment frames longer than this.
        fragment_size: Option<usize>,
    },
    /// A ready JSON frame (service response, status, forwarded call).
    Text(String),
}

/// What a queue has done so far.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct QueueStats {
    /// Frames handed to the socket.
    pub sent: u64,
    /// Messages dropped because the client fell behind, in all.
    pub dropped: u64,
    /// The same by topic.
    pub dropped_by_topic: BTreeMap<String, u64>,
}

struct Inner {
    items: VecDeque<Outgoing>,
    messages: usize,
    stats: QueueStats,
    closed: bool,
}

/// The queue between the hub and one client's writer task.
pub struct ClientQueue {
    inner: Mutex<Inner>,
    ready: Notify,
    capacity: usize,
}

impl ClientQueue {
    /// A queue holding at most `capacity` messages.
    pub fn new(capacity: usize) -> Arc<ClientQueue> {
        Arc::new(ClientQueue {
            inner: Mutex::new(Inner {
                items: VecDeque::new(),
                messages: 0,
                stats: QueueStats::default(),
                closed: false,
            }),
            ready: Notify::new(),
            capacity: capacity.max(1),
        })
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A writer that panicked leaves plain data behind; keep going.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Adds a frame; drops the oldest message when full.
    pub fn push(&self, item: Outgoing) {
        {
            let mut q = self.lock();
            if q.closed {
                return;
            }
            if matches!(item, Outgoing::Publish { .. }) {
                if q.messages >= self.capacity
                    && let Some(pos) = q
                        .items
                        .iter()
                        .position(|i| matches!(i, Outgoing::Publish { .. }))
                    && let Some(Outgoing::Publish { topic, .. }) = q.items.remove(pos)
                {
                    q.messages -= 1;
                    q.stats.dropped += 1;
                    *q.stats.dropped_by_topic.entry(topic).or_default() += 1;
                }
                q.messages += 1;
            }
            q.items.push_back(item);
        }
        self.ready.notify_one();
    }

    /// Waits for frames and takes every one waiting; empty once closed.
    pub async fn take(&self) -> Vec<Outgoing> {
        loop {
            {
                let mut q = self.lock();
                if !q.items.is_empty() {
                    q.stats.sent += q.items.len() as u64;
                    q.messages = 0;
                    return q.items.drain(..).collect();
                }
                if q.closed {
                    return Vec::new();
                }
            }
            self.ready.notified().await;
        }
    }

    /// Stops the queue: later pushes are ignored, the writer ends.
    pub fn close(&self) {
        self.lock().closed = true;
        self.ready.notify_one();
    }

    /// What was sent and dropped so far.
    pub fn stats(&self) -> QueueStats {
        self.lock().stats.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::Time;
    use crate::msg::system::Clock;

    fn message(topic: &str) -> Outgoing {
        Outgoing::Publish {
            payload: Arc::new(Payload::from_message(Clock::default(), 0, Time::default()).unwrap()),
            topic: topic.to_string(),
            compression: Compression::None,
            fragment_size: None,
        }
    }

    #[test]
    fn a_full_queue_drops_the_oldest_message_and_keeps_responses() {
        let q = ClientQueue::new(2);
        q.push(Outgoing::Text("response".into()));
        q.push(message("/a"));
        q.push(message("/b"));
        q.push(message("/c"));
        let stats = q.stats();
        assert_eq!(stats.dropped, 1);
        assert_eq!(stats.dropped_by_topic.get("/a"), Some(&1));
        let items = futures_lite_block_on(q.take());
        let names: Vec<String> = items
            .iter()
            .map(|i| match i {
                Outgoing::Text(t) => t.clone(),
                Outgoing::Publish { topic, .. } => topic.clone(),
            })
            .collect();
        assert_eq!(names, ["response", "/b", "/c"]);
        assert_eq!(q.stats().sent, 3);
    }

    fn futures_lite_block_on<F: std::future::Future>(f: F) -> F::Output {
        tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap()
            .block_on(f)
    }
}
