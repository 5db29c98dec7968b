// The map canvas: the occupancy grid and the online field map as images,
// and over them the destinations, plan, target, particles, scan, the robot
// at its estimate and (the twin only) at its true pose, and a fleet's
// other robots where they truly are. Drag or one finger
// pans, the wheel or a pinch zooms, a click or tap picks a point.

const WALL = [34, 34, 34, 255];
const FREE = [250, 250, 250, 255];
const UNKNOWN = [0, 0, 0, 0];
const BACKGROUND = "#c8c8c8";
export const COLOURS = {
  estimate: "#1f5fbf",
  truth: "#1a9e3a",
  scan: "#d62728",
  particles: "#e08a00",
  plan: "#7b3fbf",
  target: "#d62728",
  landmark: "#333333",
  field: "#008080",
  other: "#555555",
};
// Viridis, 9 stops, for |B|.
const VIRIDIS = [
  [68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
  [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37],
];
const ROBOT_RADIUS_M = 0.153; // half the Waffle Pi's 306 mm width
const DRAG_PX = 5;

export function viridis(t) {
  const u = Math.min(1, Math.max(0, t)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(u));
  const f = u - i;
  return VIRIDIS[i].map((c, k) => Math.round(c + f * (VIRIDIS[i + 1][k] - c)));
}

// An image of `cells` (row-major from the origin, y up) coloured by `colour`.
function cellImage(info, cells, colour) {
  const { width, height } = info;
  const image = document.createElement("canvas");
  image.width = width;
  image.height = height;
  const ctx = image.getContext("2d");
  const data = ctx.createImageData(width, height);
  for (let row = 0; row < height; row++) {
    const out = (height - 1 - row) * width; // image rows run downwards
    for (let col = 0; col < width; col++) {
      data.data.set(colour(cells[row * width + col]), 4 * (out + col));
    }
  }
  ctx.putImageData(data, 0, 0);
  return image;
}

// A nav_msgs/OccupancyGrid as an image: walls dark, free light, unknown clear.
export function gridImage(msg) {
  return {
    info: msg.info,
    image: cellImage(msg.info, msg.data, (v) => (v < 0 ? UNKNOWN : v >= 50 ? WALL : FREE)),
  };
}

// A navtwin_msgs/FieldMap's |B| as an image, and its range (µT): opaque
// where the map is sure, fading out where its std nears the largest (far
// from any reading, where it only knows the prior).
export function fieldImage(msg) {
  const finite = (v) => v !== null && Number.isFinite(v);
  const range = (values) => {
    const kept = values.filter(finite);
    return kept.length ? [Math.min(...kept), Math.max(...kept)] : null;
  };
  const b = range(msg.magnitude_ut);
  if (!b) return null;
  const [min, max] = b;
  const [smin, smax] = range(msg.std_ut) || [0, 0];
  const cells = msg.magnitude_ut.map((v, i) => [v, msg.std_ut[i]]);
  const image = cellImage(msg.info, cells, ([v, s]) => {
    if (!finite(v)) return UNKNOWN;
    const sure = finite(s) && smax > smin ? 1 - (s - smin) / (smax - smin) : 1;
    return [...viridis((v - min) / Math.max(max - min, 1e-9)), Math.round(25 + 155 * sure * sure)];
  });
  return { info: msg.info, image, min, max };
}

export class MapView extends EventTarget {
  constructor(canvas) {
    super();
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.scale = 100; // CSS px per metre
    this.cx = 0;
    this.cy = 0;
    this.fitted = false;
    this.pointers = new Map();
    this.dragged = false;
    this.resize();
    new ResizeObserver(() => this.resize()).observe(canvas);
    canvas.addEventListener("pointerdown", (e) => this.down(e));
    canvas.addEventListener("pointermove", (e) => this.move(e));
    canvas.addEventListener("pointerup", (e) => this.up(e));
    canvas.addEventListener("pointercancel", (e) => this.pointers.delete(e.pointerId));
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const r = canvas.getBoundingClientRect();
      this.zoom(Math.exp(-e.deltaY * 0.0015), e.clientX - r.left, e.clientY - r.top);
    }, { passive: false });
  }

  resize() {
    const r = this.canvas.getBoundingClientRect();
    this.dpr = window.devicePixelRatio || 1;
    this.width = Math.max(1, r.width);
    this.height = Math.max(1, r.height);
    this.canvas.width = Math.round(this.width * this.dpr);
    this.canvas.height = Math.round(this.height * this.dpr);
    this.changed();
  }

  changed() {
    this.dispatchEvent(new Event("changed"));
  }

  // Canvas CSS pixels of a map point.
  toScreen(x, y) {
    return [this.width / 2 + (x - this.cx) * this.scale, this.height / 2 - (y - this.cy) * this.scale];
  }

  // The map point under canvas CSS pixels (u, v).
  toWorld(u, v) {
    return [this.cx + (u - this.width / 2) / this.scale, this.cy - (v - this.height / 2) / this.scale];
  }

  // Backing-store pixels of a map point (what getImageData reads).
  toPixel(x, y) {
    const [u, v] = this.toScreen(x, y);
    return [Math.round(u * this.dpr), Math.round(v * this.dpr)];
  }

  // Shows the whole of `info`'s grid.
  fit(info) {
    const w = info.width * info.resolution;
    const h = info.height * info.resolution;
    this.scale = 0.95 * Math.min(this.width / w, this.height / h);
    this.cx = info.origin.position.x + w / 2;
    this.cy = info.origin.position.y + h / 2;
    this.fitted = true;
    this.changed();
  }

  // Zooms by `factor` about canvas point (u, v) (the centre by default).
  zoom(factor, u = this.width / 2, v = this.height / 2) {
    const [x, y] = this.toWorld(u, v);
    this.scale = Math.min(2000, Math.max(5, this.scale * factor));
    const [x2, y2] = this.toWorld(u, v);
    this.cx += x - x2;
    this.cy += y - y2;
    this.changed();
  }

  down(e) {
    this.canvas.setPointerCapture(e.pointerId);
    this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY });
    if (this.pointers.size === 1) this.dragged = false;
  }

  move(e) {
    const p = this.pointers.get(e.pointerId);
    if (!p) return;
    if (this.pointers.size === 1) {
      if (Math.hypot(e.clientX - p.x0, e.clientY - p.y0) > DRAG_PX) this.dragged = true;
      if (this.dragged) {
        this.cx -= (e.clientX - p.x) / this.scale;
        this.cy += (e.clientY - p.y) / this.scale;
        this.changed();
      }
    } else if (this.pointers.size === 2) {
      this.dragged = true;
      const [a, b] = [...this.pointers.values()];
      const other = a === p ? b : a;
      const before = Math.hypot(p.x - other.x, p.y - other.y);
      const after = Math.hypot(e.clientX - other.x, e.clientY - other.y);
      const r = this.canvas.getBoundingClientRect();
      if (before > 0) this.zoom(after / before, (e.clientX + other.x) / 2 - r.left, (e.clientY + other.y) / 2 - r.top);
    }
    p.x = e.clientX;
    p.y = e.clientY;
  }

  up(e) {
    const single = this.pointers.size === 1;
    this.pointers.delete(e.pointerId);
    if (single && !this.dragged) {
      const r = this.canvas.getBoundingClientRect();
      const [x, y] = this.toWorld(e.clientX - r.left, e.clientY - r.top);
      this.dispatchEvent(new CustomEvent("pick", { detail: { x, y } }));
    }
  }

  // Draws a cell image over its cells, smoothed (the field) or not (walls).
  drawImage(layer, smooth = false) {
    const { info, image } = layer;
    const o = info.origin.position;
    const [left, top] = this.toScreen(o.x, o.y + info.height * info.resolution);
    const ctx = this.ctx;
    ctx.imageSmoothingEnabled = smooth;
    ctx.drawImage(image, left, top, info.width * info.resolution * this.scale, info.height * info.resolution * this.scale);
  }

  // Draws `scene` (see panel.js) as its `layers` toggles say.
  draw(scene) {
    const ctx = this.ctx;
    const show = scene.layers;
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.fillStyle = BACKGROUND;
    ctx.fillRect(0, 0, this.width, this.height);
    if (scene.grid) this.drawImage(scene.grid);
    if (scene.field && show.field) this.drawImage(scene.field, true);
    if (show.plan && scene.plan && scene.plan.length > 1) {
      ctx.strokeStyle = COLOURS.plan;
      ctx.lineWidth = 2;
      ctx.beginPath();
      scene.plan.forEach((p, i) => {
        const [u, v] = this.toScreen(p.x, p.y);
        if (i === 0) ctx.moveTo(u, v);
        else ctx.lineTo(u, v);
      });
      ctx.stroke();
    }
    if (show.destinations) this.drawDestinations(scene.destinations);
    if (scene.target) this.drawTarget(scene.target);
    if (show.particles && scene.particles) this.drawParticles(scene.particles);
    if (show.scan && scene.scan) {
      ctx.fillStyle = COLOURS.scan;
      const size = Math.max(2, Math.min(4, 0.03 * this.scale));
      for (const p of scene.scan) {
        const [u, v] = this.toScreen(p.x, p.y);
        ctx.fillRect(u - size / 2, v - size / 2, size, size);
      }
    }
    for (const [name, pose] of Object.entries(scene.others || {})) this.drawOther(name, pose);
    if (show.truth && scene.truth) this.drawRobot(scene.truth, COLOURS.truth, true);
    if (scene.robot) this.drawRobot(scene.robot, COLOURS.estimate, false);
    this.drawScaleBar();
  }

  drawDestinations(list) {
    const ctx = this.ctx;
    ctx.font = "12px system-ui, sans-serif";
    ctx.textBaseline = "middle";
    for (const d of list) {
      const [u, v] = this.toScreen(d.x, d.y);
      ctx.fillStyle = d.field ? COLOURS.field : COLOURS.landmark;
      ctx.beginPath();
      if (d.field) ctx.rect(u - 4, v - 4, 8, 8);
      else ctx.arc(u, v, 4, 0, 2 * Math.PI);
      ctx.fill();
      ctx.lineWidth = 3;
      ctx.strokeStyle = "rgba(255,255,255,0.85)";
      ctx.strokeText(d.name, u + 7, v);
      ctx.fillText(d.name, u + 7, v);
    }
  }

  drawTarget(t) {
    const ctx = this.ctx;
    const [u, v] = this.toScreen(t.x, t.y);
    ctx.strokeStyle = COLOURS.target;
    ctx.lineWidth = 2.5;
    ctx.beginPath();
    ctx.arc(u, v, 9, 0, 2 * Math.PI);
    ctx.moveTo(u - 13, v);
    ctx.lineTo(u + 13, v);
    ctx.moveTo(u, v - 13);
    ctx.lineTo(u, v + 13);
    ctx.stroke();
  }

  drawParticles(particles) {
    const ctx = this.ctx;
    const len = Math.max(4, 0.08 * this.scale);
    ctx.strokeStyle = COLOURS.particles;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (const p of particles) {
      const [u, v] = this.toScreen(p.x, p.y);
      ctx.moveTo(u, v);
      ctx.lineTo(u + len * Math.cos(p.yaw), v - len * Math.sin(p.yaw));
    }
    ctx.stroke();
  }

  // A fleet's other robot, where it truly is, with its name.
  drawOther(name, pose) {
    this.drawRobot(pose, COLOURS.other, true);
    const ctx = this.ctx;
    const [u, v] = this.toScreen(pose.x, pose.y);
    const r = Math.max(5, ROBOT_RADIUS_M * this.scale);
    ctx.font = "12px system-ui, sans-serif";
    ctx.textBaseline = "middle";
    ctx.lineWidth = 3;
    ctx.strokeStyle = "rgba(255,255,255,0.85)";
    ctx.strokeText(name, u + r + 4, v);
    ctx.fillStyle = COLOURS.other;
    ctx.fillText(name, u + r + 4, v);
  }

  drawRobot(pose, colour, outline) {
    const ctx = this.ctx;
    const [u, v] = this.toScreen(pose.x, pose.y);
    const r = Math.max(5, ROBOT_RADIUS_M * this.scale);
    ctx.lineWidth = 2;
    ctx.strokeStyle = colour;
    ctx.setLineDash(outline ? [5, 3] : []);
    ctx.beginPath();
    ctx.arc(u, v, r, 0, 2 * Math.PI);
    if (!outline) {
      ctx.fillStyle = colour + "55";
      ctx.fill();
    }
    ctx.moveTo(u, v);
    ctx.lineTo(u + 1.4 * r * Math.cos(pose.yaw), v - 1.4 * r * Math.sin(pose.yaw));
    ctx.stroke();
    ctx.setLineDash([]);
  }

  drawScaleBar() {
    const ctx = this.ctx;
    const metres = [0.1, 0.2, 0.5, 1, 2, 5, 10].find((m) => m * this.scale >= 60) || 10;
    const px = metres * this.scale;
    const x = 12;
    const y = this.height - 14;
    ctx.strokeStyle = "#000";
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(x, y - 5);
    ctx.lineTo(x, y);
    ctx.lineTo(x + px, y);
    ctx.lineTo(x + px, y - 5);
    ctx.stroke();
    ctx.fillStyle = "#000";
    ctx.font = "12px system-ui, sans-serif";
    ctx.textBaseline = "bottom";
    ctx.fillText(`${metres} m`, x + 4, y - 3);
  }
}
