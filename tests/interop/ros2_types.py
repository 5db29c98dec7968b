"""Cyclone DDS Python types for ROS 2 messages and services, built at run time
from the vendored interface definitions (assets/msg/<pkg>/msg/<Name>.msg and
<pkg>/srv/<Name>.srv), under the DDS type names the ROS 2 RMWs use
(`sensor_msgs::msg::dds_::LaserScan_`, `navtwin_msgs::srv::dds_::GoTo_Request_`).
The payload is what rmw_cyclonedds_cpp and rmw_fastrtps_cpp put on the wire:
final structs in XCDR1, fields in the order of the definition; an empty
message carries ROS 2's `uint8 structure_needs_at_least_one_member`.

    types = Ros2Types("/work/main/assets/msg")
    LaserScan = types.msg("sensor_msgs/msg/LaserScan")
    scan = types.new(LaserScan, ranges=[1.0] * 360)    # zeros elsewhere
    Request, Response = types.srv("navtwin_msgs/srv/GoTo", cyclone=True)
    Info = discovery_type(gid_size=24)                  # ros_discovery_info
"""

import dataclasses
import re
import typing
from pathlib import Path

from cyclonedds.idl import IdlStruct, make_idl_struct
from cyclonedds.idl import types as t

PRIMITIVES = {
    "bool": bool,
    "byte": t.uint8,
    "char": t.uint8,
    "int8": t.int8,
    "uint8": t.uint8,
    "int16": t.int16,
    "uint16": t.uint16,
    "int32": t.int32,
    "uint32": t.uint32,
    "int64": t.int64,
    "uint64": t.uint64,
    "float32": t.float32,
    "float64": t.float64,
    "string": str,
}
EMPTY_MEMBER = "structure_needs_at_least_one_member"
# `type name`, then `=value` for a constant (skipped) or a default value (ignored).
LINE = re.compile(r"^(\S+)\s+([A-Za-z][A-Za-z0-9_]*)\s*(=)?")
TYPE = re.compile(r"^([A-Za-z0-9_/]+)(?:<=(\d+))?(?:\[(<=)?(\d*)\])?$")


def parse(text):
    """The fields of a .msg text (or one half of a .srv), as (type, name)."""
    fields = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        m = LINE.match(line)
        if not m:
            raise ValueError(f"cannot read the line {line!r}")
        if m.group(3) is None:
            fields.append((m.group(1), m.group(2)))
    return fields


def dds_name(full, suffix=""):
    """`sensor_msgs/msg/LaserScan` -> `sensor_msgs::msg::dds_::LaserScan_`."""
    pkg, kind, name = full.split("/")
    return f"{pkg}::{kind}::dds_::{name}{suffix}_"


