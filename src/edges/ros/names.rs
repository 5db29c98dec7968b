//! Topic, service and frame names under an optional namespace
//! (`--namespace tb3_0`: `/tb3_0/scan`, frame `tb3_0/base_scan`), as a
//! multi-robot ROS launch prefixes them.

use crate::edges::ros::topics;

/// The names of one robot.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Names {
    namespace: String,
}

impl Names {
    /// Names under `namespace` (empty or `None`: the root), which must be a
    /// ROS name: letters, digits, `_` and `/` between parts.
    pub fn new(namespace: Option<&str>) -> Result<Names, String> {
        let ns = namespace.unwrap_or("").trim_matches('/');
        let valid = ns.split('/').all(|part| {
            !part.is_empty()
                && part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && !part.starts_with(|c: char| c.is_ascii_digit())
        });
        if !ns.is_empty() && !valid {
            return Err(format!(
                "--namespace {ns:?}: a ROS name (letters, digits, _, parts separated by /, not starting with a digit)"
            ));
        }
        Ok(Names {
            namespace: ns.to_string(),
        })
    }

    /// A topic or service: `scan` → `/scan` or `/tb3_0/scan`.
    pub fn topic(&self, name: &str) -> String {
        let name = name.trim_start_matches('/');
        if self.namespace.is_empty() {
            format!("/{name}")
        } else {
            format!("/{}/{name}", self.namespace)
        }
    }

    /// A frame: `base_scan` → `base_scan` or `tb3_0/base_scan`.
    pub fn frame(&self, name: &str) -> String {
        if self.namespace.is_empty() {
            name.to_string()
        } else {
            format!("{}/{name}", self.namespace)
        }
    }

    /// A node: `turtlebot3_node` → `/turtlebot3_node` or `/tb3_0/turtlebot3_node`.
    pub fn node(&self, name: &str) -> String {
        self.topic(name)
    }
}

/// Every topic of one robot, by its full name under the namespace,
/// resolved once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicNames {
    /// [`topics::SCAN`].
    pub scan: String,
    /// [`topics::ODOM`].
    pub odom: String,
    /// [`topics::IMU`].
    pub imu: String,
    /// [`topics::MAGNETIC_FIELD`].
    pub mag: String,
    /// [`topics::JOINT_STATES`].
    pub joints: String,
    /// [`topics::TF`].
    pub tf: String,
    /// [`topics::TF_STATIC`].
    pub tf_static: String,
    /// [`topics::MAP`].
    pub map: String,
    /// [`topics::CLOCK`].
    pub clock: String,
    /// [`topics::ROSOUT`].
    pub rosout: String,
    /// [`topics::CMD_VEL`].
    pub cmd_vel: String,
    /// [`topics::PLAN`].
    pub plan: String,
    /// [`topics::AMCL_POSE`].
    pub amcl_pose: String,
    /// [`topics::PARTICLE_CLOUD`].
    pub particles: String,
    /// [`topics::STATUS`].
    pub status: String,
    /// [`topics::TRUTH`].
    pub truth: String,
    /// [`topics::FIELD_MAP`].
    pub field_map: String,
}

impl TopicNames {
    /// The topics under `names`.
    pub fn new(names: &Names) -> TopicNames {
        let t = |spec: topics::TopicSpec| names.topic(spec.name);
        TopicNames {
            scan: t(topics::SCAN),
            odom: t(topics::ODOM),
            imu: t(topics::IMU),
            mag: t(topics::MAGNETIC_FIELD),
            joints: t(topics::JOINT_STATES),
            tf: t(topics::TF),
            tf_static: t(topics::TF_STATIC),
            map: t(topics::MAP),
            clock: t(topics::CLOCK),
            rosout: t(topics::ROSOUT),
            cmd_vel: t(topics::CMD_VEL),
            plan: t(topics::PLAN),
            amcl_pose: t(topics::AMCL_POSE),
            particles: t(topics::PARTICLE_CLOUD),
            status: t(topics::STATUS),
            truth: t(topics::TRUTH),
            field_map: t(topics::FIELD_MAP),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_namespace_prefixes_names_and_frames() {
        let n = Names::new(Some("/tb3_0/")).unwrap();
        assert_eq!(n.topic("scan"), "/tb3_0/scan");
        assert_eq!(n.topic("/navtwin/go_to"), "/tb3_0/navtwin/go_to");
        assert_eq!(n.frame("base_scan"), "tb3_0/base_scan");
        let root = Names::new(None).unwrap();
        assert_eq!(
            (root.topic("scan"), root.frame("odom")),
            ("/scan".into(), "odom".into())
        );
        assert!(Names::new(Some("tb 3")).is_err());
        assert!(Names::new(Some("0tb")).is_err());
    }
}
