//! The bag itself: an MCAP file in the ROS 2 profile — `ros2msg` schemas
//! with the full definition text, `cdr` messages, each channel's
//! `offered_qos_profiles`, zstd chunks with message indexes, a summary with
//! chunk indexes and statistics — written under `FILE.partial` and renamed
//! when the run ends well. Log and publish times are the simulated clock.
//!
//! A chunk is closed and flushed to disk every simulated second (and at
//! 1 MiB), so a process killed mid-run leaves every chunk but the open one
//! readable; the boundaries depend on the simulated clock alone, so the same
//! run writes the same bytes.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::write::NoSeek;

use super::qos::offered_qos_profiles;
use crate::error::{Error, Result};
use crate::live::publisher::TopicSink;
use crate::msg::Time;
use crate::rosmsg::convert::RosMessage;
use crate::rosmsg::{Flavor, cdr, definition, registry};

/// Simulated time between flushed chunks, ns.
const FLUSH_PERIOD_NS: u64 = 1_000_000_000;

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

struct Channel {
    id: u16,
    sequence: u32,
}

/// An MCAP bag being written; a [`TopicSink`], so the twin's publisher
/// fills it with exactly what the network sees.
pub struct BagWriter {
    path: PathBuf,
    mcap: mcap::Writer<NoSeek<BufWriter<File>>>,
    latched: HashSet<String>,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, Channel>,
    now_ns: u64,
    flush_at_ns: u64,
    failure: Option<String>,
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
            // Chunks are compressed on this thread: the same bytes every run.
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
        Ok(BagWriter {
            path: path.to_path_buf(),
            mcap,
            latched: latched.iter().cloned().collect(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            now_ns: 0,
            flush_at_ns: FLUSH_PERIOD_NS,
            failure: None,
        })
    }

    /// Writes `msg` on `topic` at the current simulated time.
    pub fn write<T: RosMessage>(&mut self, topic: &str, msg: &T) {
        if self.failure.is_some() {
            return;
        }
        if let Err(e) = self.try_write(topic, msg) {
            self.failure = Some(e);
        }
    }

    fn try_write<T: RosMessage>(
        &mut self,
        topic: &str,
        msg: &T,
    ) -> std::result::Result<(), String> {
        let data = cdr::to_cdr(msg).map_err(|e| format!("{topic}: {e}"))?;
        let channel = match self.channels.get_mut(topic) {
            Some(c) => c,
            None => {
                let id = self.add_channel::<T>(topic)?;
                self.channels
                    .entry(topic.to_string())
                    .or_insert(Channel { id, sequence: 0 })
            }
        };
        channel.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: self.now_ns,
            publish_time: self.now_ns,
        };
        self.mcap
            .write_to_known_channel(&header, &data)
            .map_err(|e| e.to_string())
    }

    fn add_channel<T: RosMessage>(&mut self, topic: &str) -> std::result::Result<u16, String> {
        let schema = match self.schemas.get(T::TYPE) {
            Some(&id) => id,
            None => {
                let text = definition::full_text(registry(), T::TYPE, Flavor::Ros2);
                let id = self
                    .mcap
                    .add_schema(T::TYPE, "ros2msg", text.as_bytes())
                    .map_err(|e| e.to_string())?;
                self.schemas.insert(T::TYPE, id);
                id
            }
        };
        let qos = offered_qos_profiles(self.latched.contains(topic));
        let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos)]);
        self.mcap
            .add_channel(schema, topic, "cdr", &metadata)
            .map_err(|e| e.to_string())
    }

    /// The clock moved to `now`: past a flush boundary (or back, at a
    /// reset), the open chunk goes to disk.
    pub fn set_time(&mut self, now: Time) {
        let now_ns = now.nanos();
        if (now_ns >= self.flush_at_ns || now_ns < self.now_ns) && self.failure.is_none() {
            if let Err(e) = self.mcap.flush() {
                self.failure = Some(e.to_string());
            }
            self.flush_at_ns = now_ns + FLUSH_PERIOD_NS;
        }
        self.now_ns = now_ns;
    }

    /// Fails if a write has failed (a full disk, say), naming the file.
    pub fn check(&self) -> Result<()> {
        match &self.failure {
            Some(e) => Err(Error::io(
                &partial_path(&self.path),
                std::io::Error::other(e.clone()),
            )),
            None => Ok(()),
        }
    }

    /// Writes the summary and footer and gives the bag its name.
    pub fn finish(mut self) -> Result<()> {
        self.check()?;
        let partial = partial_path(&self.path);
        let bad = |e: std::io::Error| Error::io(&partial, e);
        self.mcap
            .finish()
            .map_err(|e| bad(std::io::Error::other(e.to_string())))?;
        let file = self
            .mcap
            .into_inner()
            .into_inner()
            .into_inner()
            .map_err(|e| bad(e.into_error()))?;
        file.sync_all().map_err(bad)?;
        std::fs::rename(&partial, &self.path).map_err(|e| Error::io(&self.path, e))
    }

    /// Removes the bag of a run that failed.
    pub fn abandon(self) {
        let partial = partial_path(&self.path);
        drop(self);
        let _ = std::fs::remove_file(partial);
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
