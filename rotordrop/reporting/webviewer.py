"""The Rerun web viewer inside a published report: copied from the rerun-sdk wheel, so that a
reader opens every recording in the browser with no internet and no install.

The web viewer is compiled into the ``rerun`` binary that the wheel ships, not kept as files.
:func:`copy_viewer` starts that binary's own web server (``rerun --web-viewer``) on loopback,
fetches the viewer's files (``index.html``, ``re_viewer.js``, ``re_viewer_bg.wasm`` and the
icons) and writes them into a folder; the page's links to web fonts are removed, so that it
asks nothing of the internet. The copied viewer opens a recording given as ``?url=`` (an
absolute URL, which the report's page builds from its own address), and a recording saved with
its default blueprint opens with the project's layout. It needs the page served over HTTP (the
viewer fetches its ``.wasm``), as a published site is.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

from ..io import write_bytes_atomic, write_json_atomic

FILES = ("index.html", "re_viewer.js", "re_viewer_bg.wasm", "sw.js", "favicon.ico",
         "apple-touch-icon.png")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _rerun_version() -> str:
    import rerun
    return rerun.__version__


def copy_viewer(dest, timeout: float = 60.0) -> Path:
    """Copy the web viewer of the installed rerun-sdk into ``dest`` (created); a no-op when
    ``dest`` already holds this version's copy. Returns ``dest``.

    Raises
    ------
    RuntimeError
        When the viewer's server does not start or does not serve a file.
    """
    dest = Path(dest)
    stamp = dest / "rotordrop-viewer.json"
    version = _rerun_version()
    if stamp.exists() and all((dest / f).exists() for f in FILES):
        try:
            if json.loads(stamp.read_text()).get("rerun_sdk") == version:
                return dest
        except (OSError, ValueError):
            pass
    grpc, web = _free_port(), _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "rerun_cli", "--web-viewer",
                             "--hide-welcome-screen", "--bind", "127.0.0.1", "--port", str(grpc),
                             "--web-viewer-port", str(web)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "RERUN_TELEMETRY": "0"},
                            start_new_session=True)
    try:
        base = f"http://127.0.0.1:{web}/"
        deadline = time.monotonic() + timeout
        while True:
            try:
                urllib.request.urlopen(base, timeout=5).read()
                break
            except OSError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("the rerun web viewer's server did not start") from None
                time.sleep(0.3)
        for name in FILES:
            with urllib.request.urlopen(base + name, timeout=60) as response:
                data = response.read()
            if name == "index.html":
                data = offline_index(data.decode("utf-8")).encode("utf-8")
            write_bytes_atomic(dest / name, data)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    write_json_atomic(stamp, {"rerun_sdk": version, "files": list(FILES)})
    return dest


def offline_index(html: str) -> str:
    """The viewer's ``index.html`` without its links to web fonts (the page then asks nothing
    of the internet; the viewer draws with its own fonts)."""
    return re.sub(r'\s*<link[^>]*fonts\.(googleapis|gstatic)\.com[^>]*>', "", html, flags=re.S)


def size_bytes(dest) -> int:
    """Bytes of the copied viewer in ``dest``."""
    return sum((Path(dest) / f).stat().st_size for f in FILES if (Path(dest) / f).exists())
