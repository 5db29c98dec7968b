"""Bags through readers and a writer no one here wrote: rosbags 0.11
(AnyReader, deserialize_cdr; Writer) and mcap-ros2-support 0.6.

  bags.py read BAG.mcap LOGDIR
      Decodes every message with both readers and compares /scan and /odom
      with the run's --log CSVs. Prints one JSON line: counts per topic per
      reader, the largest differences, /tf_static, /map, the header profile,
      the schema encodings and each topic's offered durability.
  bags.py stream BAG.mcap
      Reads a bag cut short with mcap's StreamReader, which goes record by
      record without the footer, up to the cut. Prints the whole messages'
      counts per topic.
  bags.py poses BAG TOPIC
      Prints one JSON line: every PoseWithCovarianceStamped of TOPIC (the
      localizer's /amcl_pose) as [stamp ns, x, y, yaw], read by rosbags.
  bags.py topics BAG.mcap
      Prints one JSON line: the messages per topic as each reader counts
      them, and the frames of each topic's first message (its header's
      frame, or a TFMessage's parent and child frames).
  bags.py write LOGDIR OUT mcap|sqlite3
      Writes the CSV streams as a rosbag2 bag with rosbags' own writer:
      /scan, /odom, /imu, /magnetic_field, /joint_states, the truth as
      /navtwin/truth (Odometry) and /mocap/pose (PoseStamped). Prints the
      counts written.
"""

import csv
import json
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np
from mcap.exceptions import EndOfFile
from mcap.reader import make_reader
from mcap.records import Channel
from mcap.records import Message as McapMessage
from mcap.stream_reader import StreamReader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore


# The truth CSV has a row per physics step; a tenth of them is plenty.
TRUTH_EVERY = 10


def rows(logdir, name):
    with open(Path(logdir) / f"{name}.csv", newline="") as f:
        reader = csv.reader(f)
        next(reader)
        return [[float(v) for v in row] for row in reader]


