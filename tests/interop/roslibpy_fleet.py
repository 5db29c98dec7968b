"""roslibpy 2.1 (asyncio transport) against a served fleet (`navtwin serve
scenarios/fleet_pair_by_hand.toml`): each robot's topics under its name, one
/map and one /clock, each robot's frames under its name, and /tb3_1/cmd_vel
moving tb3_1 alone (tb3_0, put in auto mode by its own service, refuses its
/cmd_vel and stays). With RESET, only: tb3_1 driven a while, then
/navtwin/reset restarts the whole fleet (the clock and every robot back at
its start). Usage: roslibpy_fleet.py HOST PORT SPEED [RESET]. Prints one
JSON line of what it measured; exits non-zero when a check fails."""

import json
import math
import sys
import time

import roslibpy
from latest import Latest, call, stamp

HOST, PORT, SPEED = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
RESET = sys.argv[4:] == ["RESET"]
ROBOTS = ("tb3_0", "tb3_1")
OWN = ("scan", "odom", "imu", "magnetic_field", "joint_states", "tf", "tf_static",
       "cmd_vel", "rosout", "amcl_pose", "navtwin/truth", "navtwin/status")
result = {}


def check(ok, what):
    if not ok:
        print(json.dumps(result))
        raise SystemExit(f"FAILED: {what}")


def where(odometry):
    p = odometry["pose"]["pose"]["position"]
    return p["x"], p["y"]


def twist(linear):
    return roslibpy.Message({"linear": {"x": linear, "y": 0.0, "z": 0.0},
                             "angular": {"x": 0.0, "y": 0.0, "z": 0.0}})


ros = roslibpy.Ros(host=HOST, port=PORT, transport="asyncio")
ros.run(timeout=20)
check(ros.is_connected, "connected")


def reset():
    """tb3_1 driven for 3 s of sim time, then the fleet's reset."""
    clock = Latest(ros, "/clock", "rosgraph_msgs/msg/Clock", check)
    truth = {r: Latest(ros, f"/{r}/navtwin/truth", "nav_msgs/msg/Odometry", check) for r in ROBOTS}
    start = {r: where(truth[r].wait()) for r in ROBOTS}
    drive = roslibpy.Topic(ros, "/tb3_1/cmd_vel", "geometry_msgs/msg/Twist")
    t0 = stamp(clock.wait()["clock"])
    while stamp(clock.msg["clock"]) < t0 + 3.0:
        drive.publish(twist(0.1))
        time.sleep(0.05 / SPEED)
    drive.publish(twist(0.0))
    before = stamp(clock.msg["clock"])
    result["driven_m"] = math.dist(where(truth["tb3_1"].wait()), start["tb3_1"])
    check(result["driven_m"] >= 0.2, f"tb3_1 drove before the reset: {result['driven_m']:.3f} m")
    answer = call(ros, "/navtwin/reset", "std_srvs/srv/Trigger", {})
    check(answer["success"], f"reset: {answer}")
    clock.wait(lambda m: stamp(m["clock"]) < before - 1.0)
    result["after_reset_m"] = {
        r: math.dist(where(truth[r].wait(lambda m: stamp(m["header"]["stamp"]) < before - 1.0)), start[r])
        for r in ROBOTS}
    check(all(d <= 0.01 for d in result["after_reset_m"].values()),
          f"every robot back at its start: {result['after_reset_m']}")


if RESET:
    reset()
    ros.terminate()
    print(json.dumps(result))
    raise SystemExit(0)

# 1. Each robot's topics under its name; the world's once, at the root.
names = set(ros.get_topics())
for robot in ROBOTS:
    for topic in OWN:
        check(f"/{robot}/{topic}" in names, f"/{robot}/{topic} listed")
check({"/map", "/clock"} <= names, "one /map and one /clock")
stray = [n for n in ("/scan", "/odom", "/cmd_vel", "/tf", "/tb3_0/map", "/tb3_1/clock") if n in names]
check(not stray, f"nothing of a robot's at the root, nothing of the world's under a robot: {stray}")
services = set(ros.get_services())
check("/navtwin/reset" in services and "/tb3_1/navtwin/go_to" in services, f"services: {sorted(services)}")
result["topics"] = len(names)

