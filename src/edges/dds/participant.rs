//! One DDS participant on its own thread: the writers, readers and
//! service servers a [`GraphSpec`] declares, created there and polled
//! there. The caller's side never waits on DDS: samples to write go
//! through a bounded queue (when it is full the sample is dropped and
//! counted), messages are encoded on the DDS thread, not the caller's,
//! and a topic no reader has matched is not written at all unless it is
//! latched; what arrives goes to a [`Handler`] on the DDS thread.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::Duration;

use rustdds::no_key::{DataReader, DataWriter};
use rustdds::policy::{Durability, History, Reliability};
use rustdds::qos::HasQoSPolicy;
use rustdds::{
    DataWriterStatus, DomainParticipant, DomainParticipantBuilder, QosPolicies, QosPolicyBuilder,
    RTPSEntity, StatusEvented, TopicKind, WriteOptionsBuilder,
};

use crate::edges::dds::graph::{self, NodeEntities};
use crate::edges::dds::names;
use crate::edges::dds::network::{DdsConfig, Reach};
use crate::edges::dds::qos::{self, TopicQos};
use crate::edges::dds::raw::{RawAdapter, RawCdr};
use crate::edges::dds::request_id::{self, RequestIdentity};

/// One topic endpoint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// The ROS topic, a full name (`/scan`).
    pub topic: String,
    /// Its ROS type (`sensor_msgs/msg/LaserScan`).
    pub ty: String,
    /// Its QoS.
    pub qos: TopicQos,
    /// The node it belongs to, a full name (`/turtlebot3_node`).
    pub node: String,
}

/// One service served.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceEndpoint {
    /// The ROS service, a full name (`/navtwin/go_to`).
    pub name: String,
    /// Its ROS type (`navtwin_msgs/srv/GoTo`).
    pub ty: String,
    /// The node that offers it.
    pub node: String,
}

/// What a participant offers and takes.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct GraphSpec {
    /// Topics written.
    pub writers: Vec<Endpoint>,
    /// Topics read.
    pub readers: Vec<Endpoint>,
    /// Services served.
    pub services: Vec<ServiceEndpoint>,
}

/// Where a service's answer stands.
pub enum AnswerState {
    /// Not yet.
    Waiting,
    /// The response's CDR.
    Ready(RawCdr),
    /// None will come (said where it failed).
    Failed,
}

/// A pending answer, polled on the DDS thread until it is ready or failed.
pub type Answer = Box<dyn FnMut() -> AnswerState + Send>;

/// What a participant does with what arrives (on its thread).
pub trait Handler: Send {
    /// A sample on a topic read (its full ROS name).
    fn sample(&mut self, topic: &str, cdr: RawCdr);
    /// A request to a service served (its full ROS name, the request's
    /// own CDR): how its answer will come.
    fn call(&mut self, service: &str, request: RawCdr) -> Answer;
}

/// A message the DDS thread encodes as CDR.
pub trait Encode: Send {
    /// Its CDR, encapsulation header first; `None` if it does not encode.
    fn encode(&self) -> Option<RawCdr>;
}

impl<T: serde::Serialize + Send> Encode for T {
    fn encode(&self) -> Option<RawCdr> {
        crate::rosmsg::cdr::to_cdr(self).ok().map(RawCdr)
    }
}

/// A sample on its way to a writer.
enum Outgoing {
    /// Encoded already.
    Cdr(RawCdr),
    /// To encode on the DDS thread.
    Message(Box<dyn Encode>),
}

/// A handle on the participant's thread; dropping it leaves the graph.
pub struct Participant {
    queue: Option<SyncSender<(usize, Outgoing)>>,
    writers: HashMap<String, usize>,
    /// Per writer: whether a sample would reach anyone (a reader matched,
    /// or the topic is latched for readers to come).
    wanted: Arc<Vec<AtomicBool>>,
    dropped: Arc<AtomicU64>,
    thread: Option<JoinHandle<()>>,
}

/// Samples that may wait for the DDS thread before new ones are dropped.
const QUEUE_CAPACITY: usize = 1024;

/// How long the DDS thread sleeps when nothing was to be written, which
/// bounds how late it writes a sample or sees what arrives.
const POLL: Duration = Duration::from_micros(250);

