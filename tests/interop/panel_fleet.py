"""The control panel of a served fleet in a real browser (Debian's Chromium
under Playwright) against `navtwin serve scenarios/fleet_pair_by_hand.toml
--http`, with roslibpy reading back each robot's true pose (never the
page's own figures): the picker chooses the robot the keys and goals go
to, and the page draws the other where it truly is.
Usage: panel_fleet.py NAVTWIN SCENARIO ARTEFACTS_DIR. Prints one JSON line
of what it measured; exits non-zero when a check fails."""

import json
import math
import os
import sys
import time

import roslibpy
from browser import Server, check, launch, position, result, shown, until, watch_errors
from latest import Latest
from playwright.sync_api import sync_playwright

NAVTWIN, SCENARIO, ARTEFACTS = sys.argv[1], sys.argv[2], sys.argv[3]
SPEED = 5.0
TABLE = (1.87, -1.82)
ROBOTS = ("tb3_0", "tb3_1")

server = Server(NAVTWIN, SCENARIO, ARTEFACTS, SPEED)
ros = roslibpy.Ros(host="127.0.0.1", port=server.ws_port, transport="asyncio")
ros.run(timeout=20)
check(ros.is_connected, "roslibpy connected")
truth = {r: Latest(ros, f"/{r}/navtwin/truth", "nav_msgs/msg/Odometry", check, queue_length=1) for r in ROBOTS}
start = {r: position(truth[r].wait()) for r in ROBOTS}


def moved(r):
    return math.dist(position(truth[r].wait()), start[r])


with sync_playwright() as pw:
    context = launch(pw)
    page = context.new_page()
    errors = watch_errors(page)

    # 1. The page for tb3_1: the picker lists both, the other robot is drawn.
    page.goto(server.http + "?robot=tb3_1")
    page.wait_for_selector('#connection[data-state="connected"]', timeout=20000)
    until(page, "window.panel.robot === 'tb3_1' && window.panel.scene.others.tb3_0 !== undefined")
    result["picker"] = page.eval_on_selector_all("#robot option", "os => os.map(o => o.value)")
    check(result["picker"] == list(ROBOTS), f"the picker lists the fleet: {result['picker']}")
    other = page.evaluate("window.panel.scene.others.tb3_0")
    result["other_drawn_off_m"] = math.dist((other["x"], other["y"]), start["tb3_0"])
    check(result["other_drawn_off_m"] <= 0.01, f"tb3_0 drawn where it is: {other}")
    shown(page, "st-mode", "manual")

    # 2. The forward key ten times (0.10 m/s): tb3_1 moves, tb3_0 does not.
    for key in ["w"] * 10:
        page.keyboard.press(key)
    shown(page, "teleop-target", "linear 0.10 m/s · angular 0.00 rad/s", timeout=5)
    truth["tb3_1"].wait(lambda m: math.dist(position(m), start["tb3_1"]) >= 0.1, timeout=20)
    page.keyboard.press("Space")
    time.sleep(2.0 / SPEED + 0.5)
    result["keys_moved_m"] = {r: moved(r) for r in ROBOTS}
    check(result["keys_moved_m"]["tb3_1"] >= 0.1 and result["keys_moved_m"]["tb3_0"] <= 0.002,
          f"the keys drove tb3_1 alone: {result['keys_moved_m']}")
    page.screenshot(path=os.path.join(ARTEFACTS, "panel-fleet.png"))

    # 3. The picker to tb3_0; auto mode and the table: tb3_0 drives there.
    with page.expect_navigation():
        page.select_option("#robot", "tb3_0")
    page.wait_for_selector('#connection[data-state="connected"]', timeout=20000)
    until(page, "window.panel.robot === 'tb3_0' && window.panel.scene.others.tb3_1 !== undefined")
    page.wait_for_selector('button[data-destination="table"]', timeout=20000)
    page.click("#mode-auto")
    shown(page, "st-mode", "auto")
    tb3_1_before = position(truth["tb3_1"].wait())
    page.click('button[data-destination="table"]')
    shown(page, "st-state", "following")
    shown(page, "st-state", "arrived", timeout=60)
    result["table_off_m"] = math.dist(position(truth["tb3_0"].wait()), TABLE)
    check(result["table_off_m"] <= 0.1, f"tb3_0 at the table: off by {result['table_off_m']:.3f} m")
    result["tb3_1_moved_meanwhile_m"] = math.dist(position(truth["tb3_1"].wait()), tb3_1_before)
    check(result["tb3_1_moved_meanwhile_m"] <= 0.002, "tb3_1 stayed while tb3_0 drove")
    check(not errors, f"no console error: {errors}")
    context.close()

ros.close()
result["server_exit"] = server.stop()
check(result["server_exit"] == 0, "Ctrl-C ends the server with exit 0")
print(json.dumps(result))
