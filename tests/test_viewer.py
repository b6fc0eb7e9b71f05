"""verification/check_viewer.py, which opens a recording in the Rerun web viewer (headless
Chromium): an empty recording fails it, and the viewer's server ends with it."""

import os
import sys
import uuid
from pathlib import Path

import pytest
import rerun as rr

from rotordrop.recording import save_blueprint

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import check_viewer  # noqa: E402


def processes_mentioning(text: str) -> list[str]:
    """Command lines of the running processes that contain ``text`` (Linux /proc)."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            line = cmdline.read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in line:
            found.append(line)
    return found


@pytest.fixture
def needs_chromium():
    if check_viewer.chromium() is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing under CI: .ci/run installs it")
        pytest.skip("chromium is not installed (apt-get install chromium)")


# That a drop opens in the viewer with its layout (the orbit's clearance circle, the traces) is
# what nox -s verify's check_viewer.py shows on the report's velocity case, with the same code;
# the test here shows that the check can fail, and that the viewer's server ends with it.
def test_an_empty_recording_fails_the_check(tmp_path, needs_chromium):
    rrd = tmp_path / "empty.rrd"
    rec = rr.RecordingStream("rotordrop", recording_id=str(uuid.uuid4()))
    rec.save(str(rrd))
    rec.log("/note", rr.TextLog("no orbit, no forces"))
    rec.disconnect()
    save_blueprint(tmp_path / "rotordrop.rbl")
    problems = check_viewer.check(rrd, tmp_path / "rotordrop.rbl", tmp_path / "v.png",
                                  timeout=10, settle=False)
    assert any("clearance circle" in p for p in problems)
    assert any("no traces" in p for p in problems)
    assert processes_mentioning(str(rrd)) == []  # the viewer's server (wrapper and binary) ended
