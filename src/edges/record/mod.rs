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

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::Path;

use crate::base::error::{Error, Result};
use crate::edges::ros::names::{Names, once_each};
use crate::edges::ros::publisher::Publishers;
use crate::edges::ros::topics::Capabilities;
use crate::msg::{Message, Twist};
use crate::run::observe::{RunObserver, RunView};
use crate::run::scenario::Scenario;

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

/// Topics offered transient-local (`/map`, `/tf_static`) by `robots`,
/// each under its names, once each.
pub fn latched_topics(robots: &[Names], capabilities: &Capabilities) -> Vec<String> {
    let latched: Vec<_> = capabilities
        .published()
        .into_iter()
        .filter(|t| t.latched)
        .collect();
    once_each(robots, &latched, |t| t.name)
        .into_iter()
        .map(|(_, _, name)| name)
        .collect()
}

/// A headless run watched by the twin's publishers (a fleet's robots
/// each under its names) writing into a bag.
struct Recorder<'a> {
    publishers: Publishers<&'a RefCell<BagWriter>>,
}

impl Recorder<'_> {
    /// Whether the bag is still being written well.
    fn check(&self) -> Result<()> {
        self.publishers
            .sink()
            .map_or(Ok(()), |bag| bag.borrow().check())
    }
}

impl RunObserver for Recorder<'_> {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        self.publishers.begin(run)?;
        self.check()
    }

    fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        self.publishers.command(time, cmd)
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        self.publishers.step(run, messages)?;
        self.check()
    }

    fn member(&mut self, k: usize) -> Option<&mut dyn RunObserver> {
        self.publishers.member(k)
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
    let robots = crate::edges::ros::names::of_scenario(scenario, None).map_err(Error::Request)?;
    let capabilities = Capabilities::of(scenario, false);
    let bag = RefCell::new(BagWriter::create(
        path,
        &latched_topics(&robots, &capabilities),
        &RunInfo::of(scenario),
    )?);
    let outcome = {
        let mut recorder = Recorder {
            publishers: Publishers::new(&bag, &robots, &capabilities),
        };
        run(Some(&mut recorder))
    };
    let bag = bag.into_inner();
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
