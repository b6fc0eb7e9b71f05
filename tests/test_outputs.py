"""Outputs that cannot be written: refused before any work (exit 2), or, when a write fails
during or after a run (a full disk, /dev/full), one line naming the file and the reason, exit 4,
every other output written and the metrics kept; a sweep on a full disk stops cleanly and
resumes; two sweeps on one folder: the second is refused, and a killed one leaves no lock.

The full-disk tests mount a small tmpfs, which needs root: they fail under CI (which runs as
root) if they cannot, and are skipped with the reason elsewhere."""

import contextlib
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

import rotordrop as rd
from rotordrop.params import ParameterError


def run(*args, cwd=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout)


def one_line(proc) -> str:
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


@pytest.mark.parametrize("args, words", [
    (["simulate", "--rrd", "/proc/x.rrd"], ["--rrd '/proc/x.rrd' cannot be written"]),
    (["simulate", "--no-rrd", "--json", "/proc/x.json"], ["--json '/proc/x.json'"]),
    (["simulate", "--no-rrd", "--save", "/proc/x.npz"], ["--save '/proc/x.npz'"]),
    (["simulate", "--rrd", "."], ["--rrd '.' cannot be written: it is a folder"]),
    (["sweep", "--grid", "force=0,10", "--out", "/proc/sweep"], ["--out '/proc/sweep'"]),
    (["recontrol", "--out", "/proc/rc", "--capacities", "150", "--outages", "0",
      "--unbalances", "0", "--unbalance-outage", "0", "--duration", "0.2"], ["--out '/proc/rc'"]),
    (["discrepancy", "--out", "/proc/d", "--keys", "Jb", "--factors", "10"],
     ["--out '/proc/d'"]),
    (["report", "--out", "/proc/site"], ["--out '/proc/site'"]),
])
def test_unwritable_outputs_are_refused_before_any_work(tmp_path, args, words):
    proc = run(*args, "--duration", "0.01", cwd=tmp_path) if args[0] in ("simulate", "sweep") \
        else run(*args, cwd=tmp_path)
    assert proc.returncode == 2
    line = one_line(proc)
    for word in words:
        assert word in line
    assert proc.stdout == ""  # no run, no summary
    assert not list(tmp_path.iterdir())


def test_the_api_refuses_them_too(tmp_path):
    with pytest.raises(ParameterError, match="--rrd '/proc/x.rrd' cannot be written"):
        rd.simulate(duration=0.01, rrd="/proc/x.rrd")


def is_device(path: str) -> bool:
    return stat.S_ISCHR(os.stat(path).st_mode)


def test_recording_to_dev_full_keeps_the_metrics(tmp_path):
    out = tmp_path / "run.json"
    proc = run("simulate", "--duration", "0.02", "--rrd", "/dev/full", "--json", str(out),
               cwd=tmp_path)
    assert proc.returncode == 4
    line = one_line(proc)
    assert "/dev/full" in line and "No space left on device" in line
    assert "max radial force" in proc.stdout  # the metrics on stdout
    data = json.loads(out.read_text())
    assert data["status"] == "write_failed" and "/dev/full" in data["status_message"]
    assert data["steps"] == 20_000 and data["max_radial_force_N"] > 0
    assert is_device("/dev/full")


def test_json_to_dev_full_is_one_line_and_leaves_the_device(tmp_path):
    proc = run("simulate", "--duration", "0.02", "--rrd", str(tmp_path / "run.rrd"),
               "--json", "/dev/full", cwd=tmp_path)
    assert proc.returncode == 4
    line = one_line(proc)
    assert "/dev/full" in line and "No space left on device" in line
    assert "max radial force" in proc.stdout
    assert (tmp_path / "run.rrd").stat().st_size > 0  # every other output written
    assert is_device("/dev/full")  # written into, not renamed over


def test_api_run_to_dev_full_reports_write_failed():
    result = rd.simulate(duration=0.01, rrd="/dev/full")
    assert result.status == "write_failed"
    assert result.metrics["write_errors"] and result.metrics["steps"] == 10_000


@contextlib.contextmanager
def small_disk(path: Path, size: str):
    """A tmpfs of ``size`` mounted on ``path`` (root only)."""
    path.mkdir(parents=True, exist_ok=True)
    ok = os.geteuid() == 0 and subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
        capture_output=True).returncode == 0
    if not ok:
        if os.environ.get("CI"):
            pytest.fail("cannot mount a tmpfs under CI (it runs as root)")
        pytest.skip("mounting a small tmpfs needs root")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


def test_a_disk_that_fills_during_a_run(tmp_path):
    with small_disk(tmp_path / "disk", "300k") as disk:
        out = tmp_path / "run.json"
        proc = run("simulate", "--duration", "0.5", "--rrd", str(disk / "run.rrd"), "--json",
                   str(out), cwd=tmp_path)
        assert proc.returncode == 4
        line = one_line(proc)
        assert str(disk / "run.rrd") in line and "No space left on device" in line
        data = json.loads(out.read_text())
        assert data["status"] == "write_failed" and data["steps"] == 500_000
        assert "max radial force" in proc.stdout


def test_a_sweep_on_a_full_disk_stops_cleanly_and_resumes(tmp_path):
    args = ["sweep", "--control", "velocity", "--grid", "force=0:40:2", "--duration", "0.01",
            "--record-every", "1000", "--no-rrd", "--no-threshold", "--workers", "1"]
    with small_disk(tmp_path / "disk", "120k") as disk:
        out = disk / "sweep"
        proc = run(*args, "--out", str(out), cwd=tmp_path)
        assert proc.returncode == 4
        line = one_line(proc)
        assert "No space left on device" in line and str(out) in line
        kept = sorted(p.name for p in (out / "cases").glob("*.json"))
        assert 0 < len(kept) < 21
        for path in (out / "cases").glob("*.json"):
            json.loads(path.read_text())  # whole, or not there
        subprocess.run(["mount", "-o", "remount,size=20m", str(disk)], check=True)
        again = run(*args, "--out", str(out), cwd=tmp_path)
        assert again.returncode == 0, again.stderr
        assert f"21 cases ({21 - len(kept)} run now)" in again.stdout
        assert len(list((out / "cases").glob("*.json"))) == 21


def test_a_second_sweep_on_the_same_folder_is_refused(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "--control", "velocity", "--grid", "force=0:20:10", "--duration", "1",
            "--record-every", "1000", "--no-rrd", "--no-threshold", "--workers", "1",
            "--out", str(out)]
    first = subprocess.Popen([sys.executable, "-m", "rotordrop", *args], cwd=tmp_path,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        lock = out / ".rotordrop.lock"
        deadline = time.monotonic() + 60
        while not (lock.exists() and lock.read_text()) and time.monotonic() < deadline:
            time.sleep(0.05)
        # held still, lock and all, while the second starts: its three drops take about a
        # second, less than a second sweep's start on a fast machine
        first.send_signal(signal.SIGSTOP)
        second = run(*args, cwd=tmp_path)
        assert second.returncode == 2
        line = one_line(second)
        assert str(out) in line and f"pid {first.pid}" in line
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    # the killed sweep left its lock file but not its lock
    third = run(*args, cwd=tmp_path)
    assert third.returncode == 0, third.stderr
    assert "3 cases" in third.stdout
