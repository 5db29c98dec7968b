//! `navtwin serve`: a scenario run live, paced to the wall clock, that
//! looks like a TurtleBot3 on the network (rosbridge v2, ROS 2 names; and
//! with `--ros2` on the ROS 2 graph itself, over DDS). The
//! simulation loop runs on the calling thread; the network on the bridge's
//! own threads, joined by the hub's bounded queues, so a slow client never
//! slows the run. What clients do becomes [`input::Input`]s stamped with the
//! sim time they take effect, recordable and replayable headless.
//!
//! The parts: [`input`] (inputs, their record and replay), [`requests`]
//! (clients' messages and calls read as inputs, and the answers),
//! [`pacing`]; the names, topics and the run as ROS messages are shared
//! with the other transports, in [`crate::edges::ros`].

pub mod input;
pub mod pacing;
pub mod requests;
pub mod served;
pub mod wire;

use std::cell::RefCell;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};

use crate::base::error::{Error, Result};
use crate::base::interrupt;
use crate::base::signal::Signal;
use crate::edges::bridge::budget::Limits;
use crate::edges::bridge::protocol::Level;
use crate::edges::bridge::{CallError, Hub, HubConfig, HubError, Server, TwinRequest};
use crate::edges::dds::network::{DdsConfig, Reach};
use crate::edges::dds::twin::start_twin;
use crate::edges::panel::{Panel, PanelConfig};
use crate::edges::record::{self, BagWriter, RunInfo, Tee};
use crate::edges::ros::names::{Names, once_each};
use crate::edges::ros::parameters;
use crate::edges::ros::publisher::Publishers;
use crate::edges::ros::topics::Capabilities;
use crate::msg::MagneticField;
use crate::rosmsg::Flavor;
use crate::run::fleet::FleetRun;
use crate::run::observe::RunObserver;
use crate::run::report::Report;
use crate::run::runner::Run;
use crate::run::scenario::Scenario;
use input::{Applied, Input, InputLog, InputRecord};
use pacing::Pacer;
use requests::Service;
use served::ServedRun;
use wire::Wire;

/// How `navtwin serve` runs.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Where the rosbridge server listens.
    pub bind: SocketAddr,
    /// Simulated seconds per wall second; `None` as fast as it goes.
    pub speed: Option<f64>,
    /// Stop after this many simulated seconds (else at Ctrl-C).
    pub duration: Option<f64>,
    /// JSON and type-name dialect.
    pub flavor: Flavor,
    /// Prefix of every name and frame.
    pub namespace: Option<String>,
    /// `/cmd_vel` is `TwistStamped`.
    pub stamped_cmd_vel: bool,
    /// Record every input here (JSON lines).
    pub record_inputs: Option<PathBuf>,
    /// What the rosbridge server holds for its clients: queues, memory
    /// budget, largest frame.
    pub limits: Limits,
    /// Record every published message here too (a ROS 2 bag, MCAP).
    pub mcap: Option<PathBuf>,
    /// What the stamps count from.
    pub stamps: Stamps,
    /// Seconds added to every stamp: a robot whose clock is off.
    pub clock_offset: f64,
    /// Where the control panel's HTTP side listens, if it runs.
    pub panel: Option<SocketAddr>,
    /// Serve rosbridge (else DDS alone).
    pub rosbridge: bool,
    /// Join this ROS 2 graph over DDS too.
    pub ros2: Option<DdsConfig>,
}

/// What the published stamps count from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stamps {
    /// Simulated time from 0 (with `/clock`, as a simulator runs).
    #[default]
    Sim,
    /// The wall clock, as a real robot stamps (its system time).
    Wall,
}

impl Stamps {
    /// The shift from simulated time to the published clock, s.
    fn shift(self, offset: f64, sim_now: f64) -> f64 {
        match self {
            Stamps::Sim => offset,
            Stamps::Wall => {
                let unix = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0.0, |d| d.as_secs_f64());
                unix - sim_now + offset
            }
        }
    }
}

/// What the server offers, once it listens.
#[derive(Debug, Clone)]
pub struct Ready {
    /// The URL rosbridge clients connect to, if rosbridge is served.
    pub url: Option<String>,
    /// The ROS 2 graph joined, if one is: its domain and reach.
    pub ros2: Option<String>,
    /// Topics published: (name, type).
    pub published: Vec<(String, String)>,
    /// Topics subscribed to.
    pub subscribed: Vec<(String, String)>,
    /// Services offered.
    pub services: Vec<(String, String)>,
    /// The control panel's URL, if it runs.
    pub panel: Option<String>,
}

