//! The twin on a ROS 2 graph: its topics and services (the rosbridge
//! table, [`crate::edges::ros::topics`]) as DDS endpoints on the nodes of a
//! real TurtleBot3 bringup; what ROS 2 nodes send handed to the served run
//! as the same [`TwinRequest`]s rosbridge clients make; the run's messages
//! written as CDR.

use std::collections::HashMap;
use std::sync::mpsc::Sender;

use serde_json::Value;
use tokio::sync::oneshot;

use crate::base::error::{Error, Result};
use crate::edges::bridge::TwinRequest;
use crate::edges::dds::network::DdsConfig;
use crate::edges::dds::participant::{
    Answer, AnswerState, Endpoint, GraphSpec, Handler, Participant, ServiceEndpoint,
};
use crate::edges::dds::qos;
use crate::edges::dds::raw::RawCdr;
use crate::edges::ros::names::{Names, once_each};
use crate::edges::ros::topics::{Capabilities, TWIN_NODE, TopicSpec};
use crate::msg::Time;
use crate::rosmsg::cdr;
use crate::rosmsg::json;
use crate::rosmsg::registry;

/// The endpoints of every robot of `robots` (a fleet's, or one), each
/// under its names; what they share (`/map`, `/clock`) once.
pub fn twin_graph(robots: &[Names], capabilities: &Capabilities) -> GraphSpec {
    let endpoint = |(names, t, topic): (&Names, TopicSpec, String)| Endpoint {
        topic,
        ty: t.ty.to_string(),
        qos: qos::of(&t),
        node: names.node(t.node),
    };
    let topics = |specs: Vec<TopicSpec>| -> Vec<Endpoint> {
        once_each(robots, &specs, |t| t.name)
            .into_iter()
            .map(endpoint)
            .collect()
    };
    GraphSpec {
        writers: topics(capabilities.published()),
        readers: topics(capabilities.subscribed()),
        services: once_each(robots, &capabilities.services(), |s| s.name)
            .into_iter()
            .map(|(names, s, name)| ServiceEndpoint {
                name,
                ty: s.ty.to_string(),
                node: names.node(TWIN_NODE),
            })
            .collect(),
    }
}

/// Joins the graph of `config` as the twin of `robots` (each under its
/// names); what nodes send goes to `to_twin`.
pub fn start_twin(
    config: &DdsConfig,
    robots: &[Names],
    capabilities: &Capabilities,
    to_twin: Sender<TwinRequest>,
) -> Result<Participant> {
    let spec = twin_graph(robots, capabilities);
    let handler = TwinHandler {
        topics: spec
            .readers
            .iter()
            .map(|r| (r.topic.clone(), r.ty.clone()))
            .collect(),
        services: spec
            .services
            .iter()
            .map(|s| (s.name.clone(), s.ty.clone()))
            .collect(),
        to_twin,
    };
    Participant::start(config, spec, Box::new(handler)).map_err(Error::Request)
}

/// Hands samples and calls to the served run.
struct TwinHandler {
    /// Topic → its ROS type.
    topics: HashMap<String, String>,
    /// Service → its ROS type.
    services: HashMap<String, String>,
    to_twin: Sender<TwinRequest>,
}

impl Handler for TwinHandler {
    fn sample(&mut self, topic: &str, sample: RawCdr) {
        let reg = registry();
        let Some(def) = self.topics.get(topic).and_then(|ty| reg.message(ty)) else {
            return;
        };
        match cdr::decode(reg, def, &sample.0) {
            Ok(value) => {
                let _ = self.to_twin.send(TwinRequest::Message {
                    topic: topic.to_string(),
                    value,
                    from: None,
                });
            }
            Err(e) => eprintln!(
                "navtwin: DDS: {topic}: a sample that is not a {}: {e}",
                def.name
            ),
        }
    }