class Ros2Types:
    """Message and service types from a folder of ROS 2 interface files."""

    def __init__(self, root):
        self.root = Path(root)
        self.cache = {}

    def resolve(self, name, pkg):
        """A field's message type name as `pkg/msg/Name`."""
        if name == "Header":
            return "std_msgs/msg/Header"
        parts = name.split("/")
        if len(parts) == 1:
            return f"{pkg}/msg/{name}"
        if len(parts) == 2:
            return f"{parts[0]}/msg/{parts[1]}"
        return name

    def field_type(self, spec, pkg):
        """The cyclonedds type of a field type such as `float32[]`, `string<=8`,
        `Point[3]` or `uint8[<=16]`."""
        m = TYPE.match(spec)
        if not m:
            raise ValueError(f"cannot read the type {spec!r}")
        base, bound, upto, size = m.groups()
        if base in PRIMITIVES:
            elem = t.bounded_str[int(bound)] if base == "string" and bound else PRIMITIVES[base]
        elif base in ("wstring", "time", "duration"):
            raise ValueError(f"{base} is not a ROS 2 type this module reads")
        else:
            elem = self.msg(self.resolve(base, pkg))
        if "[" not in spec:
            return elem
        if size and not upto:
            return t.array[elem, int(size)]
        return t.sequence[elem, int(size)] if size else t.sequence[elem]

    def struct(self, full, fields, pkg, typename, prefix=()):
        """An IdlStruct of `fields` (after the `prefix` fields) named `typename`."""
        members = dict(prefix)
        for ty, name in fields:
            members[name] = self.field_type(ty, pkg)
        if not fields:
            members[EMPTY_MEMBER] = t.uint8
        cls = make_idl_struct(re.sub(r"\W", "_", typename), typename, members)
        cls.ros_type = full
        return cls

    def msg(self, full):
        """The type of a message, `pkg/msg/Name`."""
        if full not in self.cache:
            pkg, _, name = full.split("/")
            text = (self.root / pkg / "msg" / f"{name}.msg").read_text()
            self.cache[full] = self.struct(full, parse(text), pkg, dds_name(full))
        return self.cache[full]

    def srv(self, full, cyclone=False):
        """(Request, Response) of a service, `pkg/srv/Name`. With `cyclone`, each
        starts with rmw_cyclonedds_cpp's request header, `uint64 client_guid`
        and `int64 sequence_number`, under the same DDS type names."""
        key = (full, cyclone)
        if key not in self.cache:
            pkg, _, name = full.split("/")
            text = (self.root / pkg / "srv" / f"{name}.srv").read_text()
            request, response = re.split(r"^\s*---\s*$", text, maxsplit=1, flags=re.M)
            prefix = (("client_guid", t.uint64), ("sequence_number", t.int64)) if cyclone else ()
            self.cache[key] = tuple(
                self.struct(full, parse(half), pkg, dds_name(full, suffix), prefix)
                for half, suffix in ((request, "_Request"), (response, "_Response"))
            )
        return self.cache[key]

    def new(self, cls, **fields):
        """An instance of `cls` with `fields` (nested dicts for nested messages)
        and zeros, empty strings and empty sequences elsewhere."""
        hints = typing.get_type_hints(cls, include_extras=True)
        values = {}
        for f in dataclasses.fields(cls):
            given = fields.pop(f.name, None)
            values[f.name] = self.value(hints[f.name], given)
        if fields:
            raise TypeError(f"{cls.__name__} has no fields {sorted(fields)}")
        return cls(**values)

    def value(self, hint, given):
        """A value of the type `hint`: `given`, or its zero."""
        if isinstance(hint, type) and issubclass(hint, IdlStruct):
            if isinstance(given, IdlStruct):
                return given
            return self.new(hint, **(given or {}))
        meta = getattr(hint, "__metadata__", ())
        holder = meta[0] if meta else None
        if isinstance(holder, (t.array, t.sequence)):
            if given is not None:
                return [self.value(holder.subtype, v) for v in given]
            n = holder.length if isinstance(holder, t.array) else 0
            return [self.value(holder.subtype, None) for _ in range(n)]
        if given is not None:
            return given
        base = typing.get_args(hint)[0] if meta else hint
        return {bool: False, int: 0, float: 0.0, str: ""}[base]


def discovery_type(gid_size=24):
    """rmw_dds_common/msg/ParticipantEntitiesInfo, what every ROS 2 context
    publishes on `ros_discovery_info`: a Gid holds 24 bytes in Humble, 16 from
    Jazzy on."""
    gid = make_idl_struct("Gid", "rmw_dds_common::msg::dds_::Gid_", {"data": t.array[t.uint8, gid_size]})
    node = make_idl_struct(
        "NodeEntitiesInfo",
        "rmw_dds_common::msg::dds_::NodeEntitiesInfo_",
        {
            "node_namespace": t.bounded_str[256],
            "node_name": t.bounded_str[256],
            "reader_gid_seq": t.sequence[gid],
            "writer_gid_seq": t.sequence[gid],
        },
    )
    return make_idl_struct(
        "ParticipantEntitiesInfo",
        "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_",
        {"gid": gid, "node_entities_info_seq": t.sequence[node]},
    )
