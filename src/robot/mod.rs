//! The robot, in the model layer with [`crate::world`]: a [`RobotModel`]
//! derived from a URDF file ([`urdf`]) plus the small parameters file beside
//! it (drive limits, wheel loop, floor contact; [`params`]), the sensor
//! mounts a `/tf_static` gives ([`tf_mounts`]), the magnetometer's
//! calibration ([`calibration`]) and the robot's face to the services
//! ([`interface::RobotInterface`]).

pub mod calibration;
pub mod interface;
pub mod params;
pub mod tf_mounts;
pub mod urdf;

pub use params::RobotParams;

/// A sensor or frame mount: position in `base_footprint` (metres) and yaw (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mount {
    /// Forward offset.
    pub x: f64,
    /// Leftward offset.
    pub y: f64,
    /// Height above the floor.
    pub z: f64,
    /// Rotation about z relative to the robot.
    pub yaw: f64,
}

/// A fixed joint of the URDF: where `child` sits in `parent` (what
/// `robot_state_publisher` puts on `/tf_static`).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedJoint {
    /// The parent link.
    pub parent: String,
    /// The child link.
    pub child: String,
    /// Translation, m.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw, rad.
    pub rpy: [f64; 3],
}

/// The footprint: the base collision box projected on the floor, in `base_footprint`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Rearmost x.
    pub min_x: f64,
    /// Foremost x.
    pub max_x: f64,
    /// Rightmost y.
    pub min_y: f64,
    /// Leftmost y.
    pub max_y: f64,
}

impl Footprint {
    /// The radius of the smallest circle about `base_footprint` holding the footprint.
    pub fn circumscribed_radius(&self) -> f64 {
        let far_x = self.min_x.abs().max(self.max_x.abs());
        let far_y = self.min_y.abs().max(self.max_y.abs());
        far_x.hypot(far_y)
    }
}

/// Everything the simulator and the services need to know of a robot.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// The URDF robot name.
    pub name: String,
    /// Wheel radius in metres, from the wheel collision cylinders.
    pub wheel_radius: f64,
    /// Distance between the wheel contact points in metres, from the wheel joints.
    pub wheel_separation: f64,
    /// Footprint from the base collision box.
    pub footprint: Footprint,
    /// Total mass of all links, kg.
    pub mass: f64,
    /// Centre of mass in `base_footprint` (x, y), metres.
    pub center_of_mass: (f64, f64),
    /// Moment of inertia about the vertical axis through the centre of mass, kg·m².
    pub yaw_inertia: f64,
    /// The LiDAR frame `base_scan`.
    pub scan_mount: Mount,
    /// The IMU frame `imu_link`.
    pub imu_mount: Mount,
    /// The magnetometer frame `mag_link`.
    pub mag_mount: Mount,
    /// Mean x of the caster links in `base_footprint` (0 when there are none).
    pub caster_x: f64,
    /// The URDF's fixed joints, in file order.
    pub fixed_joints: Vec<FixedJoint>,
    /// Parameters from the file beside the URDF.
    pub params: RobotParams,
}

impl RobotModel {
    /// Fraction of the robot's weight carried by the two driven wheels (the rest
    /// rests on the casters), from the centre of mass and the caster position.
    pub fn wheel_load_fraction(&self, caster_x: f64) -> f64 {
        if caster_x >= 0.0 {
            return 1.0;
        }
        ((self.center_of_mass.0 - caster_x) / (0.0 - caster_x)).clamp(0.0, 1.0)
    }
}

impl RobotModel {
    /// A few lines describing the model, for `navtwin robot`.
    pub fn describe(&self) -> String {
        let fp = &self.footprint;
        let mount = |m: &Mount| format!("({:+.3}, {:+.3}, {:.3}) yaw {:+.3}", m.x, m.y, m.z, m.yaw);
        format!(
            "{}\n  wheels: radius {:.4} m, separation {:.4} m\n  footprint: x {:+.3}..{:+.3}, y {:+.3}..{:+.3} m\n  \
             mass {:.4} kg, centre of mass ({:+.4}, {:+.4}), yaw inertia {:.5} kg m2\n  \
             base_scan {}\n  imu_link {}\n  mag_link {}\n  limits: {} m/s, {} rad/s",
            self.name,
            self.wheel_radius,
            self.wheel_separation,
            fp.min_x,
            fp.max_x,
            fp.min_y,
            fp.max_y,
            self.mass,
            self.center_of_mass.0,
            self.center_of_mass.1,
            self.yaw_inertia,
            mount(&self.scan_mount),
            mount(&self.imu_mount),
            mount(&self.mag_mount),
            self.params.drive.max_linear,
            self.params.drive.max_angular,
        )
    }
}
