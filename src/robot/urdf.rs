//! Derives a [`RobotModel`] from a URDF document: wheel radius and separation
//! from the wheel joints and collision cylinders, the footprint from the base
//! collision box, mass and planar inertia from the links, sensor mounts from
//! the frame tree. Nothing about the robot is hard-coded here but the frame
//! names, which are the TurtleBot3's (REP-105 `base_footprint` as the root).

use nalgebra::{Matrix3, Rotation3, Vector3};
use std::collections::HashMap;
use std::path::Path;

use crate::base::bounds;
use crate::base::error::{Error, Result};
use crate::robot::{FixedJoint, Footprint, Mount, RobotModel, RobotParams};

impl RobotModel {
    /// Loads `robot.urdf` and its parameters file `robot.toml` beside it.
    pub fn load(urdf_path: &Path) -> Result<RobotModel> {
        let params = RobotParams::load(&urdf_path.with_extension("toml"))?;
        let text = crate::base::error::read_text(urdf_path)?;
        model_from_urdf(&text, urdf_path, params)
    }
}

/// The robot's root frame on the floor between the wheels.
pub const ROOT_FRAME: &str = "base_footprint";
/// The chassis link whose collision box gives the footprint.
pub const BASE_LINK: &str = "base_link";
/// The two driven wheel joints, left then right.
pub const WHEEL_JOINTS: [&str; 2] = ["wheel_left_joint", "wheel_right_joint"];
/// The sensor frames the simulator mounts sensors on.
pub const SENSOR_LINKS: [&str; 3] = ["base_scan", "imu_link", "mag_link"];

/// A rigid transform in 3-D.
#[derive(Debug, Clone, Copy)]
struct Transform {
    rotation: Rotation3<f64>,
    translation: Vector3<f64>,
}

impl Transform {
    const IDENTITY: Transform = Transform {
        rotation: Rotation3::from_matrix_unchecked(Matrix3::new(
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        )),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    fn from_pose(pose: &urdf_rs::Pose) -> Transform {
        let [r, p, y] = pose.rpy.0;
        Transform {
            rotation: Rotation3::from_euler_angles(r, p, y),
            translation: Vector3::from(pose.xyz.0),
        }
    }

    fn then(&self, child: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * child.rotation,
            translation: self.translation + self.rotation * child.translation,
        }
    }

    fn yaw(&self) -> f64 {
        self.rotation.euler_angles().2
    }
}

/// Builds the model from URDF text read from `path` (named in errors).
pub fn model_from_urdf(text: &str, path: &Path, params: RobotParams) -> Result<RobotModel> {
    let robot = read_robot(text, path)?;
    let frames = frame_tree(&robot, path)?;
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();

    let (wheel_radius, wheel_separation) = wheels(&robot, &links, &frames, path)?;
    let footprint = base_footprint_box(&links, &frames, path)?;
    let (mass, center_of_mass, yaw_inertia) = planar_mass(&robot, &frames, path)?;
    let derived = [
        ("wheel_radius", wheel_radius),
        ("wheel_separation", wheel_separation),
        ("mass", mass),
        ("yaw_inertia", yaw_inertia),
        ("footprint_radius", footprint.circumscribed_radius()),
    ];
    check_derived(&derived, path)?;
    Ok(RobotModel {
        name: robot.name.clone(),
        wheel_radius,
        wheel_separation,
        footprint,
        mass,
        center_of_mass,
        yaw_inertia,
        scan_mount: mount(&frames, SENSOR_LINKS[0], path)?,
        imu_mount: mount(&frames, SENSOR_LINKS[1], path)?,
        mag_mount: mount(&frames, SENSOR_LINKS[2], path)?,
        caster_x: caster_x(&frames),
        fixed_joints: fixed_joints(&robot),
        params,
    })
}

/// Parses the URDF text and checks that every number in it is finite.
fn read_robot(text: &str, path: &Path) -> Result<urdf_rs::Robot> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| Error::invalid(path, "robot", format!("not a readable URDF: {e}")))?;
    if let Some((field, v)) = crate::base::leaves::first_non_finite(&robot) {
        return Err(Error::invalid(
            path,
            field,
            format!("must be a finite number, got {v}"),
        ));
    }
    Ok(robot)
}

