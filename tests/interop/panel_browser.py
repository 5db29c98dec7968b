"""The control panel in a real browser: Debian's Chromium, driven by
Playwright for Python, against `navtwin serve --http`, with a roslibpy
client reading back what the robot did (never the page's own figures).
Usage: panel_browser.py NAVTWIN SCENARIO ARTEFACTS_DIR. The script starts
the server itself, since it kills it and starts it again on the same ports.
Prints one JSON line of what it measured; exits non-zero when a check fails."""

import json
import math
import os
import sys
import time

from browser import Server, check, field_read, launch, map_drawn, position, result, shown, until, watch_errors
from latest import connect
from playwright.sync_api import sync_playwright

NAVTWIN, SCENARIO, ARTEFACTS = sys.argv[1], sys.argv[2], sys.argv[3]
SPEED = 5.0
TABLE = (1.87, -1.82)


server = Server(NAVTWIN, SCENARIO, ARTEFACTS, SPEED)
ros, odom, truth, magnetometer = connect("127.0.0.1", server.ws_port, check)

with sync_playwright() as pw:
    context = launch(pw)
    page = context.new_page()
    errors = watch_errors(page)

    # 1. The page loads, connects and draws the map, with no console error.
    page.goto(server.http)
    until(page, "window.panel && window.panel.stats.firstMapMs !== null")
    result["first_map_ms"] = page.evaluate("window.panel.stats.firstMapMs")
    page.wait_for_selector('#connection[data-state="connected"]', timeout=20000)
    shown(page, "st-mode", "auto")
    page.wait_for_selector('button[data-destination="table"]', timeout=20000)

    # 2. Walls dark, floor light, where the map says they are.
    result["wall_luma"], result["floor_luma"] = map_drawn(page)

    # 3. Manual mode, the forward key ten times (0.10 m/s): /odom moves.
    page.click("#mode-manual")
    shown(page, "st-mode", "manual")
    start = position(odom.wait())
    for key in ["w"] * 5 + ["ArrowUp"] * 5:
        page.keyboard.press(key)
    shown(page, "teleop-target", "linear 0.10 m/s · angular 0.00 rad/s", timeout=5)
    odom.wait(lambda m: math.dist(position(m), start) >= 0.1, timeout=20)
    page.keyboard.press("Space")
    shown(page, "teleop-target", "linear 0.00 m/s · angular 0.00 rad/s", timeout=5)
    time.sleep(2.0 / SPEED + 0.5)
    moved = math.dist(position(odom.wait()), start)
    result["teleop_moved_m"] = moved
    check(moved >= 0.1, f"the forward key moved the robot 0.1 m or more, moved {moved:.3f} m")

    # 4. A goal in manual mode: the robot's refusal, shown.
    page.click('button[data-destination="table"]')
    until(page, """!document.getElementById("alert").hidden &&
        document.getElementById("alert-text").textContent.includes("manual control active")""", 10)
    result["refusal"] = page.inner_text("#alert-text")

    # 5. Read field: the page shows the magnetometer's |B| (µT).
    field_read(page, magnetometer, 0.1)

    # 6. Auto mode, the table from the list: the robot drives there.
    page.click("#mode-auto")
    shown(page, "st-mode", "auto")
    page.click('button[data-destination="table"]')
    shown(page, "st-state", "following")
    check(page.is_hidden("#alert"), "an accepted goal clears the refusal")
    frames = page.evaluate("window.panel.stats.frames")
    time.sleep(2.0)
    result["frames_per_s_driving"] = (page.evaluate("window.panel.stats.frames") - frames) / 2.0
    check(result["frames_per_s_driving"] >= 2, "the map is redrawn while the robot drives")
    page.screenshot(path=os.path.join(ARTEFACTS, "panel.png"))
    shown(page, "st-state", "arrived", timeout=60)
    off = math.dist(position(truth.wait()), TABLE)
    result["table_off_m"] = off
    check(off <= 0.1, f"arrived within 0.1 m of the table (true pose), off by {off:.3f} m")
    check(not errors, f"no console error: {errors}")

    # 7. A tablet in portrait: the map above the controls, finger-sized buttons.
    page.set_viewport_size({"width": 768, "height": 1024})
    page.wait_for_timeout(300)
    canvas = page.locator("#map").bounding_box()
    stop = page.locator("#teleop-pad .stop").bounding_box()
    check(canvas["width"] >= 700 and stop["y"] > canvas["y"] + canvas["height"], f"stacked: {canvas} {stop}")
    check(stop["height"] >= 44, f"touch-sized stop button: {stop}")
    page.screenshot(path=os.path.join(ARTEFACTS, "panel-tablet.png"), full_page=True)
    page.set_viewport_size({"width": 1366, "height": 800})

    # 8. The server dies: "connection lost"; it comes back: the page reconnects.
    ros.close()
    ports = (server.ws_port, server.http_port)
    before = float(page.inner_text("#st-time").split()[0])
    server.kill()
    until(page, "document.getElementById('connection-text').textContent.includes('connection lost')", 10)
    page.screenshot(path=os.path.join(ARTEFACTS, "panel-lost.png"))
    server = Server(NAVTWIN, SCENARIO, ARTEFACTS, SPEED, *ports)
    page.wait_for_selector('#connection[data-state="connected"]', timeout=20000)
    until(page, f"parseFloat(document.getElementById('st-time').textContent) < {before}")
    result["reconnected"] = True
    context.close()

result["server_exit"] = server.stop()
check(result["server_exit"] == 0, "Ctrl-C ends the restarted server with exit 0")
print(json.dumps(result))