/// How often the DDS thread looks at which writers readers have matched:
/// a reader's first samples may come this much after it matched.
const MATCH_CHECK: Duration = Duration::from_millis(20);

impl Participant {
    /// Joins the graph `config` names with `spec`'s endpoints; what
    /// arrives goes to `handler`. Fails naming what DDS refused.
    pub fn start(
        config: &DdsConfig,
        spec: GraphSpec,
        handler: Box<dyn Handler>,
    ) -> Result<Participant, String> {
        let (queue, outgoing) = sync_channel(QUEUE_CAPACITY);
        let (ready_tx, ready_rx) = sync_channel(1);
        let writers = spec
            .writers
            .iter()
            .enumerate()
            .map(|(i, w)| (w.topic.clone(), i))
            .collect();
        let wanted: Arc<Vec<AtomicBool>> = Arc::new(
            spec.writers
                .iter()
                .map(|w| AtomicBool::new(w.qos.transient_local))
                .collect(),
        );
        let config = config.clone();
        let flags = Arc::clone(&wanted);
        let thread = std::thread::Builder::new()
            .name("navtwin-dds".into())
            .spawn(move || match Graph::open(&config, &spec) {
                Ok(graph) => {
                    let _ = ready_tx.send(Ok(()));
                    graph.run(&outgoing, &flags, handler);
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                }
            })
            .map_err(|e| format!("DDS: cannot start its thread: {e}"))?;
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(Participant {
                queue: Some(queue),
                writers,
                wanted,
                dropped: Arc::new(AtomicU64::new(0)),
                thread: Some(thread),
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => Err("DDS: its thread ended while starting".into()),
        }
    }

    /// Whether a sample on `topic` (a full ROS name) would reach a reader:
    /// it is written, and latched or read by someone.
    pub fn wants(&self, topic: &str) -> bool {
        self.writers
            .get(topic)
            .is_some_and(|&i| self.wanted[i].load(Ordering::Relaxed))
    }

    /// Queues `cdr` on `topic`; false when no one wants it or the queue is
    /// full (the sample is dropped and counted).
    pub fn write(&self, topic: &str, cdr: RawCdr) -> bool {
        self.send(topic, Outgoing::Cdr(cdr))
    }

    /// Queues `msg` on `topic`, to be encoded as CDR on the DDS thread;
    /// false when no one wants it or the queue is full.
    pub fn write_message<T: serde::Serialize + Send + 'static>(&self, topic: &str, msg: T) -> bool {
        self.send(topic, Outgoing::Message(Box::new(msg)))
    }

