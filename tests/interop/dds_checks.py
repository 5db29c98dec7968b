"""`navtwin serve --ros2` against Cyclone DDS, the DDS under rmw_cyclonedds_cpp,
as a native ROS 2 node would see it: DDS topics `rt/<name>`, ROS 2 type names,
the QoS of the real nodes, services with rmw_cyclonedds_cpp's request header,
and the node graph on `ros_discovery_info`. Run inside a private network
namespace (netns.sh), with the venv's python:

    netns.sh VENV/bin/python dds_checks.py --navtwin BIN --repo REPO CHECK [options]

CHECK is latched, scan, clock, initialpose, cmd_vel, goal_pose, service, discovery or fleet
(a served fleet: each robot's scan in its frame, one map, /tb3_1/cmd_vel moving tb3_1 alone). It
starts `navtwin serve SCENARIO --ros2 --no-rosbridge --speed S --duration D`
(plus each `--serve-arg=ARG`), waits for `Ctrl-C to stop`, runs the check,
stops navtwin (SIGINT, then SIGKILL after 20 s) and prints one JSON line of
what it measured with "ok"; exit 0 only when ok (navtwin's exit code 0 included)."""

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

from cyclonedds.domain import DomainParticipant
from cyclonedds.internal import InvalidSample
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ros2_types import Ros2Types, discovery_type  # noqa: E402


class Fail(Exception):
    """A check that did not hold, or could not be made."""


def require(ok, what):
    if not ok:
        raise Fail(what)


def qos(reliable, depth, transient=False):
    return Qos(
        Policy.Reliability.Reliable(duration(seconds=1)) if reliable else Policy.Reliability.BestEffort,
        Policy.Durability.TransientLocal if transient else Policy.Durability.Volatile,
        Policy.History.KeepLast(depth),
    )


# What the ROS 2 nodes a user runs ask for: rviz2's map and tf_static, the
# sensor-data profile for /scan, rclpy's default (reliable, 10) elsewhere.
LATCHED = qos(True, 1, transient=True)
QOS = {
    "rt/map": LATCHED,
    "rt/tf_static": LATCHED,
    "rt/scan": qos(False, 5),
    "rt/clock": qos(False, 1),
    "rt/goal_pose": qos(True, 5),
    "rt/initialpose": qos(True, 5),
    "ros_discovery_info": LATCHED,
}
DEFAULT_QOS = qos(True, 10)  # odom, imu, cmd_vel, navtwin/status, services


