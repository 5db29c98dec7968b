//! The topics and services of the twin, named, typed and placed on nodes
//! as on a real TurtleBot3 under ROS 2 (turtlebot3-facts.md §2.4, §3.2;
//! ros-interop.md §1.5): `turtlebot3_node` publishes odometry, IMU,
//! magnetometer, joint states and `odom → base_footprint`; the LDS-01
//! driver `/scan`; `robot_state_publisher` the URDF's fixed joints on
//! `/tf_static`; `map_server` the world's `/map`; AMCL its pose, particles and
//! `map → odom`; the twin's navigator `/plan`, `/cmd_vel` and `/rosout`.

/// One topic of the twin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicSpec {
    /// The name under the robot's namespace (no leading slash).
    pub name: &'static str,
    /// Its type.
    pub ty: &'static str,
    /// Whether a new subscriber gets the last message at once.
    pub latched: bool,
    /// The node that publishes (or subscribes to) it.
    pub node: &'static str,
}

const fn topic(name: &'static str, ty: &'static str, node: &'static str) -> TopicSpec {
    TopicSpec {
        name,
        ty,
        latched: false,
        node,
    }
}

/// The base driver (OpenCR + `turtlebot3_node`).
pub const ROBOT_NODE: &str = "turtlebot3_node";
/// The LDS-01 driver.
pub const LIDAR_NODE: &str = "hlds_laser_publisher";
/// The twin's services: navigator, survey, online map, and the simulator's clock.
pub const TWIN_NODE: &str = "navtwin";
/// The localizer.
pub const LOCALIZER_NODE: &str = "amcl";

/// `/scan`: the LDS-01 at 5 Hz, `0.0` for no return.
pub const SCAN: TopicSpec = topic("scan", "sensor_msgs/msg/LaserScan", LIDAR_NODE);
/// `/odom`: firmware odometry.
pub const ODOM: TopicSpec = topic("odom", "nav_msgs/msg/Odometry", ROBOT_NODE);
/// `/imu`.
pub const IMU: TopicSpec = topic("imu", "sensor_msgs/msg/Imu", ROBOT_NODE);
/// `/magnetic_field`: the RM3100, tesla.
pub const MAGNETIC_FIELD: TopicSpec = topic(
    "magnetic_field",
    "sensor_msgs/msg/MagneticField",
    ROBOT_NODE,
);
/// `/joint_states`: the wheel encoders.
pub const JOINT_STATES: TopicSpec = topic("joint_states", "sensor_msgs/msg/JointState", ROBOT_NODE);
/// `/tf`: `odom → base_footprint` (and `map → odom` from the localizer).
pub const TF: TopicSpec = topic("tf", "tf2_msgs/msg/TFMessage", ROBOT_NODE);
/// `/tf_static`: the URDF's fixed joints, latched.
pub const TF_STATIC: TopicSpec = TopicSpec {
    latched: true,
    ..topic(
        "tf_static",
        "tf2_msgs/msg/TFMessage",
        "robot_state_publisher",
    )
};
/// `/map`: the world's occupancy grid, latched.
pub const MAP: TopicSpec = TopicSpec {
    latched: true,
    ..topic("map", "nav_msgs/msg/OccupancyGrid", "map_server")
};
/// `/clock`: simulated time.
pub const CLOCK: TopicSpec = topic("clock", "rosgraph_msgs/msg/Clock", TWIN_NODE);
/// `/rosout`: the services' events.
pub const ROSOUT: TopicSpec = topic("rosout", "rcl_interfaces/msg/Log", TWIN_NODE);
/// `/cmd_vel` as the twin's navigator publishes it.
pub const CMD_VEL: TopicSpec = topic("cmd_vel", "geometry_msgs/msg/Twist", TWIN_NODE);
/// `/cmd_vel` when the robot wants it stamped.
pub const CMD_VEL_STAMPED: TopicSpec =
    topic("cmd_vel", "geometry_msgs/msg/TwistStamped", TWIN_NODE);
/// `/plan`: each new plan.
pub const PLAN: TopicSpec = topic("plan", "nav_msgs/msg/Path", TWIN_NODE);
/// `/amcl_pose`: the estimate at each filter update.
pub const AMCL_POSE: TopicSpec = topic(
    "amcl_pose",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    LOCALIZER_NODE,
);
/// `/particlecloud`: the filter's particles at each update.
pub const PARTICLE_CLOUD: TopicSpec = topic(
    "particlecloud",
    "geometry_msgs/msg/PoseArray",
    LOCALIZER_NODE,
);
/// `/goal_pose`: a navigator goal.
pub const GOAL_POSE: TopicSpec = topic("goal_pose", "geometry_msgs/msg/PoseStamped", TWIN_NODE);
/// `/initialpose`: resets the localizer.
pub const INITIAL_POSE: TopicSpec = topic(
    "initialpose",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    LOCALIZER_NODE,
);
/// `/navtwin/status`: mode, state, destination, last event.
pub const STATUS: TopicSpec = topic("navtwin/status", "navtwin_msgs/msg/Status", TWIN_NODE);
/// `/navtwin/field_map`: the online GP map's |B| at each solve (and every 5 s).
pub const FIELD_MAP: TopicSpec = topic("navtwin/field_map", "navtwin_msgs/msg/FieldMap", TWIN_NODE);
/// `/navtwin/truth`: the true pose in `map` (the twin only; evaluation and display).
pub const TRUTH: TopicSpec = topic("navtwin/truth", "nav_msgs/msg/Odometry", TWIN_NODE);

