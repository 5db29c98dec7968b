//! The run as ROS topics: an observer that turns each step into the
//! messages a TurtleBot3 and its navigation stack would publish, frames
//! renamed under the namespace, and hands them to a [`TopicSink`] (the
//! rosbridge hub; a recorder).

use std::sync::Arc;

use crate::base::error::Result;
use crate::base::pose::Pose2;
use crate::edges::bridge::Hub;
use crate::edges::ros::field_map;
use crate::edges::ros::names::{Names, TopicNames};
use crate::edges::ros::topics::{self, Capabilities};
use crate::msg::geometry::{
    PoseArray, PoseStamped, PoseWithCovarianceStamped, TfMessage, Transform, TransformStamped,
    TwistStamped,
};
use crate::msg::nav::{OccupancyGrid, Path};
use crate::msg::system::{Clock, Log, LogLevel, Status};
use crate::msg::{
    Header, Message, Odometry, Pose, PoseWithCovariance, Quaternion, Time, Twist,
    TwistWithCovariance, Vector3,
};
use crate::rosmsg::convert::RosMessage;
use crate::run::observe::{RunObserver, RunView};
use crate::services::control::event::Severity;

/// Where published messages go.
pub trait TopicSink {
    /// Whether a message on `topic` would be seen (so building it is worth it).
    fn wants(&self, topic: &str) -> bool;
    /// Publishes `msg` on `topic` (a full name).
    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T);
    /// The clock moved on.
    fn set_time(&mut self, _now: Time) {}
}

impl<S: TopicSink + ?Sized> TopicSink for &mut S {
    fn wants(&self, topic: &str) -> bool {
        (**self).wants(topic)
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T) {
        (**self).publish(topic, msg)
    }

    fn set_time(&mut self, now: Time) {
        (**self).set_time(now)
    }
}

/// One sink shared by several publishers (a fleet's robots, each with its own).
impl<S: TopicSink> TopicSink for &std::cell::RefCell<S> {
    fn wants(&self, topic: &str) -> bool {
        self.borrow().wants(topic)
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T) {
        self.borrow_mut().publish(topic, msg)
    }

    fn set_time(&mut self, now: Time) {
        self.borrow_mut().set_time(now)
    }
}

impl TopicSink for Arc<Hub> {
    fn wants(&self, topic: &str) -> bool {
        Hub::wants(self, topic)
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T) {
        Hub::publish(self, topic, msg)
    }

    fn set_time(&mut self, now: Time) {
        Hub::set_time(self, now)
    }
}

/// How often `/clock` is published, ns of sim time (100 Hz).
const CLOCK_PERIOD_NS: u64 = 10_000_000;

/// How often `/navtwin/status` is published when nothing changes, ns (2 Hz).
const STATUS_PERIOD_NS: u64 = 500_000_000;

/// Publishes a run's messages.
pub struct TwinPublisher<S: TopicSink> {
    sink: S,
    names: Names,
    topics: TopicNames,
    stamped_cmd_vel: bool,
    next_clock_ns: u64,
    next_status_ns: u64,
    events_seen: (usize, usize),
    plans_seen: u64,
    updates_seen: u64,
    /// What the last status said: mode, state, destination, events so far.
    last_status: Option<StatusKey>,
    last_cmd: Twist,
    shift_ns: i128,
    field_map: Option<field_map::FieldMapTopic>,
    /// Whether it publishes the world's topics (`/map`, `/clock`): a
    /// fleet's first robot's publisher does, the others' do not.
    world: bool,
}

impl<S: TopicSink> TwinPublisher<S> {
    /// A publisher into `sink` under `names`.
    pub fn new(sink: S, names: Names, capabilities: &Capabilities) -> TwinPublisher<S> {
        TwinPublisher {
            topics: TopicNames::new(&names),
            names,
            stamped_cmd_vel: capabilities.stamped_cmd_vel,
            sink,
            next_clock_ns: 0,
            next_status_ns: 0,
            events_seen: (0, 0),
            plans_seen: 0,
            updates_seen: 0,
            last_status: None,
            last_cmd: Twist::default(),
            shift_ns: 0,
            field_map: None,
            world: true,
        }
    }

    /// The same, leaving the world's topics (`/map`, `/clock`) to another
    /// robot's publisher.
    pub fn without_world(self) -> TwinPublisher<S> {
        TwinPublisher {
            world: false,
            ..self
        }
    }

