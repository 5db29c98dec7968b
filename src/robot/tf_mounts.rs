//! Sensor mounts from a `/tf_static` message, as a real robot's
//! `robot_state_publisher` sends them: `base_scan`, `imu_link` and
//! `mag_link` in `base_footprint`, chained through `base_link` as the
//! URDF's fixed joints put them.

use std::collections::BTreeMap;

use crate::msg::geometry::TfMessage;
use crate::robot::{Mount, RobotModel};

/// How many parents a chain may climb before it is given up as a loop.
const MAX_DEPTH: usize = 8;

/// Sets every mount of `model` that `tf` places in `base_footprint`;
/// whether any was set. Frame names may carry a namespace (`tb3_0/base_scan`).
pub fn apply(model: &mut RobotModel, tf: &TfMessage) -> bool {
    let strip = |f: &str| f.rsplit('/').next().unwrap_or(f).to_string();
    let parent_of: BTreeMap<String, (String, [f64; 3], f64)> = tf
        .transforms
        .iter()
        .map(|t| {
            let v = t.transform.translation;
            (
                strip(&t.child_frame_id),
                (
                    strip(&t.header.frame_id),
                    [v.x, v.y, v.z],
                    t.transform.rotation.yaw(),
                ),
            )
        })
        .collect();
    let in_footprint = |frame: &str| -> Option<Mount> {
        let (mut x, mut y, mut z, mut yaw) = (0.0, 0.0, 0.0, 0.0);
        let mut at = frame.to_string();
        for _ in 0..MAX_DEPTH {
            if at == "base_footprint" {
                return Some(Mount { x, y, z, yaw });
            }
            let (parent, t, dyaw) = parent_of.get(&at)?;
            // Planar chaining: the parents are level on a TurtleBot3.
            let (s, c) = yaw.sin_cos();
            let (tx, ty) = (t[0] * c - t[1] * s, t[0] * s + t[1] * c);
            (x, y, z, yaw) = (x + tx, y + ty, z + t[2], yaw + dyaw);
            at = parent.clone();
        }
        None
    };
    let mut any = false;
    for (frame, mount) in [
        ("base_scan", &mut model.scan_mount),
        ("imu_link", &mut model.imu_mount),
        ("mag_link", &mut model.mag_mount),
    ] {
        if let Some(m) = in_footprint(frame) {
            *mount = m;
            any = true;
        }
    }
    any
}
