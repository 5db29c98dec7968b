"""The control panel's figures for `cargo bench --bench panel`, in headless
Chromium (Debian's, driven by Playwright): page load to first map drawn,
the frame rate while scans (5 Hz), odometry (30 Hz) and 500-particle clouds
arrive as the robot tours the apartment, and the tab's memory after MINUTES
minutes. Usage: panel_client.py PANEL_URL WS_PORT MINUTES. Prints progress,
then one JSON line."""

import json
import os
import sys
import tempfile
import threading
import time

import roslibpy
from playwright.sync_api import sync_playwright

URL, WS_PORT, MINUTES = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
LOADS = 5
WINDOW_S = 30.0
TOUR = ["table", "door", "bed", "kitchen", "shelf", "station"]
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
result = {}


def tour(ros, stop):
    """Drives the robot from destination to destination until `stop`."""
    go = roslibpy.Service(ros, "/navtwin/go_to", "navtwin_msgs/srv/GoTo")
    state = {"s": ""}
    roslibpy.Topic(ros, "/navtwin/status", "navtwin_msgs/msg/Status").subscribe(
        lambda m: state.update(s=m["state"]))
    roslibpy.Service(ros, "/navtwin/set_auto_mode", "std_srvs/srv/SetBool").call(
        roslibpy.ServiceRequest({"data": True}), timeout=20)
    i = 0
    while not stop.is_set():
        go.call(roslibpy.ServiceRequest({"destination": TOUR[i % len(TOUR)]}), timeout=20)
        i += 1
        time.sleep(1.0)
        end = time.time() + 120
        while state["s"] == "following" and time.time() < end and not stop.is_set():
            time.sleep(0.2)


def counters(page):
    return page.evaluate("""() => ({
        frames: window.panel.stats.frames,
        messages: window.panel.stats.messages,
        particles: window.panel.scene.particles ? window.panel.scene.particles.length : 0,
        animation: window.benchFrames,
        longTasks: window.benchLongTasks,
    })""")


def rates(page, seconds):
    a, t0 = counters(page), time.time()
    time.sleep(seconds)
    b, dt = counters(page), time.time() - t0
    return {
        "drawn_per_s": (b["frames"] - a["frames"]) / dt,
        "animation_frames_per_s": (b["animation"] - a["animation"]) / dt,
        "messages_per_s": (b["messages"] - a["messages"]) / dt,
        "long_tasks": b["longTasks"] - a["longTasks"],
        "particles": b["particles"],
    }


def renderer_rss_mb():
    """Resident memory of this script's Chromium renderers, MB (largest first)."""
    parents = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                parents[int(pid)] = int(f.read().rsplit(")", 1)[1].split()[1])
        except OSError:
            pass

    def mine(pid):
        while pid > 1:
            if pid == os.getpid():
                return True
            pid = parents.get(pid, 0)
        return False

    sizes = []
    for pid in parents:
        try:
            with open(f"/proc/{pid}/cmdline") as f:
                if "--type=renderer" not in f.read() or not mine(pid):
                    continue
            with open(f"/proc/{pid}/status") as f:
                rss = next(l for l in f if l.startswith("VmRSS:"))
            sizes.append(int(rss.split()[1]) / 1024)
        except (OSError, StopIteration):
            pass
    return sorted(sizes, reverse=True)


def memory(cdp):
    """The tab's memory once garbage is collected."""
    cdp.send("HeapProfiler.collectGarbage")
    m = {x["name"]: x["value"] for x in cdp.send("Performance.getMetrics")["metrics"]}
    return {"js_heap_used_mb": m["JSHeapUsedSize"] / 2**20, "js_heap_total_mb": m["JSHeapTotalSize"] / 2**20,
            "dom_nodes": m["Nodes"], "renderer_rss_mb": [round(r) for r in renderer_rss_mb()]}


ros = roslibpy.Ros(host="127.0.0.1", port=WS_PORT, transport="asyncio")
ros.run(timeout=20)
stop = threading.Event()
threading.Thread(target=tour, args=(ros, stop), daemon=True).start()

with sync_playwright() as pw:
    context = pw.chromium.launch_persistent_context(
        tempfile.mkdtemp(prefix="navtwin-chromium-"), executable_path="/usr/bin/chromium",
        headless=True, args=CHROMIUM_ARGS, viewport={"width": 1366, "height": 800})
    loads = []
    for _ in range(LOADS):
        page = context.new_page()
        page.goto(URL)
        while page.evaluate("() => !(window.panel && window.panel.stats.firstMapMs !== null)"):
            time.sleep(0.01)
        loads.append(page.evaluate("() => window.panel.stats.firstMapMs"))
        page.close()
    result["first_map_ms"] = sorted(round(t) for t in loads)
    print(f"first map drawn: {loads} ms", flush=True)

    page = context.new_page()
    page.goto(URL)
    page.evaluate("""() => {
        window.benchFrames = 0;
        const tick = () => { window.benchFrames += 1; requestAnimationFrame(tick); };
        requestAnimationFrame(tick);
        window.benchLongTasks = 0;
        new PerformanceObserver((l) => { window.benchLongTasks += l.getEntries().length; })
            .observe({ entryTypes: ["longtask"] });
    }""")
    cdp = context.new_cdp_session(page)
    cdp.send("Performance.enable")
    time.sleep(10)
    result["start"] = {**rates(page, WINDOW_S), **memory(cdp)}
    print(f"start: {result['start']}", flush=True)
    end = time.time() + MINUTES * 60
    while time.time() < end - WINDOW_S:
        time.sleep(min(60, max(0, end - WINDOW_S - time.time())))
        print(f"{(MINUTES * 60 - (end - time.time())) / 60:.1f} min: {memory(cdp)}", flush=True)
    result["end"] = {**rates(page, WINDOW_S), **memory(cdp)}
    result["minutes"] = MINUTES
    stop.set()
    context.close()

print(json.dumps(result))
ros.terminate()