/// Wheel radius (the mean of the two wheels' collision cylinders) and
/// separation (the lateral distance between the wheel frames).
fn wheels(
    robot: &urdf_rs::Robot,
    links: &HashMap<&str, &urdf_rs::Link>,
    frames: &HashMap<String, Transform>,
    path: &Path,
) -> Result<(f64, f64)> {
    let mut wheel_points = Vec::new();
    let mut wheel_radii = Vec::new();
    for joint_name in WHEEL_JOINTS {
        let joint = robot
            .joints
            .iter()
            .find(|j| j.name == joint_name)
            .ok_or_else(|| {
                Error::invalid(
                    path,
                    format!("joint {joint_name}"),
                    "missing: a driven wheel joint is required",
                )
            })?;
        let link = joint.child.link.as_str();
        wheel_radii.push(cylinder_radius(links, link, path)?);
        wheel_points.push(frame(frames, link, path)?.translation);
    }
    let wheel_radius = (wheel_radii[0] + wheel_radii[1]) / 2.0;
    let wheel_separation = (wheel_points[0].y - wheel_points[1].y).abs();
    Ok((wheel_radius, wheel_separation))
}

/// The radius of the first cylinder collision of the wheel link `link`.
fn cylinder_radius(links: &HashMap<&str, &urdf_rs::Link>, link: &str, path: &Path) -> Result<f64> {
    links
        .get(link)
        .and_then(|l| {
            l.collision.iter().find_map(|c| match c.geometry {
                urdf_rs::Geometry::Cylinder { radius, .. } => Some(radius),
                _ => None,
            })
        })
        .ok_or_else(|| {
            Error::invalid(
                path,
                format!("link {link}"),
                "the wheel needs a cylinder collision",
            )
        })
}

/// Checks the quantities derived from the links and joints against their
/// bounds.
fn check_derived(derived: &[(&str, f64)], path: &Path) -> Result<()> {
    let derived: Vec<(String, crate::base::leaves::Leaf)> = derived
        .iter()
        .map(|(name, v)| (name.to_string(), crate::base::leaves::Leaf::Float(*v)))
        .collect();
    bounds::check(bounds::Source::Urdf, &derived, &[]).map_err(|v| {
        Error::invalid(
            path,
            format!("{} (from the links and joints)", v.field),
            v.message,
        )
    })
}

/// The mount of the sensor frame `name`: its position and yaw in the root
/// frame.
fn mount(frames: &HashMap<String, Transform>, name: &str, path: &Path) -> Result<Mount> {
    let t = frame(frames, name, path)?;
    Ok(Mount {
        x: t.translation.x,
        y: t.translation.y,
        z: t.translation.z,
        yaw: t.yaw(),
    })
}

/// The robot's fixed joints, in document order.
fn fixed_joints(robot: &urdf_rs::Robot) -> Vec<FixedJoint> {
    robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .map(|j| FixedJoint {
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            xyz: j.origin.xyz.0,
            rpy: j.origin.rpy.0,
        })
        .collect()
}

/// The pose of every link in the root frame, walking the joints from the root.
fn frame_tree(robot: &urdf_rs::Robot, path: &Path) -> Result<HashMap<String, Transform>> {
    if !robot.links.iter().any(|l| l.name == ROOT_FRAME) {
        return Err(Error::invalid(
            path,
            format!("link {ROOT_FRAME}"),
            "missing: the root frame on the floor is required",
        ));
    }
    // A joint to or from an undeclared link would otherwise make up a frame
    // the robot does not have.
    for joint in &robot.joints {
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !robot.links.iter().any(|l| &l.name == link) {
                return Err(Error::invalid(
                    path,
                    format!("joint {}", joint.name),
                    format!("its {role} link {link} is missing (not declared as a link)"),
                ));
            }
        }
    }
    let mut frames = HashMap::from([(ROOT_FRAME.to_string(), Transform::IDENTITY)]);
    // Joints may come in any order: sweep until no joint adds a frame.
    loop {
        let mut added = false;
        for joint in &robot.joints {
            if frames.contains_key(&joint.child.link) {
                continue;
            }
            if let Some(parent) = frames.get(&joint.parent.link).copied() {
                frames.insert(
                    joint.child.link.clone(),
                    parent.then(&Transform::from_pose(&joint.origin)),
                );
                added = true;
            }
        }
        if !added {
            break;
        }
    }
    Ok(frames)
}