def secs(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def time_msg(t):
    return {"sec": int(t), "nanosec": int(round((t - int(t)) * 1e9)) % 1_000_000_000}


class Dds:
    """One participant; topics by DDS name, types by ROS name."""

    def __init__(self, domain, types):
        self.dp = DomainParticipant(domain)
        self.types = types
        self.topics = {}

    def topic(self, name, cls):
        if name not in self.topics:
            self.topics[name] = Topic(self.dp, name, cls)
        return self.topics[name]

    def cls(self, ros_type):
        return ros_type if isinstance(ros_type, type) else self.types.msg(ros_type)


class Reader:
    """A reader of a DDS topic: `poll()` takes what came (invalid samples, the
    writer's dispose or end, skipped), `wait(pred)` the first that satisfies
    `pred`; `last` and `count` over all taken."""

    def __init__(self, dds, name, ros_type, qos=None):
        self.name = name
        self.r = DataReader(dds.dp, dds.topic(name, dds.cls(ros_type)), qos=qos or QOS.get(name, DEFAULT_QOS))
        self.last, self.count = None, 0

    def poll(self):
        got = [s for s in self.r.take(N=1000) if not isinstance(s, InvalidSample)]
        if got:
            self.last, self.count = got[-1], self.count + len(got)
        return got

    def wait(self, pred=lambda m: True, timeout=10.0, what="a sample"):
        end = time.monotonic() + timeout
        while True:
            for m in self.poll():
                if pred(m):
                    return m
            if time.monotonic() > end:
                raise Fail(f"{what} on {self.name} within {timeout:.1f} s")
            time.sleep(0.005)

    def wait_matched(self, timeout=10.0):
        end = time.monotonic() + timeout
        while not self.r.get_matched_publications():
            require(time.monotonic() < end, f"a writer of {self.name} within {timeout} s")
            time.sleep(0.01)


class Writer:
    """A writer of a DDS topic, once a reader matched (volatile samples
    written before are lost); `write(**fields)`, zeros elsewhere."""

    def __init__(self, dds, name, ros_type, qos=None, timeout=10.0):
        self.name, self.types, self.cls = name, dds.types, dds.cls(ros_type)
        self.w = DataWriter(dds.dp, dds.topic(name, self.cls), qos=qos or QOS.get(name, DEFAULT_QOS))
        end = time.monotonic() + timeout
        while not self.w.get_matched_subscriptions():
            require(time.monotonic() < end, f"a reader of {name} within {timeout} s")
            time.sleep(0.01)
        time.sleep(0.3)  # the remote side matches us a moment later

    def write(self, **fields):
        self.w.write(self.types.new(self.cls, **fields))


class Client:
    """A ROS 2 service client as rmw_cyclonedds_cpp makes one: requests on
    rq/<name>Request, replies on rr/<name>Reply, each prefixed by the client's
    id (its request writer's instance handle) and a sequence number from 1."""

    def __init__(self, dds, name, srv_type):
        request, reply = dds.types.srv(srv_type, cyclone=True)
        self.name = name
        self.replies = Reader(dds, f"rr/{name}Reply", reply)
        self.requests = Writer(dds, f"rq/{name}Request", request)
        self.replies.wait_matched()
        self.guid = self.requests.w.get_instance_handle() & (2**64 - 1)  # a uint64
        self.seq = 0

    def call(self, timeout=10.0, **fields):
        self.seq += 1
        self.requests.write(client_guid=self.guid, sequence_number=self.seq, **fields)
        reply = self.replies.wait(timeout=timeout, what=f"a reply from {self.name}")
        require(
            (reply.client_guid, reply.sequence_number) == (self.guid, self.seq),
            f"{self.name}: reply header ({reply.client_guid}, {reply.sequence_number}),"
            f" request's ({self.guid}, {self.seq})",
        )
        return reply


class Navtwin:
    """`navtwin serve ... --ros2`, its output kept for a failure's report."""

    def __init__(self, args, scenario, speed, extra):
        dur = args.duration or (args.timeout + 60) * speed
        binary = os.path.abspath(args.navtwin) if os.sep in args.navtwin else args.navtwin
        cmd = [binary, "serve", scenario, "--ros2", "--no-rosbridge",
               "--speed", f"{speed:g}", "--duration", f"{dur:g}", *extra]
        env = dict(os.environ, ROS_DOMAIN_ID=str(args.domain))
        self.cmd, self.lines, self.ready = cmd, [], threading.Event()
        self.p = subprocess.Popen(cmd, cwd=args.repo, env=env, text=True,
                                  stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        for stream, ready in ((self.p.stdout, True), (self.p.stderr, False)):
            threading.Thread(target=self.drain, args=(stream, ready), daemon=True).start()

    def drain(self, stream, ready):
        for line in stream:
            self.lines.append(line.rstrip("\n"))
            if ready and "Ctrl-C to stop" in line:
                self.ready.set()

    def wait_ready(self, timeout):
        end = time.monotonic() + timeout
        while not self.ready.wait(0.05):
            require(self.p.poll() is None, f"navtwin exited with {self.p.returncode} before it was ready")
            require(time.monotonic() < end, f"navtwin ready within {timeout} s")

    def stop(self):
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGINT)
            try:
                self.p.wait(20)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()
                return "killed"
        return self.p.returncode


class Context:
    """What a check needs: the participant, the scenario and its world, the
    speed, the figures it reports (`out`) and the twin's clock."""

    def __init__(self, args, dds, scenario_path, speed):
        self.args, self.dds, self.speed, self.out = args, dds, speed, {}
        path = Path(args.repo) / scenario_path
        self.scenario = tomllib.loads(path.read_text())
        self.world = tomllib.loads((path.parent / self.scenario["world"]).read_text())
        self._clock = None

    def landmark(self, name):
        for mark in self.world.get("landmarks", []):
            if mark["name"] == name:
                return mark["position"]
        raise Fail(f"no landmark {name} in the world")

    def now(self, timeout=10.0):
        """The twin's time, from rt/clock."""
        if self._clock is None:
            self._clock = Reader(self.dds, "rt/clock", "rosgraph_msgs/msg/Clock")
            self._clock.wait(timeout=timeout, what="a clock")
        self._clock.poll()
        return secs(self._clock.last.clock)

    def call(self, name, srv_type, **fields):
        return Client(self.dds, name, srv_type).call(**fields)

    def set_auto(self, on):
        reply = self.call("navtwin/set_auto_mode", "std_srvs/srv/SetBool", data=on)
        require(reply.success, f"set_auto_mode {on}: {reply.message}")


def check_latched(c):
    time.sleep(3.0)
    grid = Reader(c.dds, "rt/map", "nav_msgs/msg/OccupancyGrid")
    tf = Reader(c.dds, "rt/tf_static", "tf2_msgs/msg/TFMessage")
    t0 = time.monotonic()
    m = grid.wait(timeout=5.0, what="the latched map")
    c.out["map_after_s"] = round(time.monotonic() - t0, 3)
    s = tf.wait(timeout=max(0.0, t0 + 5.0 - time.monotonic()), what="the latched tf_static")
    c.out["tf_static_after_s"] = round(time.monotonic() - t0, 3)
    w, h = m.info.width, m.info.height
    frames = [x.child_frame_id for x in s.transforms]
    c.out.update(map_width=w, map_height=h, map_resolution=round(m.info.resolution, 6),
                 map_frame=m.header.frame_id, tf_static_transforms=len(frames), tf_static_frames=frames)
    require(w > 0 and h > 0 and len(m.data) == w * h, f"a {w}x{h} map with {len(m.data)} cells")
    require(any(f.endswith("mag_link") for f in frames), "mag_link among the static transforms")


def check_scan(c):
    r = Reader(c.dds, "rt/scan", "sensor_msgs/msg/LaserScan")
    scans = [r.wait(timeout=10.0, what="a scan")]
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        scans += r.poll()
        time.sleep(0.01)
    stamps = [secs(s.header.stamp) for s in scans]
    span = stamps[-1] - stamps[0]
    rate = (len(scans) - 1) / span if span > 0 else 0.0
    sizes = sorted({len(s.ranges) for s in scans})
    zeros = sum(1 for s in scans for x in s.ranges if x == 0.0)
    c.out.update(scans=len(scans), ranges_per_scan=sizes, rate_hz=round(rate, 3), zero_ranges=zeros,
                 frame_id=scans[0].header.frame_id)
    require(len(scans) >= 10, f"at least 10 scans in 3 s, got {len(scans)}")
    require(sizes == [360], f"360 ranges a scan, got {sizes}")
    require(4.5 <= rate <= 5.5, f"5 Hz by the stamps, got {rate:.2f}")
    require(zeros > 0, "a 0.0 range (no return) somewhere")


def check_clock(c):
    r = Reader(c.dds, "rt/clock", "rosgraph_msgs/msg/Clock")
    stamps = [secs(r.wait(timeout=10.0, what="a clock").clock)]
    end = time.monotonic() + 2.0 / c.speed + 10.0
    while stamps[-1] - stamps[0] < 2.0 and time.monotonic() < end:
        stamps += [secs(m.clock) for m in r.poll()]
        time.sleep(0.005)
    span = stamps[-1] - stamps[0]
    backwards = sum(1 for a, b in zip(stamps, stamps[1:]) if b <= a)
    c.out.update(clock_samples=len(stamps), clock_span_s=round(span, 6), clock_not_increasing=backwards,
                 clock_first_s=stamps[0], clock_last_s=stamps[-1])
    require(span >= 2.0, f"the clock spans 2 s, got {span:.3f}")
    require(backwards == 0, f"the clock increases, {backwards} times it did not")


def check_cmd_vel(c):
    if c.scenario.get("mode") == "auto":
        c.set_auto(False)
    odom = Reader(c.dds, "rt/odom", "nav_msgs/msg/Odometry")
    ty = "geometry_msgs/msg/TwistStamped" if c.args.stamped else "geometry_msgs/msg/Twist"
    cmd = Writer(c.dds, "rt/cmd_vel", ty)

    def send(vx):
        twist = {"linear": {"x": vx}}
        if c.args.stamped:
            cmd.write(header={"stamp": time_msg(c.now()), "frame_id": "base_footprint"}, twist=twist)
        else:
            cmd.write(**twist)

    odom.wait(timeout=10.0, what="odometry")
    odom.poll()
    p0 = odom.last.pose.pose.position
    t0, sent = c.now(), 0
    while c.now() < t0 + 5.0:
        send(0.1)
        sent += 1
        time.sleep(0.1 / c.speed)
    for _ in range(3):
        send(0.0)
        time.sleep(0.02)
    t_stop = c.now()
    p1 = odom.wait(lambda m: secs(m.header.stamp) > t_stop + 1.5, timeout=3.0 / c.speed + 10.0,
                   what="odometry 1.5 s after the stop").pose.pose.position
    moved = math.hypot(p1.x - p0.x, p1.y - p0.y)
    c.out.update(cmd_vel_type=ty, commands=sent, commanded_s=round(t_stop - t0, 3), moved_m=round(moved, 4))
    require(abs(moved - 0.5) <= 0.025, f"odometry moved 0.5 m ± 5 %, got {moved:.4f} m")


def check_goal_pose(c):
    c.set_auto(True)
    x, y = c.landmark("table")
    status = Reader(c.dds, "rt/navtwin/status", "navtwin_msgs/msg/Status")
    truth = Reader(c.dds, "rt/navtwin/truth", "nav_msgs/msg/Odometry")
    goal = Writer(c.dds, "rt/goal_pose", "geometry_msgs/msg/PoseStamped")
    t0 = c.now()
    goal.write(header={"stamp": time_msg(t0), "frame_id": "map"},
               pose={"position": {"x": x, "y": y}, "orientation": {"w": 1.0}})
    states = []

    def arrived(s):
        if not states or states[-1] != s.state:
            states.append(s.state)
        require(c.now() < t0 + 60.0, f"arrived at the table within 60 s of the twin's time, states {states}")
        return s.state == "arrived"

    s = status.wait(arrived, timeout=60.0 / c.speed + 20.0, what="status arrived")
    p = truth.wait(timeout=5.0, what="the true pose").pose.pose.position
    off = math.hypot(p.x - x, p.y - y)
    c.out.update(table=[x, y], states=states, arrived_after_s=round(secs(s.header.stamp) - t0, 3),
                 destination=s.destination, off_m=round(off, 4))
    require(off <= 0.1, f"arrived within 0.1 m of the table, off by {off:.3f} m")


def check_initialpose(c):
    """rviz2's 2D Pose Estimate: the localizer starts over at the pose given."""
    pose = Reader(c.dds, "rt/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped")
    before = pose.wait(timeout=10.0, what="an AMCL pose").pose.pose.position
    target = (before.x + 0.3, before.y + 0.2)
    sent_at = c.now()
    w = Writer(c.dds, "rt/initialpose", "geometry_msgs/msg/PoseWithCovarianceStamped")
    cov = [0.0] * 36
    cov[0] = cov[7] = 0.0025
    cov[35] = 0.003
    w.write(header={"stamp": time_msg(sent_at), "frame_id": "map"},
            pose={"pose": {"position": {"x": target[0], "y": target[1]}, "orientation": {"w": 1.0}},
                  "covariance": cov})
    after = pose.wait(lambda m: secs(m.header.stamp) > sent_at, timeout=10.0 / c.speed + 5.0,
                      what="an AMCL pose after /initialpose").pose.pose.position
    # The first update after the reset weighs the scan too, which pulls the
    # cloud back toward the truth; it starts from the pose given.
    off = math.hypot(after.x - target[0], after.y - target[1])
    moved = math.hypot(after.x - before.x, after.y - before.y)
    c.out.update(before=[round(before.x, 3), round(before.y, 3)], target=[round(t, 3) for t in target],
                 after=[round(after.x, 3), round(after.y, 3)], off_m=round(off, 4), moved_m=round(moved, 4))
    require(off <= 0.25 and moved >= 0.15,
            f"the estimate restarted near the pose given: {off:.3f} m off it, {moved:.3f} m from before")


def check_service(c):
    c.set_auto(True)
    x, y = c.landmark("table")
    go = Client(c.dds, "navtwin/go_to", "navtwin_msgs/srv/GoTo")
    r = go.call(destination="table")
    c.out.update(go_to_accepted=r.accepted, go_to_message=r.message, go_to_x=r.x, go_to_y=r.y,
                 client_guid=go.guid, sequence_number=go.seq,
                 reply_client_guid=r.client_guid, reply_sequence_number=r.sequence_number)
    require(r.accepted, f"go_to table accepted: {r.message}")
    require(abs(r.x - x) < 1e-6 and abs(r.y - y) < 1e-6, f"go_to says the table is at {x}, {y}")
    cancel = c.call("navtwin/cancel", "std_srvs/srv/Trigger")
    c.out.update(cancel_success=cancel.success, cancel_message=cancel.message)
    require(cancel.success, f"cancel dropped the goal: {cancel.message}")


def discovered(c, need):
    """The node entities on ros_discovery_info, once the full names `need`
    ("/ns/name") are all there and a second has passed for updates."""
    r = Reader(c.dds, "ros_discovery_info", discovery_type(c.args.gid_size))
    own = c.dds.dp.get_guid().bytes
    latest, end, settle = {}, time.monotonic() + 10.0, None
    while time.monotonic() < (settle or end):
        for s in r.poll():
            gid = bytes(s.gid.data)
            if gid[:16] != own:
                latest[gid] = s
        names = {full_name(n) for s in latest.values() for n in s.node_entities_info_seq}
        if settle is None and need <= names:
            settle = time.monotonic() + 1.0  # for the updates that follow
        time.sleep(0.02)
    c.out.update(participants=len(latest))
    return [n for s in latest.values() for n in s.node_entities_info_seq]


def full_name(node):
    return node.node_namespace.rstrip("/") + "/" + node.node_name


def check_discovery(c):
    need = {"/turtlebot3_node", "/robot_state_publisher", "/map_server", "/navtwin"}
    if c.scenario.get("localization", {}).get("method") == "amcl":
        need.add("/amcl")
    nodes = {n.node_name: {"namespace": n.node_namespace, "readers": len(n.reader_gid_seq),
                           "writers": len(n.writer_gid_seq)}
             for n in discovered(c, need)}
    c.out.update(nodes=nodes)
    missing = {n.lstrip("/") for n in need} - nodes.keys()
    require(not missing, f"nodes {sorted(missing)} on ros_discovery_info")


def check_fleet(c):
    robots = [r["name"] for r in c.scenario["robots"]]
    truth = {r: Reader(c.dds, f"rt/{r}/navtwin/truth", "nav_msgs/msg/Odometry") for r in robots}
    scans = {r: Reader(c.dds, f"rt/{r}/scan", "sensor_msgs/msg/LaserScan", QOS["rt/scan"])
             .wait(timeout=10.0, what=f"{r}'s scan") for r in robots}
    grid = Reader(c.dds, "rt/map", "nav_msgs/msg/OccupancyGrid").wait(timeout=10.0, what="the one map")
    frames = {r: s.header.frame_id for r, s in scans.items()}
    c.out.update(scan_frames=frames, map_frame=grid.header.frame_id)
    require(all(f == f"{r}/base_scan" for r, f in frames.items()), f"each scan in its robot's frame: {frames}")
    require(grid.header.frame_id == "map", "the map in frame map")

    def where(r, pred=lambda m: True):
        p = truth[r].wait(pred, timeout=3.0 / c.speed + 10.0, what=f"{r}'s truth").pose.pose.position
        return p.x, p.y

    start = {r: where(r) for r in robots}
    driven = robots[1]
    cmd = Writer(c.dds, f"rt/{driven}/cmd_vel", "geometry_msgs/msg/Twist")
    t0 = c.now()
    while c.now() < t0 + 5.0:
        cmd.write(linear={"x": 0.1})
        time.sleep(0.1 / c.speed)
    for _ in range(3):
        cmd.write(linear={"x": 0.0})
        time.sleep(0.02)
    t_stop = c.now()
    moved = {r: round(math.dist(where(r, lambda m: secs(m.header.stamp) > t_stop + 1.5), start[r]), 4)
             for r in robots}
    c.out.update(driven=driven, moved_m=moved)
    need = {f"/{r}/{n}" for r in robots for n in ("turtlebot3_node", "hlds_laser_publisher", "amcl")}
    nodes = sorted(full_name(n) for n in discovered(c, need))
    c.out.update(nodes=nodes)
    require(need <= set(nodes), f"each robot's nodes under its name on ros_discovery_info: {nodes}")
    require(abs(moved[driven] - 0.5) <= 0.025, f"{driven} moved 0.5 m ± 5 %, got {moved[driven]} m")
    still = {r: m for r, m in moved.items() if r != driven and m > 0.002}
    require(not still, f"only {driven} moved: {still}")


LIVE = "scenarios/live_apartment.toml"
CHECKS = {  # name: (check, default scenario, default speed)
    "latched": (check_latched, LIVE, 1.0),
    "scan": (check_scan, LIVE, 1.0),
    "clock": (check_clock, LIVE, 1.0),
    "initialpose": (check_initialpose, LIVE, 1.0),
    "cmd_vel": (check_cmd_vel, LIVE, 1.0),
    "goal_pose": (check_goal_pose, LIVE, 4.0),
    "service": (check_service, LIVE, 1.0),
    "discovery": (check_discovery, LIVE, 1.0),
    "fleet": (check_fleet, "scenarios/fleet_pair_by_hand.toml", 2.0),
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("check", choices=CHECKS)
    ap.add_argument("--navtwin", required=True, help="the navtwin binary")
    ap.add_argument("--repo", required=True, help="the repository (scenarios and assets/msg)")
    ap.add_argument("--scenario", help="relative to --repo; default per check")
    ap.add_argument("--speed", type=float, help="default per check (goal_pose 4, others 1)")
    ap.add_argument("--duration", type=float, help="navtwin's --duration, default (timeout + 60) x speed")
    ap.add_argument("--serve-arg", action="append", default=[], metavar="ARG",
                    help="one more argument for navtwin serve (write --serve-arg=--flag)")
    ap.add_argument("--domain", type=int, default=0, help="DDS domain (navtwin gets ROS_DOMAIN_ID)")
    ap.add_argument("--timeout", type=float, default=60.0, help="wall seconds for the whole check")
    ap.add_argument("--stamped", action="store_true", help="cmd_vel: TwistStamped (navtwin --stamped-cmd-vel)")
    ap.add_argument("--gid-size", type=int, default=24, help="discovery: 24 (Humble) or 16 (Jazzy)")
    args = ap.parse_args()

    check, scenario, speed = CHECKS[args.check]
    scenario, speed = args.scenario or scenario, args.speed or speed
    extra = list(args.serve_arg) + (["--stamped-cmd-vel"] if args.stamped else [])
    out = {"check": args.check, "scenario": scenario, "speed": speed}

    def overall(*_):
        raise Fail(f"the check did not end within --timeout {args.timeout} s")

    signal.signal(signal.SIGALRM, overall)
    signal.alarm(math.ceil(args.timeout))
    twin, ok = None, False
    try:
        t0 = time.monotonic()
        twin = Navtwin(args, scenario, speed, extra)
        twin.wait_ready(args.timeout)
        out["ready_after_s"] = round(time.monotonic() - t0, 3)
        c = Context(args, Dds(args.domain, Ros2Types(Path(args.repo) / "assets/msg")), scenario, speed)
        try:
            check(c)
            ok = True
        finally:
            out.update(c.out)
    except Exception as e:  # a failed check, or one that could not be made
        out["error"] = str(e) if isinstance(e, Fail) else f"{type(e).__name__}: {e}"
    finally:
        signal.alarm(0)
        if twin is not None:
            out["navtwin_exit"] = twin.stop()
    ok = ok and out.get("navtwin_exit") == 0
    if twin is not None and not ok:
        print("navtwin: " + " ".join(twin.cmd), *twin.lines[-40:], sep="\n", file=sys.stderr)
    out["ok"] = ok
    print(json.dumps(out), flush=True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
