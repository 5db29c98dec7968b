"""roslibpy 2.1 (asyncio transport) against `navtwin serve`: the topic list,
/scan, driving by /cmd_vel, a throttled subscription, rosapi's type
descriptions and parameters (a live speed set before the go-to drives it
faster) and the go-to service, as a ROS user's script would do them. Usage: roslibpy_client.py HOST PORT SPEED.
Prints one JSON line of what it measured; exits non-zero when a check fails."""

import json
import math
import sys
import time

import roslibpy
from latest import Latest, call, stamp

HOST, PORT, SPEED = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
TURTLEBOT3 = {
    "/scan": "sensor_msgs/msg/LaserScan",
    "/odom": "nav_msgs/msg/Odometry",
    "/imu": "sensor_msgs/msg/Imu",
    "/magnetic_field": "sensor_msgs/msg/MagneticField",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/map": "nav_msgs/msg/OccupancyGrid",
    "/clock": "rosgraph_msgs/msg/Clock",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "/particlecloud": "geometry_msgs/msg/PoseArray",
    "/plan": "nav_msgs/msg/Path",
    "/rosout": "rcl_interfaces/msg/Log",
    "/goal_pose": "geometry_msgs/msg/PoseStamped",
    "/initialpose": "geometry_msgs/msg/PoseWithCovarianceStamped",
}
result = {}


def check(ok, what):
    if not ok:
        print(json.dumps(result))
        raise SystemExit(f"FAILED: {what}")


ros = roslibpy.Ros(host=HOST, port=PORT, transport="asyncio")
ros.run(timeout=20)
check(ros.is_connected, "connected")

# 1. The topic list, with ROS 2 types.
names = ros.get_topics()
listed = call(ros, "/rosapi/topics", "rosapi_msgs/srv/Topics", {})
topics = dict(zip(listed["topics"], listed["types"]))
for name, ty in TURTLEBOT3.items():
    check(name in names, f"{name} listed by get_topics()")
    check(topics.get(name) == ty, f"{name} has type {ty}, got {topics.get(name)}")
result["topics"] = len(names)

# 2. /scan: the LDS-01's 360 beams, stamps advancing in sim time at 5 Hz.
scans = []
scan_topic = roslibpy.Topic(ros, "/scan", "sensor_msgs/msg/LaserScan")
scan_topic.subscribe(lambda m: scans.append(m))
end = time.time() + 20
while len(scans) < 4 and time.time() < end:
    time.sleep(0.01)
scan_topic.unsubscribe()
check(len(scans) >= 4, "four scans arrived")
check(all(len(s["ranges"]) == 360 for s in scans), "360 ranges a scan")
check(all(s["header"]["frame_id"] == "base_scan" for s in scans), "frame base_scan")
# The LDS-01's intensities: one a beam, 0 exactly where there is no return.
check(all(len(s["intensities"]) == 360 for s in scans), "360 intensities a scan")
check(all((r == 0.0) == (i == 0.0) for s in scans for r, i in zip(s["ranges"], s["intensities"])),
      "intensity 0 exactly where the range is 0")
result["intensities_nonzero"] = sum(i > 0 for i in scans[0]["intensities"])
gaps = [stamp(b["header"]["stamp"]) - stamp(a["header"]["stamp"]) for a, b in zip(scans, scans[1:])]
check(all(abs(g - 0.2) < 1e-6 for g in gaps), f"scan stamps 0.2 s apart in sim time, got {gaps}")
result["scan_gaps_s"] = gaps

# 3. Manual mode, then /cmd_vel 0.1 m/s for 5 s of sim time: /odom moves 0.5 m.
answer = call(ros, "/navtwin/set_auto_mode", "std_srvs/srv/SetBool", {"data": False})
check(answer["success"], "manual mode")
clock = Latest(ros, "/clock", "rosgraph_msgs/msg/Clock", check)
odom = Latest(ros, "/odom", "nav_msgs/msg/Odometry", check)
start_pos = odom.wait()["pose"]["pose"]["position"]
cmd = roslibpy.Topic(ros, "/cmd_vel", "geometry_msgs/msg/Twist")
t0 = stamp(clock.wait()["clock"])
while stamp(clock.msg["clock"]) < t0 + 5.0:
    cmd.publish(roslibpy.Message({"linear": {"x": 0.1, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.0}}))
    time.sleep(0.05 / SPEED)
