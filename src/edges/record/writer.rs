//! The bag itself: an MCAP file in the ROS 2 profile — `ros2msg` schemas
//! with the full definition text, `cdr` messages, each channel's
//! `offered_qos_profiles`, zstd chunks with message indexes, a summary with
//! chunk indexes and statistics — written under `FILE.partial` and renamed
//! when the run ends well. Log and publish times are the simulated clock.
//!
//! The simulation thread only encodes each message (CDR) and hands a
//! simulated second of them at a time to the bag's own thread, which
//! compresses and writes, so a run pays little for its bag.
//! A chunk is closed and flushed to disk every simulated second (and at
//! 1 MiB), so a process killed mid-run leaves every chunk but the open one
//! readable; the boundaries depend on the simulated clock alone, so the same
//! run writes the same bytes.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use mcap::write::NoSeek;

use crate::base::error::{Error, Result};
use crate::edges::record::qos::offered_qos_profiles;
use crate::edges::ros::publisher::TopicSink;
use crate::msg::Time;
use crate::rosmsg::convert::RosMessage;
use crate::rosmsg::{Flavor, cdr, definition, registry};

/// Simulated time between flushed chunks, ns.
const FLUSH_PERIOD_NS: u64 = 1_000_000_000;

/// Simulated seconds of messages that may wait for the bag's thread before
/// the run waits for it.
const BACKLOG: usize = 8;

/// What the bag's `navtwin` metadata record says about the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunInfo {
    /// Entries (scenario, world, seed, …), written in key order.
    pub entries: BTreeMap<String, String>,
}

/// The name `path` is written under until it is complete.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// What the run hands the bag's thread.
enum Command {
    /// A new topic, numbered in order of appearance.
    Channel {
        topic: String,
        ty: &'static str,
        latched: bool,
    },
    /// A message on channel `channel` at `time` ns: bytes `data` of the batch.
    Message {
        channel: usize,
        time: u64,
        data: std::ops::Range<usize>,
    },
    /// Close the open chunk and put it on disk.
    Flush,
    /// Write the summary and footer.
    Finish,
}

/// Commands and the messages' bytes, one buffer for all (a simulated second).
#[derive(Default)]
struct Batch {
    commands: Vec<Command>,
    bytes: Vec<u8>,
}

/// The first failure, shared by the run and the bag's thread.
type Failure = Arc<Mutex<Option<String>>>;

fn fail(failure: &Failure, e: impl ToString) {
    let mut f = failure.lock().unwrap_or_else(|p| p.into_inner());
    f.get_or_insert_with(|| e.to_string());
}

/// An MCAP bag being written; a [`TopicSink`], so the twin's publisher
/// fills it with exactly what the network sees.
pub struct BagWriter {
    path: PathBuf,
    to_disk: Option<SyncSender<Batch>>,
    batch: Batch,
    disk: Option<JoinHandle<()>>,
    latched: HashSet<String>,
    channels: HashMap<String, usize>,
    now_ns: u64,
    flush_at_ns: u64,
    failure: Failure,
}

