"""What the browser scripts here share: Debian's Chromium under Playwright,
waiting on the page, the apartment map's check points, and failing with the
figures measured so far."""

import json
import tempfile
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
