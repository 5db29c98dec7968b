//! Clients: one connecting (with its bounded send queue), one leaving (its
//! subscriptions, advertisements, services and calls with it), the status
//! level each asked for and the error statuses it is sent, and the pieces
//! of its fragmented frames put back together.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::edges::bridge::error::OpError;
use crate::edges::bridge::hub::state::{Client, ClientId, Hub, Provider};
use crate::edges::bridge::protocol::{self, Level};
use crate::edges::bridge::queue::{ClientQueue, Outgoing, QueueStats};

/// The largest fragmented frame a client may send, bytes.
const MAX_FRAGMENTED: usize = 64 << 20;

/// A client that left, and what its queue did.
#[derive(Debug, Clone)]
pub struct Departure {
    /// Its address.
    pub name: String,
    /// How long it stayed.
    pub stayed: Duration,
    /// Frames sent and messages dropped.
    pub stats: QueueStats,
}

impl Hub {
    /// A new client; its frames go to its queue.
    pub fn connect(&self, name: &str) -> (ClientId, Arc<ClientQueue>) {
        let id = self.next_client.fetch_add(1, Ordering::Relaxed);
        let queue = ClientQueue::new(self.config.queue_capacity);
        let client = Client {
            queue: Arc::clone(&queue),
            name: name.to_string(),
            level: Level::None,
            fragments: HashMap::new(),
            fragment_bytes: 0,
            connected: Instant::now(),
        };
        self.lock().clients.insert(id, client);
        (id, queue)
    }

    /// A client left: its subscriptions, topics and services go with it.
    pub fn disconnect(&self, client: ClientId) -> Option<Departure> {
        let c = {
            let mut st = self.lock();
            let c = st.clients.remove(&client)?;
            for t in st.topics.values_mut() {
                t.subscriptions.retain(|s| s.client != client);
                t.client_publishers.remove(&client);
            }
            st.topics.retain(|_, t| t.in_use());
            st.services
                .retain(|_, s| s.provider != Provider::Client(client));
            st.calls.retain(|_, c| c.caller != client);
            c
        };
        c.queue.close();
        Some(Departure {
            name: c.name,
            stayed: c.connected.elapsed(),
            stats: c.queue.stats(),
        })
    }

    /// How many clients are connected, for the server log.
    pub fn client_count(&self) -> usize {
        self.lock().clients.len()
    }

    /// The status level a client asked for.
    pub(super) fn set_level(&self, client: ClientId, level: Level) {
        if let Some(c) = self.lock().clients.get_mut(&client) {
            c.level = level;
        }
    }

    /// Logs a problem with a client's frame and, if it asked for status
    /// messages at `level`, tells it.
    pub(super) fn report(&self, client: ClientId, level: Level, error: &OpError) {
        let found = self
            .lock()
            .clients
            .get(&client)
            .map(|c| (c.name.clone(), c.level, Arc::clone(&c.queue)));
        let Some((name, asked, queue)) = found else {
            return;
        };
        let msg = error.to_string();
        eprintln!(
            "navtwin serve: client {} ({}): {}: {msg}",
            client,
            name,
            level.name()
        );
        if asked >= level && level != Level::None {
            queue.push(Outgoing::Text(protocol::status(level, &msg, error.id())));
        }
    }

    /// Sends a ready frame to a client (if it is still there).
    pub(super) fn reply(&self, client: ClientId, frame: String) {
        if let Some(queue) = self.queue_of(client) {
            queue.push(Outgoing::Text(frame));
        }
    }

    /// A client's queue.
    pub(super) fn queue_of(&self, client: ClientId) -> Option<Arc<ClientQueue>> {
        let st = self.lock();
        st.clients.get(&client).map(|c| Arc::clone(&c.queue))
    }

    /// One piece of a client's fragmented frame; the last one missing
    /// completes the frame, which is then carried out.
    pub(super) fn fragment(
        &self,
        client: ClientId,
        id: &Value,
        data: String,
        num: usize,
        total: usize,
    ) -> Result<(), OpError> {
        if total == 0 || num >= total || total > 1_000_000 {
            return Err(OpError::FragmentOutOfRange { num, total });
        }
        let complete = match self.lock().clients.get_mut(&client) {
            Some(c) => c.add_piece(id.to_string(), data, num, total)?,
            None => return Ok(()),
        };
        if let Some(pieces) = complete {
            let frame: String = pieces.into_iter().flatten().collect();
            self.handle(client, frame.as_bytes());
        }
        Ok(())
    }
}

impl Client {
    /// Keeps piece `num` of `total` of the frame `key`; all of its pieces
    /// once they are all there.
    fn add_piece(
        &mut self,
        key: String,
        data: String,
        num: usize,
        total: usize,
    ) -> Result<Option<Vec<Option<String>>>, OpError> {
        self.fragment_bytes += data.len();
        if self.fragment_bytes > MAX_FRAGMENTED {
            self.fragments.clear();
            self.fragment_bytes = 0;
            return Err(OpError::FragmentsTooLarge);
        }
        let entry = self
            .fragments
            .entry(key.clone())
            .or_insert_with(|| (total, vec![None; total]));
        if entry.0 != total {
            self.fragments.remove(&key);
            return Err(OpError::FragmentTotalChanged(key));
        }
        entry.1[num] = Some(data);
        if !entry.1.iter().all(Option::is_some) {
            return Ok(None);
        }
        let (_, pieces) = self.fragments.remove(&key).unwrap_or_default();
        let bytes: usize = pieces.iter().flatten().map(String::len).sum();
        self.fragment_bytes = self.fragment_bytes.saturating_sub(bytes);
        Ok(Some(pieces))
    }
}
