//! A robot on the other side of a link (rosbridge, or DDS on its ROS 2
//! graph), as a [`Robot`] the runner drives like the twin. It reads what a real TurtleBot3 sends:
//! `null` or `inf` ranges and the LDS-01's `0.0` as no return, stamps from
//! the robot's own clock (its offset from ours estimated and reported, and
//! every stamp put on the run's clock), late or out-of-order messages
//! dropped and counted, the mounts from `/tf_static`. A watchdog holds the
//! robot (zero velocity, the goal kept) when odometry or scans go stale,
//! lets it go when they return, and gives up after a longer outage.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::base::error::{Error, Result};
use crate::edges::bridge::client::{BridgeClient, ClientConfig, LinkEvent};
use crate::edges::dds::link::DdsLink;
use crate::edges::dds::network::DdsConfig;
use crate::edges::drive::transport::Transport;
use crate::edges::ros::names::{Names, TopicNames};
use crate::edges::ros::topics::{self, TopicSpec};
use crate::eval::ground_truth::GroundTruth;
use crate::msg::geometry::{TfMessage, TwistStamped};
use crate::msg::system::Clock;
use crate::msg::{Header, LaserScan, Message, Odometry, Time, Twist};
use crate::robot::RobotModel;
use crate::robot::interface::RobotInterface;
use crate::rosmsg::Flavor;
use crate::rosmsg::convert::from_value;
use crate::run::link::{LinkReport, Outage};
use crate::run::robot::Robot;

/// How a drive talks to its robot.
#[derive(Debug, Clone)]
pub struct LinkOptions {
    /// `ws://HOST:PORT/` of the robot's rosbridge server, or how the ROS 2
    /// graph is named (`ros2: domain 0`).
    pub url: String,
    /// Reach the robot on its ROS 2 graph over DDS (else by rosbridge).
    pub ros2: Option<DdsConfig>,
    /// The server's dialect.
    pub flavor: Flavor,
    /// The robot's namespace.
    pub names: Names,
    /// `/cmd_vel` is `TwistStamped`.
    pub stamped_cmd_vel: bool,
    /// Odometry older than this holds the robot, s.
    pub odom_stale: f64,
    /// Scans older than this hold the robot, s.
    pub scan_stale: f64,
    /// An outage longer than this ends the drive, s.
    pub give_up: f64,
    /// A topic of true poses (`nav_msgs/Odometry` in `map`) to evaluate by,
    /// when the robot has one (a served twin's `/navtwin/truth`).
    pub truth_topic: Option<String>,
}

/// How often a held robot is sent zero velocity, s.
const HOLD_EVERY: f64 = 0.1;
/// How long one step waits for the robot, at most.
const STEP_WAIT: Duration = Duration::from_millis(10);
/// How long the start waits for the first odometry and scan.
const FIRST_MESSAGES: Duration = Duration::from_secs(10);

/// The robot over the link.
pub struct RemoteRobot {
    client: Box<dyn Transport>,
    options: LinkOptions,
    model: RobotModel,
    topics: TopicNames,
    /// The truth topic, when the robot offers one (a served twin's).
    truth_topic: Option<String>,
    started: Instant,
    /// Our wall clock (Unix seconds) when the link started.
    unix_started: f64,
    /// Robot clock minus ours, s: the largest (least delayed) stamp − arrival.
    offset: Option<f64>,
    /// The latest `/clock`, robot seconds.
    clock: Option<f64>,
    /// Robot time of the run's zero, s.
    t0: Option<f64>,
    inbox: Vec<(u64, Message)>,
    last_stamp: BTreeMap<&'static str, u64>,
    last_odom: Option<Instant>,
    last_scan: Option<Instant>,
    holding: Option<Instant>,
    last_zero: Option<Instant>,
    truth: Option<GroundTruth>,
    /// The robot's stamp of the newest scan no command has followed yet, s.
    pending_scan: Option<f64>,
    report: LinkReport,
}

