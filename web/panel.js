// The control panel: the thesis GUI's modes, teleop, destinations and
// field readout, and a live map, as one rosbridge client. Every action is
// a topic or service any ROS client could use, so the page works the same
// against the twin (`navtwin serve`) and the robot (`navtwin drive`).

import { Rosbridge } from "./rosbridge.js";
import { Frames, frameName, planar, compose } from "./frames.js";
import { MapView, gridImage, fieldImage } from "./map_view.js";
import { Teleop, KEYS } from "./teleop.js";

const $ = (id) => document.getElementById(id);
const LOG_LINES = 200;
const DESTINATIONS_EVERY_MS = 30000; // and at each new field map
// What a fleet's robots share, at the root: the world's map, the clock,
// the fleet's field map and its reset.
const SHARED = ["map", "clock", "navtwin/field_map", "navtwin/reset"];
const LEVELS = { 1: "debug", 2: "info", 4: "warn", 8: "error", 16: "error", 10: "debug", 20: "info", 30: "warn", 40: "error", 50: "error" };

// What the map shows: the newest of each.
const scene = {
  grid: null, field: null, destinations: [], plan: null, target: null,
  particles: null, scan: null, robot: null, truth: null, layers: {},
  others: {}, // a fleet's other robots: name -> true pose
};
// For the tests and the figures: when the map was first drawn, frames drawn.
const stats = { firstMapMs: null, frames: 0, messages: 0 };
window.panel = { scene, stats };

const frames = new Frames();
let view;
let ros;
let names;
let teleop;
let status = null;
let odom = null;
let scanMsg = null;
let mapFrame = "map";
let dirty = false;
let targetSince = 0; // a status sent before the goal was taken must not clear it

main().catch((e) => showAlert(`the panel could not start: ${e.message}`));

async function main() {
  const config = await (await fetch("config.json", { cache: "no-store" })).json();
  const robots = config.robots || [];
  const ns = robots.length ? pickRobot(robots) : (config.namespace || "").replace(/^\/|\/$/g, "");
  const own = (t) => ns && !(robots.length && SHARED.includes(t));
  names = (t) => "/" + (own(t) ? `${ns}/${t}` : t);
  const frame = (f) => (ns ? `${ns}/${f}` : f);
  window.panel.robot = ns;
  $("title").textContent = config.title || "";
  document.title = `navtwin panel — ${config.title || ""}`;
  const url = new URLSearchParams(location.search).get("rosbridge") || `ws://${location.hostname}:${config.rosbridge_port}/`;

  view = new MapView($("map"));
  window.panel.view = view;
  view.addEventListener("changed", redraw);
  view.addEventListener("pick", (e) => {
    const { x, y } = e.detail;
    goTo(`${x.toFixed(2)},${y.toFixed(2)}`, `(${x.toFixed(2)}, ${y.toFixed(2)})`);
  });
  for (const box of document.querySelectorAll("#layers input")) {
    scene.layers[box.dataset.layer] = box.checked;
    box.addEventListener("change", () => {
      scene.layers[box.dataset.layer] = box.checked;
      redraw();
    });
  }

  ros = new Rosbridge(url);
  window.panel.ros = ros;
  teleop = new Teleop((linear, angular) => sendCommand(linear, angular));
  teleop.addEventListener("changed", showTeleop);
  ros.addEventListener("state", (e) => connection(e.detail, url));
  ros.addEventListener("status", (e) => log("error", `server: ${e.detail.msg}`));
  subscribe(frame);
  for (const other of robots.filter((r) => r !== ns)) {
    ros.subscribe(`/${other}/navtwin/truth`, "nav_msgs/msg/Odometry", (m) => {
      scene.others[other] = planar(m.pose.pose);
      redraw();
    }, { queue_length: 1, throttle_rate: 100 });
  }
  wireControls();
  ros.connect();
  setInterval(() => {
    if (ros.state === "connected") refreshDestinations();
  }, DESTINATIONS_EVERY_MS);
  setInterval(showRetry, 500);
}

// A fleet's robot the keys and goals go to: `?robot=` when it names one,
// else the first; the picker in the header switches (a fresh page for it).
function pickRobot(robots) {
  const query = new URLSearchParams(location.search);
  const asked = query.get("robot");
  const chosen = robots.includes(asked) ? asked : robots[0];
  const picker = $("robot");
  for (const name of robots) picker.add(new Option(name, name, false, name === chosen));
  picker.hidden = false;
  picker.addEventListener("change", () => {
    query.set("robot", picker.value);
    location.search = query.toString();
  });
  return chosen;
}

