"""The control panel of `navtwin drive --http`, in Debian's Chromium driven
by Playwright: the same page as the twin's, on the drive's own rosbridge
server, acting on a robot on the other side of a link (a served twin here).
A roslibpy client on the robot's server reads back what the robot did.
Usage: panel_drive.py PANEL_URL ROBOT_WS ARTEFACTS_DIR. Prints one JSON
line of what it measured; exits non-zero when a check fails."""

import json
import math
import os
import sys
import time

from browser import check, field_read, launch, map_drawn, position, result, shown, until, watch_errors
from latest import connect
from playwright.sync_api import sync_playwright

PANEL, ROBOT, ARTEFACTS = sys.argv[1], sys.argv[2], sys.argv[3]
TABLE = (1.87, -1.82)

host, port = ROBOT.removeprefix("ws://").rstrip("/").rsplit(":", 1)
ros, _, truth, magnetometer = connect(host, int(port), check)

with sync_playwright() as pw:
    context = launch(pw)
    page = context.new_page()
    errors = watch_errors(page)

    # 1. The page loads from the drive, says it drives a robot, draws the map.
    page.goto(PANEL)
    until(page, "window.panel && window.panel.stats.firstMapMs !== null")
    page.wait_for_selector('#connection[data-state="connected"]', timeout=20000)
    result["title"] = page.inner_text("#title")
    check(result["title"].startswith("robot:"), f"the title names a robot: {result['title']}")
    result["wall_luma"], result["floor_luma"] = map_drawn(page)
    shown(page, "st-mode", "auto")

    # 2. Manual mode, the forward key: the robot across the link moves.
    page.click("#mode-manual")
    shown(page, "st-mode", "manual")
    start = position(truth.wait())
    for _ in range(10):
        page.keyboard.press("ArrowUp")
    truth.wait(lambda m: math.dist(position(m), start) >= 0.1, timeout=30)
    page.keyboard.press("Space")
    shown(page, "teleop-target", "linear 0.00 m/s · angular 0.00 rad/s", timeout=5)
    time.sleep(1.5)
    held = position(truth.wait())
    time.sleep(1.0)
    result["teleop_moved_m"] = math.dist(held, start)
    result["after_stop_m"] = math.dist(position(truth.wait()), held)
    check(result["after_stop_m"] < 0.01, f"the stop key stopped it: {result['after_stop_m']:.3f} m on")

    # 3. Read field: the page shows the robot's own |B| (µT).
    field_read(page, magnetometer, 0.2)

    # 4. Auto mode, the table from the list: the drive's navigator takes the robot there.
    page.click("#mode-auto")
    shown(page, "st-mode", "auto")
    page.click('button[data-destination="table"]')
    shown(page, "st-state", "following")
    shown(page, "st-state", "arrived", timeout=90)
    result["table_off_m"] = math.dist(position(truth.wait()), TABLE)
    check(result["table_off_m"] <= 0.15, f"arrived at the table: off by {result['table_off_m']:.3f} m")
    page.screenshot(path=os.path.join(ARTEFACTS, "panel-drive.png"))
    check(not errors, f"no console error: {errors}")
    context.close()

ros.close()
print(json.dumps(result))
