//! Where a served run's messages go: the rosbridge hub (its clients) and,
//! with `--ros2`, the DDS participant (the ROS 2 graph).

use std::sync::Arc;

use crate::edges::bridge::Hub;
use crate::edges::dds::participant::Participant;
use crate::edges::dds::raw::RawCdr;
use crate::edges::ros::publisher::TopicSink;
use crate::msg::Time;
use crate::rosmsg::convert::RosMessage;

/// The hub and the ROS 2 participant, if one runs.
pub struct Wire {
    /// The rosbridge hub (no clients when rosbridge is not served).
    pub hub: Arc<Hub>,
    /// The twin on the ROS 2 graph.
    pub dds: Option<Participant>,
}

impl TopicSink for Wire {
    fn wants(&self, topic: &str) -> bool {
        self.hub.wants(topic) || self.dds.as_ref().is_some_and(|d| d.wants(topic))
    }

    fn publish<T: RosMessage + Send + Sync + 'static>(&mut self, topic: &str, msg: T) {
        let Some(dds) = self.dds.as_ref().filter(|d| d.wants(topic)) else {
            self.hub.publish(topic, msg);
            return;
        };
        if self.hub.wants(topic) {
            // Both want it: the DDS sample is encoded here, the message
            // goes on to the hub.
            if let Ok(bytes) = crate::rosmsg::cdr::to_cdr(&msg) {
                dds.write(topic, RawCdr(bytes));
            }
            self.hub.publish(topic, msg);
        } else {
            self.hub.count(topic);
            dds.write_message(topic, msg);
        }
    }

    fn set_time(&mut self, now: Time) {
        self.hub.set_time(now);
    }
}
