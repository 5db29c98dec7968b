"""The control panel in Firefox: Debian's Firefox ESR over WebDriver BiDi
(firefox.py), against `navtwin serve --http`, with a roslibpy client reading
back what the robot did (never the page's own figures).
Usage: panel_firefox.py NAVTWIN SCENARIO ARTEFACTS_DIR. The script starts
the server itself. Prints one JSON line of what it measured; exits non-zero
when a check fails."""

import json
import math
import os
import sys
import time

from browser import Server, check, field_read, map_drawn, position, result, shown, until
from firefox import Firefox
from latest import connect

NAVTWIN, SCENARIO, ARTEFACTS = sys.argv[1], sys.argv[2], sys.argv[3]
SPEED = 5.0
TABLE = (1.87, -1.82)

server = Server(NAVTWIN, SCENARIO, ARTEFACTS, SPEED)
ros, odom, truth, magnetometer = connect("127.0.0.1", server.ws_port, check)

with Firefox(ARTEFACTS) as tab:
    result["firefox"] = tab.version

    # 1. The page loads, connects and draws the map, with no console error.
    tab.navigate(server.http)
    until(tab, "window.panel && window.panel.stats.firstMapMs !== null")
    result["first_map_ms"] = tab.evaluate("() => window.panel.stats.firstMapMs")
    until(tab, "document.querySelector('#connection[data-state=\"connected\"]')")
    shown(tab, "st-mode", "auto")
    until(tab, "document.querySelector('button[data-destination=\"table\"]')")
    check(not tab.errors, f"no console error on loading: {tab.errors}")

    # 2. Walls dark, floor light, where the map says they are.
    result["wall_luma"], result["floor_luma"] = map_drawn(tab)

    # 3. Manual mode, the forward key ten times (0.10 m/s): /odom moves;
    # space (on the focused mode button) stops it.
    tab.click("#mode-manual")
    shown(tab, "st-mode", "manual")
    start = position(odom.wait())
    tab.press(*["ArrowUp"] * 10)
    shown(tab, "teleop-target", "linear 0.10 m/s · angular 0.00 rad/s", timeout=5)
    odom.wait(lambda m: math.dist(position(m), start) >= 0.1, timeout=20)
    tab.press("Space")
    shown(tab, "teleop-target", "linear 0.00 m/s · angular 0.00 rad/s", timeout=5)
    shown(tab, "st-mode", "manual", timeout=1)
    time.sleep(2.0 / SPEED + 0.5)
    stopped = position(odom.wait())
    time.sleep(1.0)
    result["teleop_moved_m"] = math.dist(position(odom.wait()), start)
    result["after_stop_m"] = math.dist(position(odom.wait()), stopped)
    check(result["teleop_moved_m"] >= 0.1,
          f"the forward key moved the robot 0.1 m or more, moved {result['teleop_moved_m']:.3f} m")
    check(result["after_stop_m"] < 0.005, f"space stopped the robot, crept {result['after_stop_m']:.3f} m")

    # 4. Read field: the page shows the magnetometer's |B| (µT).
    field_read(tab, magnetometer, 0.1)

    # 5. Auto mode, the table from the list: the robot drives there.
    tab.click("#mode-auto")
    shown(tab, "st-mode", "auto")
    tab.click('button[data-destination="table"]')
    shown(tab, "st-state", "following")
    frames = tab.evaluate("() => window.panel.stats.frames")
    time.sleep(2.0)
    result["frames_per_s_driving"] = (tab.evaluate("() => window.panel.stats.frames") - frames) / 2.0
    check(result["frames_per_s_driving"] >= 2, "the map is redrawn while the robot drives")
    tab.screenshot(os.path.join(ARTEFACTS, "panel-firefox.png"))
    shown(tab, "st-state", "arrived", timeout=60)
    off = math.dist(position(truth.wait()), TABLE)
    result["table_off_m"] = off
    check(off <= 0.1, f"arrived within 0.1 m of the table (true pose), off by {off:.3f} m")
    tab.evaluate("() => null")  # takes in any last log entries
    check(not tab.errors, f"no console error: {tab.errors}")

ros.close()
result["server_exit"] = server.stop()
check(result["server_exit"] == 0, "Ctrl-C ends the server with exit 0")
print(json.dumps(result))
