//! The meeting point of the twin and its clients: topics (who publishes,
//! who subscribes, the last latched message), services (rosapi, the twin's,
//! or a client's), and each client's send queue. The twin publishes here
//! without waiting; a client's operations are carried out here and answered
//! through its queue. Nothing here touches a socket.

use std::collections::{BTreeSet, HashMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use serde_json::Value;
use tokio::sync::oneshot;

use crate::edges::bridge::names::{BRIDGE_NODE, canonical};
use crate::edges::bridge::payload::Payload;
use crate::edges::bridge::protocol::{self, ClientOp, Level, SubscribeOptions};
use crate::edges::bridge::queue::{ClientQueue, Outgoing, QueueStats};
use crate::edges::bridge::rosapi;
use crate::msg::Time;
use crate::rosmsg::schema::{MessageDef, ServiceDef};
use crate::rosmsg::{Flavor, json, registry};

/// A connected client's number.
pub type ClientId = u64;

/// How long a call to the twin or to a client's service may take.
const CALL_TIMEOUT: Duration = Duration::from_secs(10);

/// The largest fragmented frame a client may send, bytes.
const MAX_FRAGMENTED: usize = 64 << 20;

/// What the hub needs to know of the server it is part of.
#[derive(Debug, Clone)]
pub struct HubConfig {
    /// JSON and type-name dialect.
    pub flavor: Flavor,
    /// Messages a client may have waiting.
    pub queue_capacity: usize,
}

/// What a client sent that the twin itself must act on.
pub enum TwinRequest {
    /// A message on a topic the twin subscribes to (canonical value).
    Message {
        /// The topic (canonical name).
        topic: String,
        /// The message.
        value: Value,
    },
    /// A call of one of the twin's services (canonical request).
    Call {
        /// The service (canonical name).
        service: String,
        /// The request.
        request: Value,
        /// Where the answer goes: the response's canonical value, or why not.
        reply: oneshot::Sender<Result<Value, String>>,
    },
}

/// Who offers a service.
#[derive(Debug, Clone, PartialEq)]
enum Provider {
    Rosapi,
    Twin,
    Client(ClientId),
}

struct ServiceEntry {
    def: &'static ServiceDef,
    provider: Provider,
    node: String,
}

/// One client's subscriptions to one topic. rosbridge sends a client each
/// message once however many times it subscribed, with the lowest throttle,
/// the smallest fragment size, the longest queue and the strongest
/// compression among them.
struct Subscription {
    client: ClientId,
    ids: Vec<(Option<Value>, SubscribeOptions)>,
    topic: String,
    options: SubscribeOptions,
    last_sent: Option<Instant>,
    pending: VecDeque<Arc<Payload>>,
}

struct Topic {
    def: &'static MessageDef,
    latched: bool,
    last: Option<Arc<Payload>>,
    twin_node: Option<String>,
    twin_subscriber: Option<String>,
    client_publishers: BTreeSet<ClientId>,
    subscriptions: Vec<Subscription>,
    seq: u32,
}

impl Topic {
    fn new(def: &'static MessageDef) -> Topic {
        Topic {
            def,
            latched: false,
            last: None,
            twin_node: None,
            twin_subscriber: None,
            client_publishers: BTreeSet::new(),
            subscriptions: Vec::new(),
            seq: 0,
        }
    }
}

struct Client {
    queue: Arc<ClientQueue>,
    name: String,
    level: Level,
    fragments: HashMap<String, (usize, Vec<Option<String>>)>,
    fragment_bytes: usize,
    connected: Instant,
}

struct PendingCall {
    caller: ClientId,
    id: Option<Value>,
    service: String,
    def: &'static ServiceDef,
}

#[derive(Default)]
struct State {
    topics: HashMap<String, Topic>,
    services: HashMap<String, ServiceEntry>,
    clients: HashMap<ClientId, Client>,
    calls: HashMap<String, PendingCall>,
    next_call: u64,
}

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

/// The shared state of one rosbridge server.
pub struct Hub {
    config: HubConfig,
    state: Mutex<State>,
    now_ns: AtomicU64,
    next_client: AtomicU64,
    twin: Mutex<Option<std::sync::mpsc::Sender<TwinRequest>>>,
    runtime: Mutex<Option<tokio::runtime::Handle>>,
}

impl Hub {
    /// An empty hub with rosapi's services.
    pub fn new(config: HubConfig) -> Arc<Hub> {
        let hub = Hub {
            config,
            state: Mutex::new(State::default()),
            now_ns: AtomicU64::new(0),
            next_client: AtomicU64::new(1),
            twin: Mutex::new(None),
            runtime: Mutex::new(None),
        };
        {
            let mut st = hub.lock();
            for s in rosapi::SERVICES {
                if let Some(def) = registry().service(s.ty) {
                    st.services.insert(
                        canonical(s.name),
                        ServiceEntry {
                            def,
                            provider: Provider::Rosapi,
                            node: rosapi::NODE.to_string(),
                        },
                    );
                }
            }
        }
        Arc::new(hub)
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The hub's dialect.
    pub fn flavor(&self) -> Flavor {
        self.config.flavor
    }

    /// Sets the clock that `"now"`, missing stamps and `get_time` read.
    pub fn set_time(&self, now: Time) {
        self.now_ns.store(now.nanos(), Ordering::Relaxed);
    }

    /// The clock.
    pub fn now(&self) -> Time {
        Time::from_nanos(self.now_ns.load(Ordering::Relaxed))
    }

    /// Where client messages and calls for the twin go.
    pub fn connect_twin(&self, to: std::sync::mpsc::Sender<TwinRequest>) {
        *self.twin.lock().unwrap_or_else(|e| e.into_inner()) = Some(to);
    }

    /// The runtime that waits for answers to forwarded calls.
    pub fn set_runtime(&self, handle: tokio::runtime::Handle) {
        *self.runtime.lock().unwrap_or_else(|e| e.into_inner()) = Some(handle);
    }

    /// Declares a topic the twin publishes (its node named for rosapi);
    /// a latched topic replays its last message to every new subscriber.
    pub fn advertise(
        &self,
        topic: &str,
        ty: &str,
        latched: bool,
        node: &str,
    ) -> Result<(), String> {
        let def = registry()
            .message(ty)
            .ok_or_else(|| format!("{ty} is not a vendored type"))?;
        let mut st = self.lock();
        let t = st
            .topics
            .entry(canonical(topic))
            .or_insert_with(|| Topic::new(def));
        t.latched |= latched;
        t.twin_node = Some(node.to_string());
        Ok(())
    }

    /// Declares a topic the twin subscribes to: clients' messages on it
    /// become [`TwinRequest::Message`]s.
    pub fn subscribe_twin(&self, topic: &str, ty: &str, node: &str) -> Result<(), String> {
        let def = registry()
            .message(ty)
            .ok_or_else(|| format!("{ty} is not a vendored type"))?;
        let mut st = self.lock();
        let t = st
            .topics
            .entry(canonical(topic))
            .or_insert_with(|| Topic::new(def));
        t.twin_subscriber = Some(node.to_string());
        Ok(())
    }

    /// Declares one of the twin's services.
    pub fn advertise_twin_service(
        &self,
        service: &str,
        ty: &str,
        node: &str,
    ) -> Result<(), String> {
        let def = registry()
            .service(ty)
            .ok_or_else(|| format!("{ty} is not a vendored service type"))?;
        self.lock().services.insert(
            canonical(service),
            ServiceEntry {
                def,
                provider: Provider::Twin,
                node: node.to_string(),
            },
        );
        Ok(())
    }

    /// Whether anyone would see a message on `topic` now (subscribed, or
    /// latched for later): the twin skips building messages no one reads.
    pub fn wants(&self, topic: &str) -> bool {
        let st = self.lock();
        st.topics
            .get(topic)
            .is_some_and(|t| t.latched || !t.subscriptions.is_empty())
    }

    /// The twin publishes a Rust message on `topic` (canonical name).
    pub fn publish<T: crate::rosmsg::convert::RosMessage + Send + Sync + 'static>(
        &self,
        topic: &str,
        msg: T,
    ) {
        let now = self.now();
        let mut st = self.lock();
        let State {
            topics, clients, ..
        } = &mut *st;
        let Some(t) = topics.get_mut(topic) else {
            return;
        };
        if !t.latched && t.subscriptions.is_empty() {
            t.seq = t.seq.wrapping_add(1);
            return;
        }
        t.seq = t.seq.wrapping_add(1);
        if let Some(p) = Payload::from_message(msg, t.seq, now) {
            deliver(t, Arc::new(p), clients, Instant::now());
        }
    }

    /// A new client; its frames go to its queue.
    pub fn connect(&self, name: &str) -> (ClientId, Arc<ClientQueue>) {
        let id = self.next_client.fetch_add(1, Ordering::Relaxed);
        let queue = ClientQueue::new(self.config.queue_capacity);
        self.lock().clients.insert(
            id,
            Client {
                queue: Arc::clone(&queue),
                name: name.to_string(),
                level: Level::None,
                fragments: HashMap::new(),
                fragment_bytes: 0,
                connected: Instant::now(),
            },
        );
        (id, queue)
    }

    /// A client left: its subscriptions, topics and services go with it.
    pub fn disconnect(&self, client: ClientId) -> Option<Departure> {
        let mut st = self.lock();
        let c = st.clients.remove(&client)?;
        c.queue.close();
        for t in st.topics.values_mut() {
            t.subscriptions.retain(|s| s.client != client);
            t.client_publishers.remove(&client);
        }
        st.topics.retain(|_, t| {
            t.twin_node.is_some()
                || t.twin_subscriber.is_some()
                || !t.client_publishers.is_empty()
                || !t.subscriptions.is_empty()
        });
        st.services
            .retain(|_, s| s.provider != Provider::Client(client));
        st.calls.retain(|_, c| c.caller != client);
        Some(Departure {
            name: c.name,
            stayed: c.connected.elapsed(),
            stats: c.queue.stats(),
        })
    }

    /// Every client's name, for the server log.
    pub fn client_count(&self) -> usize {
        self.lock().clients.len()
    }

    /// Sends messages that waited out their subscription's throttle (call
    /// every few milliseconds).
    pub fn flush_throttled(&self) {
        let mut st = self.lock();
        let State {
            topics, clients, ..
        } = &mut *st;
        let now = Instant::now();
        for t in topics.values_mut() {
            for s in &mut t.subscriptions {
                if s.pending.is_empty() || !s.due(now) {
                    continue;
                }
                if let (Some(p), Some(c)) = (s.pending.pop_front(), clients.get(&s.client)) {
                    s.last_sent = Some(now);
                    c.queue.push(s.outgoing(p));
                }
            }
        }
    }

    /// Carries out one frame from `client` (text or binary, both JSON).
    pub fn handle(&self, client: ClientId, frame: &[u8]) {
        let parsed = std::str::from_utf8(frame)
            .map_err(|_| "a frame that is not UTF-8 JSON".to_string())
            .and_then(|text| {
                serde_json::from_str::<Value>(text)
                    .map_err(|e| format!("a frame that is not JSON: {e}"))
            })
            .and_then(|v| {
                if v.is_object() {
                    Ok(v)
                } else {
                    Err("a frame must be a JSON object".to_string())
                }
            });
        let value = match parsed {
            Ok(v) => v,
            Err(e) => return self.report(client, Level::Error, &e, None),
        };
        match protocol::parse(&value) {
            Ok(op) => self.dispatch(client, op),
            Err(e) => self.report(client, Level::Error, &e.message, e.id.as_ref()),
        }
    }

    /// Logs a problem with a client's frame and, if it asked for status
    /// messages at `level`, tells it.
    fn report(&self, client: ClientId, level: Level, msg: &str, id: Option<&Value>) {
        let st = self.lock();
        let Some(c) = st.clients.get(&client) else {
            return;
        };
        eprintln!(
            "navtwin serve: client {} ({}): {}: {msg}",
            client,
            c.name,
            level.name()
        );
        if c.level >= level && level != Level::None {
            c.queue
                .push(Outgoing::Text(protocol::status(level, msg, id)));
        }
    }

    fn reply(&self, client: ClientId, frame: String) {
        if let Some(c) = self.lock().clients.get(&client) {
            c.queue.push(Outgoing::Text(frame));
        }
    }

    fn dispatch(&self, client: ClientId, op: ClientOp) {
        let result = match op {
            ClientOp::Advertise { topic, ty, .. } => self.client_advertise(client, &topic, &ty),
            ClientOp::Unadvertise { topic, .. } => {
                if let Some(t) = self.lock().topics.get_mut(&canonical(&topic)) {
                    t.client_publishers.remove(&client);
                }
                Ok(())
            }
            ClientOp::Publish { topic, msg, ty, .. } => {
                self.client_publish(client, &topic, &msg, ty.as_deref())
            }
            ClientOp::Subscribe {
                id,
                topic,
                ty,
                options,
            } => self.client_subscribe(client, id, &topic, ty.as_deref(), options),
            ClientOp::Unsubscribe { id, topic } => {
                if let Some(t) = self.lock().topics.get_mut(&canonical(&topic)) {
                    for s in t.subscriptions.iter_mut().filter(|s| s.client == client) {
                        s.ids.retain(|(sid, _)| id.is_some() && *sid != id);
                        s.merge();
                    }
                    t.subscriptions.retain(|s| !s.ids.is_empty());
                }
                Ok(())
            }
            ClientOp::CallService { id, service, args } => {
                self.call(client, id, &service, args);
                Ok(())
            }
            ClientOp::ServiceResponse { id, result, values } => {
                self.provider_answer(id, result, values)
            }
            ClientOp::AdvertiseService { service, ty } => {
                let def = registry().service(&ty);
                let mut st = self.lock();
                match (def, st.services.get(&canonical(&service))) {
                    (None, _) => Err(format!("advertise_service {service}: unknown type {ty}")),
                    (_, Some(e)) if e.provider != Provider::Client(client) => Err(format!(
                        "advertise_service {service}: already provided by {}",
                        e.node
                    )),
                    (Some(def), _) => {
                        st.services.insert(
                            canonical(&service),
                            ServiceEntry {
                                def,
                                provider: Provider::Client(client),
                                node: BRIDGE_NODE.to_string(),
                            },
                        );
                        Ok(())
                    }
                }
            }
            ClientOp::UnadvertiseService { service } => {
                let mut st = self.lock();
                let key = canonical(&service);
                if st
                    .services
                    .get(&key)
                    .is_some_and(|e| e.provider == Provider::Client(client))
                {
                    st.services.remove(&key);
                }
                Ok(())
            }
            ClientOp::SetLevel { level, .. } => {
                if let Some(c) = self.lock().clients.get_mut(&client) {
                    c.level = level;
                }
                Ok(())
            }
            ClientOp::Fragment {
                id,
                data,
                num,
                total,
            } => self.fragment(client, &id, data, num, total),
        };
        if let Err(e) = result {
            self.report(client, Level::Error, &e, None);
        }
    }

    fn client_advertise(&self, client: ClientId, topic: &str, ty: &str) -> Result<(), String> {
        let def = registry()
            .message(ty)
            .ok_or_else(|| format!("advertise {topic}: unknown type {ty}"))?;
        let mut st = self.lock();
        let t = st
            .topics
            .entry(canonical(topic))
            .or_insert_with(|| Topic::new(def));
        if t.def.name != def.name {
            return Err(format!(
                "advertise {topic}: the topic has type {}, not {ty}",
                self.config.flavor.type_name(&t.def.name)
            ));
        }
        t.client_publishers.insert(client);
        Ok(())
    }

    fn client_publish(
        &self,
        client: ClientId,
        topic: &str,
        msg: &Value,
        ty: Option<&str>,
    ) -> Result<(), String> {
        let key = canonical(topic);
        let now = self.now();
        let mut st = self.lock();
        let State {
            topics, clients, ..
        } = &mut *st;
        let t = match (topics.get_mut(&key), ty) {
            (Some(t), _) => t,
            (None, Some(ty)) => {
                let def = registry()
                    .message(ty)
                    .ok_or_else(|| format!("publish {topic}: unknown type {ty}"))?;
                topics.entry(key.clone()).or_insert_with(|| Topic::new(def))
            }
            (None, None) => {
                return Err(format!(
                    "publish {topic}: unknown topic; advertise it with its type first"
                ));
            }
        };
        if let Some(ty) = ty
            && registry().message(ty).map(|d| &d.name) != Some(&t.def.name)
        {
            return Err(format!(
                "publish {topic}: the topic has type {}, not {ty}",
                self.config.flavor.type_name(&t.def.name)
            ));
        }
        let value = json::normalize(registry(), t.def, msg, now)
            .map_err(|e| format!("publish {topic}: {e}"))?;
        // A publish without an advertise advertises (rosbridge does too).
        t.client_publishers.insert(client);
        t.seq = t.seq.wrapping_add(1);
        let payload = Arc::new(Payload::from_value(t.def, value.clone(), t.seq, now));
        deliver(t, payload, clients, Instant::now());
        if t.twin_subscriber.is_some() {
            drop(st);
            self.to_twin(TwinRequest::Message { topic: key, value })
                .map_err(|e| format!("publish {topic}: {e}"))?;
        }
        Ok(())
    }

    fn to_twin(&self, request: TwinRequest) -> Result<(), String> {
        let twin = self.twin.lock().unwrap_or_else(|e| e.into_inner());
        twin.as_ref()
            .ok_or_else(|| "the twin is not running".to_string())?
            .send(request)
            .map_err(|_| "the twin has stopped".to_string())
    }

    fn client_subscribe(
        &self,
        client: ClientId,
        id: Option<Value>,
        topic: &str,
        ty: Option<&str>,
        options: SubscribeOptions,
    ) -> Result<(), String> {
        let key = canonical(topic);
        let mut st = self.lock();
        let State {
            topics, clients, ..
        } = &mut *st;
        let t = match (topics.get_mut(&key), ty) {
            (Some(t), _) => t,
            (None, Some(ty)) => {
                let def = registry()
                    .message(ty)
                    .ok_or_else(|| format!("subscribe {topic}: unknown type {ty}"))?;
                topics.entry(key.clone()).or_insert_with(|| Topic::new(def))
            }
            (None, None) => {
                return Err(format!(
                    "subscribe {topic}: unknown topic, and no type given"
                ));
            }
        };
        if let Some(ty) = ty
            && registry().message(ty).map(|d| &d.name) != Some(&t.def.name)
        {
            return Err(format!(
                "subscribe {topic}: the topic has type {}, not {ty}",
                self.config.flavor.type_name(&t.def.name)
            ));
        }
        let latched = t.last.clone();
        let sub = match t.subscriptions.iter_mut().position(|s| s.client == client) {
            Some(i) => &mut t.subscriptions[i],
            None => {
                t.subscriptions.push(Subscription {
                    client,
                    ids: Vec::new(),
                    topic: topic.to_string(),
                    options: options.clone(),
                    last_sent: None,
                    pending: VecDeque::new(),
                });
                let last = t.subscriptions.len() - 1;
                &mut t.subscriptions[last]
            }
        };
        // Subscribing again with an id already in use replaces it.
        sub.ids.retain(|(sid, _)| sid.is_none() || *sid != id);
        sub.ids.push((id, options));
        sub.merge();
        if let (Some(last), Some(c)) = (latched, clients.get(&client)) {
            sub.last_sent = Some(Instant::now());
            c.queue.push(sub.outgoing(last));
        }
        Ok(())
    }

    fn fragment(
        &self,
        client: ClientId,
        id: &Value,
        data: String,
        num: usize,
        total: usize,
    ) -> Result<(), String> {
        if total == 0 || num >= total || total > 1_000_000 {
            return Err(format!("fragment {num} of {total}: out of range"));
        }
        let key = id.to_string();
        let complete = {
            let mut st = self.lock();
            let Some(c) = st.clients.get_mut(&client) else {
                return Ok(());
            };
            c.fragment_bytes += data.len();
            if c.fragment_bytes > MAX_FRAGMENTED {
                c.fragments.clear();
                c.fragment_bytes = 0;
                return Err("fragmented frames beyond 64 MiB: dropped".into());
            }
            let entry = c
                .fragments
                .entry(key.clone())
                .or_insert_with(|| (total, vec![None; total]));
            if entry.0 != total {
                c.fragments.remove(&key);
                return Err(format!("fragment {key}: the total changed"));
            }
            entry.1[num] = Some(data);
            if entry.1.iter().all(Option::is_some) {
                let (_, parts) = c.fragments.remove(&key).unwrap_or_default();
                let joined: String = parts.into_iter().flatten().collect();
                c.fragment_bytes = c.fragment_bytes.saturating_sub(joined.len());
                Some(joined)
            } else {
                None
            }
        };
        if let Some(frame) = complete {
            self.handle(client, frame.as_bytes());
        }
        Ok(())
    }

    /// A client calls a service; the answer goes to its queue.
    fn call(&self, client: ClientId, id: Option<Value>, service: &str, args: Value) {
        let key = canonical(service);
        let fail = |msg: String| {
            self.reply(
                client,
                protocol::service_response(service, id.as_ref(), false, Value::String(msg)),
            )
        };
        let found = self
            .lock()
            .services
            .get(&key)
            .map(|e| (e.def, e.provider.clone()));
        let Some((def, provider)) = found else {
            return fail(format!("service {key} does not exist"));
        };
        let args = match args {
            Value::Array(list) => Value::Object(
                def.request
                    .fields
                    .iter()
                    .zip(list)
                    .map(|(f, v)| (f.name.clone(), v))
                    .collect(),
            ),
            other => other,
        };
        let request = match json::normalize(registry(), &def.request, &args, self.now()) {
            Ok(r) => r,
            Err(e) => return fail(format!("{key}: bad arguments: {e}")),
        };
        match provider {
            Provider::Rosapi => {
                let answer = rosapi::answer(self, &key, &request).map_err(|e| e.to_string());
                self.respond(client, id.as_ref(), service, def, answer);
            }
            Provider::Twin => {
                let (tx, rx) = oneshot::channel();
                let sent = self.to_twin(TwinRequest::Call {
                    service: key.clone(),
                    request,
                    reply: tx,
                });
                if let Err(e) = sent {
                    return fail(format!("{key}: {e}"));
                }
                self.await_answer(client, id, service.to_string(), def, rx);
            }
            Provider::Client(provider) => {
                let mut st = self.lock();
                st.next_call += 1;
                let call_id = format!("service_request:{key}:{}", st.next_call);
                st.calls.insert(
                    call_id.clone(),
                    PendingCall {
                        caller: client,
                        id,
                        service: service.to_string(),
                        def,
                    },
                );
                if let Some(p) = st.clients.get(&provider) {
                    p.queue.push(Outgoing::Text(protocol::call_service(
                        &key, &call_id, &request,
                    )));
                }
            }
        }
    }

    fn await_answer(
        self: &Hub,
        client: ClientId,
        id: Option<Value>,
        service: String,
        def: &'static ServiceDef,
        rx: oneshot::Receiver<Result<Value, String>>,
    ) {
        let Some(rt) = self
            .runtime
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
        else {
            return;
        };
        let queue = {
            let st = self.lock();
            match st.clients.get(&client) {
                Some(c) => Arc::clone(&c.queue),
                None => return,
            }
        };
        let flavor = self.config.flavor;
        rt.spawn(async move {
            let answer = match tokio::time::timeout(CALL_TIMEOUT, rx).await {
                Ok(Ok(a)) => a,
                Ok(Err(_)) => Err("the twin stopped before answering".to_string()),
                Err(_) => Err("the twin did not answer within 10 s".to_string()),
            };
            queue.push(Outgoing::Text(response_frame(
                &service,
                id.as_ref(),
                def,
                answer,
                flavor,
            )));
        });
    }

    fn respond(
        &self,
        client: ClientId,
        id: Option<&Value>,
        service: &str,
        def: &ServiceDef,
        answer: Result<Value, String>,
    ) {
        self.reply(
            client,
            response_frame(service, id, def, answer, self.config.flavor),
        );
    }

    fn provider_answer(
        &self,
        id: Option<Value>,
        result: bool,
        values: Value,
    ) -> Result<(), String> {
        let key = id
            .as_ref()
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string();
        let pending = self.lock().calls.remove(&key);
        let Some(call) = pending else {
            return Err(format!("service_response {key}: no such call"));
        };
        let answer = if result {
            json::normalize(registry(), &call.def.response, &values, self.now())
                .map_err(|e| format!("the provider's response does not fit: {e}"))
        } else {
            Err(values.as_str().unwrap_or("the service failed").to_string())
        };
        self.respond(
            call.caller,
            call.id.as_ref(),
            &call.service,
            call.def,
            answer,
        );
        Ok(())
    }
}

impl rosapi::Graph for Hub {
    fn flavor(&self) -> Flavor {
        Hub::flavor(self)
    }

    fn now(&self) -> Time {
        Hub::now(self)
    }

    fn topics(&self) -> Vec<rosapi::TopicInfo> {
        let mut list: Vec<rosapi::TopicInfo> = {
            let st = self.lock();
            st.topics
                .iter()
                .filter(|(_, t)| {
                    t.twin_node.is_some()
                        || t.twin_subscriber.is_some()
                        || !t.client_publishers.is_empty()
                        || !t.subscriptions.is_empty()
                })
                .map(|(name, t)| {
                    let mut publishers: Vec<String> = t.twin_node.iter().cloned().collect();
                    let mut subscribers: Vec<String> = t.twin_subscriber.iter().cloned().collect();
                    if !t.client_publishers.is_empty() {
                        publishers.push(BRIDGE_NODE.to_string());
                    }
                    if !t.subscriptions.is_empty() {
                        subscribers.push(BRIDGE_NODE.to_string());
                    }
                    rosapi::TopicInfo {
                        name: name.clone(),
                        def: t.def,
                        publishers,
                        subscribers,
                    }
                })
                .collect()
        };
        list.sort_by(|a, b| a.name.cmp(&b.name));
        list
    }

    fn services(&self) -> Vec<rosapi::ServiceInfo> {
        let mut list: Vec<rosapi::ServiceInfo> = {
            let st = self.lock();
            st.services
                .iter()
                .map(|(name, s)| rosapi::ServiceInfo {
                    name: name.clone(),
                    def: s.def,
                    node: s.node.clone(),
                })
                .collect()
        };
        list.sort_by(|a, b| a.name.cmp(&b.name));
        list
    }
}

/// A service answer as a frame: values rendered in the flavour on success,
/// the reason on failure.
fn response_frame(
    service: &str,
    id: Option<&Value>,
    def: &ServiceDef,
    answer: Result<Value, String>,
    flavor: Flavor,
) -> String {
    match answer {
        Ok(mut values) => {
            json::render(registry(), &def.response, &mut values, flavor, 0);
            protocol::service_response(service, id, true, values)
        }
        Err(e) => protocol::service_response(service, id, false, Value::String(e)),
    }
}

impl Subscription {
    /// The options that serve every one of the client's subscriptions.
    fn merge(&mut self) {
        use crate::edges::bridge::protocol::Compression;
        let strength = |c: Compression| match c {
            Compression::None => 0,
            Compression::Cbor => 1,
            Compression::CborRaw => 2,
        };
        let all = || self.ids.iter().map(|(_, o)| o);
        self.options = SubscribeOptions {
            throttle_ms: all().map(|o| o.throttle_ms).min().unwrap_or(0),
            queue_length: all().map(|o| o.queue_length).max().unwrap_or(0),
            fragment_size: all().filter_map(|o| o.fragment_size).min(),
            compression: all()
                .map(|o| o.compression)
                .max_by_key(|c| strength(*c))
                .unwrap_or_default(),
        };
    }

    fn due(&self, now: Instant) -> bool {
        self.last_sent.is_none_or(|t| {
            now.duration_since(t) >= Duration::from_millis(self.options.throttle_ms)
        })
    }

    fn outgoing(&self, payload: Arc<Payload>) -> Outgoing {
        Outgoing::Publish {
            payload,
            topic: self.topic.clone(),
            compression: self.options.compression,
            fragment_size: self.options.fragment_size,
        }
    }
}

/// Hands a message to each subscription of `t`, as its throttle and queue
/// allow, and keeps it if the topic is latched.
fn deliver(
    t: &mut Topic,
    payload: Arc<Payload>,
    clients: &HashMap<ClientId, Client>,
    now: Instant,
) {
    if t.latched {
        t.last = Some(Arc::clone(&payload));
    }
    for s in &mut t.subscriptions {
        let Some(c) = clients.get(&s.client) else {
            continue;
        };
        if s.options.throttle_ms == 0 || (s.due(now) && s.pending.is_empty()) {
            s.last_sent = Some(now);
            c.queue.push(s.outgoing(Arc::clone(&payload)));
        } else if s.options.queue_length > 0 {
            if s.pending.len() >= s.options.queue_length {
                s.pending.pop_front();
            }
            s.pending.push_back(Arc::clone(&payload));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn hub() -> Arc<Hub> {
        let hub = Hub::new(HubConfig {
            flavor: Flavor::Ros2,
            queue_capacity: 64,
        });
        hub.advertise("/odom", "nav_msgs/msg/Odometry", false, "/navtwin")
            .unwrap();
        hub.advertise("map", "nav_msgs/msg/OccupancyGrid", true, "/navtwin")
            .unwrap();
        hub.subscribe_twin("/cmd_vel", "geometry_msgs/msg/Twist", "/navtwin")
            .unwrap();
        hub.advertise_twin_service("/navtwin/set_auto_mode", "std_srvs/srv/SetBool", "/navtwin")
            .unwrap();
        hub.set_time(Time::from_nanos(12_345_000_000));
        hub
    }

    /// Every frame waiting in `queue`: texts whole, messages by topic.
    fn waiting(queue: &ClientQueue) -> Vec<String> {
        let items = tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap()
            .block_on(queue.take());
        texts(items)
    }

    /// The frames left in `queue`, which is closed.
    fn drain(queue: &ClientQueue) -> Vec<String> {
        queue.close();
        waiting(queue)
    }

    fn texts(items: Vec<Outgoing>) -> Vec<String> {
        items
            .into_iter()
            .map(|i| match i {
                Outgoing::Text(t) => t,
                Outgoing::Publish { topic, .. } => format!("publish {topic}"),
            })
            .collect()
    }

    #[test]
    fn the_twins_registrations_name_what_is_wrong() {
        let hub = hub();
        let texts = [
            hub.advertise("/x", "foo/msg/Bar", false, "/n")
                .unwrap_err()
                .to_string(),
            hub.subscribe_twin("/x", "foo/Bar", "/n")
                .unwrap_err()
                .to_string(),
            hub.advertise_twin_service("/s", "foo/srv/Baz", "/n")
                .unwrap_err()
                .to_string(),
        ];
        assert_eq!(
            texts,
            [
                "foo/msg/Bar is not a vendored type",
                "foo/Bar is not a vendored type",
                "foo/srv/Baz is not a vendored service type",
            ]
        );
    }

    /// What two clients see of a scripted session (a provider and a caller),
    /// every frame as text: the status and service texts are pinned.
    #[test]
    fn a_scripted_session_answers_as_it_always_has() {
        let hub = hub();
        let (a, qa) = hub.connect("a");
        let (b, qb) = hub.connect("b");
        let frames_a = [
            r#"{"op":"set_level","level":"error"}"#,
            "not json",
            r#"[1,2]"#,
            r#"{"op":"dance","id":"d1"}"#,
            r#"{"op":"subscribe","id":"s0"}"#,
            r#"{"op":"advertise","topic":"/odom","type":"std_msgs/msg/String"}"#,
            r#"{"op":"advertise","topic":"/chat","type":"foo/msg/Nope"}"#,
            r#"{"op":"advertise","topic":"chat","type":"std_msgs/String"}"#,
            r#"{"op":"publish","topic":"/nowhere","msg":{}}"#,
            r#"{"op":"publish","topic":"/nowhere","type":"foo/Nope","msg":{}}"#,
            r#"{"op":"publish","topic":"/odom","type":"std_msgs/String","msg":{}}"#,
            r#"{"op":"publish","topic":"/cmd_vel","msg":{"linear":{"x":"fast"}}}"#,
            r#"{"op":"publish","topic":"/cmd_vel","msg":{"linear":{"x":0.1}}}"#,
            r#"{"op":"subscribe","topic":"/nothing"}"#,
            r#"{"op":"subscribe","topic":"/nothing","type":"foo/Nope"}"#,
            r#"{"op":"subscribe","topic":"/odom","type":"std_msgs/String"}"#,
            r#"{"op":"subscribe","id":"m1","topic":"/map"}"#,
            r#"{"op":"fragment","id":"f","data":"x","num":3,"total":2}"#,
            r#"{"op":"fragment","id":"f","data":"{\"op\":","num":0,"total":2}"#,
            r#"{"op":"fragment","id":"f","data":"x","num":1,"total":3}"#,
            r#"{"op":"fragment","id":"g","data":"{\"op\":\"call_service\",","num":0,"total":2}"#,
            r#"{"op":"fragment","id":"g","data":"\"service\":\"/rosapi/get_time\",\"id\":\"t\"}","num":1,"total":2}"#,
            r#"{"op":"service_response","id":"nope","values":{}}"#,
            r#"{"op":"advertise_service","service":"/ping","type":"foo/srv/Nope"}"#,
            r#"{"op":"advertise_service","service":"/rosapi/topics","type":"std_srvs/srv/Trigger"}"#,
            r#"{"op":"advertise_service","service":"/ping","type":"std_srvs/srv/Trigger"}"#,
            r#"{"op":"call_service","id":1,"service":"/nope"}"#,
            r#"{"op":"call_service","id":2,"service":"/navtwin/set_auto_mode","args":{"data":"yes"}}"#,
            r#"{"op":"call_service","id":3,"service":"navtwin/set_auto_mode","args":[true]}"#,
        ];
        for f in frames_a {
            hub.handle(a, f.as_bytes());
        }
        let frames_b = [
            r#"{"op":"set_level","level":"warning"}"#,
            r#"{"op":"call_service","id":"p1","service":"ping"}"#,
            r#"{"op":"call_service","id":"p2","service":"/ping"}"#,
            r#"{"op":"call_service","id":"p3","service":"/ping"}"#,
            r#"{"op":"subscribe","id":"c","topic":"/chat","throttle_rate":0}"#,
        ];
        for f in frames_b {
            hub.handle(b, f.as_bytes());
        }
        let forwarded = waiting(&qa);
        let answers = [
            json!({"op":"service_response","id":"service_request:/ping:1","values":{"success":true,"message":"pong"}}),
            json!({"op":"service_response","id":"service_request:/ping:2","result":false,"values":"busy"}),
            json!({"op":"service_response","id":"service_request:/ping:3","values":{"success":"maybe"}}),
            json!({"op":"publish","topic":"/chat","msg":{"data":"hi"}}),
            json!({"op":"unadvertise_service","service":"/ping"}),
        ];
        for f in answers {
            hub.handle(a, f.to_string().as_bytes());
        }
        hub.handle(b, br#"{"op":"call_service","id":"p4","service":"/ping"}"#);
        let seen_a = [forwarded, drain(&qa)].concat();
        let seen_b = drain(&qb);
        assert_eq!(seen_a, EXPECTED_A, "{seen_a:#?}");
        assert_eq!(seen_b, EXPECTED_B, "{seen_b:#?}");
    }

    const EXPECTED_A: &[&str] = &[
        "{\"level\":\"error\",\"msg\":\"a frame that is not JSON: expected ident at line 1 column 2\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"a frame must be a JSON object\",\"op\":\"status\"}",
        "{\"id\":\"d1\",\"level\":\"error\",\"msg\":\"unknown op \\\"dance\\\"\",\"op\":\"status\"}",
        "{\"id\":\"s0\",\"level\":\"error\",\"msg\":\"subscribe needs a string \\\"topic\\\"\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"advertise /odom: the topic has type nav_msgs/msg/Odometry, not std_msgs/msg/String\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"advertise /chat: unknown type foo/msg/Nope\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"publish /nowhere: unknown topic; advertise it with its type first\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"publish /nowhere: unknown type foo/Nope\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"publish /odom: the topic has type nav_msgs/msg/Odometry, not std_msgs/String\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"publish /cmd_vel: linear.x: expected a number, got a string\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"publish /cmd_vel: the twin is not running\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"subscribe /nothing: unknown topic, and no type given\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"subscribe /nothing: unknown type foo/Nope\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"subscribe /odom: the topic has type nav_msgs/msg/Odometry, not std_msgs/String\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"fragment 3 of 2: out of range\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"fragment \\\"f\\\": the total changed\",\"op\":\"status\"}",
        "{\"id\":\"t\",\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/get_time\",\"values\":{\"time\":{\"nanosec\":345000000,\"nsecs\":345000000,\"sec\":12,\"secs\":12}}}",
        "{\"level\":\"error\",\"msg\":\"service_response nope: no such call\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"advertise_service /ping: unknown type foo/srv/Nope\",\"op\":\"status\"}",
        "{\"level\":\"error\",\"msg\":\"advertise_service /rosapi/topics: already provided by /rosapi\",\"op\":\"status\"}",
        "{\"id\":1,\"op\":\"service_response\",\"result\":false,\"service\":\"/nope\",\"values\":\"service /nope does not exist\"}",
        "{\"id\":2,\"op\":\"service_response\",\"result\":false,\"service\":\"/navtwin/set_auto_mode\",\"values\":\"/navtwin/set_auto_mode: bad arguments: data: expected a boolean, got a string\"}",
        "{\"id\":3,\"op\":\"service_response\",\"result\":false,\"service\":\"navtwin/set_auto_mode\",\"values\":\"/navtwin/set_auto_mode: the twin is not running\"}",
        "{\"args\":{},\"id\":\"service_request:/ping:1\",\"op\":\"call_service\",\"service\":\"/ping\"}",
        "{\"args\":{},\"id\":\"service_request:/ping:2\",\"op\":\"call_service\",\"service\":\"/ping\"}",
        "{\"args\":{},\"id\":\"service_request:/ping:3\",\"op\":\"call_service\",\"service\":\"/ping\"}",
    ];
    const EXPECTED_B: &[&str] = &[
        "{\"id\":\"p1\",\"op\":\"service_response\",\"result\":true,\"service\":\"ping\",\"values\":{\"message\":\"pong\",\"success\":true}}",
        "{\"id\":\"p2\",\"op\":\"service_response\",\"result\":false,\"service\":\"/ping\",\"values\":\"busy\"}",
        "{\"id\":\"p3\",\"op\":\"service_response\",\"result\":false,\"service\":\"/ping\",\"values\":\"the provider's response does not fit: success: expected a boolean, got a string\"}",
        "publish /chat",
        "{\"id\":\"p4\",\"op\":\"service_response\",\"result\":false,\"service\":\"/ping\",\"values\":\"service /ping does not exist\"}",
    ];
    const EXPECTED_ROSAPI: &[&str] = &[
        "{\"id\":0,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/topics\",\"values\":{\"topics\":[\"/cmd_vel\",\"/map\",\"/odom\"],\"types\":[\"geometry_msgs/msg/Twist\",\"nav_msgs/msg/OccupancyGrid\",\"nav_msgs/msg/Odometry\"]}}",
        "{\"id\":1,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/topic_type\",\"values\":{\"type\":\"nav_msgs/msg/Odometry\"}}",
        "{\"id\":2,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/topic_type\",\"values\":{\"type\":\"\"}}",
        "{\"id\":3,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/topics_for_type\",\"values\":{\"topics\":[\"/odom\"]}}",
        "{\"id\":4,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/publishers\",\"values\":{\"publishers\":[]}}",
        "{\"id\":5,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/subscribers\",\"values\":{\"subscribers\":[\"/rosbridge_websocket\"]}}",
        "{\"id\":6,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/subscribers\",\"values\":{\"subscribers\":[\"/navtwin\"]}}",
        "{\"id\":7,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/services\",\"values\":{\"services\":[\"/navtwin/set_auto_mode\",\"/ping\",\"/rosapi/get_param_names\",\"/rosapi/get_ros_version\",\"/rosapi/get_time\",\"/rosapi/node_details\",\"/rosapi/nodes\",\"/rosapi/publishers\",\"/rosapi/service_node\",\"/rosapi/service_type\",\"/rosapi/services\",\"/rosapi/subscribers\",\"/rosapi/topic_type\",\"/rosapi/topics\",\"/rosapi/topics_and_raw_types\",\"/rosapi/topics_for_type\"]}}",
        "{\"id\":8,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/service_type\",\"values\":{\"type\":\"std_srvs/srv/Trigger\"}}",
        "{\"id\":9,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/service_node\",\"values\":{\"node\":\"/navtwin\"}}",
        "{\"id\":10,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/service_node\",\"values\":{\"node\":\"\"}}",
        "{\"id\":11,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/nodes\",\"values\":{\"nodes\":[\"/navtwin\",\"/rosapi\",\"/rosbridge_websocket\"]}}",
        "{\"id\":12,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/node_details\",\"values\":{\"publishing\":[\"/map\",\"/odom\"],\"services\":[\"/navtwin/set_auto_mode\"],\"subscribing\":[\"/cmd_vel\"]}}",
        "{\"id\":13,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/node_details\",\"values\":{\"publishing\":[],\"services\":[\"/ping\"],\"subscribing\":[\"/odom\"]}}",
        "{\"id\":14,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/get_time\",\"values\":{\"time\":{\"nanosec\":345000000,\"nsecs\":345000000,\"sec\":12,\"secs\":12}}}",
        "{\"id\":15,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/get_ros_version\",\"values\":{\"distro\":\"humble\",\"version\":2}}",
        "{\"id\":16,\"op\":\"service_response\",\"result\":true,\"service\":\"/rosapi/get_param_names\",\"values\":{\"names\":[\"/navtwin:use_sim_time\",\"/rosapi:use_sim_time\"]}}",
    ];

    /// Every rosapi service's answer to a request, pinned.
    #[test]
    fn rosapi_answers_as_it_always_has() {
        let hub = hub();
        let (a, qa) = hub.connect("a");
        hub.handle(a, br#"{"op":"subscribe","topic":"/odom"}"#);
        hub.handle(
            a,
            br#"{"op":"advertise_service","service":"/ping","type":"std_srvs/srv/Trigger"}"#,
        );
        let calls = [
            ("topics", json!({})),
            ("topic_type", json!({"topic": "odom"})),
            ("topic_type", json!({"topic": "/none"})),
            ("topics_for_type", json!({"type": "nav_msgs/Odometry"})),
            ("publishers", json!({"topic": "/cmd_vel"})),
            ("subscribers", json!({"topic": "/odom"})),
            ("subscribers", json!({"topic": "/cmd_vel"})),
            ("services", json!({})),
            ("service_type", json!({"service": "ping"})),
            ("service_node", json!({"service": "/navtwin/set_auto_mode"})),
            ("service_node", json!({"service": "/none"})),
            ("nodes", json!({})),
            ("node_details", json!({"node": "navtwin"})),
            ("node_details", json!({"node": "/rosbridge_websocket"})),
            ("get_time", json!({})),
            ("get_ros_version", json!({})),
            ("get_param_names", json!({})),
        ];
        for (i, (service, args)) in calls.iter().enumerate() {
            let frame = json!({"op": "call_service", "id": i, "service": format!("/rosapi/{service}"), "args": args});
            hub.handle(a, frame.to_string().as_bytes());
        }
        let raw =
            json!({"op": "call_service", "id": "raw", "service": "/rosapi/topics_and_raw_types"});
        hub.handle(a, raw.to_string().as_bytes());
        let seen = drain(&qa);
        let (raw, seen) = seen.split_last().unwrap();
        assert_eq!(seen, EXPECTED_ROSAPI, "{seen:#?}");
        let raw: Value = serde_json::from_str(raw).unwrap();
        assert_eq!(
            raw["values"]["topics"],
            json!(["/cmd_vel", "/map", "/odom"])
        );
        assert_eq!(
            raw["values"]["types"],
            json!([
                "geometry_msgs/msg/Twist",
                "nav_msgs/msg/OccupancyGrid",
                "nav_msgs/msg/Odometry"
            ])
        );
        let texts: Vec<String> = [
            "geometry_msgs/msg/Twist",
            "nav_msgs/msg/OccupancyGrid",
            "nav_msgs/msg/Odometry",
        ]
        .iter()
        .map(|ty| crate::rosmsg::definition::full_text(registry(), ty, Flavor::Ros2))
        .collect();
        assert_eq!(raw["values"]["typedefs_full_text"], json!(texts));
    }

    /// The twin's answers, its refusals and its messages, through a
    /// running twin.
    #[test]
    fn the_twin_answers_refuses_and_stops() {
        let hub = hub();
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_time()
            .build()
            .unwrap();
        hub.set_runtime(rt.handle().clone());
        let (tx, rx) = std::sync::mpsc::channel();
        hub.connect_twin(tx);
        let (a, qa) = hub.connect("a");
        for (i, data) in ["true", "false", "true"].iter().enumerate() {
            let frame = format!(
                r#"{{"op":"call_service","id":"c{i}","service":"navtwin/set_auto_mode","args":{{"data":{data}}}}}"#
            );
            hub.handle(a, frame.as_bytes());
        }
        hub.handle(
            a,
            br#"{"op":"publish","topic":"cmd_vel","msg":{"linear":{"x":0.1}}}"#,
        );
        let mut seen_by_twin = Vec::new();
        for i in 0..4 {
            match rx.recv_timeout(Duration::from_secs(5)).unwrap() {
                TwinRequest::Call {
                    service,
                    request,
                    reply,
                } => {
                    seen_by_twin.push(format!("call {service} {request}"));
                    match i {
                        0 => {
                            let _ = reply.send(Ok(json!({"success": true, "message": "auto"})));
                        }
                        1 => {
                            let _ = reply.send(Err(refusal("not now")));
                        }
                        _ => drop(reply),
                    }
                }
                TwinRequest::Message { topic, value } => {
                    seen_by_twin.push(format!("message {topic} {value}"))
                }
            }
        }
        let mut answers = Vec::new();
        while answers.len() < 3 {
            let items = rt.block_on(async {
                tokio::time::timeout(Duration::from_secs(5), qa.take())
                    .await
                    .unwrap()
            });
            answers.extend(texts(items));
        }
        answers.sort();
        assert_eq!(seen_by_twin, EXPECTED_TWIN_SAW, "{seen_by_twin:#?}");
        assert_eq!(answers, EXPECTED_TWIN_ANSWERS, "{answers:#?}");
    }

    const EXPECTED_TWIN_SAW: &[&str] = &[
        "call /navtwin/set_auto_mode {\"data\":true}",
        "call /navtwin/set_auto_mode {\"data\":false}",
        "call /navtwin/set_auto_mode {\"data\":true}",
        "message /cmd_vel {\"angular\":{\"x\":0.0,\"y\":0.0,\"z\":0.0},\"linear\":{\"x\":0.1,\"y\":0.0,\"z\":0.0}}",
    ];
    const EXPECTED_TWIN_ANSWERS: &[&str] = &[
        "{\"id\":\"c0\",\"op\":\"service_response\",\"result\":true,\"service\":\"navtwin/set_auto_mode\",\"values\":{\"message\":\"auto\",\"success\":true}}",
        "{\"id\":\"c1\",\"op\":\"service_response\",\"result\":false,\"service\":\"navtwin/set_auto_mode\",\"values\":\"not now\"}",
        "{\"id\":\"c2\",\"op\":\"service_response\",\"result\":false,\"service\":\"navtwin/set_auto_mode\",\"values\":\"the twin stopped before answering\"}",
    ];

    /// The twin's refusal of a call.
    fn refusal(text: &str) -> String {
        text.to_string()
    }
}