/// One service of the twin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceSpec {
    /// The name under the robot's namespace.
    pub name: &'static str,
    /// Its type.
    pub ty: &'static str,
}

/// The thesis GUI's manual/auto switch: `data` true for auto.
pub const SET_AUTO_MODE: ServiceSpec = ServiceSpec {
    name: "navtwin/set_auto_mode",
    ty: "std_srvs/srv/SetBool",
};
/// Go to a destination (landmark, `x,y`, `max_field`, `min_field`, `…@online`).
pub const GO_TO: ServiceSpec = ServiceSpec {
    name: "navtwin/go_to",
    ty: "navtwin_msgs/srv/GoTo",
};
/// Drop the goal being driven to.
pub const CANCEL: ServiceSpec = ServiceSpec {
    name: "navtwin/cancel",
    ty: "std_srvs/srv/Trigger",
};
/// The latest magnetometer reading.
pub const READ_FIELD: ServiceSpec = ServiceSpec {
    name: "navtwin/read_field",
    ty: "navtwin_msgs/srv/ReadField",
};
/// The destinations `go_to` knows, and where they are.
pub const DESTINATIONS: ServiceSpec = ServiceSpec {
    name: "navtwin/destinations",
    ty: "navtwin_msgs/srv/ListDestinations",
};
/// Start the run again from its beginning.
pub const RESET: ServiceSpec = ServiceSpec {
    name: "navtwin/reset",
    ty: "std_srvs/srv/Trigger",
};

/// What a run has, which decides what it publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capabilities {
    /// The scenario drives by the services (navigator, localizer).
    pub services: bool,
    /// Its localizer is a particle filter.
    pub particle_filter: bool,
    /// `/cmd_vel` is `TwistStamped`.
    pub stamped_cmd_vel: bool,
    /// It maps the field online (`[mapping]`).
    pub field_map: bool,
}

impl Capabilities {
    /// What a run of `scenario` has: services when it drives by them, a
    /// particle filter when it localizes by AMCL (or fused), a field map
    /// when it maps online.
    pub fn of(scenario: &crate::run::scenario::Scenario, stamped_cmd_vel: bool) -> Capabilities {
        use crate::services::localize::kind::LocalizerKind;
        let services = scenario.drives();
        Capabilities {
            services,
            particle_filter: services
                && matches!(
                    scenario.mission.localization.method,
                    LocalizerKind::Amcl | LocalizerKind::Fused
                ),
            stamped_cmd_vel,
            field_map: services && scenario.mission.mapping.is_some(),
        }
    }

    /// The topics the twin publishes.
    pub fn published(&self) -> Vec<TopicSpec> {
        let mut list = vec![
            SCAN,
            ODOM,
            IMU,
            MAGNETIC_FIELD,
            JOINT_STATES,
            TF,
            TF_STATIC,
            MAP,
            CLOCK,
            ROSOUT,
            self.cmd_vel(),
            STATUS,
            TRUTH,
        ];
        if self.services {
            list.push(PLAN);
        }
        if self.particle_filter {
            list.extend([AMCL_POSE, PARTICLE_CLOUD]);
        }
        if self.field_map {
            list.push(FIELD_MAP);
        }
        list
    }

    /// The topics the twin listens to.
    pub fn subscribed(&self) -> Vec<TopicSpec> {
        let mut list = vec![TopicSpec {
            node: ROBOT_NODE,
            ..self.cmd_vel()
        }];
        if self.services {
            list.extend([GOAL_POSE, INITIAL_POSE]);
        }
        list
    }

    /// The `/cmd_vel` topic in its configured type.
    pub fn cmd_vel(&self) -> TopicSpec {
        if self.stamped_cmd_vel {
            CMD_VEL_STAMPED
        } else {
            CMD_VEL
        }
    }

    /// The services the twin offers.
    pub fn services(&self) -> Vec<ServiceSpec> {
        let mut list = vec![READ_FIELD, RESET, DESTINATIONS];
        if self.services {
            list.extend([SET_AUTO_MODE, GO_TO, CANCEL]);
        }
        list
    }
}