cmd.publish(roslibpy.Message({"linear": {"x": 0.0}, "angular": {"z": 0.0}}))
t_stop = stamp(clock.msg["clock"])
odom.wait(lambda m: stamp(m["header"]["stamp"]) > t_stop + 1.5)
end_pos = odom.msg["pose"]["pose"]["position"]
moved = math.hypot(end_pos["x"] - start_pos["x"], end_pos["y"] - start_pos["y"])
result["cmd_vel_moved_m"] = moved
check(abs(moved - 0.5) <= 0.025, f"/odom moved 0.5 m ± 5 %, got {moved:.4f} m")

# 4. throttle_rate 1000 ms: one message a second of wall time (alone on
# the topic: a server sends a client's topic once, at its lowest throttle).
odom.topic.unsubscribe()
slow = Latest(ros, "/odom", "nav_msgs/msg/Odometry", check, throttle_rate=1000)
slow.wait()
n0, w0 = slow.count, time.time()
time.sleep(3.05)
rate = (slow.count - n0) / (time.time() - w0)
result["throttled_hz"] = rate
check(0.6 <= rate <= 1.4, f"throttled /odom at 1 msg/s, got {rate:.2f}")
slow.topic.unsubscribe()

# 5. rosapi's descriptions and parameters through roslibpy's own calls.
details = ros.get_message_details("nav_msgs/msg/Odometry")["typedefs"]
described = [d["type"] for d in details]
check(described[0] == "nav_msgs/Odometry" and "geometry_msgs/PoseWithCovariance" in described, f"typedefs: {described}")
covariance = next(d for d in details if d["type"] == "geometry_msgs/PoseWithCovariance")
check(covariance["fieldarraylen"] == [-1, 36], f"a fixed 36-array: {covariance}")
response = ros.get_service_response_details("std_srvs/srv/SetBool")["typedefs"][0]
check(response["fieldnames"] == ["success", "message"], f"SetBool's response: {response}")
check(ros.get_services_for_type("navtwin_msgs/srv/GoTo") == ["/navtwin/go_to"], "GoTo by type")
params = ros.get_params()
check("/amcl:laser_model_type" in params and "/rosapi:use_sim_time" in params, f"parameters: {params}")
check(roslibpy.Param(ros, "/navtwin:use_sim_time").get(timeout=20) is True, "simulated time")
check(roslibpy.Param(ros, "/amcl:max_particles").get(timeout=20) == 3000, "AMCL's 3000 particles at most")
refused = call(ros, "/rosapi/set_param", "rosapi_msgs/srv/SetParam", {"name": "/navtwin:planner.resolution", "value": "0.1"})
check(not refused["successful"] and "cannot change" in refused["reason"], f"a fixed parameter refuses: {refused}")
roslibpy.Param(ros, "/navtwin:follower.rotate_then_drive.speed").set(0.2, timeout=20)
check(roslibpy.Param(ros, "/navtwin:follower.rotate_then_drive.speed").get(timeout=20) == 0.2, "the speed set")
result["parameters"] = len(params)

# 6. Auto mode, then go to the table: the robot arrives, driving at the
# speed just set (twice the scenario's 0.1 m/s).
check(call(ros, "/navtwin/set_auto_mode", "std_srvs/srv/SetBool", {"data": True})["success"], "auto mode")
fastest = [0.0]
drive = roslibpy.Topic(ros, "/odom", "nav_msgs/msg/Odometry")
drive.subscribe(lambda m: fastest.__setitem__(0, max(fastest[0], m["twist"]["twist"]["linear"]["x"])))
places = call(ros, "/navtwin/destinations", "navtwin_msgs/srv/ListDestinations", {})
table = dict(zip(places["names"], zip(places["x"], places["y"])))["table"]
go = call(ros, "/navtwin/go_to", "navtwin_msgs/srv/GoTo", {"destination": "table"})
check(go["accepted"], f"go_to table accepted: {go['message']}")
check(abs(go["x"] - table[0]) < 1e-9 and abs(go["y"] - table[1]) < 1e-9, "go_to says where the table is")
status = Latest(ros, "/navtwin/status", "navtwin_msgs/msg/Status", check)
status.wait(lambda s: s["state"] == "arrived", timeout=150.0 / SPEED + 20)
drive.unsubscribe()
result["fastest_m_s"] = fastest[0]
check(0.17 <= fastest[0] <= 0.23, f"drove at the 0.2 m/s set, fastest {fastest[0]:.3f} m/s")
truth = Latest(ros, "/navtwin/truth", "nav_msgs/msg/Odometry", check).wait()["pose"]["pose"]["position"]
off = math.hypot(truth["x"] - table[0], truth["y"] - table[1])
result["go_to_off_m"] = off
check(off <= 0.1, f"arrived within the thesis's 0.1 m of the table, off by {off:.3f} m")

print(json.dumps(result))
ros.terminate()
