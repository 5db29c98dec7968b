"""A bad network between a rosbridge client and server, for the drive
tests: each frame delayed by LATENCY ± JITTER seconds (so frames may pass
each other), a fraction DROP of published messages lost, and a cut of the
link (every frame lost both ways) at CUT_AT seconds after the first client
came, for CUT_FOR seconds. Usage:
proxy.py UPSTREAM_URL LATENCY JITTER DROP CUT_AT CUT_FOR SEED
Prints "listening ws://127.0.0.1:PORT/" once ready; at each cut's start and
end a line "cut from UNIX_TIME" / "cut until UNIX_TIME"; runs until killed."""

import asyncio
import json
import random
import sys
import time

import websockets

UPSTREAM = sys.argv[1]
LATENCY, JITTER, DROP, CUT_AT, CUT_FOR = map(float, sys.argv[2:7])
rng = random.Random(int(sys.argv[7]))
first = None


def cut_now():
    return first is not None and CUT_FOR > 0 and CUT_AT <= time.time() - first < CUT_AT + CUT_FOR


async def announce_cut():
    while first is None:
        await asyncio.sleep(0.01)
    if CUT_FOR <= 0:
        return
    await asyncio.sleep(max(0.0, first + CUT_AT - time.time()))
    print(f"cut from {time.time():.3f}", flush=True)
    await asyncio.sleep(CUT_FOR)
    print(f"cut until {time.time():.3f}", flush=True)


async def pump(source, sink):
    async def deliver(frame, delay):
        await asyncio.sleep(delay)
        try:
            await sink.send(frame)
        except websockets.ConnectionClosed:
            pass

    async for frame in source:
        if cut_now():
            continue
        text = frame if isinstance(frame, str) else frame.decode(errors="replace")
        try:
            op = json.loads(text).get("op")
        except (ValueError, AttributeError):
            op = None
        if op == "publish" and rng.random() < DROP:
            continue
        delay = max(0.0, LATENCY + rng.uniform(-JITTER, JITTER))
        asyncio.ensure_future(deliver(frame, delay))


async def handle(client):
    global first
    if first is None:
        first = time.time()
    async with websockets.connect(UPSTREAM, max_size=None) as server:
        up = asyncio.ensure_future(pump(client, server))
        down = asyncio.ensure_future(pump(server, client))
        await asyncio.wait([up, down], return_when=asyncio.FIRST_COMPLETED)
        up.cancel()
        down.cancel()


async def main():
    async with websockets.serve(handle, "127.0.0.1", 0, max_size=None) as server:
        port = server.sockets[0].getsockname()[1]
        print(f"listening ws://127.0.0.1:{port}/", flush=True)
        await announce_cut()
        await asyncio.Future()


asyncio.run(main())
