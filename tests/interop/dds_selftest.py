"""Tests dds_checks.py and ros2_types.py themselves, with no navtwin: a crude
stand-in twin written with the same Cyclone DDS types (it publishes and serves
what `navtwin serve --ros2` is to, on the same names, QoS and service header)
in one process, each check in another. Run inside netns.sh:

    netns.sh VENV/bin/python dds_selftest.py [CHECK...]    # all checks by default

Prints each check's JSON line; exits 0 when all are ok. (`dds_selftest.py
serve SCENARIO ...` is the stand-in, as dds_checks.py starts it.)"""

import math
import os
import re
import signal
import struct
import subprocess
import sys
import tempfile
import time
import typing
from pathlib import Path

from cyclonedds.pub import DataWriter

import dds_checks as dc
from ros2_types import Ros2Types, discovery_type, parse

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent


def serve(argv):
    speed = float(argv[argv.index("--speed") + 1])
    stamped = "--stamped-cmd-vel" in argv
    types = Ros2Types(REPO / "assets/msg")
    dds = dc.Dds(int(os.environ.get("ROS_DOMAIN_ID", "0")), types)

    keep = []  # the writers: one that is dropped disposes its samples

    def pub(name, ty, qos=None):
        cls = dds.cls(ty)
        keep.append(DataWriter(dds.dp, dds.topic(name, cls), qos=qos or dc.QOS.get(name, dc.DEFAULT_QOS)))
        return lambda w=keep[-1], **f: w.write(types.new(cls, **f))

    def server(name, srv, answer):
        request, reply = types.srv(srv, cyclone=True)
        return dc.Reader(dds, f"rq/{name}Request", request), pub(f"rr/{name}Reply", reply), answer

    pub("rt/map", "nav_msgs/msg/OccupancyGrid")(
        header={"frame_id": "map"}, info={"width": 4, "height": 2, "resolution": 0.05}, data=[0, 100, -1, 0] * 2)
    pub("rt/tf_static", "tf2_msgs/msg/TFMessage")(
        transforms=[{"child_frame_id": f, "header": {"frame_id": "base_link"}} for f in ("base_scan", "mag_link")])
    info = discovery_type()
    gid = lambda i: {"data": list(dds.dp.get_guid().bytes) + [0, 0, 0, i] + [0] * 4}  # noqa: E731
    nodes = ["turtlebot3_node", "robot_state_publisher", "map_server", "navtwin", "amcl", "hlds_laser_publisher"]
    pub("ros_discovery_info", info)(gid={"data": list(dds.dp.get_guid().bytes) + [0] * 8}, node_entities_info_seq=[
        {"node_namespace": "/", "node_name": n, "reader_gid_seq": [gid(i)] * (i % 2), "writer_gid_seq": [gid(i)] * 2}
        for i, n in enumerate(nodes)])
    out = {n: pub(f"rt/{n}", ty) for n, ty in [
        ("clock", "rosgraph_msgs/msg/Clock"), ("scan", "sensor_msgs/msg/LaserScan"),
        ("odom", "nav_msgs/msg/Odometry"), ("navtwin/truth", "nav_msgs/msg/Odometry"),
        ("navtwin/status", "navtwin_msgs/msg/Status")]}
    cmd = dc.Reader(dds, "rt/cmd_vel", "geometry_msgs/msg/TwistStamped" if stamped else "geometry_msgs/msg/Twist")
    goal_pose = dc.Reader(dds, "rt/goal_pose", "geometry_msgs/msg/PoseStamped")
    s = {"auto": True, "goal": None, "state": "idle", "x": 0.0, "y": 0.0, "v": 0.0, "cmd_t": -1.0}
    table = (1.87, -1.82)

    def set_auto(r):
        s["auto"] = r.data
        return {"success": True, "message": ""}

    def go_to(r):
        if not s["auto"] or r.destination != "table":
            return {"accepted": False, "message": "refused"}
        s["goal"], s["state"] = table, "following"
        return {"accepted": True, "message": "", "x": table[0], "y": table[1]}

    def cancel(_):
        had, s["goal"], s["state"] = s["goal"] is not None, None, "idle"
        return {"success": had, "message": ""}

    servers = [server("navtwin/set_auto_mode", "std_srvs/srv/SetBool", set_auto),
               server("navtwin/go_to", "navtwin_msgs/srv/GoTo", go_to),
               server("navtwin/cancel", "std_srvs/srv/Trigger", cancel)]
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    print("navtwin serve (stand-in)\n  Ctrl-C to stop", flush=True)
    step, wall0 = 0, time.monotonic()
    while not stop:
        step += 1
        t = step * 0.01
        now = {"stamp": dc.time_msg(t)}
        for requests, reply, answer in servers:
            for r in requests.poll():
                reply(client_guid=r.client_guid, sequence_number=r.sequence_number, **answer(r))
        for c in cmd.poll():
            if not s["auto"]:
                s["v"], s["cmd_t"] = (c.twist if stamped else c).linear.x, t
        for g in goal_pose.poll():
            if s["auto"]:
                s["goal"], s["state"] = (g.pose.position.x, g.pose.position.y), "following"
        if s["goal"]:
            dx, dy = s["goal"][0] - s["x"], s["goal"][1] - s["y"]
            d = math.hypot(dx, dy)
            s["x"], s["y"] = s["x"] + dx * min(1, 0.002 / d), s["y"] + dy * min(1, 0.002 / d)
            if d < 0.01:
                s["goal"], s["state"] = None, "arrived"
        elif t - s["cmd_t"] <= 0.5:
            s["x"] += s["v"] * 0.01
        out["clock"](clock=now["stamp"])
        if step % 3 == 0:
            pose = {"pose": {"position": {"x": s["x"], "y": s["y"]}, "orientation": {"w": 1.0}}}
            out["odom"](header=dict(now, frame_id="odom"), child_frame_id="base_footprint", pose=pose)
            out["navtwin/truth"](header=dict(now, frame_id="map"), child_frame_id="base_footprint", pose=pose)
        if step % 20 == 0:
            out["scan"](header=dict(now, frame_id="base_scan"), ranges=[0.0 if i % 7 == 0 else 1.0 for i in range(360)])
        if step % 50 == 0:
            out["navtwin/status"](header=now, mode="auto" if s["auto"] else "manual", state=s["state"])
        time.sleep(max(0.0, wall0 + t / speed - time.monotonic()))


