//! A rosbridge v2 *client*: the other end of the server, written on the
//! same message layer ([`crate::rosmsg`]). It keeps a connection to a
//! robot's `rosbridge_server` (or a served twin) on a small runtime of its
//! own, subscribes and advertises, and reconnects (re-subscribing) when the
//! link drops; what arrives is handed over with the local time it arrived,
//! and what the services send goes out in order.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio::sync::mpsc as async_mpsc;
use tokio_tungstenite::tungstenite::Message as Frame;

use crate::base::error::{Error, Result};
use crate::msg::Time;
use crate::rosmsg::convert::RosMessage;
use crate::rosmsg::{Flavor, json as rosjson, registry};

/// How long the first connection may take.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);
/// Waits between attempts to reconnect.
const RECONNECT_EVERY: Duration = Duration::from_millis(250);

/// What to subscribe to and advertise.
#[derive(Debug, Clone)]
pub struct ClientConfig {
    /// `ws://HOST:PORT/`.
    pub url: String,
    /// The server's dialect.
    pub flavor: Flavor,
    /// Topics to receive: (name, type).
    pub subscribe: Vec<(String, String)>,
    /// Topics to send: (name, type).
    pub advertise: Vec<(String, String)>,
}

/// Something that happened on the link.
#[derive(Debug)]
pub enum LinkEvent {
    /// A message on a subscribed topic, canonical, and when it arrived.
    Message {
        /// The topic as the server wrote it.
        topic: String,
        /// The message, normalised to its type's canonical value.
        value: Value,
        /// When it arrived here.
        at: Instant,
    },
    /// A frame that could not be read as its type (counted, not fatal).
    Unreadable {
        /// The topic.
        topic: String,
        /// Why.
        reason: String,
    },
    /// (Re)connected and subscribed.
    Connected,
    /// The connection was lost (a reconnect follows).
    Lost(String),
}

/// A connection kept to a rosbridge server.
pub struct BridgeClient {
    runtime: Option<tokio::runtime::Runtime>,
    outgoing: async_mpsc::UnboundedSender<String>,
    events: mpsc::Receiver<LinkEvent>,
    flavor: Flavor,
    next_id: u64,
}

impl BridgeClient {
    /// Connects to `config.url` (an error if that fails within 10 s),
    /// subscribes and advertises; keeps reconnecting afterwards.
    pub fn connect(config: ClientConfig) -> Result<BridgeClient> {
        let url = config.url.clone();
        let io = |e: std::io::Error| Error::Request(format!("{url}: {e}"));
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("navtwin-link")
            .enable_io()
            .enable_time()
            .build()
            .map_err(io)?;
        let (out_tx, out_rx) = async_mpsc::unbounded_channel();
        let (ev_tx, ev_rx) = mpsc::channel();
        let flavor = config.flavor;
        runtime.spawn(keep_linked(config, out_rx, ev_tx));
        let client = BridgeClient {
            runtime: Some(runtime),
            outgoing: out_tx,
            events: ev_rx,
            flavor,
            next_id: 0,
        };
        match client.events.recv_timeout(CONNECT_TIMEOUT) {
            Ok(LinkEvent::Connected) => Ok(client),
            Ok(LinkEvent::Lost(e)) => Err(Error::Request(format!(
                "cannot reach the robot at {url}: {e}"
            ))),
            _ => Err(Error::Request(format!(
                "cannot reach the robot at {url} within {} s",
                CONNECT_TIMEOUT.as_secs()
            ))),
        }
    }

    /// The next event, waiting at most `timeout`.
    pub fn next_event(&self, timeout: Duration) -> Option<LinkEvent> {
        self.events.recv_timeout(timeout).ok()
    }

    /// Publishes a Rust message on `topic`, stamped frames in the server's
    /// flavour.
    pub fn publish<T: RosMessage>(&mut self, topic: &str, msg: &T) {
        let mut value = crate::rosmsg::convert::to_value(msg);
        if let Some(def) = registry().message(T::TYPE) {
            rosjson::render(registry(), def, &mut value, self.flavor, 0);
        }
        self.next_id += 1;
        let frame = json!({"op": "publish", "id": format!("publish:{topic}:{}", self.next_id), "topic": topic, "msg": value});
        let _ = self.outgoing.send(frame.to_string());
    }
}