impl RemoteRobot {
    /// Connects to the robot and waits for its first odometry and scan;
    /// the mounts come from `/tf_static` when it sends one, else `model`'s.
    pub fn connect(options: LinkOptions, model: RobotModel) -> Result<RemoteRobot> {
        let cmd_vel = if options.stamped_cmd_vel {
            topics::CMD_VEL_STAMPED
        } else {
            topics::CMD_VEL
        };
        let names = TopicNames::new(&options.names);
        let mut read: Vec<(TopicSpec, String)> = [
            (topics::SCAN, &names.scan),
            (topics::ODOM, &names.odom),
            (topics::IMU, &names.imu),
            (topics::MAGNETIC_FIELD, &names.mag),
            (topics::JOINT_STATES, &names.joints),
            (topics::TF_STATIC, &names.tf_static),
            (topics::CLOCK, &names.clock),
        ]
        .into_iter()
        .map(|(spec, n)| (spec, n.clone()))
        .collect();
        if let Some(truth) = &options.truth_topic {
            read.push((topics::TRUTH, truth.clone()));
        }
        let write = [(cmd_vel, names.cmd_vel.clone())];
        let client: Box<dyn Transport> = match &options.ros2 {
            Some(config) => Box::new(DdsLink::connect(config, &read, &write)?),
            None => Box::new(BridgeClient::connect(ClientConfig {
                url: options.url.clone(),
                flavor: options.flavor,
                subscribe: read
                    .iter()
                    .map(|(spec, n)| (n.clone(), spec.ty.to_string()))
                    .collect(),
                advertise: write
                    .iter()
                    .map(|(spec, n)| (n.clone(), spec.ty.to_string()))
                    .collect(),
            })?),
        };
        let mut robot = RemoteRobot {
            client,
            model,
            topics: names,
            truth_topic: options.truth_topic.clone(),
            started: Instant::now(),
            unix_started: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64()),
            offset: None,
            clock: None,
            t0: None,
            inbox: Vec::new(),
            last_stamp: BTreeMap::new(),
            last_odom: None,
            last_scan: None,
            holding: None,
            last_zero: None,
            truth: None,
            pending_scan: None,
            report: LinkReport::new(&options.url),
            options,
        };
        let deadline = Instant::now() + FIRST_MESSAGES;
        let waiting_truth = |r: &RemoteRobot| r.truth_topic.is_some() && r.truth.is_none();
        while robot.last_odom.is_none() || robot.last_scan.is_none() || waiting_truth(&robot) {
            if Instant::now() > deadline {
                return Err(Error::Request(format!(
                    "{}: no {} within {} s (is it the robot's {}, and the namespace right?)",
                    robot.options.url,
                    if robot.last_odom.is_none() {
                        &robot.topics.odom
                    } else if robot.last_scan.is_none() {
                        &robot.topics.scan
                    } else {
                        robot.truth_topic.as_deref().unwrap_or_default()
                    },
                    FIRST_MESSAGES.as_secs(),
                    if robot.options.ros2.is_some() {
                        "ROS 2 graph (domain, localhost setting)"
                    } else {
                        "rosbridge"
                    }
                )));
            }
            robot.receive(Duration::from_millis(50));
        }
        robot.inbox.clear();
        Ok(robot)
    }

    /// What the link did, for the report.
    pub fn link_report(&self) -> LinkReport {
        let mut r = self.report.summarized();
        r.clock_offset_s = self.offset;
        r
    }

    /// Our wall clock at `at`, Unix seconds.
    fn local(&self, at: Instant) -> f64 {
        self.unix_started + at.duration_since(self.started).as_secs_f64()
    }

    /// The robot's clock now, s.
    fn robot_now(&self) -> f64 {
        match (self.clock, self.offset) {
            (Some(c), _) => c,
            (None, Some(o)) => self.local(Instant::now()) + o,
            (None, None) => 0.0,
        }
    }

    /// Takes every event waiting (the first waited for at most `wait`).
    fn receive(&mut self, wait: Duration) {
        let mut next = self.client.next_event(wait);
        while let Some(event) = next {
            match event {
                LinkEvent::Message { topic, value, at } => self.take(&topic, &value, at),
                LinkEvent::Unreadable { topic, reason } => {
                    *self.report.unreadable.entry(topic.clone()).or_default() += 1;
                    eprintln!("navtwin drive: {topic}: cannot read a message: {reason}");
                }
                LinkEvent::Lost(reason) => {
                    self.report.reconnects += 1;
                    eprintln!(
                        "navtwin drive: the link to {} was lost: {reason}",
                        self.options.url
                    );
                }
                LinkEvent::Connected => {
                    eprintln!("navtwin drive: reconnected to {}", self.options.url)
                }
            }
            next = self.client.next_event(Duration::ZERO);
        }
        self.inbox.sort_by_key(|(stamp, _)| *stamp);
    }

    /// One message from the robot.
    fn take(&mut self, topic: &str, value: &Value, at: Instant) {
        *self.report.received.entry(topic.to_string()).or_default() += 1;
        if topic == self.topics.clock {
            if let Ok(c) = from_value::<Clock>(value) {
                self.clock = Some(c.clock.seconds());
            }
            return;
        }
        if topic == self.topics.tf_static {
            if let Ok(tf) = from_value::<TfMessage>(value) {
                self.mounts_from(&tf);
            }
            return;
        }
        if self.truth_topic.as_deref() == Some(topic) {
            if let Ok(o) = from_value::<Odometry>(value) {
                self.take_truth(&o);
            }
            return;
        }
        let message = match self.decode(topic, value) {
            Ok(m) => m,
            Err(reason) => {
                *self.report.unreadable.entry(topic.to_string()).or_default() += 1;
                eprintln!("navtwin drive: {topic}: {reason}");
                return;
            }
        };
        let stamp = message.header().stamp.seconds();
        let off = stamp - self.local(at);
        self.offset = Some(self.offset.map_or(off, |o| o.max(off)));
        let t0 = *self.t0.get_or_insert(stamp);
        let on_run_clock = stamp - t0;
        let kind = message.kind();
        let ns = (on_run_clock.max(0.0) * 1e9).round() as u64;
        if on_run_clock < 0.0 || self.last_stamp.get(kind).is_some_and(|&last| ns <= last) {
            *self
                .report
                .dropped_late
                .entry(topic.to_string())
                .or_default() += 1;
            return;
        }
        self.report
            .note_gap(topic, self.last_stamp.get(kind).copied(), ns);
        self.last_stamp.insert(kind, ns);
        match kind {
            "odom" => self.last_odom = Some(at),
            "scan" => {
                self.last_scan = Some(at);
                self.pending_scan = Some(stamp);
            }
            _ => {}
        }
        let mut message = message;
        message.header_mut().stamp = Time::from_nanos(ns);
        self.inbox.push((ns, message));
    }

    fn decode(&self, topic: &str, value: &Value) -> std::result::Result<Message, String> {
        let e = |e: serde_json::Error| e.to_string();
        Ok(if topic == self.topics.scan {
            let mut s: LaserScan = from_value(value).map_err(e)?;
            // No return: `null` (NaN or inf in JSON) and inf become the
            // LDS-01's 0.0, which every service reads as no return.
            for r in &mut s.ranges {
                if !r.is_finite() {
                    *r = 0.0;
                }
            }
            Message::Scan(s)
        } else if topic == self.topics.odom {
            Message::Odom(Box::new(from_value(value).map_err(e)?))
        } else if topic == self.topics.imu {
            Message::Imu(from_value(value).map_err(e)?)
        } else if topic == self.topics.mag {
            Message::Mag(from_value(value).map_err(e)?)
        } else if topic == self.topics.joints {
            Message::Joints(from_value(value).map_err(e)?)
        } else {
            return Err(format!("{topic} is not a topic the drive reads"));
        })
    }

    fn mounts_from(&mut self, tf: &TfMessage) {
        if crate::robot::tf_mounts::apply(&mut self.model, tf) {
            self.report.mounts_from_tf_static = true;
        }
    }

    fn take_truth(&mut self, o: &Odometry) {
        let t = &o.twist.twist;
        self.truth = Some(GroundTruth::after(
            self.truth,
            o.pose.pose.to_pose2(),
            [t.linear.x, t.linear.y, t.angular.z],
        ));
    }

    fn send(&mut self, cmd: Twist) {
        let topic = self.topics.cmd_vel.clone();
        if self.options.stamped_cmd_vel {
            let stamp = Time::from_nanos((self.robot_now().max(0.0) * 1e9) as u64);
            let msg = TwistStamped {
                header: Header::new(stamp, &self.options.names.frame("base_link")),
                twist: cmd,
            };
            self.client.send_twist_stamped(&topic, &msg);
        } else {
            self.client.send_twist(&topic, &cmd);
        }
        self.report.commands += 1;
        if let (Some(stamp), Some(offset)) = (self.pending_scan.take(), self.offset) {
            // Our clock put on the robot's by the offset (not `/clock`,
            // whose messages come at their own pace).
            self.report
                .note_control(self.local(Instant::now()) + offset - stamp);
        }
    }

    /// The watchdog: hold on stale odometry or scans, let go when they are
    /// fresh again, give up after `give_up` seconds.
    fn watch(&mut self) -> Result<()> {
        let now = Instant::now();
        let age = |seen: Option<Instant>| {
            seen.map_or(f64::INFINITY, |t| now.duration_since(t).as_secs_f64())
        };
        let (odom_age, scan_age) = (age(self.last_odom), age(self.last_scan));
        let stale = odom_age > self.options.odom_stale || scan_age > self.options.scan_stale;
        match (stale, self.holding) {
            (true, None) => {
                self.holding = Some(now);
                eprintln!(
                    "navtwin drive: holding the robot: /odom {odom_age:.2} s old, /scan {scan_age:.2} s old"
                );
                self.send(Twist::default());
                self.last_zero = Some(now);
            }
            (true, Some(since)) => {
                let out = now.duration_since(since).as_secs_f64();
                if out > self.options.give_up {
                    self.send(Twist::default());
                    return Err(Error::Request(format!(
                        "no odometry or scans from {} for {out:.1} s: gave up (the robot was sent zero velocity)",
                        self.options.url
                    )));
                }
                if self
                    .last_zero
                    .is_none_or(|t| now.duration_since(t).as_secs_f64() >= HOLD_EVERY)
                {
                    self.send(Twist::default());
                    self.last_zero = Some(now);
                }
            }
            (false, Some(since)) => {
                let out = now.duration_since(since).as_secs_f64();
                self.report.outages.push(Outage {
                    at_s: since.duration_since(self.started).as_secs_f64(),
                    duration_s: out,
                });
                eprintln!("navtwin drive: messages back after {out:.2} s: going on");
                self.holding = None;
            }
            (false, None) => {}
        }
        Ok(())
    }
}

impl RobotInterface for RemoteRobot {
    fn now(&self) -> Time {
        let t = self.robot_now() - self.t0.unwrap_or(0.0);
        Time::from_nanos((t.max(0.0) * 1e9) as u64)
    }

    fn send_command(&mut self, cmd: Twist) {
        // A held robot stays held: the services' commands wait for fresh data.
        let cmd = if self.holding.is_some() {
            Twist::default()
        } else {
            cmd
        };
        self.send(cmd);
    }

    fn take_messages(&mut self, out: &mut Vec<Message>) {
        out.extend(self.inbox.drain(..).map(|(_, m)| m));
    }
}

impl Robot for RemoteRobot {
    fn advance(&mut self) -> Result<()> {
        self.receive(STEP_WAIT);
        self.watch()
    }

    fn model(&self) -> &RobotModel {
        &self.model
    }

    fn truth(&self) -> Option<GroundTruth> {
        self.truth
    }

    fn link(&self) -> Option<LinkReport> {
        Some(self.link_report())
    }

    fn stop(&mut self) {
        self.send(Twist::default());
        // Let the frame leave before the link closes.
        std::thread::sleep(Duration::from_millis(100));
    }
}