def filled(cls):
    """Every field of `cls` set, not to zero: sequences of two, strings "ab"."""
    def value(hint):
        if hasattr(hint, "__idl__"):
            return cls_value(hint)
        meta = getattr(hint, "__metadata__", (None,))[0]
        if hasattr(meta, "subtype"):
            return [value(meta.subtype) for _ in range(getattr(meta, "length", 2))]
        base = typing.get_args(hint)[0] if hasattr(hint, "__metadata__") else hint
        return {bool: True, int: 3, float: 0.5, str: "ab"}[base]

    def cls_value(c):
        return c(**{k: value(h) for k, h in typing.get_type_hints(c, include_extras=True).items()})

    return cls_value(cls)


def same_bytes_as_rosbags():
    """Every vendored message and service half, and discovery_type(), filled,
    serializes to the bytes of rosbags' own ROS 2 CDR (an independent
    serializer); a service half with the Cyclone header to those 16 bytes
    and then the same."""
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg

    root = REPO / "assets/msg"
    store, types, defs, checked = get_typestore(Stores.ROS2_HUMBLE), Ros2Types(root), {}, []
    for p in root.glob("*/msg/*.msg"):
        defs.update(get_types_from_msg(p.read_text(), f"{p.parts[-3]}/msg/{p.stem}"))
        checked.append((types.msg(f"{p.parts[-3]}/msg/{p.stem}"), f"{p.parts[-3]}/msg/{p.stem}", False))
    for p in root.glob("*/srv/*.srv"):
        full, halves = f"{p.parts[-3]}/srv/{p.stem}", re.split(r"^---$", p.read_text(), flags=re.M)
        for half, cls, cyc, suffix in zip(halves, types.srv(full), types.srv(full, True), ("_Request", "_Response")):
            name = f"{p.parts[-3]}/msg/{p.stem}{suffix}"  # a name rosbags takes
            defs.update(get_types_from_msg(half if parse(half) else "uint8 structure_needs_at_least_one_member", name))
            checked += [(cls, name, False), (cyc, name, True)]
    for name, text in [("Gid", "char[24] data"),
                       ("NodeEntitiesInfo", "string<=256 node_namespace\nstring<=256 node_name\n"
                        "Gid[] reader_gid_seq\nGid[] writer_gid_seq"),
                       ("ParticipantEntitiesInfo", "Gid gid\nNodeEntitiesInfo[] node_entities_info_seq")]:
        defs.update(get_types_from_msg(text, f"rmw_dds_common/msg/{name}"))
    checked.append((discovery_type(24), "rmw_dds_common/msg/ParticipantEntitiesInfo", False))
    store.register(defs)
    for cls, name, cyclone in checked:
        b = filled(cls).serialize()
        if cyclone:
            head, b = b[4:20], b[:4] + b[20:]
            assert head == struct.pack("<Qq", 3, 3), f"{name}: the Cyclone header is {head.hex()}"
        assert bytes(store.serialize_cdr(store.deserialize_cdr(b, name), name)) == b, f"{name} differs from rosbags"
    print(f"{len(checked)} types: the same CDR as rosbags", flush=True)


def main(checks):
    same_bytes_as_rosbags()
    with tempfile.TemporaryDirectory() as tmp:
        twin = Path(tmp) / "navtwin"
        twin.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{Path(__file__).resolve()}" "$@"\n')
        twin.chmod(0o755)
        failed = 0
        for check in checks:
            extra = ["--stamped"] if check == "cmd_vel_stamped" else []
            cmd = [sys.executable, str(HERE / "dds_checks.py"), "--navtwin", str(twin), "--repo", str(REPO),
                   check.removesuffix("_stamped"), *extra]
            failed += subprocess.run(cmd).returncode != 0
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    if sys.argv[1:2] == ["serve"]:
        serve(sys.argv[2:])
    else:
        main(sys.argv[1:] or [*dc.CHECKS, "cmd_vel_stamped"])