impl BagWriter {
    /// Starts `path` (as `path.partial`); `latched` names the topics offered
    /// transient-local.
    pub fn create(path: &Path, latched: &[String], info: &RunInfo) -> Result<BagWriter> {
        let partial = partial_path(path);
        let file = File::create(&partial).map_err(|e| Error::io(&partial, e))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("navtwin ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            // Chunks are compressed on one thread: the same bytes every run.
            .compression_threads(0)
            // Each chunk goes to disk whole, never a half-written one.
            .disable_seeking(true);
        let bad = |e: mcap::McapError| Error::io(&partial, std::io::Error::other(e.to_string()));
        let mut mcap = options
            .create(NoSeek::new(BufWriter::new(file)))
            .map_err(bad)?;
        if !info.entries.is_empty() {
            mcap.write_metadata(&mcap::records::Metadata {
                name: "navtwin".into(),
                metadata: info.entries.clone(),
            })
            .map_err(bad)?;
        }
        let failure = Failure::default();
        let (to_disk, commands) = sync_channel(BACKLOG);
        let disk = {
            let failure = Arc::clone(&failure);
            std::thread::Builder::new()
                .name("navtwin-bag".into())
                .spawn(move || Disk::new(mcap).run(&commands, &failure))
                .map_err(|e| Error::io(&partial, e))?
        };
        Ok(BagWriter {
            path: path.to_path_buf(),
            to_disk: Some(to_disk),
            batch: Batch::default(),
            disk: Some(disk),
            latched: latched.iter().cloned().collect(),
            channels: HashMap::new(),
            now_ns: 0,
            flush_at_ns: FLUSH_PERIOD_NS,
            failure,
        })
    }

    /// Hands the commands so far to the bag's thread.
    fn send(&mut self) {
        let capacity = self.batch.bytes.len();
        let batch = std::mem::replace(
            &mut self.batch,
            Batch {
                commands: Vec::new(),
                bytes: Vec::with_capacity(capacity),
            },
        );
        let gone = self
            .to_disk
            .as_ref()
            .is_none_or(|tx| tx.send(batch).is_err());
        if gone {
            fail(&self.failure, "the bag's writer stopped");
        }
    }

    /// Writes `msg` on `topic` at the current simulated time.
    pub fn write<T: RosMessage>(&mut self, topic: &str, msg: &T) {
        let start = self.batch.bytes.len();
        if let Err(e) = cdr::to_cdr_into(msg, &mut self.batch.bytes) {
            return fail(&self.failure, format!("{topic}: {e}"));
        }
        let data = start..self.batch.bytes.len();
        let channel = match self.channels.get(topic) {
            Some(&c) => c,
            None => {
                let c = self.channels.len();
                self.channels.insert(topic.to_string(), c);
                self.batch.commands.push(Command::Channel {
                    topic: topic.to_string(),
                    ty: T::TYPE,
                    latched: self.latched.contains(topic),
                });
                c
            }
        };
        self.batch.commands.push(Command::Message {
            channel,
            time: self.now_ns,
            data,
        });
    }

    /// The clock moved to `now`: past a flush boundary (or back, at a
    /// reset), the open chunk goes to disk.
    pub fn set_time(&mut self, now: Time) {
        let now_ns = now.nanos();
        if now_ns >= self.flush_at_ns || now_ns < self.now_ns {
            self.batch.commands.push(Command::Flush);
            self.send();
            self.flush_at_ns = now_ns + FLUSH_PERIOD_NS;
        }
        self.now_ns = now_ns;
    }

    /// Fails if a write has failed (a full disk, say), naming the file.
    pub fn check(&self) -> Result<()> {
        let failure = self.failure.lock().unwrap_or_else(|p| p.into_inner());
        match failure.as_ref() {
            Some(e) => Err(Error::io(
                &partial_path(&self.path),
                std::io::Error::other(e.clone()),
            )),
            None => Ok(()),
        }
    }

    /// Waits for the bag's thread to end.
    fn join(&mut self) {
        self.to_disk = None;
        if let Some(disk) = self.disk.take()
            && disk.join().is_err()
        {
            fail(&self.failure, "the bag's writer panicked");
        }
    }

    /// Writes the summary and footer and gives the bag its name.
    pub fn finish(mut self) -> Result<()> {
        self.batch.commands.push(Command::Finish);
        self.send();
        self.join();
        self.check()?;
        std::fs::rename(partial_path(&self.path), &self.path).map_err(|e| Error::io(&self.path, e))
    }

    /// Removes the bag of a run that failed.
    pub fn abandon(mut self) {
        self.join();
        let _ = std::fs::remove_file(partial_path(&self.path));
    }
}

impl Drop for BagWriter {
    fn drop(&mut self) {
        self.join();
    }
}

/// The bag's thread: the MCAP writer and its channels.
struct Disk {
    mcap: mcap::Writer<NoSeek<BufWriter<File>>>,
    schemas: HashMap<&'static str, u16>,
    /// MCAP channel id and last sequence number, by channel number.
    channels: Vec<(u16, u32)>,
}

impl Disk {
    fn new(mcap: mcap::Writer<NoSeek<BufWriter<File>>>) -> Disk {
        Disk {
            mcap,
            schemas: HashMap::new(),
            channels: Vec::new(),
        }
    }

