"""What the browser scripts here share: `navtwin serve --http` run for them,
Debian's Chromium under Playwright, waiting on the page, the apartment map's
check points, and failing with the figures measured so far."""

import ctypes
import json
import math
import os
import queue
import signal
import subprocess
import tempfile
import threading
import time

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
# Cells of the apartment's /map: wall centres (the outer wall's bottom run,
# the partition's middle run) and free floor away from labels and scans.
WALLS = [(2.0, -3.45), (1.0, -0.6)]
FLOOR = [(3.5, -0.2), (0.5, -1.5)]
# What the script measured, printed as one JSON line at the end or a failure.
result = {}


def check(ok, what):
    if not ok:
        print(json.dumps(result))
        raise SystemExit(f"FAILED: {what}")


def die_with_parent():
    """PR_SET_PDEATHSIG, for a child process: it goes when the script does,
    however the script ends."""
    ctypes.CDLL("libc.so.6").prctl(1, signal.SIGKILL)


class Server:
    """`navtwin serve SCENARIO --http` at `speed`, once it listens (on the
    ports given, or any free ones); its log appended to ARTEFACTS/serve.log."""

    def __init__(self, navtwin, scenario, artefacts, speed, ws_port=0, http_port=0):
        log = open(os.path.join(artefacts, "serve.log"), "a")
        self.proc = subprocess.Popen(
            [navtwin, "serve", scenario, "--speed", str(speed), "--duration", "1500",
             "--bind", "127.0.0.1", "--port", str(ws_port), "--http", str(http_port)],
            stdout=subprocess.PIPE, stderr=log, text=True, preexec_fn=die_with_parent)
        lines = queue.Queue()
        threading.Thread(target=lambda: [lines.put(l) for l in self.proc.stdout], daemon=True).start()
        self.ws = self.http = None
        while self.ws is None or self.http is None:
            try:
                line = lines.get(timeout=30)
            except queue.Empty:
                check(False, "navtwin serve said where it listens")
            for word in line.split():
                if word.startswith("ws://"):
                    self.ws = word
                elif word.startswith("http://"):
                    self.http = word
        self.ws_port = int(self.ws.rstrip("/").rsplit(":", 1)[1])
        self.http_port = int(self.http.rstrip("/").rsplit(":", 1)[1])

    def kill(self):
        self.proc.kill()
        self.proc.wait(timeout=20)

    def stop(self):
        """Ctrl-C; the exit status."""
        self.proc.send_signal(signal.SIGINT)
        return self.proc.wait(timeout=20)


def launch(pw):
    """A fresh headless Chromium context at a laptop's size."""
    return pw.chromium.launch_persistent_context(
        tempfile.mkdtemp(prefix="navtwin-chromium-"), executable_path=CHROMIUM,
        headless=True, args=CHROMIUM_ARGS, viewport={"width": 1366, "height": 800})


def watch_errors(page):
    """The console errors and uncaught exceptions of `page`, as they come."""
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    return errors


def until(page, expression, timeout=20.0):
    """Waits for a JavaScript expression to hold in the page. (Polled from
    here: Playwright's own wait_for_function evaluates strings, which the
    panel's Content-Security-Policy rightly forbids.)"""
    end = time.time() + timeout
    while time.time() < end:
        if page.evaluate(f"() => Boolean({expression})"):
            return
        time.sleep(0.05)
    check(False, f"{expression} within {timeout} s")


def shown(page, element, value, timeout=20.0):
    until(page, f"document.getElementById('{element}').textContent === {json.dumps(value)}", timeout)


def map_drawn(page):
    """Checks the walls are drawn dark and the floor light where the map
    says; returns their luma."""
    pixels = page.evaluate("""(points) => {
        const view = window.panel.view;
        const ctx = view.canvas.getContext("2d");
        return points.map(([x, y]) => {
            const [u, v] = view.toPixel(x, y);
            return Array.from(ctx.getImageData(u, v, 1, 1).data);
        });
    }""", WALLS + FLOOR)
    luma = [0.299 * r + 0.587 * g + 0.114 * b for r, g, b, _ in pixels]
    check(all(l < 80 for l in luma[:2]), f"walls drawn dark at {WALLS}: {pixels[:2]}")
    check(all(l > 200 for l in luma[2:]), f"floor drawn light at {FLOOR}: {pixels[2:]}")
    return luma[:2], luma[2:]


def position(m):
    p = m["pose"]["pose"]["position"]
    return p["x"], p["y"]


def field_read(page, magnetometer, limit_ut):
    """Clicks "Read field" and checks the |B| the page shows against the
    newest /magnetic_field (`magnetometer`, a Latest) within `limit_ut`;
    records both in the result."""
    page.click("#read-field")
    until(page, "document.getElementById('read-magnitude').textContent !== '–'", 10)
    b = magnetometer.wait()["magnetic_field"]
    result["field_message_ut"] = math.sqrt(b["x"] ** 2 + b["y"] ** 2 + b["z"] ** 2) * 1e6
    result["field_shown_ut"] = float(
        page.evaluate("() => document.getElementById('read-magnitude').textContent"))
    off = abs(result["field_shown_ut"] - result["field_message_ut"])
    check(off <= limit_ut, f"read field within {limit_ut} µT of /magnetic_field, off by {off:.3f} µT")
