// Planar poses and the transform tree from /tf and /tf_static: enough to
// put the robot, its scan and its true pose on the map, whatever the
// namespace calls the frames.

// The yaw of a quaternion (rotation about z).
export function yawOf(q) {
  return Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
}

// A geometry_msgs/Pose as {x, y, yaw}.
export function planar(pose) {
  return { x: pose.position.x, y: pose.position.y, yaw: yawOf(pose.orientation) };
}

// `b` expressed in `a`'s parent frame (a ∘ b).
export function compose(a, b) {
  const c = Math.cos(a.yaw);
  const s = Math.sin(a.yaw);
  return { x: a.x + c * b.x - s * b.y, y: a.y + s * b.x + c * b.y, yaw: a.yaw + b.yaw };
}

// A frame's name without ROS 1's leading slash.
export function frameName(name) {
  return (name || "").replace(/^\//, "");
}

export class Frames {
  constructor() {
    this.parents = new Map(); // child -> {parent, pose}
  }

  // Takes every transform of a tf2_msgs/TFMessage.
  take(message) {
    for (const t of message.transforms || []) {
      const r = t.transform.rotation;
      const p = t.transform.translation;
      this.parents.set(frameName(t.child_frame_id), {
        parent: frameName(t.header.frame_id),
        pose: { x: p.x, y: p.y, yaw: yawOf(r) },
      });
    }
  }

  // Forgets every transform (a new connection may serve another run).
  clear() {
    this.parents.clear();
  }

  // The pose of `frame` in `target`, or null when the tree does not join
  // them (walking up from `frame` only: target is an ancestor).
  lookup(target, frame) {
    target = frameName(target);
    let name = frameName(frame);
    let pose = { x: 0, y: 0, yaw: 0 };
    for (let hops = 0; hops < 32; hops++) {
      if (name === target) return pose;
      const link = this.parents.get(name);
      if (!link) return null;
      pose = compose(link.pose, pose);
      name = link.parent;
    }
    return null;
  }

  // The root of the tree above `frame` (the map, or odom with no localizer).
  root(frame) {
    let name = frameName(frame);
    for (let hops = 0; hops < 32 && this.parents.has(name); hops++) name = this.parents.get(name).parent;
    return name;
  }
}
