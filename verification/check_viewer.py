"""Open a recording in the Rerun web viewer, in headless Chromium, and check what it draws.

``rerun --web-viewer`` (the viewer inside the rerun-sdk wheel) serves the ``.rrd`` and its
``.rbl`` layout; Chromium (Debian's ``chromium``, WebGL through SwiftShader) loads the viewer,
driven through its DevTools pipe so that the page gets real time to load and draw. The viewer
paints on a canvas, so the check is on pixels: the screenshot must show the clearance circle's
colour in the orbit view (the left part of the layout) and the series' colours in the time
series (the right part), once two screenshots 3 s apart are the same (the recording has
finished loading). It retries for up to ``--timeout`` seconds, keeps the screenshot
(``reports/site/viewer-<name>.png`` by default) and exits 0 when both are drawn, 1 with one line
a problem.

Without Chromium (a newcomer's machine) it says so and passes; under CI (``CI`` set), where
.ci/run installs Chromium, its absence fails.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from check_report import chromium, report_problems  # noqa: E402

# the styles of rotordrop.recording: the clearance circle, and the time series' colours (radial
# force and disk spin, friction and journal spin, AMB fx and ring spin, impact markers)
CLEARANCE_RGB = (200, 40, 40)
TRACE_RGBS = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40))
MIN_CIRCLE_PX, MIN_TRACE_PX = 500, 2000
WIDTH, HEIGHT = 1600, 1000


class DevTools:
    """The smallest DevTools-protocol client: JSON messages ended by NUL on fds 3 and 4."""

    def __init__(self, exe: str, profile: str):
        to_browser, self._to_browser = os.pipe()
        self._from_browser, from_browser = os.pipe()
        for fd in (to_browser, from_browser):
            os.set_inheritable(fd, True)

        def child_fds():
            os.dup2(to_browser, 3)
            os.dup2(from_browser, 4)

        self.proc = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--remote-debugging-pipe",
             f"--user-data-dir={profile}", "--use-gl=angle", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run",
             "--disable-background-networking", f"--window-size={WIDTH},{HEIGHT}",
             "about:blank"],
            close_fds=False, preexec_fn=child_fds, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True)
        os.close(to_browser)
        os.close(from_browser)
        self._buffer = b""
        self._next_id = 0

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float = 60.0) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" not in self._buffer:
                if time.monotonic() > deadline:
                    raise TimeoutError(f"no answer to {method} in {timeout:g} s")
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed its DevTools pipe")
                self._buffer += chunk
            raw, self._buffer = self._buffer.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=10)
        except (OSError, RuntimeError, TimeoutError):
            pass
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            pass
        stop_group(self.proc)  # renderer and GPU processes too
        os.close(self._to_browser)
        os.close(self._from_browser)


def serve(rrd: Path, rbl: Path) -> tuple[subprocess.Popen, str]:
    """Start ``rerun --web-viewer`` on free loopback ports; return it and the viewer's URL."""
    proc = subprocess.Popen(["rerun", "--web-viewer", "--hide-welcome-screen", "--bind",
                             "127.0.0.1", "--port", "auto", "--web-viewer-port", "0",
                             "--renderer", "webgl", str(rrd), str(rbl)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ, RERUN_TELEMETRY="0", NO_COLOR="1"),
                            start_new_session=True)  # the wrapper runs the binary as a child
    deadline = time.monotonic() + 60
    for line in proc.stdout:
        match = re.search(r"connect at (http://\S+)", line)
        if match:
            url = match.group(1).replace("localhost", "127.0.0.1")
            # keep reading its log, so that a full pipe never blocks the server
            threading.Thread(target=proc.stdout.read, daemon=True).start()
            return proc, url
        if time.monotonic() > deadline:
            break
    stop_group(proc)
    raise RuntimeError("rerun --web-viewer did not say where it serves the viewer")


def stop_group(proc: subprocess.Popen) -> None:
    """End a process started in its own session and everything it started: SIGTERM to the
    group, SIGKILL to what is left after 10 s."""
    def alive() -> bool:
        proc.poll()  # reap the leader, or its zombie keeps the group alive
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return False
        return True

    for sig in (signal.SIGTERM, signal.SIGKILL):
        if not alive():
            return
        os.killpg(proc.pid, sig)
        deadline = time.monotonic() + 10.0
        while alive() and time.monotonic() < deadline:
            time.sleep(0.1)