impl Drop for BridgeClient {
    /// Closes the link with a close frame: the link task sees its queue
    /// end, closes the socket and returns.
    fn drop(&mut self) {
        let (closed, _) = async_mpsc::unbounded_channel();
        drop(std::mem::replace(&mut self.outgoing, closed));
        if let Some(rt) = self.runtime.take() {
            std::thread::sleep(Duration::from_millis(50));
            rt.shutdown_timeout(Duration::from_millis(500));
        }
    }
}

/// Connects, subscribes, forwards; on a lost link, tries again until the
/// client is dropped.
async fn keep_linked(
    config: ClientConfig,
    mut outgoing: async_mpsc::UnboundedReceiver<String>,
    events: mpsc::Sender<LinkEvent>,
) {
    let types: Vec<(String, &'static crate::rosmsg::schema::MessageDef)> = config
        .subscribe
        .iter()
        .filter_map(|(t, ty)| registry().message(ty).map(|d| (t.clone(), d)))
        .collect();
    loop {
        let reason = match tokio_tungstenite::connect_async(config.url.as_str()).await {
            Ok((ws, _)) => {
                let (mut sink, mut stream) = ws.split();
                let mut failed = None;
                for frame in setup(&config) {
                    if let Err(e) = sink.send(Frame::text(frame.to_string())).await {
                        failed = Some(e.to_string());
                        break;
                    }
                }
                if let Some(e) = failed {
                    e
                } else {
                    if events.send(LinkEvent::Connected).is_err() {
                        return;
                    }
                    loop {
                        tokio::select! {
                            frame = stream.next() => match frame {
                                Some(Ok(Frame::Text(t))) => {
                                    if !forward(t.as_bytes(), &types, &events) {
                                        return;
                                    }
                                }
                                Some(Ok(Frame::Binary(b))) => {
                                    if !forward(&b, &types, &events) {
                                        return;
                                    }
                                }
                                Some(Ok(Frame::Close(_))) | None => break "the server closed the link".to_string(),
                                Some(Err(e)) => break e.to_string(),
                                Some(Ok(_)) => {}
                            },
                            out = outgoing.recv() => match out {
                                Some(text) => {
                                    if let Err(e) = sink.send(Frame::text(text)).await {
                                        break e.to_string();
                                    }
                                }
                                None => {
                                    let _ = sink.close().await;
                                    return;
                                }
                            },
                        }
                    }
                }
            }
            Err(e) => e.to_string(),
        };
        if events.send(LinkEvent::Lost(reason)).is_err() {
            return;
        }
        tokio::time::sleep(RECONNECT_EVERY).await;
        // Commands queued while the link was down are stale: drop them.
        while outgoing.try_recv().is_ok() {}
    }
}

/// The frames that subscribe and advertise, sent on each (re)connection.
fn setup(config: &ClientConfig) -> Vec<Value> {
    let mut frames = Vec::new();
    for (i, (topic, ty)) in config.subscribe.iter().enumerate() {
        frames.push(
            json!({"op": "subscribe", "id": format!("subscribe:{topic}:{i}"),
            "topic": topic, "type": config.flavor.type_name(ty), "queue_length": 0}),
        );
    }
    for (topic, ty) in &config.advertise {
        frames.push(
            json!({"op": "advertise", "id": format!("advertise:{topic}"),
            "topic": topic, "type": config.flavor.type_name(ty)}),
        );
    }
    frames
}

/// Hands a publish frame over as its type's canonical value; false when
/// the receiving side has gone.
fn forward(
    frame: &[u8],
    types: &[(String, &'static crate::rosmsg::schema::MessageDef)],
    events: &mpsc::Sender<LinkEvent>,
) -> bool {
    let at = Instant::now();
    let Ok(v) = serde_json::from_slice::<Value>(frame) else {
        return true;
    };
    if v.get("op").and_then(Value::as_str) != Some("publish") {
        return true;
    }
    let topic = v.get("topic").and_then(Value::as_str).unwrap_or("");
    let Some((_, def)) = types.iter().find(|(t, _)| t == topic) else {
        return true;
    };
    let msg = v.get("msg").unwrap_or(&Value::Null);
    let event = match rosjson::normalize(registry(), def, msg, Time::default()) {
        Ok(value) => LinkEvent::Message {
            topic: topic.to_string(),
            value,
            at,
        },
        Err(e) => LinkEvent::Unreadable {
            topic: topic.to_string(),
            reason: e.to_string(),
        },
    };
    events.send(event).is_ok()
}
