"""Debian's Firefox ESR, headless, driven over WebDriver BiDi (which it speaks
itself, no geckodriver) by a small synchronous client on `websockets`.
Playwright cannot drive Debian's Firefox, so this stands in for it: a tab
whose `evaluate(function, arg)` takes a JavaScript function's source as
Playwright's does, which lets browser.py's `until`, `shown` and `map_drawn`
work on it unchanged; real clicks and key presses through `input.performActions`;
console errors and uncaught exceptions collected from `log.entryAdded`."""

import base64
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading

from browser import check, die_with_parent
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

FIREFOX = "/usr/bin/firefox-esr"
# Keep the browser to the page under test: no experiments, captive-portal or
# connectivity probes (the remote agent's own recommended preferences turn
# off updates, telemetry and first-run pages).
PREFS = {
    "messaging-system.rsexperimentloader.enabled": False,
    "network.captive-portal-service.enabled": False,
    "network.connectivity-service.enabled": False,
    "browser.safebrowsing.update.enabled": False,
}
# WebDriver's codes for the keys the scripts press that are not characters.
KEYS = {"ArrowUp": "\ue013", "ArrowDown": "\ue015", "ArrowLeft": "\ue012",
        "ArrowRight": "\ue014", "Space": " ", "Escape": "\ue00c"}
TIMEOUT = 30.0


def local_value(v):
    """A Python value as a BiDi LocalValue."""
    if v is None:
        return {"type": "null"}
    if isinstance(v, bool):
        return {"type": "boolean", "value": v}
    if isinstance(v, (int, float)):
        return {"type": "number", "value": v}
    if isinstance(v, str):
        return {"type": "string", "value": v}
    if isinstance(v, (list, tuple)):
        return {"type": "array", "value": [local_value(x) for x in v]}
    return {"type": "object", "value": [[k, local_value(x)] for k, x in v.items()]}


def python_value(r):
    """A BiDi RemoteValue as a Python value (nodes and functions by type)."""
    t, v = r["type"], r.get("value")
    if t in ("undefined", "null"):
        return None
    if t == "number" and isinstance(v, str):
        return float(v.replace("Infinity", "inf"))
    if t in ("string", "number", "boolean"):
        return v
    if t == "array":
        return [python_value(x) for x in v]
    if t == "object":
        return {k: python_value(x) for k, x in v}
    return t


class Firefox:
    """A fresh headless Firefox with one tab at `width`×`height`, its stderr
    in ARTEFACTS/firefox.log; a context manager that closes the browser and
    removes its profile however the block ends."""

    def __init__(self, artefacts, width=1366, height=800):
        check(os.path.exists(FIREFOX), f"{FIREFOX} is installed (.ci/run installs firefox-esr)")
        self.errors = []
        self.profile = tempfile.mkdtemp(prefix="navtwin-firefox-")
        with open(os.path.join(self.profile, "user.js"), "w") as f:
            f.writelines(f"user_pref({json.dumps(k)}, {json.dumps(v)});\n" for k, v in PREFS.items())
        self.proc = subprocess.Popen(
            [FIREFOX, "--headless", "--no-remote", "--profile", self.profile,
             "--remote-debugging-port", "0", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            text=True, preexec_fn=die_with_parent)
        # Read all of stderr, or a full pipe would stall the browser.
        listening = queue.Queue()
        log = open(os.path.join(artefacts, "firefox.log"), "w")

        def drain():
            for line in self.proc.stderr:
                log.write(line)
                log.flush()
                if line.startswith("WebDriver BiDi listening on "):
                    listening.put(line.split()[-1])
        threading.Thread(target=drain, daemon=True).start()
        try:
            url = listening.get(timeout=TIMEOUT)
        except queue.Empty:
            self.close()
            check(False, f"Firefox listened for WebDriver BiDi within {TIMEOUT} s")
        self.ws = connect(f"{url}/session", max_size=None, open_timeout=TIMEOUT)
        self.next_id = 0
        self.version = self.send("session.new", capabilities={})["capabilities"]["browserVersion"]
        self.context = self.send("browsingContext.getTree")["contexts"][0]["context"]
        self.send("session.subscribe", events=["log.entryAdded"])
        self.send("browsingContext.setViewport", context=self.context,
                  viewport={"width": width, "height": height})

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.close()

    def send(self, method, **params):
        """One BiDi command's result, taking in the events that come first."""
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            try:
                m = json.loads(self.ws.recv(timeout=TIMEOUT))
            except TimeoutError:
                check(False, f"Firefox answered {method} within {TIMEOUT} s")
            if m.get("type") == "event":
                self.event(m)
            elif m.get("id") == self.next_id:
                check(m["type"] == "success", f"{method}: {m.get('error')}: {m.get('message')}")
                return m["result"]

    def event(self, m):
        p = m["params"]
        if m["method"] == "log.entryAdded" and p.get("level") == "error":
            self.errors.append(f"{p.get('type')}: {p.get('text')}")

    def navigate(self, url):
        self.send("browsingContext.navigate", context=self.context, url=url, wait="complete")

    def evaluate(self, function, arg=None):
        """What the JavaScript function `function` returns in the page,
        called with `arg` (awaited when a promise)."""
        r = self.send("script.callFunction", functionDeclaration=function, awaitPromise=True,
                      target={"context": self.context}, arguments=[local_value(arg)],
                      resultOwnership="none")
        check(r["type"] == "success", f"{function}: {r.get('exceptionDetails', {}).get('text')}")
        return python_value(r["result"])

    def click(self, selector):
        """A real left click in the middle of the element `selector`."""
        xy = self.evaluate("""(selector) => {
            const e = document.querySelector(selector);
            if (!e) return null;
            e.scrollIntoView({ block: "nearest" });
            const r = e.getBoundingClientRect();
            return [Math.round(r.x + r.width / 2), Math.round(r.y + r.height / 2)];
        }""", selector)
        check(xy is not None, f"{selector} is on the page")
        self.send("input.performActions", context=self.context, actions=[{
            "type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
            "actions": [{"type": "pointerMove", "x": xy[0], "y": xy[1]},
                        {"type": "pointerDown", "button": 0},
                        {"type": "pointerUp", "button": 0}]}])

    def press(self, *keys):
        """Real presses, one after the other, of keys by name ("ArrowUp",
        "Space") or character."""
        actions = []
        for key in keys:
            value = KEYS.get(key, key)
            actions += [{"type": "keyDown", "value": value}, {"type": "keyUp", "value": value}]
        self.send("input.performActions", context=self.context,
                  actions=[{"type": "key", "id": "keyboard", "actions": actions}])

    def screenshot(self, path):
        data = self.send("browsingContext.captureScreenshot", context=self.context)["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def close(self):
        """Ends the browser (politely, then not) and removes its profile."""
        if getattr(self, "ws", None) is not None:
            try:
                self.ws.send(json.dumps({"id": 0, "method": "browser.close", "params": {}}))
                self.ws.close()
            except (ConnectionClosed, OSError):
                pass  # the browser went first
            self.ws = None
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)
