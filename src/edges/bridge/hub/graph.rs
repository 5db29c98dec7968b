//! The hub as rosapi sees it: the topics in use with their types and
//! nodes, and the services with theirs, each a copy taken under the lock.

use crate::edges::bridge::hub::state::Hub;
use crate::edges::bridge::names::BRIDGE_NODE;
use crate::edges::bridge::rosapi::{Graph, ServiceInfo, TopicInfo};
use crate::msg::Time;
use crate::rosmsg::Flavor;

impl Graph for Hub {
    fn flavor(&self) -> Flavor {
        Hub::flavor(self)
    }

    fn now(&self) -> Time {
        Hub::now(self)
    }

    fn topics(&self) -> Vec<TopicInfo> {
        let mut list: Vec<TopicInfo> = {
            let st = self.lock();
            st.topics
                .iter()
                .filter(|(_, t)| t.in_use())
                .map(|(name, t)| {
                    let mut publishers: Vec<String> = t.twin_node.iter().cloned().collect();
                    let mut subscribers: Vec<String> = t.twin_subscriber.iter().cloned().collect();
                    if !t.client_publishers.is_empty() {
                        publishers.push(BRIDGE_NODE.to_string());
                    }
                    if !t.subscriptions.is_empty() {
                        subscribers.push(BRIDGE_NODE.to_string());
                    }
                    TopicInfo {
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

    fn services(&self) -> Vec<ServiceInfo> {
        let mut list: Vec<ServiceInfo> = {
            let st = self.lock();
            st.services
                .iter()
                .map(|(name, s)| ServiceInfo {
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