/// How a served run ended.
#[derive(Debug)]
pub struct Served {
    /// The report of the run since its last reset.
    pub report: Report,
    /// The signal that ended it, if one did.
    pub signal: Option<Signal>,
}

/// Serves `scenario`'s twin (one robot, or a fleet's, each under its own
/// name) until `options.duration` or a signal; `others` watch the run too
/// (logs, figures, Rerun: a fleet's first robot); `ready` hears where it
/// listens. A client's reset starts the run again.
pub fn serve(
    scenario: &Scenario,
    options: &ServeOptions,
    others: &mut [&mut dyn RunObserver],
    ready: impl FnOnce(&Ready),
) -> Result<Served> {
    if scenario.robots.is_empty() {
        return serve_run(
            scenario,
            Run::new(scenario)?,
            options,
            Some(&mut || Run::new(scenario)),
            others,
            ready,
        );
    }
    if options.namespace.is_some() {
        return Err(Error::Request(
            "--namespace: a fleet's robots are each served under their own [[robots]] name".into(),
        ));
    }
    serve_run(
        scenario,
        FleetRun::new(scenario)?,
        options,
        Some(&mut || FleetRun::new(scenario)),
        others,
        ready,
    )
}

/// The sink every robot's publisher writes into: the network and the bag.
type Sink<'s, 'b> = &'s RefCell<Tee<'b, Wire>>;

/// Serves `run` of `scenario` — the twin, a fleet, or the services driving
/// a robot over a link — until `options.duration`, a signal or the run's
/// own end; `restart` makes the run a client's reset asks for (without
/// one, a reset is refused). The robots are sent zero velocity at the end.
pub fn serve_run<T: ServedRun>(
    scenario: &Scenario,
    mut run: T,
    options: &ServeOptions,
    restart: Option<&mut dyn FnMut() -> Result<T>>,
    others: &mut [&mut dyn RunObserver],
    ready: impl FnOnce(&Ready),
) -> Result<Served> {
    let robots = crate::edges::ros::names::of_scenario(scenario, options.namespace.as_deref())
        .map_err(Error::Request)?;
    let capabilities = Capabilities::of(scenario, options.stamped_cmd_vel);
    let hub = Hub::new(HubConfig {
        flavor: options.flavor,
        limits: options.limits,
    });
    let offered = register(&hub, &robots, &capabilities)?;
    hub.declare_parameters(all_parameters(&run, &robots, &capabilities));
    let (to_twin, requests) = channel();
    hub.connect_twin(to_twin.clone());
    let dds = options
        .ros2
        .as_ref()
        .map(|config| start_twin(config, &robots, &capabilities, to_twin))
        .transpose()?;
    let server = options
        .rosbridge
        .then(|| Server::start(Arc::clone(&hub), options.bind))
        .transpose()?;
    let panel = match &server {
        Some(server) => start_panel(options, server, scenario, run.is_twin())?,
        None => None,
    };
    let mut log = options
        .record_inputs
        .as_deref()
        .map(InputLog::create)
        .transpose()?;
    interrupt::install()?;
    ready(&Ready {
        url: server.as_ref().map(|s| format!("ws://{}/", s.local_addr())),
        ros2: options.ros2.as_ref().map(describe_graph),
        panel: panel.as_ref().map(Panel::url),
        ..offered
    });

    let mut bag = options
        .mcap
        .as_deref()
        .map(|path| open_bag(path, &robots, &capabilities, scenario))
        .transpose()?;
    let sink = RefCell::new(Tee {
        sink: Wire {
            hub: Arc::clone(&hub),
            dds,
        },
        bag: bag.as_mut(),
    });
    let mut publishers = Publishers::new(&sink, &robots, &capabilities);
    publishers.set_shift(options.stamps.shift(options.clock_offset, run.seconds()));
    let mut session = Session {
        scenario,
        robots: &robots,
        capabilities: &capabilities,
        hub: &hub,
        stamped: options.stamped_cmd_vel,
        log: log.as_mut(),
        last_field: vec![None; robots.len()],
        restartable: restart.is_some(),
    };
    let outcome = session.serve(
        &mut run,
        restart,
        &mut publishers,
        others,
        options,
        &requests,
    );
    run.stop_robots();
    let outcome = outcome.and_then(|signal| {
        let report = run.finish(&mut with_publisher(&mut publishers, others))?;
        Ok((report, signal))
    });
    drop(panel);
    if let Some(server) = server {
        server.stop();
    }
    drop(publishers);
    let sink = sink.into_inner();
    if let Some(dds) = &sink.sink.dds
        && dds.dropped() > 0
    {
        eprintln!(
            "navtwin serve: DDS: {} samples dropped (the DDS thread was behind)",
            dds.dropped()
        );
    }
    drop(sink);
    close_outputs(outcome, log, bag)
}