    fn call(&mut self, service: &str, request: RawCdr) -> Answer {
        let reg = registry();
        let Some(def) = self.services.get(service).and_then(|ty| reg.service(ty)) else {
            return Box::new(|| AnswerState::Failed);
        };
        let value = match cdr::decode(reg, &def.request, &request.0) {
            Ok(v) => v,
            Err(e) => {
                eprintln!(
                    "navtwin: DDS: {service}: a request that is not a {}: {e}",
                    def.name
                );
                return Box::new(|| AnswerState::Failed);
            }
        };
        let (reply, mut answer) = oneshot::channel();
        let _ = self.to_twin.send(TwinRequest::Call {
            service: service.to_string(),
            request: value,
            reply,
        });
        let (name, response) = (service.to_string(), def.response.clone());
        Box::new(move || match answer.try_recv() {
            Ok(Ok(value)) => match encode_response(&response, &value) {
                Ok(bytes) => AnswerState::Ready(RawCdr(bytes)),
                Err(e) => {
                    eprintln!("navtwin: DDS: {name}: {e}");
                    AnswerState::Failed
                }
            },
            Ok(Err(e)) => {
                eprintln!("navtwin: DDS: {name}: {e}");
                AnswerState::Failed
            }
            Err(oneshot::error::TryRecvError::Empty) => AnswerState::Waiting,
            Err(oneshot::error::TryRecvError::Closed) => AnswerState::Failed,
        })
    }
}

/// The CDR of a canonical-or-partial response `value` of `def`.
fn encode_response(
    def: &crate::rosmsg::schema::MessageDef,
    value: &Value,
) -> std::result::Result<Vec<u8>, String> {
    let reg = registry();
    let value = json::normalize(reg, def, value, Time::default()).map_err(|e| e.to_string())?;
    cdr::encode(reg, def, &value).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edges::ros::topics::{self, Capabilities};

    #[test]
    fn a_namespace_puts_every_endpoint_and_node_under_it() {
        let names = Names::new(Some("tb3_0")).unwrap();
        let caps = Capabilities {
            services: true,
            particle_filter: true,
            stamped_cmd_vel: false,
            field_map: false,
        };
        let spec = twin_graph(std::slice::from_ref(&names), &caps);
        let scan = spec
            .writers
            .iter()
            .find(|w| w.topic == "/tb3_0/scan")
            .unwrap();
        assert_eq!(scan.node, "/tb3_0/hlds_laser_publisher");
        assert_eq!(scan.qos, qos::SENSOR_DATA);
        let cmd = spec
            .readers
            .iter()
            .find(|r| r.topic == "/tb3_0/cmd_vel")
            .unwrap();
        assert_eq!(cmd.node, "/tb3_0/turtlebot3_node");
        assert!(
            spec.services
                .iter()
                .all(|s| s.name.starts_with("/tb3_0/navtwin/") && s.node == "/tb3_0/navtwin")
        );
        assert_eq!(spec.writers.len(), caps.published().len());
        assert!(
            spec.readers
                .iter()
                .any(|r| r.topic == "/tb3_0/initialpose" && r.ty == topics::INITIAL_POSE.ty)
        );
    }

    #[test]
    fn a_fleet_has_each_robots_endpoints_and_one_map_and_clock() {
        let caps = Capabilities {
            services: true,
            particle_filter: true,
            stamped_cmd_vel: false,
            field_map: true,
        };
        let robots = [
            Names::member("tb3_0").unwrap(),
            Names::member("tb3_1").unwrap(),
        ];
        let spec = twin_graph(&robots, &caps);
        let writers = |topic: &str| spec.writers.iter().filter(|w| w.topic == topic).count();
        assert_eq!((writers("/map"), writers("/clock")), (1, 1));
        assert_eq!((writers("/tb3_0/scan"), writers("/tb3_1/scan")), (1, 1));
        assert_eq!(writers("/navtwin/field_map"), 1);
        assert!(spec.readers.iter().any(|r| r.topic == "/tb3_1/cmd_vel"));
        assert_eq!(
            spec.services
                .iter()
                .filter(|s| s.name == "/navtwin/reset")
                .count(),
            1
        );
        assert_eq!(spec.writers.len(), 2 * caps.published().len() - 3);
    }
}
