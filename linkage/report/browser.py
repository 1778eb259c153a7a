"""The report page in a real browser: headless Chromium driven over the DevTools protocol (standard library only).

:func:`check_page` opens ``index.html`` (any local HTML file) in headless Chromium, waits until
every ``<img>`` and ``<video>`` has loaded or failed, and returns what the browser saw: each
image's ``naturalWidth``, each video's duration and error, the console's errors and warnings,
failed requests and uncaught exceptions; it can save a screenshot. Chromium is driven through
``--remote-debugging-pipe`` (JSON messages on file descriptors 3 and 4), so no Python package
and no network port is needed. :func:`find_chromium` names the browser (Debian's package
``chromium``: ``/usr/bin/chromium``).
"""

from __future__ import annotations

import base64
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

#: Where the browser is looked for first (Debian's package ``chromium``), then these names on PATH.
CHROMIUM = "/usr/bin/chromium"
NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: Switches for a quiet, self-contained headless run (no GPU, no network services, no first run).
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--no-default-browser-check",
         "--disable-extensions", "--mute-audio", "--hide-scrollbars", "--autoplay-policy=no-user-gesture-required",
         "--remote-debugging-pipe")

#: What the page reports once every image and video has loaded or failed (a Promise, awaited).
_PROBE = """
(async () => {
  const wait = (el, ok, bad) => new Promise(res => {
    if (ok()) return res();
    const done = () => res();
    for (const ev of bad) el.addEventListener(ev, done, {once: true});
  });
  const imgs = [...document.images];
  await Promise.all(imgs.map(i => wait(i, () => i.complete, ['load', 'error'])));
  const vids = [...document.querySelectorAll('video')];
  await Promise.all(vids.map(v => wait(v, () => v.readyState >= 1 || v.error,
                                       ['loadedmetadata', 'error'])));
  await Promise.all(vids.map(v => wait(v, () => v.readyState >= 2 || v.error, ['loadeddata', 'error'])));
  return JSON.stringify({
    title: document.title,
    height: document.documentElement.scrollHeight,
    images: imgs.map(i => ({src: i.getAttribute('src'), naturalWidth: i.naturalWidth,
                            naturalHeight: i.naturalHeight, complete: i.complete})),
    videos: vids.map(v => ({src: v.currentSrc || v.getAttribute('src'), duration: v.duration,
                            readyState: v.readyState, controls: v.controls,
                            videoWidth: v.videoWidth, videoHeight: v.videoHeight,
                            error: v.error ? v.error.code + ': ' + v.error.message : null})),
  });
})()
"""


class BrowserError(RuntimeError):
    """Chromium could not be started or did not answer in time."""


def find_chromium() -> str | None:
    """Path of a Chromium (``/usr/bin/chromium`` first, then :data:`NAMES` on PATH), or None."""
    if os.access(CHROMIUM, os.X_OK):
        return CHROMIUM
    for name in NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