/// The observers of a served run: the publishers first, then the caller's.
fn with_publisher<'o>(
    publishers: &'o mut dyn RunObserver,
    others: &'o mut [&mut dyn RunObserver],
) -> Vec<&'o mut dyn RunObserver> {
    let mut all: Vec<&mut dyn RunObserver> = vec![publishers];
    for o in others.iter_mut() {
        all.push(&mut **o);
    }
    all
}

/// Every robot's parameters, each under its names.
fn all_parameters<T: ServedRun>(
    run: &T,
    robots: &[Names],
    capabilities: &Capabilities,
) -> Vec<crate::edges::bridge::parameter::Parameter> {
    robots
        .iter()
        .enumerate()
        .flat_map(|(k, names)| run.parameters(k, names, capabilities))
        .collect()
}

/// The ROS 2 graph `config` joins, as the start-up lines say it.
fn describe_graph(config: &DdsConfig) -> String {
    let reach = match config.reach {
        Reach::Localhost => "this machine only".to_string(),
        Reach::Interface(ip) => format!("the network of {ip}"),
        Reach::Everywhere => "every network".to_string(),
    };
    format!("ROS 2 domain {} over DDS, {reach}", config.domain)
}

/// Starts the control panel when `options` ask for one, pointed at
/// `server`; its title says whether the run is the twin's.
fn start_panel(
    options: &ServeOptions,
    server: &Server,
    scenario: &Scenario,
    twin: bool,
) -> Result<Option<Panel>> {
    options
        .panel
        .map(|addr| {
            let robots: Vec<String> = scenario.robots.iter().map(|r| r.name.clone()).collect();
            let config = PanelConfig {
                rosbridge_port: server.local_addr().port(),
                namespace: match robots.first() {
                    Some(first) => first.clone(),
                    None => options.namespace.clone().unwrap_or_default(),
                },
                robots,
                title: if twin {
                    format!("twin: {}", scenario.name)
                } else {
                    format!("robot: {}", scenario.name)
                },
            };
            Panel::start(server.runtime(), addr, &config)
        })
        .transpose()
}

/// The bag (`--mcap`) of a served run of `robots`, each under its names.
fn open_bag(
    path: &Path,
    robots: &[Names],
    capabilities: &Capabilities,
    scenario: &Scenario,
) -> Result<BagWriter> {
    BagWriter::create(
        path,
        &record::latched_topics(robots, capabilities),
        &RunInfo::of(scenario),
    )
}

/// Closes the inputs' log and the bag: whole when the run ended well,
/// abandoned (nothing half-written) when it failed.
fn close_outputs(
    outcome: Result<(Report, Option<Signal>)>,
    log: Option<InputLog>,
    bag: Option<BagWriter>,
) -> Result<Served> {
    match outcome {
        Ok((report, signal)) => {
            if let Some(log) = log {
                log.finish()?;
            }
            if let Some(bag) = bag {
                bag.finish()?;
            }
            Ok(Served { report, signal })
        }
        Err(e) => {
            if let Some(log) = log {
                log.abandon();
            }
            if let Some(bag) = bag {
                bag.abandon();
            }
            Err(e)
        }
    }
}

/// Declares every robot's topics and services on `hub` (what they share
/// once), and lists them.
fn register(hub: &Hub, robots: &[Names], capabilities: &Capabilities) -> Result<Ready> {
    let bad = |e: HubError| Error::Request(format!("rosbridge: {e}"));
    let flavor = hub.flavor();
    let mut ready = Ready {
        url: None,
        ros2: None,
        published: Vec::new(),
        subscribed: Vec::new(),
        services: Vec::new(),
        panel: None,
    };
    for (names, t, name) in once_each(robots, &capabilities.published(), |t| t.name) {
        let ty = crate::rosmsg::ros1_types::served_type(flavor, t.ty);
        hub.advertise(&name, ty, t.latched, &names.node(t.node))
            .map_err(bad)?;
        ready.published.push((name, flavor.type_name(ty)));
    }
    for (names, t, name) in once_each(robots, &capabilities.subscribed(), |t| t.name) {
        hub.subscribe_twin(&name, t.ty, &names.node(t.node))
            .map_err(bad)?;
        ready.subscribed.push((name, flavor.type_name(t.ty)));
    }
    for (names, s, name) in once_each(robots, &capabilities.services(), |s| s.name) {
        hub.advertise_twin_service(
            &name,
            s.ty,
            &names.node(crate::edges::ros::topics::TWIN_NODE),
        )
        .map_err(bad)?;
        ready.services.push((name, flavor.type_name(s.ty)));
    }
    Ok(ready)
}