    /// Carries out `commands` until the run finishes or goes; after a
    /// failure, keeps taking them (so the run never blocks) but writes none.
    fn run(mut self, batches: &Receiver<Batch>, failure: &Failure) {
        let mut failed = false;
        while let Ok(batch) = batches.recv() {
            for command in batch.commands {
                let outcome = match command {
                    _ if failed => Ok(()),
                    Command::Finish => return self.close().unwrap_or_else(|e| fail(failure, e)),
                    command => self.apply(command, &batch.bytes),
                };
                if let Err(e) = outcome {
                    fail(failure, e);
                    failed = true;
                }
            }
        }
    }

    /// Writes the summary and footer.
    fn close(mut self) -> std::result::Result<(), String> {
        self.mcap.finish().map_err(|e| e.to_string())?;
        // Flushes what the buffer holds; the file closes when dropped.
        self.mcap
            .into_inner()
            .into_inner()
            .into_inner()
            .map(drop)
            .map_err(|e| e.into_error().to_string())
    }

    fn apply(&mut self, command: Command, bytes: &[u8]) -> std::result::Result<(), String> {
        let e = |e: mcap::McapError| e.to_string();
        match command {
            Command::Channel { topic, ty, latched } => {
                let schema = match self.schemas.get(ty) {
                    Some(&id) => id,
                    None => {
                        let text = definition::full_text(registry(), ty, Flavor::Ros2);
                        let id = self
                            .mcap
                            .add_schema(ty, "ros2msg", text.as_bytes())
                            .map_err(e)?;
                        self.schemas.insert(ty, id);
                        id
                    }
                };
                let qos = offered_qos_profiles(latched);
                let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos)]);
                let id = self
                    .mcap
                    .add_channel(schema, &topic, "cdr", &metadata)
                    .map_err(e)?;
                self.channels.push((id, 0));
            }
            Command::Message {
                channel,
                time,
                data,
            } => {
                let (id, sequence) = &mut self.channels[channel];
                *sequence += 1;
                let header = mcap::records::MessageHeader {
                    channel_id: *id,
                    sequence: *sequence,
                    log_time: time,
                    publish_time: time,
                };
                self.mcap
                    .write_to_known_channel(&header, &bytes[data])
                    .map_err(e)?;
            }
            Command::Flush => self.mcap.flush().map_err(e)?,
            // `run` closes the bag itself.
            Command::Finish => {}
        }
        Ok(())
    }
}

impl TopicSink for BagWriter {
    fn wants(&self, _topic: &str) -> bool {
        true
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T) {
        self.write(topic, &msg);
    }

    fn set_time(&mut self, now: Time) {
        BagWriter::set_time(self, now);
    }
}

/// A sink and a bag at once (`navtwin serve --mcap`): the bag holds every
/// message the sink is given.
pub struct Tee<'a, S> {
    /// The network side.
    pub sink: S,
    /// The bag, if one is being written.
    pub bag: Option<&'a mut BagWriter>,
}

impl<S: TopicSink> TopicSink for Tee<'_, S> {
    fn wants(&self, topic: &str) -> bool {
        self.bag.is_some() || self.sink.wants(topic)
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T) {
        if let Some(bag) = self.bag.as_deref_mut() {
            bag.write(topic, &msg);
        }
        self.sink.publish(topic, msg);
    }

    fn set_time(&mut self, now: Time) {
        if let Some(bag) = self.bag.as_deref_mut() {
            bag.set_time(now);
        }
        self.sink.set_time(now);
    }
}
