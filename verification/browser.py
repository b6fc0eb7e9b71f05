"""Headless Chromium for the checks, through Playwright for Python, and a loopback web server.

:func:`chromium` finds the system's Chromium (Debian's ``chromium``; Playwright drives it
through ``executable_path``, so no browser is downloaded). :func:`browser` opens it with WebGL
through SwiftShader (the Rerun viewer paints on a WebGL canvas) and none of Chromium's
background traffic, which this machine's closed network refuses. :func:`serve_folder` serves a
folder on 127.0.0.1 on a free port, as a published site is served (the Rerun web viewer fetches
its ``.wasm``, which a ``file://`` page cannot). :func:`report_problems` prints a check's verdict,
one line a problem.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import shutil
import threading
from pathlib import Path

WIDTH, HEIGHT = 1600, 1000
ARGS = ["--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--disable-quic", "--hide-scrollbars"]


def chromium() -> str | None:
    """The Chromium executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@contextlib.contextmanager
def browser():
    """A Playwright ``Browser`` on the system Chromium (or Playwright's own where there is none),
    closed with its processes on exit."""
    from playwright.sync_api import sync_playwright
    exe = chromium()
    with sync_playwright() as playwright:
        # the system Chromium; without one, Playwright's own (`playwright install chromium`)
        chrome = playwright.chromium.launch(executable_path=exe, headless=True, args=ARGS)
        try:
            yield chrome
        finally:
            chrome.close()


class _Quiet(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".wasm": "application/wasm", ".rrd": "application/octet-stream"}

    def log_message(self, format, *args):  # noqa: A002 - the base class's name
        pass


@contextlib.contextmanager
def serve_folder(folder):
    """Serve ``folder`` on http://127.0.0.1:PORT/ in a thread; yields the base URL."""
    handler = functools.partial(_Quiet, directory=str(Path(folder).resolve()))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


def report_problems(tool: str, problems: list[str], success: str) -> int:
    """Print one line a problem (or ``success``), each led by ``tool``; the exit code."""
    for problem in problems or [success]:
        print(f"{tool}: {problem}")
    return 1 if problems else 0
