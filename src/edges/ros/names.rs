//! Topic, service and frame names under an optional namespace
//! (`--namespace tb3_0`: `/tb3_0/scan`, frame `tb3_0/base_scan`), as a
//! multi-robot ROS launch prefixes them. A fleet's robots are each under
//! their own name, but share what is the world's: one `/map` in frame
//! `map`, one `/clock`, the fleet's one field map and its reset.

use crate::edges::ros::topics;

/// What a fleet's robots share, by name under the root: the world's map,
/// the clock, the fleet's one online field map, and the reset (of them all).
const SHARED: [&str; 4] = [
    topics::MAP.name,
    topics::CLOCK.name,
    topics::FIELD_MAP.name,
    topics::RESET.name,
];

/// The frame a fleet's robots share.
const SHARED_FRAME: &str = "map";

/// The names of one robot.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Names {
    namespace: String,
    /// A fleet's robot: the world's names stay at the root.
    member: bool,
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
            member: false,
        })
    }

    /// The names of fleet robot `name` (a namespace): its own under it,
    /// the world's ([`SHARED`], frame `map`) at the root.
    pub fn member(name: &str) -> Result<Names, String> {
        Ok(Names {
            member: true,
            ..Names::new(Some(name))?
        })
    }

    /// Whether `name` is the world's rather than this robot's.
    fn shared(&self, name: &str) -> bool {
        self.member && SHARED.contains(&name)
    }

    /// A topic or service: `scan` → `/scan` or `/tb3_0/scan`.
    pub fn topic(&self, name: &str) -> String {
        let name = name.trim_start_matches('/');
        if self.namespace.is_empty() || self.shared(name) {
            format!("/{name}")
        } else {
            format!("/{}/{name}", self.namespace)
        }
    }

    /// A frame: `base_scan` → `base_scan` or `tb3_0/base_scan`.
    pub fn frame(&self, name: &str) -> String {
        if self.namespace.is_empty() || (self.member && name == SHARED_FRAME) {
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

/// The names each robot of `scenario` is published under: a fleet's
/// robots under theirs ([`Names::member`]), a lone robot under
/// `namespace` (or the root).
pub fn of_scenario(
    scenario: &crate::run::scenario::Scenario,
    namespace: Option<&str>,
) -> Result<Vec<Names>, String> {
    if scenario.robots.is_empty() {
        return Ok(vec![Names::new(namespace)?]);
    }
    scenario
        .robots
        .iter()
        .map(|r| Names::member(&r.name))
        .collect()
}

/// Each of `specs` (topics or services, named by `name`) under each of
/// `robots`' names, with its full name, robot by robot and once each: what
/// the robots share (`/map`, `/clock`) comes with the first robot.
pub fn once_each<'n, T: Copy>(
    robots: &'n [Names],
    specs: &[T],
    name: impl Fn(&T) -> &'static str,
) -> Vec<(&'n Names, T, String)> {
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for names in robots {
        for spec in specs {
            let full = names.topic(name(spec));
            if seen.insert(full.clone()) {
                out.push((names, *spec, full));
            }
        }
    }
    out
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

    #[test]
    fn a_fleet_robot_shares_the_worlds_names_and_keeps_its_own() {
        let n = Names::member("tb3_1").unwrap();
        assert_eq!(n.topic("scan"), "/tb3_1/scan");
        assert_eq!(n.topic("navtwin/go_to"), "/tb3_1/navtwin/go_to");
        assert_eq!(n.frame("odom"), "tb3_1/odom");
        assert_eq!(
            (n.topic("map"), n.topic("clock"), n.frame("map")),
            ("/map".into(), "/clock".into(), "map".into())
        );
        assert_eq!(n.topic("navtwin/field_map"), "/navtwin/field_map");
        assert_eq!(n.topic("navtwin/reset"), "/navtwin/reset");
        let lone = Names::new(Some("tb3_1")).unwrap();
        assert_eq!(
            (lone.topic("map"), lone.frame("map")),
            ("/tb3_1/map".into(), "tb3_1/map".into()),
            "a lone robot under a namespace keeps everything under it"
        );
    }
}