fn frame(frames: &HashMap<String, Transform>, name: &str, path: &Path) -> Result<Transform> {
    frames.get(name).copied().ok_or_else(|| {
        Error::invalid(
            path,
            format!("link {name}"),
            format!("missing, or not connected to {ROOT_FRAME}"),
        )
    })
}

fn base_footprint_box(
    links: &HashMap<&str, &urdf_rs::Link>,
    frames: &HashMap<String, Transform>,
    path: &Path,
) -> Result<Footprint> {
    let base = links
        .get(BASE_LINK)
        .ok_or_else(|| Error::invalid(path, format!("link {BASE_LINK}"), "missing"))?;
    let (collision, size) = base
        .collision
        .iter()
        .find_map(|c| match &c.geometry {
            urdf_rs::Geometry::Box { size } => Some((c, size.0)),
            _ => None,
        })
        .ok_or_else(|| {
            Error::invalid(
                path,
                format!("link {BASE_LINK}"),
                "needs a box collision for the footprint",
            )
        })?;
    let to_root = frame(frames, BASE_LINK, path)?.then(&Transform::from_pose(&collision.origin));
    let mut fp = Footprint {
        min_x: f64::MAX,
        max_x: f64::MIN,
        min_y: f64::MAX,
        max_y: f64::MIN,
    };
    for sx in [-0.5, 0.5] {
        for sy in [-0.5, 0.5] {
            for sz in [-0.5, 0.5] {
                let corner = to_root.translation
                    + to_root.rotation * Vector3::new(sx * size[0], sy * size[1], sz * size[2]);
                fp.min_x = fp.min_x.min(corner.x);
                fp.max_x = fp.max_x.max(corner.x);
                fp.min_y = fp.min_y.min(corner.y);
                fp.max_y = fp.max_y.max(corner.y);
            }
        }
    }
    Ok(fp)
}

/// Total mass, planar centre of mass, and the inertia about the vertical axis
/// through it: each link's inertia tensor rotated into the root frame, plus the
/// parallel-axis term of its offset.
fn planar_mass(
    robot: &urdf_rs::Robot,
    frames: &HashMap<String, Transform>,
    path: &Path,
) -> Result<(f64, (f64, f64), f64)> {
    let mut parts = Vec::new();
    for link in &robot.links {
        let m = link.inertial.mass.value;
        if m == 0.0 {
            continue;
        }
        if !(m.is_finite() && m > 0.0) {
            return Err(Error::invalid(
                path,
                format!("link {} inertial.mass", link.name),
                "must be positive",
            ));
        }
        let Some(link_frame) = frames.get(&link.name) else {
            continue;
        };
        let t = link_frame.then(&Transform::from_pose(&link.inertial.origin));
        let i = &link.inertial.inertia;
        let tensor = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let in_root = t.rotation.matrix() * tensor * t.rotation.matrix().transpose();
        parts.push((m, t.translation, in_root[(2, 2)]));
    }
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if mass <= 0.0 {
        return Err(Error::invalid(path, "inertial", "the links have no mass"));
    }
    let cx = parts.iter().map(|p| p.0 * p.1.x).sum::<f64>() / mass;
    let cy = parts.iter().map(|p| p.0 * p.1.y).sum::<f64>() / mass;
    let izz = parts
        .iter()
        .map(|(m, at, izz)| izz + m * ((at.x - cx).powi(2) + (at.y - cy).powi(2)))
        .sum();
    Ok((mass, (cx, cy), izz))
}

/// Mean x of the links whose name says they are casters.
fn caster_x(frames: &HashMap<String, Transform>) -> f64 {
    let xs: Vec<f64> = frames
        .iter()
        .filter(|(name, _)| name.contains("caster"))
        .map(|(_, t)| t.translation.x)
        .collect();
    if xs.is_empty() {
        0.0
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}