/// The served run's handling of what clients send.
struct Session<'a> {
    scenario: &'a Scenario,
    /// Each robot's names, in the run's order.
    robots: &'a [Names],
    /// What the run has (its parameters are declared again on a reset).
    capabilities: &'a Capabilities,
    /// Where refusals of a client's message are told (in a status).
    hub: &'a Hub,
    stamped: bool,
    log: Option<&'a mut InputLog>,
    /// Each robot's newest magnetometer message, renamed into its namespace.
    last_field: Vec<Option<MagneticField>>,
    /// Whether a reset may start the run again (not a robot's drive).
    restartable: bool,
}

impl Session<'_> {
    /// Steps `run`, paced, taking what clients send between steps, until
    /// `options.duration`, the run's own end or a signal (returned); a
    /// client's reset starts it again when there is a `restart`.
    fn serve<T: ServedRun>(
        &mut self,
        run: &mut T,
        mut restart: Option<&mut dyn FnMut() -> Result<T>>,
        publishers: &mut Publishers<Sink>,
        others: &mut [&mut dyn RunObserver],
        options: &ServeOptions,
        requests: &Receiver<TwinRequest>,
    ) -> Result<Option<Signal>> {
        run.begin(&mut with_publisher(publishers, others))?;
        let mut pacer = Pacer::new(options.speed, run.seconds());
        let signal = loop {
            if let Some(s) = interrupt::requested() {
                break Some(s);
            }
            if options.duration.is_some_and(|d| run.seconds() >= d - 1e-9) || run.ended() {
                break None;
            }
            if self.take_requests(requests, run, others)?
                && let Some(new_run) = restart.as_mut()
            {
                *run = new_run()?;
                let fresh = all_parameters(run, self.robots, self.capabilities);
                self.hub.declare_parameters(fresh);
                publishers.set_shift(options.stamps.shift(options.clock_offset, run.seconds()));
                run.begin(&mut with_publisher(publishers, others))?;
                pacer = Pacer::new(options.speed, run.seconds());
            }
            run.step(&mut with_publisher(publishers, others))?;
            if let Some(sink) = publishers.sink()
                && let Some(bag) = &sink.borrow().bag
            {
                bag.check()?;
            }
            self.note_field(run);
            pacer.wait(run.seconds());
        };
        self.record(run.now(), 0, Input::End)?;
        Ok(signal)
    }

    /// Records robot `k`'s `input` at `now`; returns it as the recording
    /// reads. A fleet's records name their robot.
    fn record(&mut self, now: crate::msg::Time, k: usize, input: Input) -> Result<Input> {
        let robot = match input {
            Input::End => None,
            _ => self.scenario.robots.get(k).map(|r| r.name.clone()),
        };
        let record = InputRecord {
            at_ns: now.nanos(),
            robot,
            input,
        };
        Ok(match self.log.as_mut() {
            Some(log) => log.write(&record)?.input,
            None => record.input,
        })
    }

    /// Keeps each robot's newest magnetometer message, renamed into its
    /// namespace.
    fn note_field<T: ServedRun>(&mut self, run: &T) {
        for (k, names) in self.robots.iter().enumerate() {
            for m in run.messages(k) {
                if let crate::msg::Message::Mag(b) = m {
                    let mut b = b.clone();
                    b.header.frame_id = names.frame(&b.header.frame_id);
                    self.last_field[k] = Some(b);
                }
            }
        }
    }

    /// The robot a client's message on `topic` is for, and what it asks.
    fn topic_input(&self, topic: &str, value: &serde_json::Value) -> Option<(usize, Input)> {
        self.robots.iter().enumerate().find_map(|(k, names)| {
            requests::topic_input(names, topic, value, self.stamped).map(|input| (k, input))
        })
    }

    /// Applies every request waiting; true when one asked for a reset.
    fn take_requests<T: ServedRun>(
        &mut self,
        requests: &Receiver<TwinRequest>,
        run: &mut T,
        others: &mut [&mut dyn RunObserver],
    ) -> Result<bool> {
        let mut restart = false;
        while let Ok(request) = requests.try_recv() {
            match request {
                TwinRequest::Message { topic, value, from } => {
                    let Some((k, input)) = self.topic_input(&topic, &value) else {
                        continue;
                    };
                    let input = self.record(run.now(), k, input)?;
                    let applied = run.steer(k, |r| input::apply(r, &input, others));
                    if let Some(Err(e)) = applied {
                        match from {
                            Some(client) => {
                                let msg = format!("publish {topic}: {e}");
                                self.hub.tell(client, Level::Warning, &msg, None);
                            }
                            None => eprintln!("navtwin serve: {topic}: {e}"),
                        }
                    }
                }
                TwinRequest::Parameter { node, name, value } => {
                    let k = self
                        .robots
                        .iter()
                        .rposition(|names| node.starts_with(&names.topic("")))
                        .unwrap_or(0);
                    // The hub let only a checked value of a live one through.
                    match parameters::tuning(&name, &value) {
                        Ok(tuning) => {
                            let input = self.record(run.now(), k, Input::Tune { tuning })?;
                            if let Some(Err(e)) = run.steer(k, |r| input::apply(r, &input, others))
                            {
                                eprintln!("navtwin serve: set_param {node}:{name}: {e}");
                            }
                        }
                        Err(e) => eprintln!("navtwin serve: set_param {node}:{name}: {e}"),
                    }
                }
                TwinRequest::Call {
                    service,
                    request,
                    reply,
                } => {
                    let Some((k, kind)) = self
                        .robots
                        .iter()
                        .enumerate()
                        .find_map(|(k, names)| Service::named(names, &service).map(|s| (k, s)))
                    else {
                        let refusal = format!("{service} is not a service of the twin");
                        let _ = reply.send(Err(CallError::Refused(refusal)));
                        continue;
                    };
                    let answer = match kind.input(&request) {
                        Some(input) => {
                            let input = self.record(run.now(), k, input)?;
                            let applied = run
                                .steer(k, |r| input::apply(r, &input, others))
                                .unwrap_or_else(|| {
                                    Err(Error::Request(format!("no robot {k} to take it")))
                                });
                            let applied = match applied {
                                Ok(Applied::Restart) if !self.restartable => Err(Error::Request(
                                    "a drive cannot reset a robot: restart navtwin drive".into(),
                                )),
                                applied => applied,
                            };
                            restart |= matches!(applied, Ok(Applied::Restart));
                            kind.answer(&applied, self.last_field[k].as_ref())
                        }
                        None => requests::destinations(&run.destinations(k)),
                    };
                    let _ = reply.send(Ok(answer));
                }
            }
            if restart {
                break;
            }
        }
        Ok(restart)
    }
}

