"""Open a recording in the Rerun web viewer, in headless Chromium, and check what it draws.

``rerun --web-viewer`` (the viewer inside the rerun-sdk wheel) serves the ``.rrd`` and its
``.rbl`` layout; Chromium (Debian's ``chromium``, WebGL through SwiftShader) loads the viewer,
driven by Playwright for Python (:mod:`browser`), so that the page gets real time to load and
draw. The viewer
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
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from browser import HEIGHT, WIDTH, browser, chromium, report_problems  # noqa: E402

# the styles of rotordrop.recording: the clearance circle, and the time series' colours (radial
# force and disk spin, friction and journal spin, AMB fx and ring spin, impact markers)
CLEARANCE_RGB = (200, 40, 40)
TRACE_RGBS = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40))
MIN_CIRCLE_PX, MIN_TRACE_PX = 500, 2000


def serve(rrd: Path, rbl: Path) -> tuple[subprocess.Popen, str]:
    """Start ``rerun --web-viewer`` on free loopback ports; return it and the viewer's URL."""
    proc = subprocess.Popen(["rerun", "--web-viewer", "--hide-welcome-screen", "--bind",
                             "127.0.0.1", "--port", "auto", "--web-viewer-port", "0",
                             "--renderer", "webgl", str(rrd), str(rbl)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ, RERUN_TELEMETRY="0", NO_COLOR="1",
                                     RUST_LOG="info"),  # it says where it serves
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


def watch(page, url: str, screenshot: Path, timeout: float, settle: bool = True) -> dict:
    """Open ``url`` in the Playwright ``page`` and take a screenshot every 3 s until the orbit
    and the traces are drawn (and, with ``settle``, two screenshots in a row are the same: the
    recording has finished loading) or ``timeout`` s have passed; the last screenshot stays in
    ``screenshot``. Returns the pixel counts of :func:`drawn`."""
    from playwright.sync_api import Error as PlaywrightError
    page.goto(url)
    deadline = time.monotonic() + timeout
    previous, pixels = None, {}
    while True:
        time.sleep(3.0)
        screenshot.parent.mkdir(parents=True, exist_ok=True)
        # a renderer busy loading the recording can hold one screenshot past Playwright's
        # default 30 s (seen in CI on two busy cores): it gets the time left before the
        # deadline, and one that cannot be taken even then leaves what was drawn so far. So
        # does one that Chromium refuses ("Unable to capture screenshot", seen in a rehearsal
        # on a viewer without its .wasm): the pixels counted so far say what is missing
        left = max(deadline - time.monotonic(), 5.0)
        try:
            png = page.screenshot(path=str(screenshot), timeout=1e3 * left)
        except PlaywrightError:   # its TimeoutError among them
            return pixels
        pixels = drawn(screenshot)
        if (_enough(pixels) and (png == previous or not settle)) \
                or time.monotonic() > deadline:
            return pixels
        previous = png


def problems_of(pixels: dict) -> list[str]:
    """What the pixel counts of :func:`drawn` say is missing."""
    problems = []
    if pixels.get("clearance_circle_px", 0) < MIN_CIRCLE_PX:
        problems.append(f"the orbit view shows no clearance circle ({pixels}; need "
                        f"{MIN_CIRCLE_PX} px)")
    if pixels.get("trace_px", 0) < MIN_TRACE_PX:
        problems.append(f"the time series show no traces ({pixels}; need {MIN_TRACE_PX} px)")
    return problems


def check(rrd: Path, rbl: Path, screenshot: Path, timeout: float,
          settle: bool = True) -> list[str]:
    """Problems found (empty when the viewer drew the orbit and the force traces). With
    ``settle``, wait until the page is still, so that the screenshot shows the whole run."""
    for path in (rrd, rbl):
        if not path.exists():
            return [f"{path} is missing"]
    if chromium() is None:
        return ["chromium is not installed (apt-get install chromium)"]
    server, url = serve(rrd, rbl)
    try:
        with browser() as chrome:
            page = chrome.new_page(viewport={"width": WIDTH, "height": HEIGHT})
            pixels = watch(page, url, screenshot, timeout, settle)
    finally:
        stop_group(server)
    return problems_of(pixels)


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
