//! `--mcap FILE`: a run recorded as a ROS 2 bag (MCAP, CDR) that rosbags,
//! the mcap tools, Foxglove and Rerun open. The twin's publisher
//! ([`crate::edges::ros::publisher`]) writes into a [`BagWriter`] as it would to
//! the network, so the bag holds exactly what a subscriber sees, plus the
//! ground truth on `/navtwin/truth`.
//!
//! The parts: [`qos`] (each topic's offered QoS), [`writer`] (the MCAP file,
//! and the tee to the network of `navtwin serve`). Reading bags back is
//! [`crate::edges::bag`].

pub mod qos;
pub mod writer;

use std::collections::BTreeMap;
use std::path::Path;

use crate::base::error::Result;
use crate::edges::ros::names::Names;
use crate::edges::ros::publisher::TwinPublisher;
use crate::edges::ros::topics::Capabilities;
use crate::msg::{Message, Twist};
use crate::run::observe::{RunObserver, RunView};
use crate::run::scenario::{Action, Scenario};

pub use writer::{BagWriter, RunInfo, Tee};

impl RunInfo {
    /// What identifies a run of `scenario`.
    pub fn of(scenario: &Scenario) -> RunInfo {
        RunInfo {
            entries: BTreeMap::from([
                ("scenario".to_string(), scenario.name.clone()),
                ("seed".to_string(), scenario.seed.to_string()),
                ("world".to_string(), scenario.world.display().to_string()),
                ("robot".to_string(), scenario.robot.display().to_string()),
            ]),
        }
    }
}

/// Topics offered transient-local under `names` (`/map`, `/tf_static`).
pub fn latched_topics(names: &Names, capabilities: &Capabilities) -> Vec<String> {
    capabilities
        .published()
        .into_iter()
        .filter(|t| t.latched)
        .map(|t| names.topic(t.name))
        .collect()
}

/// A headless run watched by the twin's publisher writing into a bag.
struct Recorder<'a> {
    publisher: TwinPublisher<&'a mut BagWriter>,
}

impl RunObserver for Recorder<'_> {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        self.publisher.begin(run)?;
        self.publisher.sink().check()
    }

    fn action(&mut self, run: &RunView, action: &Action) -> Result<()> {
        self.publisher.action(run, action)
    }

    fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        self.publisher.command(time, cmd)
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        self.publisher.step(run, messages)?;
        self.publisher.sink().check()
    }
}

/// With `path`, lets `run` drive a run with a bag recorder as one of its
/// observers and closes the bag: it appears under its name only if the run
/// succeeds. Without, `run` gets no recorder.
pub fn with_bag<T>(
    path: Option<&Path>,
    scenario: &Scenario,
    run: impl FnOnce(Option<&mut dyn RunObserver>) -> Result<T>,
) -> Result<T> {
    let Some(path) = path else {
        return run(None);
    };
    let names = Names::default();
    let capabilities = Capabilities::of(scenario, false);
    let mut bag = BagWriter::create(
        path,
        &latched_topics(&names, &capabilities),
        &RunInfo::of(scenario),
    )?;
    let outcome = {
        let mut recorder = Recorder {
            publisher: TwinPublisher::new(&mut bag, names, &capabilities),
        };
        run(Some(&mut recorder))
    };
    match outcome {
        Ok(value) => {
            bag.finish()?;
            Ok(value)
        }
        Err(e) => {
            bag.abandon();
            Err(e)
        }
    }
}