/// Runs `scenario` headless (one robot or a fleet) with recorded inputs
/// applied at their times, until the recording's end (or the scenario's
/// duration without one).
pub fn run_with_inputs(
    scenario: &Scenario,
    records: &[InputRecord],
    observers: &mut [&mut dyn RunObserver],
) -> Result<Report> {
    if scenario.robots.is_empty() {
        replay(scenario, || Run::new(scenario), records, observers)
    } else {
        replay(scenario, || FleetRun::new(scenario), records, observers)
    }
}

/// Which robot of `scenario` a record is for: the named one of a fleet,
/// else the only one.
fn robot_of(scenario: &Scenario, record: &InputRecord) -> Result<usize> {
    match &record.robot {
        None => Ok(0),
        Some(name) => scenario
            .robots
            .iter()
            .position(|r| &r.name == name)
            .ok_or_else(|| {
                Error::Request(format!(
                    "inputs: {name} is not one of {}'s [[robots]]",
                    scenario.name
                ))
            }),
    }
}

/// [`run_with_inputs`] on the run `make` builds (again at each reset).
fn replay<T: ServedRun>(
    scenario: &Scenario,
    make: impl Fn() -> Result<T>,
    records: &[InputRecord],
    observers: &mut [&mut dyn RunObserver],
) -> Result<Report> {
    let end_ns = records
        .iter()
        .rev()
        .find(|r| r.input == Input::End)
        .map(|r| r.at_ns);
    let mut run = make()?;
    run.begin(observers)?;
    let mut next = 0;
    loop {
        let now = run.now().nanos();
        let mut restart = false;
        while let Some(r) = records.get(next).filter(|r| r.at_ns <= now && !restart) {
            next += 1;
            if r.input == Input::End {
                continue;
            }
            let k = robot_of(scenario, r)?;
            let applied = run.steer(k, |s| input::apply(s, &r.input, observers));
            restart = matches!(applied, Some(Ok(Applied::Restart)));
        }
        if restart {
            run = make()?;
            run.begin(observers)?;
            continue;
        }
        let done = match end_ns {
            Some(end) => next >= records.len() && now >= end,
            None => run.seconds() >= scenario.duration - 1e-9,
        };
        if done {
            break;
        }
        run.step(observers)?;
    }
    run.finish(observers)
}