    /// Where the messages go.
    pub fn sink(&self) -> &S {
        &self.sink
    }

    /// Puts every stamp `seconds` later: a robot whose clock is off, or
    /// the wall clock (`serve --clock wall`).
    pub fn set_shift(&mut self, seconds: f64) {
        self.shift_ns = (seconds * 1e9).round() as i128;
    }

    /// `t` on the published clock.
    fn shifted(&self, t: Time) -> Time {
        Time::from_nanos((t.nanos() as i128 + self.shift_ns).max(0) as u64)
    }

    fn header(&self, stamp: Time, frame: &str) -> Header {
        Header::new(self.shifted(stamp), &self.names.frame(frame))
    }

    fn rename(&self, header: &Header) -> Header {
        self.header(header.stamp, &header.frame_id)
    }

    fn transform(&self, stamp: Time, parent: &str, child: &str, pose: &Pose2) -> TfMessage {
        TfMessage {
            transforms: vec![TransformStamped {
                header: self.header(stamp, parent),
                child_frame_id: self.names.frame(child),
                transform: Transform::planar(pose),
            }],
        }
    }

    fn sensors(&mut self, messages: &[Message], run: &RunView) {
        for m in messages {
            match m {
                Message::Scan(s) => {
                    if self.sink.wants(&self.topics.scan) {
                        let mut s = s.clone();
                        s.header = self.rename(&s.header);
                        self.sink.publish(&self.topics.scan, s);
                    }
                }
                Message::Odom(o) => self.odometry(o, run),
                Message::Imu(i) => {
                    if self.sink.wants(&self.topics.imu) {
                        let mut i = i.clone();
                        i.header = self.rename(&i.header);
                        self.sink.publish(&self.topics.imu, i);
                    }
                }
                Message::Mag(b) => {
                    if self.sink.wants(&self.topics.mag) {
                        let mut b = b.clone();
                        b.header = self.rename(&b.header);
                        self.sink.publish(&self.topics.mag, b);
                    }
                }
                Message::Joints(j) => {
                    if self.sink.wants(&self.topics.joints) {
                        let mut j = j.clone();
                        j.header = self.rename(&j.header);
                        self.sink.publish(&self.topics.joints, j);
                    }
                }
            }
        }
    }

    fn odometry(&mut self, o: &Odometry, run: &RunView) {
        let stamp = o.header.stamp;
        let mut odom = o.clone();
        odom.header = self.rename(&o.header);
        odom.child_frame_id = self.names.frame(&o.child_frame_id);
        let pose = o.pose.pose.to_pose2();
        let tf = self.transform(stamp, &o.header.frame_id, &o.child_frame_id, &pose);
        self.sink.publish(&self.topics.odom, odom);
        self.sink.publish(&self.topics.tf, tf);
        if let Some(mission) = run.mission {
            // map → odom: what puts odometry's pose onto the estimate.
            let map_odom = mission.estimate().compose(&pose.inverse());
            let tf = self.transform(stamp, "map", &o.header.frame_id, &map_odom);
            self.sink.publish(&self.topics.tf, tf);
        }
        if let Some(truth) = run.truth.filter(|_| self.sink.wants(&self.topics.truth)) {
            let msg = Odometry {
                header: self.header(stamp, "map"),
                child_frame_id: self.names.frame(&o.child_frame_id),
                pose: PoseWithCovariance {
                    pose: Pose::planar(&truth.pose),
                    covariance: [0.0; 36],
                },
                twist: TwistWithCovariance {
                    twist: Twist {
                        linear: Vector3::new(truth.linear, truth.lateral, 0.0),
                        angular: Vector3::new(0.0, 0.0, truth.angular),
                    },
                    covariance: [0.0; 36],
                },
            };
            self.sink.publish(&self.topics.truth, msg);
        }
    }