function subscribe(frame) {
  const latest = { queue_length: 1 };
  const on = (topic, type, handler, options = latest) =>
    ros.subscribe(names(topic), type, (msg) => {
      stats.messages += 1;
      handler(msg);
    }, options);
  on("map", "nav_msgs/msg/OccupancyGrid", (m) => {
    mapFrame = frameName(m.header.frame_id) || mapFrame;
    scene.grid = gridImage(m);
    if (!view.fitted) view.fit(m.info);
    redraw();
  });
  on("tf", "tf2_msgs/msg/TFMessage", (m) => {
    frames.take(m);
    redraw();
  }, {});
  on("tf_static", "tf2_msgs/msg/TFMessage", (m) => frames.take(m), {});
  on("odom", "nav_msgs/msg/Odometry", (m) => {
    odom = m;
  });
  on("scan", "sensor_msgs/msg/LaserScan", (m) => {
    scanMsg = m;
    redraw();
  });
  on("particlecloud", "geometry_msgs/msg/PoseArray", (m) => {
    scene.particles = m.poses.map(planar);
    redraw();
  });
  on("plan", "nav_msgs/msg/Path", (m) => {
    scene.plan = m.poses.map((p) => p.pose.position);
    const last = scene.plan[scene.plan.length - 1];
    if (last && !scene.target) scene.target = { x: last.x, y: last.y };
    redraw();
  });
  on("navtwin/truth", "nav_msgs/msg/Odometry", (m) => {
    scene.truth = planar(m.pose.pose);
    redraw();
  });
  on("navtwin/field_map", "navtwin_msgs/msg/FieldMap", (m) => {
    scene.field = fieldImage(m);
    $("field-range").textContent = scene.field ? `${scene.field.min.toFixed(1)}–${scene.field.max.toFixed(1)} µT` : "";
    refreshDestinations();
    redraw();
  });
  on("navtwin/status", "navtwin_msgs/msg/Status", showStatus);
  on("magnetic_field", "sensor_msgs/msg/MagneticField", (m) => {
    const b = m.magnetic_field;
    showField("live", b.x * 1e6, b.y * 1e6, b.z * 1e6);
  }, { queue_length: 1, throttle_rate: 200 });
  on("rosout", "rcl_interfaces/msg/Log", (m) => log(LEVELS[m.level] || "info", m.msg, seconds(m.stamp)), {});
  window.panel.baseFrame = frame("base_footprint");
}

// --- the map ------------------------------------------------------------

function redraw() {
  if (dirty || !view) return;
  dirty = true;
  requestAnimationFrame(render);
}

function render() {
  dirty = false;
  const base = odom ? frameName(odom.child_frame_id) : window.panel.baseFrame;
  scene.robot = frames.lookup(mapFrame, base) || frames.lookup(frames.root(base), base);
  scene.scan = scanPoints();
  view.draw(scene);
  stats.frames += 1;
  if (scene.grid && stats.firstMapMs === null) stats.firstMapMs = performance.now();
  if (odom) {
    const t = odom.twist.twist;
    $("st-speed").textContent = `${t.linear.x.toFixed(2)} m/s, ${t.angular.z.toFixed(2)} rad/s`;
  }
}

// The latest scan's returns as map points.
function scanPoints() {
  if (!scanMsg) return null;
  const at = frames.lookup(mapFrame, scanMsg.header.frame_id);
  if (!at) return null;
  const s = scanMsg;
  const points = [];
  s.ranges.forEach((r, i) => {
    if (r === null || !(r >= s.range_min && r <= s.range_max) || r === 0) return;
    const a = s.angle_min + i * s.angle_increment;
    points.push(compose(at, { x: r * Math.cos(a), y: r * Math.sin(a), yaw: 0 }));
  });
  return points;
}

// --- the status strip, teleop, field readout, log ------------------------

function seconds(stamp) {
  if (!stamp) return null;
  return (stamp.sec ?? stamp.secs ?? 0) + (stamp.nanosec ?? stamp.nsecs ?? 0) * 1e-9;
}