class _Pipe:
    """DevTools protocol over ``--remote-debugging-pipe``: NUL-terminated JSON messages."""

    def __init__(self, exe: str, profile: str, width: int, height: int):
        import fcntl

        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()
        # the child's ends above 10 (close-on-exec), so that dup2 onto 3 and 4 cannot clobber them
        cin = fcntl.fcntl(to_child_r, fcntl.F_DUPFD_CLOEXEC, 10)
        cout = fcntl.fcntl(from_child_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(to_child_r)
        os.close(from_child_w)

        def fds() -> None:  # in the child: the protocol's fixed descriptors 3 (in) and 4 (out)
            os.dup2(cin, 3)
            os.dup2(cout, 4)

        cmd = [exe, *FLAGS, f"--user-data-dir={profile}", f"--window-size={width},{height}", "about:blank"]
        self.log = Path(profile) / "chromium.log"
        with open(self.log, "wb") as err:
            # close_fds=False: 3 and 4 are the only descriptors made inheritable (Python's are not)
            self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=err, preexec_fn=fds, close_fds=False)
        os.close(cin)
        os.close(cout)
        self._buf = b""
        self._id = 0
        self.events: list[dict[str, Any]] = []

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float = 30.0) -> dict[str, Any]:
        """Send one command and wait for its answer (events that arrive meanwhile are kept)."""
        self._id += 1
        msg: dict[str, Any] = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        while True:
            m = self._next(timeout, method)
            if m.get("id") == self._id:
                if "error" in m:
                    raise BrowserError(f"{method}: {m['error'].get('message', m['error'])}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method: str, timeout: float) -> dict[str, Any]:
        """The first event ``method`` (kept ones first)."""
        for m in self.events:
            if m.get("method") == method:
                return m
        while True:
            m = self._next(timeout, method)
            self.events.append(m)
            if m.get("method") == method:
                return m

    def _next(self, timeout: float, what: str) -> dict[str, Any]:
        end = time.monotonic() + timeout
        while b"\0" not in self._buf:
            left = end - time.monotonic()
            if left <= 0 or not select.select([self._r], [], [], left)[0]:
                raise BrowserError(f"Chromium did not answer {what} within {timeout:g} s")
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                err = self.log.read_text(errors="replace")[-800:] if self.log.exists() else ""
                raise BrowserError(f"Chromium exited (status {self.proc.poll()}) during {what}: {err}")
            self._buf += chunk
        raw, self._buf = self._buf.split(b"\0", 1)
        return json.loads(raw)

    def close(self) -> None:
        try:
            os.write(self._w, json.dumps({"id": 0, "method": "Browser.close"}).encode() + b"\0")
            self.proc.wait(timeout=10)
        except (OSError, subprocess.TimeoutExpired):
            self.proc.kill()
            self.proc.wait()
        finally:
            for fd in (self._w, self._r):
                try:
                    os.close(fd)
                except OSError:
                    pass


def check_page(page: str | os.PathLike, *, screenshot: str | os.PathLike | None = None,
               screenshots: dict[str | os.PathLike, str | None] | None = None,
               width: int = 1280, height: int = 1000, timeout: float = 60.0,
               chromium: str | None = None) -> dict[str, Any]:
    """Open local HTML file ``page`` in headless Chromium; what the browser saw, as a dict.

    Keys: ``title``, ``height`` (page height in CSS pixels), ``images`` (``src``,
    ``naturalWidth``, ``naturalHeight``, ``complete`` per ``<img>``), ``videos`` (``src``,
    ``duration`` in seconds, ``readyState``, ``controls``, ``videoWidth``, ``videoHeight``,
    ``error``), ``console`` (messages of level error or warning: ``level``, ``text``, ``url``),
    ``exceptions`` (uncaught), ``failed_requests`` (``url``, ``error``), ``screenshots`` (the
    PNGs written), ``browser`` (the version), ``wall_s``. ``screenshot``: save the top of the
    page (``width`` x ``height`` CSS pixels) as PNG there; ``screenshots``: more of them, each
    PNG path mapped to the CSS selector of the element scrolled to the top first (None: the top
    of the page). ``BrowserError`` when Chromium is missing, cannot start or does not answer
    within ``timeout`` seconds, or a selector matches nothing.
    """
    t0 = time.perf_counter()
    exe = chromium or find_chromium()
    if exe is None:
        raise BrowserError(f"no Chromium found ({CHROMIUM} or {', '.join(NAMES)} on PATH); "
                           "install Debian's package: apt-get install chromium")
    url = Path(page).resolve().as_uri()
    with tempfile.TemporaryDirectory(prefix="linkage-chromium-") as profile:
        pipe = _Pipe(exe, profile, width, height)
        try:
            version = pipe.send("Browser.getVersion", timeout=timeout).get("product", "")
            target = pipe.send("Target.createTarget", {"url": "about:blank"})["targetId"]
            sid = pipe.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                pipe.send(f"{domain}.enable", session=sid)
            pipe.send("Emulation.setDeviceMetricsOverride", {"width": width, "height": height,
                                                             "deviceScaleFactor": 1, "mobile": False},
                      session=sid)
            nav = pipe.send("Page.navigate", {"url": url}, session=sid)
            if nav.get("errorText"):
                raise BrowserError(f"could not open {url}: {nav['errorText']}")
            pipe.wait_event("Page.loadEventFired", timeout)
            r = pipe.send("Runtime.evaluate", {"expression": _PROBE, "awaitPromise": True,
                                               "returnByValue": True}, session=sid, timeout=timeout)
            if "exceptionDetails" in r:
                raise BrowserError(f"the page probe failed: {r['exceptionDetails'].get('text')}")
            out: dict[str, Any] = json.loads(r["result"]["value"])
            shots = dict(screenshots or {})
            if screenshot is not None:
                shots = {screenshot: None, **shots}
            written = []
            for path, selector in shots.items():
                where = "window.scrollTo(0, 0); true" if selector is None else (
                    f"(e => {{ if (!e) return false; e.scrollIntoView(); return true; }})"
                    f"(document.querySelector({json.dumps(selector)}))")
                ok = pipe.send("Runtime.evaluate", {"expression": where, "returnByValue": True}, session=sid)
                if not ok.get("result", {}).get("value"):
                    raise BrowserError(f"no element {selector!r} on the page to take a screenshot of")
                png = pipe.send("Page.captureScreenshot", {"format": "png"}, session=sid, timeout=timeout)
                shot = Path(path)
                tmp = shot.with_name(f".{shot.name}.{os.getpid()}.tmp")
                tmp.write_bytes(base64.b64decode(png["data"]))
                os.replace(tmp, shot)
                written.append(str(shot))
        finally:
            pipe.close()
    out.update(_events(pipe.events))
    out.update({"screenshots": written, "browser": version, "url": url, "wall_s": time.perf_counter() - t0})
    return out


def _events(events: list[dict[str, Any]]) -> dict[str, list]:
    """Console errors and warnings, uncaught exceptions and failed requests among the protocol's events."""
    console, exceptions, failed = [], [], []
    urls: dict[str, str] = {}
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            console.append({"level": p["type"], "text": text, "url": ""})
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") in ("error", "warning"):
            en = p["entry"]
            console.append({"level": en["level"], "text": en.get("text", ""), "url": en.get("url", "")})
        elif m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            exceptions.append(d.get("exception", {}).get("description") or d.get("text", ""))
        elif m == "Network.requestWillBeSent":
            urls[p.get("requestId", "")] = p.get("request", {}).get("url", "")
        elif m == "Network.loadingFailed" and not p.get("canceled"):
            failed.append({"url": urls.get(p.get("requestId", ""), ""), "error": p.get("errorText", "")})
    return {"console": console, "exceptions": exceptions, "failed_requests": failed}


def problems(seen: dict[str, Any]) -> list[str]:
    """What is wrong with a page :func:`check_page` saw (empty: all well).

    Images not loaded, videos without a duration, console errors, uncaught exceptions, failed
    requests.
    """
    out = [f"image {i['src']} did not load (naturalWidth {i['naturalWidth']})"
           for i in seen["images"] if not i["naturalWidth"] > 0]
    for v in seen["videos"]:
        d = v.get("duration")
        if v.get("error") or not (isinstance(d, (int, float)) and 0 < d < float("inf")):
            out.append(f"video {v['src']} has no duration ({d}; error {v.get('error')})")
    out += [f"console {c['level']}: {c['text']} {c['url']}".rstrip() for c in seen["console"]
            if c["level"] == "error"]
    out += [f"uncaught exception: {x}" for x in seen["exceptions"]]
    out += [f"request failed: {f['url']} ({f['error']})" for f in seen["failed_requests"]]
    return out