    fn services(&mut self, run: &RunView, now: Time) {
        let Some(mission) = run.mission else { return };
        let loc = mission.localizer();
        if loc.filter_updates() != self.updates_seen {
            self.updates_seen = loc.filter_updates();
            let estimate = loc.estimate();
            let msg = PoseWithCovarianceStamped {
                header: self.header(estimate.stamp, "map"),
                pose: estimate.to_msg(),
            };
            self.sink.publish(&self.topics.amcl_pose, msg);
            if self.sink.wants(&self.topics.particles) {
                let cloud = PoseArray {
                    header: self.header(estimate.stamp, "map"),
                    poses: loc.particles().iter().map(Pose::planar).collect(),
                };
                self.sink.publish(&self.topics.particles, cloud);
            }
        }
        let nav = mission.driving_navigator();
        if nav.plans_made() != self.plans_seen {
            self.plans_seen = nav.plans_made();
            if let Some(plan) = nav.last_plan() {
                let header = self.header(now, "map");
                let path = Path {
                    poses: plan
                        .points
                        .iter()
                        .map(|&(x, y)| PoseStamped {
                            header: header.clone(),
                            pose: Pose::planar(&Pose2::new(x, y, 0.0)),
                        })
                        .collect(),
                    header,
                };
                self.sink.publish(&self.topics.plan, path);
            }
        }
        if let Some((model, version)) = mission.field_map()
            && self.sink.wants(&self.topics.field_map)
        {
            let header = self.header(now, "map");
            if let Some(msg) = self
                .field_map
                .as_mut()
                .and_then(|t| t.due(model, version, header))
            {
                self.sink.publish(&self.topics.field_map, msg);
            }
        }
        let goal_events = mission.navigator().events();
        let survey_events = mission.survey_navigator().map_or(&[][..], |n| n.events());
        let (seen_goal, seen_survey) = self.events_seen;
        let fresh: Vec<_> = goal_events
            .get(seen_goal..)
            .unwrap_or(&[])
            .iter()
            .chain(survey_events.get(seen_survey..).unwrap_or(&[]))
            .cloned()
            .collect();
        self.events_seen = (goal_events.len(), survey_events.len().max(seen_survey));
        for e in fresh {
            let level = match e.kind.severity() {
                Severity::Warn => LogLevel::Warn,
                Severity::Info => LogLevel::Info,
            };
            let log = Log {
                stamp: self.shifted(Time::from_nanos((e.time * 1e9).round() as u64)),
                level: level as u8,
                name: self.names.frame(topics::TWIN_NODE),
                msg: e.what(),
                ..Log::default()
            };
            self.sink.publish(&self.topics.rosout, log);
        }
    }

    fn status(&mut self, run: &RunView, now: Time) {
        // Built only when it says something new, or at its period: the
        // comparison is on what it is made of, not on its text.
        let key = run.mission.map(|m| {
            let nav = m.driving_navigator();
            (nav.mode(), nav.state(), m.destination(), nav.events().len())
        });
        let same = self.last_status.as_ref().is_some_and(|last| match key {
            Some((mode, state, destination, events)) => {
                last.mode == Some(mode)
                    && last.state == Some(state)
                    && last.destination == destination.unwrap_or("")
                    && last.events == events
            }
            None => last.mode.is_none(),
        });
        if same && now.nanos() < self.next_status_ns {
            return;
        }
        let (mode, state, destination, last_event) = match run.mission {
            Some(m) => {
                let nav = m.driving_navigator();
                (
                    if nav.mode() == crate::services::control::mode::Mode::Manual {
                        "manual"
                    } else {
                        "auto"
                    },
                    serde_json::to_value(nav.state())
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default(),
                    m.destination().unwrap_or("").to_string(),
                    nav.events().last().map(|e| e.what()).unwrap_or_default(),
                )
            }
            None => ("manual", "manual".to_string(), String::new(), String::new()),
        };
        let status = Status {
            header: self.header(now, "map"),
            mode: mode.into(),
            state,
            destination,
            linear: self.last_cmd.linear.x,
            angular: self.last_cmd.angular.z,
            last_event,
        };
        self.next_status_ns = now.nanos() + STATUS_PERIOD_NS;
        self.last_status = Some(StatusKey {
            mode: key.map(|k| k.0),
            state: key.map(|k| k.1),
            destination: status.destination.clone(),
            events: key.map_or(0, |k| k.3),
        });
        self.sink.publish(&self.topics.status, status);
    }
}

/// What a published status was made of.
#[derive(Debug, Clone, PartialEq)]
struct StatusKey {
    mode: Option<crate::services::control::mode::Mode>,
    state: Option<crate::services::control::navigator::NavState>,
    destination: String,
    events: usize,
}

