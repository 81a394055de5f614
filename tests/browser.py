"""A tiny headless-Chromium driver over the DevTools protocol, for tests of HTML output.

Starts Debian's ``chromium`` with a fresh profile and remote debugging on loopback, opens a
page, and reports what the page did: its screenshot, JavaScript errors and network requests.
"""

from __future__ import annotations

import base64
import itertools
import json
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-port=0",
    "--remote-allow-origins=*",
    "--window-size=900,700",
]


def chromium() -> str | None:
    """The Chromium executable, if installed."""
    return shutil.which("chromium") or shutil.which("chromium-browser")


@dataclass
class PageReport:
    """What a page did while it loaded and rendered."""

    screenshot: bytes
    errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)


def open_page(path: Path, settle: float = 3.0) -> PageReport:
    """Load ``path`` in headless Chromium; return its screenshot, errors and requests."""
    import websocket

    profile = tempfile.mkdtemp(prefix="graspkit-chromium-")
    process = subprocess.Popen(
        [chromium(), *FLAGS, f"--user-data-dir={profile}", "about:blank"],
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        port = None
        deadline = time.time() + 30
        while port is None and time.time() < deadline:
            line = process.stderr.readline()
            match = re.search(r"DevTools listening on ws://127\.0\.0\.1:(\d+)/", line)
            port = match and int(match.group(1))
        if port is None:
            raise RuntimeError("chromium did not start its DevTools endpoint")
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as response:
            page = next(t for t in json.load(response) if t["type"] == "page")
        socket = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=30)
        counter = itertools.count(1)
        report = PageReport(b"")

        def send(method: str, **params) -> int:
            ident = next(counter)
            socket.send(json.dumps({"id": ident, "method": method, "params": params}))
            return ident

        def pump(until: float, wanted: int | None = None) -> dict | None:
            while time.time() < until:
                socket.settimeout(max(0.05, until - time.time()))
                try:
                    message = json.loads(socket.recv())
                except websocket.WebSocketTimeoutException:
                    return None
                method = message.get("method", "")
                params = message.get("params", {})
                if method == "Network.requestWillBeSent":
                    report.requests.append(params["request"]["url"])
                elif method == "Runtime.exceptionThrown":
                    report.errors.append(params["exceptionDetails"].get("text", "exception"))
                elif method == "Runtime.consoleAPICalled" and params.get("type") == "error":
                    report.errors.append(str(params.get("args")))
                elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
                    report.errors.append(params["entry"]["text"])
                if wanted is not None and message.get("id") == wanted:
                    return message
            return None

        for domain in ("Network", "Runtime", "Log", "Page"):
            pump(time.time() + 5, send(f"{domain}.enable"))
        pump(time.time() + 30, send("Page.navigate", url=path.resolve().as_uri()))
        pump(time.time() + settle)  # let the page load and plotly draw
        shot = pump(time.time() + 30, send("Page.captureScreenshot", format="png"))
        report.screenshot = base64.b64decode(shot["result"]["data"])
        socket.close()
        return report
    finally:
        process.terminate()
        process.wait(timeout=10)
        shutil.rmtree(profile, ignore_errors=True)
