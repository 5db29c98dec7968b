"""Cyclone DDS readers for `cargo bench --bench ros2` (run inside the bench's
private network namespace). Usage:
dds_bench_client.py REPO latency SECONDS     best-effort /scan: each scan's stamp and arrival
dds_bench_client.py REPO everything SECONDS  a reader on every rt/ topic the twin writes
dds_bench_client.py REPO fanout N SECONDS    N participants, each reading /scan (best effort)
                                             and /odom (reliable): counts and stamp gaps
Prints "subscribed" once every reader matched a writer, then one JSON line."""

import json
import sys
import time
from pathlib import Path

REPO = Path(sys.argv[1])
sys.path.insert(0, str(REPO / "tests/interop"))
from dds_checks import DEFAULT_QOS, Dds, Reader, Ros2Types, qos  # noqa: E402

TYPES = Ros2Types(REPO / "assets/msg")


def stamp_ns(m):
    return m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec


def subscribed(readers):
    for r in readers:
        r.wait_matched(timeout=20)
    print("subscribed", flush=True)


def latency(seconds):
    dds = Dds(0, TYPES)
    scan = Reader(dds, "rt/scan", "sensor_msgs/msg/LaserScan")
    subscribed([scan])
    arrivals, end = [], time.time() + seconds
    while time.time() < end:
        for m in scan.poll():
            arrivals.append((stamp_ns(m), time.time_ns()))
        time.sleep(0.0002)
    print(json.dumps({"arrivals": arrivals}))


# Every topic the twin writes in the AMCL scenario, by ROS type.
EVERY = {
    "scan": "sensor_msgs/msg/LaserScan",
    "odom": "nav_msgs/msg/Odometry",
    "imu": "sensor_msgs/msg/Imu",
    "magnetic_field": "sensor_msgs/msg/MagneticField",
    "joint_states": "sensor_msgs/msg/JointState",
    "tf": "tf2_msgs/msg/TFMessage",
    "tf_static": "tf2_msgs/msg/TFMessage",
    "map": "nav_msgs/msg/OccupancyGrid",
    "clock": "rosgraph_msgs/msg/Clock",
    "rosout": "rcl_interfaces/msg/Log",
    "cmd_vel": "geometry_msgs/msg/Twist",
    "navtwin/status": "navtwin_msgs/msg/Status",
    "navtwin/truth": "nav_msgs/msg/Odometry",
    "plan": "nav_msgs/msg/Path",
    "amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "particlecloud": "geometry_msgs/msg/PoseArray",
}


def everything(seconds):
    dds = Dds(0, TYPES)
    # The particle cloud is sensor data (best effort), as nav2_amcl writes it.
    best_effort = {"particlecloud": qos(False, 5)}
    readers = [Reader(dds, f"rt/{name}", ty, qos=best_effort.get(name)) for name, ty in EVERY.items()]
    subscribed(readers)
    end = time.time() + seconds
    while time.time() < end:
        for r in readers:
            r.poll()
        time.sleep(0.001)
    print(json.dumps({"samples": {r.name: r.count for r in readers}}))


def fanout(n, seconds):
    readers = []
    for _ in range(n):
        dds = Dds(0, TYPES)
        readers.append((Reader(dds, "rt/scan", "sensor_msgs/msg/LaserScan"),
                        Reader(dds, "rt/odom", "nav_msgs/msg/Odometry", qos=DEFAULT_QOS)))
    subscribed([r for pair in readers for r in pair])
    last, steps = [None] * n, []
    end = time.time() + seconds
    while time.time() < end:
        for i, (scan, odom) in enumerate(readers):
            scan.poll()
            for m in odom.poll():
                t = stamp_ns(m)
                if last[i] is not None:
                    steps.append(t - last[i])
                last[i] = t
        time.sleep(0.001)
    period = min((s for s in steps if s > 0), default=None)
    print(json.dumps({
        "odom": [o.count for _, o in readers],
        "scan": [s.count for s, _ in readers],
        "odom_gaps": sum(1 for s in steps if period and s > 1.5 * period),
        "odom_period_ns": period,
    }))


mode = sys.argv[2]
if mode == "latency":
    latency(float(sys.argv[3]))
elif mode == "everything":
    everything(float(sys.argv[3]))
elif mode == "fanout":
    fanout(int(sys.argv[3]), float(sys.argv[4]))
else:
    sys.exit(f"unknown mode {mode}")