function showStatus(m) {
  status = m;
  $("st-mode").textContent = m.mode || "–";
  $("st-state").textContent = m.state || "–";
  $("st-destination").textContent = m.destination || "–";
  $("st-command").textContent = `${m.linear.toFixed(2)} m/s, ${m.angular.toFixed(2)} rad/s`;
  $("st-time").textContent = `${seconds(m.header.stamp).toFixed(1)} s`;
  $("st-event").textContent = m.last_event || "–";
  $("mode-manual").setAttribute("aria-pressed", String(m.mode === "manual"));
  $("mode-auto").setAttribute("aria-pressed", String(m.mode === "auto"));
  const driving = m.state === "following" || m.state === "blocked";
  if (!driving && (scene.target || scene.plan) && performance.now() - targetSince > 1500) {
    scene.target = null;
    scene.plan = null;
    redraw();
  }
  enableControls();
}

function showTeleop() {
  $("teleop-target").textContent = `linear ${teleop.linear.toFixed(2)} m/s · angular ${teleop.angular.toFixed(2)} rad/s`;
}

function showField(row, x, y, z) {
  $(`${row}-x`).textContent = x.toFixed(2);
  $(`${row}-y`).textContent = y.toFixed(2);
  $(`${row}-z`).textContent = z.toFixed(2);
  $(`${row}-magnitude`).textContent = Math.hypot(x, y, z).toFixed(2);
}

// Adds a line to the event log, stamped in the robot's time (the latest
// status's for the page's own lines).
function log(level, text, time = seconds(status?.header?.stamp)) {
  const item = document.createElement("li");
  item.className = level;
  const stamp = document.createElement("time");
  stamp.textContent = time === null ? "–" : `${time.toFixed(1)} s`;
  item.append(stamp, text);
  const list = $("log");
  list.prepend(item);
  while (list.children.length > LOG_LINES) list.lastChild.remove();
}

function showAlert(text) {
  $("alert-text").textContent = text;
  $("alert").hidden = false;
  log("error", text);
}

function hideAlert() {
  $("alert").hidden = true;
}

// --- the connection -----------------------------------------------------

function connection(state, url) {
  const text = { connecting: `connecting to ${url}…`, connected: `connected to ${url}`, lost: "connection lost" }[state];
  $("connection").dataset.state = state;
  document.body.dataset.connection = state;
  $("connection-text").textContent = text;
  $("reconnect").hidden = state !== "lost";
  if (state === "connected") {
    frames.clear();
    detectCommandType();
    refreshDestinations();
    log("panel", `connected to ${url}`);
  } else if (state === "lost") {
    log("error", "connection lost");
  }
  enableControls();
}

function showRetry() {
  if (ros.state !== "lost") return;
  const left = Math.max(0, Math.ceil((ros.retryAt - performance.now()) / 1000));
  $("connection-text").textContent = `connection lost — retrying in ${left} s`;
}

function enableControls() {
  const up = ros.state === "connected";
  const manual = up && status?.mode === "manual";
  teleop.setEnabled(manual);
  for (const b of document.querySelectorAll("#teleop-pad button")) b.disabled = !manual && b.dataset.action !== "stop";
  for (const b of document.querySelectorAll("#controls button:not(#teleop-pad button)")) b.disabled = !up;
  $("goto-xy").disabled = !up;
}

// /cmd_vel is a Twist, or a TwistStamped on robots configured so.
let commandType = "geometry_msgs/msg/Twist";
async function detectCommandType() {
  try {
    const r = await ros.call("/rosapi/topic_type", "rosapi_msgs/srv/TopicType", { topic: names("cmd_vel") });
    if (r.type) commandType = r.type;
  } catch {
    // No rosapi: keep Twist.
  }
  ros.advertise(names("cmd_vel"), commandType);
}

function sendCommand(linear, angular) {
  const twist = { linear: { x: linear, y: 0, z: 0 }, angular: { x: 0, y: 0, z: angular } };
  const stamped = commandType.endsWith("TwistStamped");
  ros.publish(names("cmd_vel"), stamped ? { header: { stamp: { sec: 0, nanosec: 0 }, frame_id: "" }, twist } : twist);
}

// --- the services -------------------------------------------------------

async function call(service, type, args, what) {
  try {
    return await ros.call(names(service), type, args);
  } catch (e) {
    showAlert(`${what} failed: ${e.message}`);
    return null;
  }
}

async function setMode(auto) {
  if (!auto) teleop.stop();
  const r = await call("navtwin/set_auto_mode", "std_srvs/srv/SetBool", { data: auto }, "switching mode");
  if (r && r.success === false) showAlert(`switching to ${auto ? "auto" : "manual"} refused: ${r.message}`);
  else if (r) log("panel", `${auto ? "auto" : "manual"} mode`);
}