    fn send(&self, topic: &str, sample: Outgoing) -> bool {
        let (Some(&index), Some(queue)) = (self.writers.get(topic), self.queue.as_ref()) else {
            return false;
        };
        if !self.wanted[index].load(Ordering::Relaxed) {
            return false;
        }
        match queue.try_send((index, sample)) {
            Ok(()) => true,
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Samples dropped because the DDS thread was behind.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

impl Drop for Participant {
    fn drop(&mut self) {
        // Closing the queue ends the thread once it has written what waits.
        self.queue = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The QoS policies of `q`.
fn policies(q: TopicQos) -> QosPolicies {
    let reliability = if q.reliable {
        Reliability::Reliable {
            max_blocking_time: rustdds::Duration::from_millis(100),
        }
    } else {
        Reliability::BestEffort
    };
    let durability = if q.transient_local {
        Durability::TransientLocal
    } else {
        Durability::Volatile
    };
    QosPolicyBuilder::new()
        .reliability(reliability)
        .durability(durability)
        .history(History::KeepLast {
            depth: i32::from(q.depth),
        })
        .build()
}

/// One service's DDS side.
struct Server {
    name: String,
    requests: DataReader<RawCdr, RawAdapter>,
    replies: DataWriter<RawCdr, RawAdapter>,
}

/// An answer on its way to a client.
struct Pending {
    service: usize,
    identity: RequestIdentity,
    answer: Answer,
}

/// The participant and its endpoints, owned by the DDS thread.
struct Graph {
    // Kept alive with its endpoints; never read.
    _participant: DomainParticipant,
    writers: Vec<DataWriter<RawCdr, RawAdapter>>,
    readers: Vec<(String, DataReader<RawCdr, RawAdapter>)>,
    servers: Vec<Server>,
    _discovery: DataWriter<RawCdr, RawAdapter>,
    /// The participant's GUID prefix: its own samples (the twin writes
    /// `/cmd_vel` as a navigator and reads it as the robot) are not news.
    own: [u8; 12],
}

impl Graph {
    /// The participant of `config` with `spec`'s endpoints, its node table
    /// published.
    fn open(config: &DdsConfig, spec: &GraphSpec) -> Result<Graph, String> {
        let dds = |what: &str, e: &dyn std::fmt::Display| format!("DDS: {what}: {e}");
        let builder = DomainParticipantBuilder::new(config.domain);
        let builder = match config.reach {
            Reach::Localhost => builder.with_only_networks([std::net::Ipv4Addr::LOCALHOST]),
            Reach::Interface(ip) => builder.with_only_networks([ip]),
            Reach::Everywhere => builder,
        };
        let participant = builder
            .build()
            .map_err(|e| dds(&format!("cannot join domain {}", config.domain), &e))?;
        let default = QosPolicyBuilder::new().build();
        let publisher = participant
            .create_publisher(&default)
            .map_err(|e| dds("publisher", &e))?;
        let subscriber = participant
            .create_subscriber(&default)
            .map_err(|e| dds("subscriber", &e))?;
        let topic = |name: String, ty: String, q: TopicQos| {
            participant
                .create_topic(name.clone(), ty, &policies(q), TopicKind::NoKey)
                .map_err(|e| dds(&name, &e))
        };
        let writer = |name: String, ty: String, q: TopicQos| {
            let t = topic(name.clone(), ty, q)?;
            publisher
                .create_datawriter_no_key::<RawCdr, RawAdapter>(&t, Some(policies(q)))
                .map_err(|e| dds(&name, &e))
        };
        let reader = |name: String, ty: String, q: TopicQos| {
            let t = topic(name.clone(), ty, q)?;
            subscriber
                .create_datareader_no_key::<RawCdr, RawAdapter>(&t, Some(policies(q)))
                .map_err(|e| dds(&name, &e))
        };
        let mut nodes = NodeTable::default();
        let mut writers = Vec::new();
        for w in &spec.writers {
            let dw = writer(names::topic(&w.topic), names::message_type(&w.ty), w.qos)?;
            nodes.writer(&w.node, dw.guid().to_bytes());
            writers.push(dw);
        }
        let mut readers = Vec::new();
        for r in &spec.readers {
            let dr = reader(names::topic(&r.topic), names::message_type(&r.ty), r.qos)?;
            nodes.reader(&r.node, dr.guid().to_bytes());
            readers.push((r.topic.clone(), dr));
        }
        let mut servers = Vec::new();
        for s in &spec.services {
            let requests = reader(
                names::request_topic(&s.name),
                names::request_type(&s.ty),
                qos::SERVICES,
            )?;
            let replies = writer(
                names::reply_topic(&s.name),
                names::response_type(&s.ty),
                qos::SERVICES,
            )?;
            nodes.reader(&s.node, requests.guid().to_bytes());
            nodes.writer(&s.node, replies.guid().to_bytes());
            servers.push(Server {
                name: s.name.clone(),
                requests,
                replies,
            });
        }
        let discovery = writer(graph::TOPIC.into(), graph::TYPE.into(), qos::DISCOVERY_INFO)?;
        let info = graph::participant_info(
            config.gids,
            participant.guid().to_bytes(),
            &nodes.into_entities(),
        );
        discovery
            .write(info, None)
            .map_err(|e| dds(graph::TOPIC, &e))?;
        Ok(Graph {
            own: prefix(participant.guid()),
            _participant: participant,
            writers,
            readers,
            servers,
            _discovery: discovery,
        })
    }

    /// Writes what is queued and hands over what arrives until the queue
    /// closes; keeps `wanted` up to date with the readers matched.
    fn run(
        mut self,
        outgoing: &Receiver<(usize, Outgoing)>,
        wanted: &[AtomicBool],
        mut handler: Box<dyn Handler>,
    ) {
        let mut pending: Vec<Pending> = Vec::new();
        let mut next_match_check = std::time::Instant::now();
        loop {
            // Polled, not waited on: a sender never has to wake this
            // thread, which at --speed max would cost the simulation a
            // system call per message.
            let mut wrote = false;
            loop {
                match outgoing.try_recv() {
                    Ok((index, sample)) => {
                        self.write(index, sample);
                        wrote = true;
                    }
                    Err(TryRecvError::Empty) => break,
                    Err(TryRecvError::Disconnected) => return,
                }
            }
            if !wrote {
                std::thread::sleep(POLL);
            }
            if std::time::Instant::now() >= next_match_check {
                next_match_check += MATCH_CHECK;
                self.note_matches(wanted);
            }
            self.take_samples(handler.as_mut());
            self.take_requests(handler.as_mut(), &mut pending);
            self.answer(&mut pending);
        }
    }

    fn write(&self, index: usize, sample: Outgoing) {
        let cdr = match sample {
            Outgoing::Cdr(cdr) => cdr,
            Outgoing::Message(msg) => match msg.encode() {
                Some(cdr) => cdr,
                None => return,
            },
        };
        if let Some(w) = self.writers.get(index) {
            // A reliable writer keeps its last samples for readers behind;
            // a failed write is a sample lost, as on a busy network.
            let _ = w.write(cdr, None);
        }
    }

    /// Marks each volatile writer wanted while a reader is matched to it
    /// (latched ones always are, for the readers to come).
    fn note_matches(&self, wanted: &[AtomicBool]) {
        for (w, flag) in self.writers.iter().zip(wanted) {
            while let Some(status) = w.try_recv_status() {
                if let DataWriterStatus::PublicationMatched { current, .. } = status
                    && w.qos().is_volatile()
                {
                    flag.store(current.count() > 0, Ordering::Relaxed);
                }
            }
        }
    }

    fn take_samples(&mut self, handler: &mut dyn Handler) {
        for (topic, reader) in &mut self.readers {
            while let Ok(Some(sample)) = reader.take_next_sample() {
                if prefix(sample.sample_info().writer_guid()) != self.own {
                    handler.sample(topic, sample.into_value());
                }
            }
        }
    }

    fn take_requests(&mut self, handler: &mut dyn Handler, pending: &mut Vec<Pending>) {
        for (service, server) in self.servers.iter_mut().enumerate() {
            while let Ok(Some(sample)) = server.requests.take_next_sample() {
                let info = sample.sample_info();
                let (related, own) = (info.related_sample_identity(), info.sample_identity());
                let Some((identity, request)) = request_id::split(sample.value(), related, own)
                else {
                    eprintln!(
                        "navtwin: DDS: {}: a request too short for its header",
                        server.name
                    );
                    continue;
                };
                let answer = handler.call(&server.name, request);
                pending.push(Pending {
                    service,
                    identity,
                    answer,
                });
            }
        }
    }

    fn answer(&self, pending: &mut Vec<Pending>) {
        pending.retain_mut(|p| match (p.answer)() {
            AnswerState::Waiting => true,
            AnswerState::Failed => false,
            AnswerState::Ready(response) => {
                let (sample, related) = request_id::reply(p.identity, &response);
                let mut options = WriteOptionsBuilder::new();
                if let Some(related) = related {
                    options = options.related_sample_identity(related);
                }
                if let Some(server) = self.servers.get(p.service) {
                    let _ = server.replies.write_with_options(sample, options.build());
                }
                false
            }
        });
    }
}

/// The participant part of a GUID (its first 12 bytes).
fn prefix(guid: rustdds::GUID) -> [u8; 12] {
    let bytes = guid.to_bytes();
    let mut p = [0; 12];
    p.copy_from_slice(&bytes[..12]);
    p
}

/// The nodes and their endpoints, by name.
#[derive(Default)]
struct NodeTable(BTreeMap<String, NodeEntities>);

impl NodeTable {
    fn entry(&mut self, node: &str) -> &mut NodeEntities {
        self.0.entry(node.to_string()).or_insert_with(|| {
            let (namespace, name) = names::node_parts(node);
            NodeEntities {
                namespace,
                name,
                readers: Vec::new(),
                writers: Vec::new(),
            }
        })
    }

    fn reader(&mut self, node: &str, guid: [u8; 16]) {
        self.entry(node).readers.push(guid);
    }

    fn writer(&mut self, node: &str, guid: [u8; 16]) {
        self.entry(node).writers.push(guid);
    }

    fn into_entities(self) -> Vec<NodeEntities> {
        self.0.into_values().collect()
    }
}
