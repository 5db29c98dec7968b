"""The newest message of a topic, a stamp in seconds and a service call,
for the roslibpy scripts here."""

import threading
import time

import roslibpy


class Latest:
    """The newest message of a topic, and a count; `check(ok, what)` is the
    script's way to fail."""

    def __init__(self, ros, name, ty, check, **options):
        self.msg, self.count, self.lock, self.check = None, 0, threading.Lock(), check
        self.topic = roslibpy.Topic(ros, name, ty, **options)
        self.topic.subscribe(self._take)

    def _take(self, m):
        with self.lock:
            self.msg, self.count = m, self.count + 1

    def wait(self, pred=lambda m: True, timeout=20.0):
        """The newest message once one satisfies `pred`."""
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                if self.msg is not None and pred(self.msg):
                    return self.msg
            time.sleep(0.01)
        self.check(False, f"no suitable message on {self.topic.name} within {timeout} s")


def connect(host, port, check):
    """roslibpy on ws://host:port (the run fails by `check` if it cannot
    connect), with the newest /odom, /navtwin/truth and /magnetic_field:
    (ros, odom, truth, magnetometer)."""
    ros = roslibpy.Ros(host=host, port=port, transport="asyncio")
    ros.run(timeout=20)
    check(ros.is_connected, f"roslibpy connected to {host}:{port}")

    def newest(topic, kind):
        return Latest(ros, topic, kind, check, queue_length=1)

    return (
        ros,
        newest("/odom", "nav_msgs/msg/Odometry"),
        newest("/navtwin/truth", "nav_msgs/msg/Odometry"),
        newest("/magnetic_field", "sensor_msgs/msg/MagneticField"),
    )


def stamp(s):
    """A ROS 2 time's seconds."""
    return s["sec"] + s["nanosec"] * 1e-9


def call(ros, name, ty, args):
    """Calls service `name` of type `ty` with `args`; the response."""
    return roslibpy.Service(ros, name, ty).call(roslibpy.ServiceRequest(args), timeout=20)