async function goTo(destination, label = destination) {
  const r = await call("navtwin/go_to", "navtwin_msgs/srv/GoTo", { destination }, `go to ${label}`);
  if (!r) return;
  if (r.accepted) {
    hideAlert();
    scene.target = { x: r.x, y: r.y };
    targetSince = performance.now();
    log("panel", `go to ${label}: accepted, (${r.x.toFixed(2)}, ${r.y.toFixed(2)})`);
    redraw();
  } else {
    showAlert(`go to ${label} refused: ${r.message}`);
  }
}

async function cancel() {
  const r = await call("navtwin/cancel", "std_srvs/srv/Trigger", {}, "cancel");
  if (r) log("panel", `cancel: ${r.message}`);
}

async function readField() {
  const r = await call("navtwin/read_field", "navtwin_msgs/srv/ReadField", {}, "read field");
  if (!r) return;
  if (!r.valid) {
    showAlert(`read field: ${r.message}`);
    return;
  }
  showField("read", r.x_ut, r.y_ut, r.z_ut);
  const t = seconds(r.reading?.header?.stamp);
  $("read-time").textContent = t === null ? "" : `@ ${t.toFixed(1)} s`;
  log("panel", `field ${r.magnitude_ut.toFixed(2)} µT (${r.x_ut.toFixed(2)}, ${r.y_ut.toFixed(2)}, ${r.z_ut.toFixed(2)})`);
}

async function refreshDestinations() {
  let r;
  try {
    r = await ros.call(names("navtwin/destinations"), "navtwin_msgs/srv/ListDestinations", {});
  } catch {
    return;
  }
  const list = r.names.map((name, i) => ({ name, x: r.x[i], y: r.y[i], field: name.includes("_field") }));
  const same = list.length === scene.destinations.length &&
    list.every((d, i) => d.name === scene.destinations[i].name && d.x === scene.destinations[i].x && d.y === scene.destinations[i].y);
  if (same) return;
  scene.destinations = list;
  const box = $("destinations");
  box.replaceChildren(...list.map((d) => {
    const b = document.createElement("button");
    b.type = "button";
    b.textContent = d.name;
    b.dataset.destination = d.name;
    b.title = `(${d.x.toFixed(2)}, ${d.y.toFixed(2)})`;
    if (d.field) b.className = "field";
    b.addEventListener("click", () => goTo(d.name));
    return b;
  }));
  enableControls();
  redraw();
}

// --- buttons and keys ---------------------------------------------------

function wireControls() {
  $("mode-manual").addEventListener("click", () => setMode(false));
  $("mode-auto").addEventListener("click", () => setMode(true));
  $("cancel").addEventListener("click", cancel);
  $("read-field").addEventListener("click", readField);
  $("reconnect").addEventListener("click", () => ros.connect());
  $("alert-close").addEventListener("click", hideAlert);
  $("zoom-in").addEventListener("click", () => view.zoom(1.25));
  $("zoom-out").addEventListener("click", () => view.zoom(0.8));
  $("zoom-fit").addEventListener("click", () => scene.grid && view.fit(scene.grid.info));
  for (const b of document.querySelectorAll("#teleop-pad button")) {
    b.addEventListener("click", () => teleop.act(b.dataset.action));
  }
  $("goto-form").addEventListener("submit", (e) => {
    e.preventDefault();
    const xy = $("goto-xy").value.split(",").map((v) => Number(v.trim()));
    if (xy.length !== 2 || !xy.every(Number.isFinite)) {
      showAlert(`"${$("goto-xy").value}" is not x, y in metres`);
      return;
    }
    goTo(`${xy[0]},${xy[1]}`, `(${xy[0]}, ${xy[1]})`);
  });
  document.addEventListener("keydown", (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.target.closest && e.target.closest("input, textarea, select")) return;
    const action = KEYS[e.key];
    if (action) {
      e.preventDefault();
      if (!teleop.act(action)) $("teleop-target").textContent = "teleop drives in manual mode only";
    } else if (e.key === "Escape") {
      cancel();
    } else if (e.key === "+" || e.key === "=") {
      view.zoom(1.25);
    } else if (e.key === "-") {
      view.zoom(0.8);
    } else if (e.key === "0" && scene.grid) {
      view.fit(scene.grid.info);
    }
  });
  // Space is the stop key even on a focused button (which space would click).
  document.addEventListener("keyup", (e) => {
    if (e.key === " " && !(e.target.closest && e.target.closest("input, textarea, select"))) e.preventDefault();
  });
  document.addEventListener("visibilitychange", () => {
    if (document.hidden) teleop.act("stop");
  });
}