# 2. Frames under the robot's name; the map's shared.
scan = Latest(ros, "/tb3_1/scan", "sensor_msgs/msg/LaserScan", check).wait()
check(scan["header"]["frame_id"] == "tb3_1/base_scan", f"scan frame {scan['header']['frame_id']}")
check(len(scan["ranges"]) == 360, "360 beams")
grid = Latest(ros, "/map", "nav_msgs/msg/OccupancyGrid", check).wait()
check(grid["header"]["frame_id"] == "map", "the map in frame map")
pairs = set()
tf = roslibpy.Topic(ros, "/tb3_1/tf", "tf2_msgs/msg/TFMessage")
tf.subscribe(lambda m: pairs.update((t["header"]["frame_id"], t["child_frame_id"]) for t in m["transforms"]))
wanted = {("tb3_1/odom", "tb3_1/base_footprint"), ("map", "tb3_1/odom")}
end = time.time() + 20
while not wanted <= pairs and time.time() < end:
    time.sleep(0.01)
tf.unsubscribe()
check(wanted <= pairs, f"tb3_1's transforms: {sorted(pairs)}")
statics = Latest(ros, "/tb3_1/tf_static", "tf2_msgs/msg/TFMessage", check).wait()
children = [t["child_frame_id"] for t in statics["transforms"]]
check(children and all(c.startswith("tb3_1/") for c in children), f"static frames {children}")
result["tb3_1_frames"] = sorted({f for pair in pairs for f in pair})

# 3. tb3_0 to auto mode by its own service: its /cmd_vel is refused.
check(call(ros, "/tb3_0/navtwin/set_auto_mode", "std_srvs/srv/SetBool", {"data": True})["success"],
      "tb3_0 in auto mode")
truth = {r: Latest(ros, f"/{r}/navtwin/truth", "nav_msgs/msg/Odometry", check) for r in ROBOTS}
start = {r: where(truth[r].wait()) for r in ROBOTS}
clock = Latest(ros, "/clock", "rosgraph_msgs/msg/Clock", check)
odom = Latest(ros, "/tb3_1/odom", "nav_msgs/msg/Odometry", check)
odom_start = where(odom.wait())

# 4. /tb3_1/cmd_vel 0.1 m/s for 5 s of sim time, and the same to tb3_0.
drive = {r: roslibpy.Topic(ros, f"/{r}/cmd_vel", "geometry_msgs/msg/Twist") for r in ROBOTS}
t0 = stamp(clock.wait()["clock"])
while stamp(clock.msg["clock"]) < t0 + 5.0:
    for topic in drive.values():
        topic.publish(twist(0.1))
    time.sleep(0.05 / SPEED)
for topic in drive.values():
    topic.publish(twist(0.0))
t_stop = stamp(clock.msg["clock"])
for r in ROBOTS:
    truth[r].wait(lambda m: stamp(m["header"]["stamp"]) > t_stop + 1.5)
odom.wait(lambda m: stamp(m["header"]["stamp"]) > t_stop + 1.5)
moved = {r: math.dist(where(truth[r].msg), start[r]) for r in ROBOTS}
result["moved_m"] = moved
result["tb3_1_odom_moved_m"] = math.dist(where(odom.msg), odom_start)
check(abs(moved["tb3_1"] - 0.5) <= 0.025, f"tb3_1 moved 0.5 m ± 5 %, got {moved['tb3_1']:.4f} m")
check(moved["tb3_0"] <= 0.002, f"tb3_0 stayed, moved {moved['tb3_0']:.4f} m")

# 5. Each robot's own services: tb3_1's field reading in its frame.
field = call(ros, "/tb3_1/navtwin/read_field", "navtwin_msgs/srv/ReadField", {})
check(field["valid"] and field["reading"]["header"]["frame_id"].startswith("tb3_1/"), f"read_field: {field}")
result["tb3_1_field_ut"] = field["magnitude_ut"]
ros.terminate()
print(json.dumps(result))