impl<S: TopicSink> RunObserver for TwinPublisher<S> {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        let now = run.now;
        self.sink.set_time(now);
        let robot = run.robot;
        let statics = TfMessage {
            transforms: robot
                .fixed_joints
                .iter()
                .map(|j| TransformStamped {
                    header: self.header(now, &j.parent),
                    child_frame_id: self.names.frame(&j.child),
                    transform: Transform {
                        translation: Vector3::new(j.xyz[0], j.xyz[1], j.xyz[2]),
                        rotation: Quaternion::from_rpy(j.rpy[0], j.rpy[1], j.rpy[2]),
                    },
                })
                .collect(),
        };
        self.sink.publish(&self.topics.tf_static, statics);
        let grid = crate::world::planning_grid::world_grid(
            run.world,
            crate::world::raster::DEFAULT_RESOLUTION,
            0.0,
        )?;
        let map = OccupancyGrid {
            header: self.header(now, "map"),
            info: field_map::grid_info(&grid, now),
            data: grid.cells().to_vec(),
        };
        if self.world {
            self.sink.publish(&self.topics.map, map);
        }
        self.field_map = Some(field_map::FieldMapTopic::new(grid));
        self.next_clock_ns = 0;
        self.events_seen = (0, 0);
        self.plans_seen = 0;
        self.updates_seen = 0;
        self.last_status = None;
        Ok(())
    }

    fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        self.last_cmd = *cmd;
        let topic = &self.topics.cmd_vel;
        if self.stamped_cmd_vel {
            let stamp = Time::from_nanos((time * 1e9).round() as u64);
            let msg = TwistStamped {
                header: self.header(stamp, "base_link"),
                twist: *cmd,
            };
            self.sink.publish(topic, msg);
        } else {
            self.sink.publish(topic, *cmd);
        }
        Ok(())
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        let now = run.now;
        self.sink.set_time(now);
        if self.world && now.nanos() >= self.next_clock_ns {
            self.next_clock_ns = now.nanos() + CLOCK_PERIOD_NS;
            let clock = self.shifted(now);
            self.sink.publish(&self.topics.clock, Clock { clock });
        }
        self.sensors(messages, run);
        self.services(run, now);
        self.status(run, now);
        Ok(())
    }
}

/// Every robot's publisher of a run into one sink, each under its names
/// (a lone robot's one): the first robot's publishes the world's topics
/// and is the observer; the others' are its members
/// ([`RunObserver::member`]).
pub struct Publishers<S: TopicSink> {
    list: Vec<TwinPublisher<S>>,
}

impl<S: TopicSink + Clone> Publishers<S> {
    /// A publisher into `sink` for each of `robots`, in the run's order.
    pub fn new(sink: S, robots: &[Names], capabilities: &Capabilities) -> Publishers<S> {
        let list = robots
            .iter()
            .enumerate()
            .map(|(k, names)| {
                let p = TwinPublisher::new(sink.clone(), names.clone(), capabilities);
                if k == 0 { p } else { p.without_world() }
            })
            .collect();
        Publishers { list }
    }
}

impl<S: TopicSink> Publishers<S> {
    /// Puts every stamp `seconds` later ([`TwinPublisher::set_shift`]).
    pub fn set_shift(&mut self, seconds: f64) {
        for p in self.list.iter_mut() {
            p.set_shift(seconds);
        }
    }

    /// Where the messages go (none for no robot).
    pub fn sink(&self) -> Option<&S> {
        self.list.first().map(TwinPublisher::sink)
    }
}

impl<S: TopicSink> RunObserver for Publishers<S> {
    fn begin(&mut self, run: &RunView) -> Result<()> {
        self.list.first_mut().map_or(Ok(()), |p| p.begin(run))
    }

    fn command(&mut self, time: f64, cmd: &Twist) -> Result<()> {
        self.list
            .first_mut()
            .map_or(Ok(()), |p| p.command(time, cmd))
    }

    fn step(&mut self, run: &RunView, messages: &[Message]) -> Result<()> {
        self.list
            .first_mut()
            .map_or(Ok(()), |p| p.step(run, messages))
    }

    fn member(&mut self, k: usize) -> Option<&mut dyn RunObserver> {
        match k {
            0 => None,
            k => self.list.get_mut(k).map(|p| p as &mut dyn RunObserver),
        }
    }
}
