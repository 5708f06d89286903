"""A minimal headless-Chromium driver over the DevTools protocol on a local pipe.

Chromium is started with ``--remote-debugging-pipe`` (requests on fd 3, replies on fd 4, each
message a JSON object terminated by NUL): no network port is opened.  Used by the HTML report
test to load a page, collect console messages and exceptions, evaluate DOM queries and take a
screenshot.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from typing import Any

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None


class Browser:
    """``with Browser() as b: b.load(url); b.eval("document.title")``."""

    def __init__(self, exe: str | None = None, width: int = 1400, height: int = 1000,
                 timeout: float = 60.0):
        self.exe = exe or find_chromium()
        if self.exe is None:
            raise FileNotFoundError("chromium is not installed")
        self.timeout = timeout
        self.size = (width, height)
        self._id = 0
        self.events: list[dict[str, Any]] = []
        self._buf = b""

    def __enter__(self) -> Browser:  # noqa: PYI034
        self.profile = tempfile.mkdtemp(prefix="tafsm-chromium-")
        r1, w1 = os.pipe()  # we write requests to w1; chromium reads fd 3
        r2, w2 = os.pipe()  # chromium writes fd 4; we read r2
        args = [self.exe, *FLAGS, f"--user-data-dir={self.profile}", "--remote-debugging-pipe",
                f"--window-size={self.size[0]},{self.size[1]}", "about:blank"]

        def child() -> None:
            os.dup2(r1, 3)
            os.dup2(w2, 4)

        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, pass_fds=(3, 4),
                                     preexec_fn=child,  # noqa: PLW1509 (no threads)
                                     close_fds=True)
        os.close(r1)
        os.close(w2)
        self._w, self._r = w1, r2
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=page["targetId"],
                                 flatten=True)["sessionId"]
        for dom in ("Page.enable", "Runtime.enable", "Log.enable"):
            self.call(dom, session=True)
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            self.call("Browser.close")
        except (RuntimeError, OSError, TimeoutError):
            self.proc.kill()  # the browser is gone or stuck: make sure it is
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._w, self._r):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)

    # protocol
    def _read_message(self, deadline: float) -> dict[str, Any]:
        while b"\0" not in self._buf:
            if time.monotonic() > deadline:
                raise TimeoutError("chromium did not answer")
            chunk = os.read(self._r, 1 << 16)
            if not chunk:
                err = self.proc.stderr.read().decode(errors="replace") if self.proc.stderr else ""
                raise RuntimeError(f"chromium closed the pipe: {err[-2000:]}")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, session: bool = False, **params: Any) -> dict[str, Any]:
        self._id += 1
        req: dict[str, Any] = {"id": self._id, "method": method, "params": params}
        if session:
            req["sessionId"] = self.session
        os.write(self._w, json.dumps(req).encode() + b"\0")
        deadline = time.monotonic() + self.timeout
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method: str) -> dict[str, Any]:
        for m in self.events:
            if m.get("method") == method:
                return m
        deadline = time.monotonic() + self.timeout
        while True:
            m = self._read_message(deadline)
            self.events.append(m)
            if m.get("method") == method:
                return m

    # conveniences
    def load(self, url: str) -> None:
        self.call("Page.navigate", session=True, url=url)
        self.wait_event("Page.loadEventFired")

    def eval(self, expression: str) -> Any:
        r = self.call("Runtime.evaluate", session=True, expression=expression,
                      returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"evaluation failed: {r['exceptionDetails']}")
        return r["result"].get("value")

    def screenshot(self, path: str) -> None:
        h = self.eval("Math.min(document.documentElement.scrollHeight, 16000)")
        self.call("Emulation.setDeviceMetricsOverride", session=True, width=self.size[0],
                  height=int(h), deviceScaleFactor=1, mobile=False)
        data = self.call("Page.captureScreenshot", session=True, format="png",
                         captureBeyondViewport=True)["data"]
        with open(path, "wb") as fh:
            fh.write(base64.b64decode(data))

    def problems(self) -> list[str]:
        """Console errors / warnings, uncaught exceptions and failed loads seen so far."""
        out = []
        for m in self.events:
            meth, p = m.get("method"), m.get("params", {})
            if meth == "Runtime.exceptionThrown":
                out.append(f"exception: {p.get('exceptionDetails', {}).get('text')}")
            elif meth == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning",
                                                                           "assert"):
                out.append(f"console.{p['type']}: {p.get('args')}")
            elif meth == "Log.entryAdded" and p.get("entry", {}).get("level") in ("error",
                                                                                   "warning"):
                e = p["entry"]
                out.append(f"log {e.get('level')} {e.get('source')}: {e.get('text')} "
                           f"{e.get('url', '')}")
        return out