def nanos(seconds):
    return round(seconds * 1e9)


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def stamp(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def compare(scans, odoms, logdir):
    """Largest |difference| of scan ranges and odom poses against the CSVs,
    and the scans' intensities: one per beam, 0 exactly where no return."""
    scan_rows, odom_rows = rows(logdir, "scan"), rows(logdir, "odom")
    assert len(scans) == len(scan_rows), (len(scans), len(scan_rows))
    assert len(odoms) == len(odom_rows), (len(odoms), len(odom_rows))
    scan_diff, odom_diff, stamps_equal = 0.0, 0.0, True
    intensities = {"per_beam": True, "zero_iff_no_return": True, "nonzero": 0}
    for m, row in zip(scans, scan_rows):
        stamps_equal &= stamp(m.header) == nanos(row[0])
        assert len(m.ranges) == len(row) - 1
        intensities["per_beam"] &= len(m.intensities) == len(m.ranges)
        for r, i in zip(m.ranges, m.intensities):
            intensities["zero_iff_no_return"] &= (float(r) == 0.0) == (float(i) == 0.0)
            intensities["nonzero"] += float(i) > 0.0
        for r, expected in zip(m.ranges, row[1:]):
            scan_diff = max(scan_diff, abs(float(r) - expected))
    for m, row in zip(odoms, odom_rows):
        stamps_equal &= stamp(m.header) == nanos(row[0])
        p, t = m.pose.pose, m.twist.twist
        got = [p.position.x, p.position.y, yaw(p.orientation), t.linear.x, t.angular.z]
        for g, expected in zip(got, row[1:]):
            odom_diff = max(odom_diff, abs(g - expected))
    return {"scan": scan_diff, "odom": odom_diff, "stamps_equal": stamps_equal,
            "intensities": intensities}


def read(bag, logdir):
    out = {}
    with AnyReader([Path(bag)]) as reader:
        counts, scans, odoms, statics, grid = Counter(), [], [], [], None
        for conn, _, raw in reader.messages():
            msg = reader.typestore.deserialize_cdr(raw, conn.msgtype)
            counts[conn.topic] += 1
            if conn.topic == "/scan":
                scans.append(msg)
            elif conn.topic == "/odom":
                odoms.append(msg)
            elif conn.topic == "/tf_static":
                for t in msg.transforms:
                    tr, q = t.transform.translation, t.transform.rotation
                    statics.append(
                        [t.header.frame_id, t.child_frame_id, tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w]
                    )
            elif conn.topic == "/map":
                o = msg.info.origin.position
                grid = {
                    "frame": msg.header.frame_id,
                    "width": msg.info.width,
                    "height": msg.info.height,
                    "resolution": float(msg.info.resolution),
                    "origin": [o.x, o.y],
                    "data": [int(v) for v in msg.data],
                }
        out["rosbags"] = {"counts": counts, "diff": compare(scans, odoms, logdir)}
        out["durability"] = {
            c.topic: c.ext.offered_qos_profiles[0].durability.name.lower()
            for c in reader.connections
        }
        out["tf_static"], out["map"] = statics, grid
    counts, scans, odoms = Counter(), [], []
    for m in read_ros2_messages(bag):
        counts[m.channel.topic] += 1
        if m.channel.topic == "/scan":
            scans.append(m.ros_msg)
        elif m.channel.topic == "/odom":
            odoms.append(m.ros_msg)
    out["mcap_ros2"] = {"counts": counts, "diff": compare(scans, odoms, logdir)}
    with open(bag, "rb") as f:
        r = make_reader(f)
        summary = r.get_summary()
        out["profile"] = r.get_header().profile
        out["schema_encodings"] = sorted({s.encoding for s in summary.schemas.values()})
        out["message_encodings"] = sorted({c.message_encoding for c in summary.channels.values()})
        out["compression"] = sorted({c.compression for c in summary.chunk_indexes})
        out["chunks"] = len(summary.chunk_indexes)
        out["statistics_messages"] = summary.statistics.message_count
    print(json.dumps(out))


def stream(bag):
    topics, counts = {}, Counter()
    with open(bag, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                elif isinstance(record, McapMessage):
                    counts[topics[record.channel_id]] += 1
        except EndOfFile:
            pass
    print(json.dumps({"counts": counts}))


def frames_of(msg):
    if hasattr(msg, "transforms"):
        return sorted({(t.header.frame_id, t.child_frame_id) for t in msg.transforms})
    header = getattr(msg, "header", None)
    return header.frame_id if header is not None else None


def topics(bag):
    counts, frames = {"rosbags": Counter(), "mcap_ros2": Counter()}, {}
    with AnyReader([Path(bag)]) as reader:
        for conn, _, raw in reader.messages():
            counts["rosbags"][conn.topic] += 1
            if conn.topic not in frames:
                frames[conn.topic] = frames_of(reader.deserialize(raw, conn.msgtype))
    for m in read_ros2_messages(bag):
        counts["mcap_ros2"][m.channel.topic] += 1
    print(json.dumps({"counts": counts, "frames": frames}))


def poses(bag, topic):
    out = []
    with AnyReader([Path(bag)]) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        for conn, _, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            p = m.pose.pose
            out.append([stamp(m.header), p.position.x, p.position.y, yaw(p.orientation)])
    print(json.dumps({"poses": out}))


def write(logdir, out, storage):
    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    V3, Pose = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Pose"]
    Point = T["geometry_msgs/msg/Point"]

    def header(seconds, frame):
        ns = nanos(seconds)
        return Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame)

    def quaternion(yaw_rad):
        return T["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(yaw_rad / 2), w=math.cos(yaw_rad / 2)
        )

    def pose(x, y, yaw_rad):
        return Pose(position=Point(x=x, y=y, z=0.0), orientation=quaternion(yaw_rad))

    def f64(values):
        return np.array(values, dtype=np.float64)

    def odometry(row, frame, child, lateral=0.0):
        twist = T["geometry_msgs/msg/Twist"](
            linear=V3(x=row[4], y=lateral, z=0.0), angular=V3(x=0.0, y=0.0, z=row[-1])
        )
        zero = f64([0.0] * 36)
        return T["nav_msgs/msg/Odometry"](
            header=header(row[0], frame),
            child_frame_id=child,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(*row[1:4]), covariance=zero),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=zero),
        )

    cov9 = f64([0.0] * 9)
    streams = {
        "/scan": (
            "sensor_msgs/msg/LaserScan",
            "scan",
            lambda r: T["sensor_msgs/msg/LaserScan"](
                header=header(r[0], "base_scan"),
                angle_min=0.0,
                angle_max=2 * math.pi * 359 / 360,
                angle_increment=2 * math.pi / 360,
                # The LDS-01 turns once a scan: 0.2 s over 360 beams.
                time_increment=0.2 / 360,
                scan_time=0.2,
                range_min=0.12,
                range_max=3.5,
                ranges=np.array(r[1:], dtype=np.float32),
                intensities=np.array([], dtype=np.float32),
            ),
        ),
        "/odom": ("nav_msgs/msg/Odometry", "odom", lambda r: odometry(r, "odom", "base_footprint")),
        "/imu": (
            "sensor_msgs/msg/Imu",
            "imu",
            lambda r: T["sensor_msgs/msg/Imu"](
                header=header(r[0], "imu_link"),
                orientation=quaternion(r[1]),
                orientation_covariance=cov9,
                angular_velocity=V3(x=r[2], y=r[3], z=r[4]),
                angular_velocity_covariance=cov9,
                linear_acceleration=V3(x=r[5], y=r[6], z=r[7]),
                linear_acceleration_covariance=cov9,
            ),
        ),
        "/magnetic_field": (
            "sensor_msgs/msg/MagneticField",
            "magnetic_field",
            lambda r: T["sensor_msgs/msg/MagneticField"](
                header=header(r[0], "mag_link"),
                magnetic_field=V3(x=r[1], y=r[2], z=r[3]),
                magnetic_field_covariance=cov9,
            ),
        ),
        "/joint_states": (
            "sensor_msgs/msg/JointState",
            "joint_states",
            lambda r: T["sensor_msgs/msg/JointState"](
                header=header(r[0], ""),
                name=["wheel_left_joint", "wheel_right_joint"],
                position=f64(r[1:3]),
                velocity=f64(r[3:5]),
                effort=f64([]),
            ),
        ),
        "/navtwin/truth": (
            "nav_msgs/msg/Odometry",
            "truth",
            lambda r: odometry(r, "map", "base_footprint", lateral=r[5]),
        ),
        "/mocap/pose": (
            "geometry_msgs/msg/PoseStamped",
            "truth",
            lambda r: T["geometry_msgs/msg/PoseStamped"](
                header=header(r[0], "map"), pose=pose(*r[1:4])
            ),
        ),
    }
    plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}[storage]
    written = {}
    with Writer(Path(out), version=9, storage_plugin=plugin) as writer:
        messages = []
        for topic, (msgtype, stream, build) in streams.items():
            conn = writer.add_connection(topic, msgtype, typestore=ts)
            data = rows(logdir, stream)
            if stream == "truth":
                data = data[::TRUTH_EVERY]
            written[topic] = len(data)
            for r in data:
                messages.append((nanos(r[0]), len(messages), conn, build(r), msgtype))
        for t, _, conn, msg, msgtype in sorted(messages, key=lambda m: (m[0], m[1])):
            writer.write(conn, t, ts.serialize_cdr(msg, msgtype))
    print(json.dumps({"written": written}))


if __name__ == "__main__":
    if sys.argv[1] == "read":
        read(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "stream":
        stream(sys.argv[2])
    elif sys.argv[1] == "topics":
        topics(sys.argv[2])
    elif sys.argv[1] == "poses":
        poses(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "write":
        write(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        raise SystemExit(__doc__)
