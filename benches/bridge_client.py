"""Clients for `cargo bench --bench bridge`. Usage:
bridge_client.py latency HOST PORT SECONDS   roslibpy on /scan: each scan's stamp and arrival time
bridge_client.py everything URL SECONDS      websockets, subscribed to every topic, reading all it can
bridge_client.py fanout URL SECONDS          websockets on /scan + /odom: counts and stamp gaps
Prints "subscribed" once subscribed, then one JSON line at the end."""

import asyncio
import json
import sys
import time

MODE = sys.argv[1]


def stamp_ns(s):
    return s["sec"] * 1_000_000_000 + s["nanosec"]


def latency(host, port, seconds):
    import roslibpy

    ros = roslibpy.Ros(host=host, port=int(port), transport="asyncio")
    ros.run(timeout=20)
    arrivals = []
    topic = roslibpy.Topic(ros, "/scan", "sensor_msgs/msg/LaserScan")
    topic.subscribe(lambda m: arrivals.append((stamp_ns(m["header"]["stamp"]), time.time_ns())))
    print("subscribed", flush=True)
    time.sleep(float(seconds))
    topic.unsubscribe()
    print(json.dumps({"arrivals": arrivals}))
    ros.terminate()


async def everything(url, seconds):
    import websockets

    async with websockets.connect(url, max_size=None) as ws:
        await ws.send(json.dumps({"op": "call_service", "id": "t", "service": "/rosapi/topics"}))
        topics = json.loads(await ws.recv())["values"]["topics"]
        for t in topics:
            await ws.send(json.dumps({"op": "subscribe", "topic": t}))
        print("subscribed", flush=True)
        n, end = 0, time.time() + float(seconds)
        while time.time() < end:
            try:
                await asyncio.wait_for(ws.recv(), timeout=max(0.01, end - time.time()))
                n += 1
            except asyncio.TimeoutError:
                break
        print(json.dumps({"frames": n}))


async def fanout(url, seconds):
    import websockets

    async with websockets.connect(url) as ws:
        for t in ["/scan", "/odom"]:
            await ws.send(json.dumps({"op": "subscribe", "topic": t}))
        print("subscribed", flush=True)
        last, counts, gaps, end = {}, {"/scan": 0, "/odom": 0}, 0, time.time() + float(seconds)
        # The twin's periods, ns: scans at 5 Hz, odometry at 30 Hz (its
        # stamps fall on the 500 Hz physics steps, 32 or 34 ms apart).
        longest = {"/scan": 200_000_000, "/odom": 34_000_000}
        while time.time() < end:
            try:
                m = json.loads(await asyncio.wait_for(ws.recv(), timeout=max(0.01, end - time.time())))
            except asyncio.TimeoutError:
                break
            t, s = m["topic"], stamp_ns(m["msg"]["header"]["stamp"])
            counts[t] += 1
            if t in last and s - last[t] > longest[t]:
                gaps += 1
            last[t] = s
        print(json.dumps({"counts": counts, "gaps": gaps}))


if MODE == "latency":
    latency(*sys.argv[2:5])
else:
    asyncio.run(globals()[MODE](*sys.argv[2:4]))