def drawn(png: Path) -> dict:
    """Pixels of the clearance circle's colour in the orbit view (the left part of the
    screenshot) and of the time series' colours in the plots (the right part), each within 8
    of every channel."""
    import matplotlib.image as mpimg
    import numpy as np
    image = (mpimg.imread(png)[:, :, :3] * 255).astype(int)
    width = image.shape[1]
    orbit = image[:, int(0.12 * width):int(0.40 * width)]
    plots = image[:, int(0.40 * width):int(0.80 * width)]

    def count(region, rgb):
        return int((np.abs(region - np.array(rgb)).max(axis=2) <= 8).sum())

    return {"clearance_circle_px": count(orbit, CLEARANCE_RGB),
            "trace_px": sum(count(plots, rgb) for rgb in TRACE_RGBS)}


def _enough(pixels: dict) -> bool:
    return (pixels.get("clearance_circle_px", 0) >= MIN_CIRCLE_PX
            and pixels.get("trace_px", 0) >= MIN_TRACE_PX)


def check(rrd: Path, rbl: Path, screenshot: Path, timeout: float,
          settle: bool = True) -> list[str]:
    """Problems found (empty when the viewer drew the orbit and the force traces). With
    ``settle``, wait until the page is still, so that the screenshot shows the whole run."""
    for path in (rrd, rbl):
        if not path.exists():
            return [f"{path} is missing"]
    exe = chromium()
    if exe is None:
        return ["chromium is not installed (apt-get install chromium)"]
    server, url = serve(rrd, rbl)
    pixels: dict = {}
    try:
        with tempfile.TemporaryDirectory() as profile:
            browser = DevTools(exe, profile)
            try:
                target = browser.send("Target.createTarget", {"url": "about:blank"})
                session = browser.send("Target.attachToTarget", {
                    "targetId": target["targetId"], "flatten": True})["sessionId"]
                browser.send("Page.enable", session=session)
                browser.send("Page.navigate", {"url": url}, session=session)
                deadline = time.monotonic() + timeout
                previous = None
                while True:  # until both are drawn and the page is still (fully loaded)
                    time.sleep(3.0)
                    png = base64.b64decode(browser.send("Page.captureScreenshot",
                                                        {"format": "png"},
                                                        session=session)["data"])
                    screenshot.parent.mkdir(parents=True, exist_ok=True)
                    screenshot.write_bytes(png)
                    pixels = drawn(screenshot)
                    done = _enough(pixels) and (png == previous or not settle)
                    if done or time.monotonic() > deadline:
                        break
                    previous = png
            finally:
                browser.close()
    finally:
        stop_group(server)
    problems = []
    if pixels.get("clearance_circle_px", 0) < MIN_CIRCLE_PX:
        problems.append(f"the orbit view shows no clearance circle ({pixels}; need "
                        f"{MIN_CIRCLE_PX} px)")
    if pixels.get("trace_px", 0) < MIN_TRACE_PX:
        problems.append(f"the time series show no traces ({pixels}; need {MIN_TRACE_PX} px)")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rrd", type=Path, nargs="?",
                        default=Path("reports/site/runs/paper-velocity.rrd"))
    parser.add_argument("--layout", type=Path, default=None,
                        help="the .rbl (default: rotordrop.rbl beside the recording)")
    parser.add_argument("--screenshot", type=Path, default=None)
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args(argv)
    layout = args.layout or args.rrd.with_name("rotordrop.rbl")
    screenshot = args.screenshot or Path("reports/site") / f"viewer-{args.rrd.stem}.png"
    if chromium() is None and not os.environ.get("CI"):
        print("check_viewer: chromium is not installed (Debian: apt-get install chromium): "
              "the recording was not opened in the viewer")
        return 0
    problems = check(args.rrd, layout, screenshot, args.timeout)
    return report_problems("check_viewer", problems, f"{args.rrd} opens in the Rerun web viewer "
                           f"with its layout; screenshot {screenshot}")


if __name__ == "__main__":
    sys.exit(main())
