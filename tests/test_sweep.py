"""Sweeps: grid syntax, determinism across workers, resuming, thresholds, regime maps, Dask."""

import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

import rotordrop as rd
from rotordrop.params import ParameterError
from rotordrop.studies.sweeps import parse_grid

TIMING = ("wall_s", "ns_per_step", "rrd", "name")
SMALL = dict(controls=("velocity", "whirl"), grid=[("force", [0.0, 10.0, 20.0])],
             duration=0.02, record_every=100, rrd=False, threshold=False)


def table(result):
    return [{k: v for k, v in row.items() if k not in TIMING} for row in result["rows"]]


def test_grid_syntax():
    assert parse_grid("force=0:40:2") == ("force", [float(v) for v in range(0, 41, 2)])
    key, values = parse_grid("Chx=1:1000:log4")
    assert key == "Chx" and values[0] == pytest.approx(1) and values[-1] == pytest.approx(1000)
    assert values[1] == pytest.approx(10)
    assert parse_grid("Cb=5,50,500") == ("Cb", [5.0, 50.0, 500.0])
    assert parse_grid("friction_law=coulomb,stribeck") == ("friction_law",
                                                          ["coulomb", "stribeck"])


@pytest.mark.parametrize("text, words", [
    ("force=40:0:2", ["inverted"]),
    ("force=0:40:0", ["STEP > 0"]),
    ("force=0:40", ["START:STOP:STEP"]),
    ("Chx=0:100:log5", ["0 < START"]),
    ("Chx=1:100:log1", ["N >= 2"]),
    ("Kx=1,2", ["Kx", "Khx"]),
    ("force=a,b", ["'a'"]),
    ("force=nan,1", ["not finite"]),
    ("force", ["KEY=START:STOP:STEP"]),
])
def test_bad_grids_are_refused(text, words):
    with pytest.raises(ParameterError) as info:
        parse_grid(text)
    for word in words:
        assert word in str(info.value)


def test_bad_sweep_values_are_refused_before_any_run(tmp_path):
    with pytest.raises(ParameterError, match="Kc=-1.0"):
        rd.sweep(grid=[("Kc", [1e8, -1.0])], duration=0.01, out=tmp_path / "s", rrd=False)
    with pytest.raises(ParameterError, match="control"):
        rd.sweep(controls=("velocity", "pid"), duration=0.01, out=tmp_path / "s", rrd=False)
    assert not list(tmp_path.rglob("cases/*.json"))  # nothing ran


def test_same_table_whatever_the_number_of_workers(tmp_path):
    one = rd.sweep(**SMALL, out=tmp_path / "one", workers=1)
    two = rd.sweep(**SMALL, out=tmp_path / "two", workers=2)
    assert table(one) == table(two)
    assert [r["control"] for r in one["rows"]] == ["velocity"] * 3 + ["whirl"] * 3
    assert (tmp_path / "two" / "results.csv").read_text() == (
        tmp_path / "one" / "results.csv").read_text()


def test_resume_runs_only_the_missing_cases(tmp_path):
    out = tmp_path / "s"
    first = rd.sweep(**SMALL, out=out, workers=1)
    assert first["cases_run"] == 6
    files = sorted((out / "cases").glob("*.json"))
    for path in files[:2]:
        path.unlink()
    files[2].write_text('{"truncated": ')  # a corrupt file is run again
    again = rd.sweep(**SMALL, out=out, workers=1)
    assert again["cases_run"] == 3
    assert table(again) == table(first)
    lines = (out / "results.jsonl").read_text().splitlines()
    assert len(lines) == 6 and len({json.loads(line)["case"] for line in lines}) == 6


def test_sigkill_at_a_random_moment_then_resume(tmp_path):
    out = tmp_path / "killed"
    args = [sys.executable, "-m", "rotordrop", "sweep", "--control", "velocity,whirl",
            "--grid", "force=0:30:5", "--duration", "1.0", "--record-every", "100",
            "--no-rrd", "--no-threshold", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not list(out.glob("cases/*.json")):
        time.sleep(0.05)
    time.sleep(random.Random().uniform(0.0, 0.5))  # a random moment while cases run
    os.killpg(proc.pid, signal.SIGKILL)  # the whole group: the command and its workers
    proc.wait()
    done_before = len(list(out.glob("cases/*.json")))
    subprocess.run(args, check=True, capture_output=True, timeout=600)
    reference = tmp_path / "reference"
    subprocess.run(args[:-1] + [str(reference)], check=True, capture_output=True, timeout=600)
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    ref = [json.loads(line) for line in (reference / "results.jsonl").read_text().splitlines()]
    assert len(rows) == 14 and len({r["case"] for r in rows}) == 14
    strip = [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
    assert strip == [{k: v for k, v in r.items() if k not in TIMING} for r in ref]
    assert 1 <= done_before < 14
    assert not list(out.rglob("*.tmp"))


def test_threshold_is_bracketed_then_bisected(tmp_path):
    result = rd.sweep(controls=("velocity",), grid=[("force", [0.0, 20.0])], duration=0.3,
                      record_every=1000, rrd=False, out=tmp_path / "t",
                      threshold_resolution=2.0, workers=1)
    (entry,) = result["thresholds"]
    lo, hi = entry["refined_bracket_N"]
    assert 0.0 <= lo < hi <= 20.0 and hi - lo <= 2.0
    assert entry["threshold_N"] == hi
    verdicts = {b["force_N"]: b["backward_whirl"] for b in entry["bisection"]}
    assert verdicts.get(hi, False) is False
    if lo > 0:
        assert verdicts[lo] is True
    assert json.loads((tmp_path / "t" / "thresholds.json").read_text())[0]["threshold_N"] == hi


def test_regime_map_over_two_keys(tmp_path):
    result = rd.sweep(controls=("none",), grid=[("Chx", [2.0, 2000.0]), ("Cb", [90.0, 900.0])],
                      duration=0.05, record_every=1000, rrd=False, out=tmp_path / "r",
                      workers=1)
    regime = result["regime"]["none"]
    assert regime["x_key"] == "Chx" and regime["y_key"] == "Cb"
    assert len(regime["forms"]) == 2 and len(regime["forms"][0]) == 2
    assert all(f is not None for row in regime["forms"] for f in row)
    svg = (tmp_path / "r" / "regime_none.svg").read_text()
    assert svg.startswith("<?xml") and "</svg>" in svg


def test_per_case_recordings(tmp_path):
    result = rd.sweep(controls=("velocity",), grid=[("force", [10.0, 20.0])], duration=0.01,
                      record_every=10, out=tmp_path / "w", workers=1, threshold=False)
    for row in result["rows"]:
        assert (tmp_path / "w" / "rrd" / f"{row['case']}.rrd").exists()


def test_dask_cluster_gives_the_local_table(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    local = rd.sweep(**SMALL, out=tmp_path / "local", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        remote = rd.sweep(**SMALL, out=tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert table(remote) == table(local)


@pytest.mark.parametrize("grid, words", [
    ([("force", "abc")], ["give a list"]),
    ([("force", [])], ["one value or more"]),
    ([("force", [-1.0])], ["forces >= 0"]),
    ([("force", [float("nan")])], ["finite"]),
    ([("Kx", [1.0])], ["Kx", "Khx"]),
])
def test_bad_python_grids_are_refused(tmp_path, grid, words):
    with pytest.raises(ParameterError) as info:
        rd.sweep(grid=grid, duration=0.01, rrd=False, out=tmp_path / "g")
    for word in words:
        assert word in str(info.value)


def test_resume_removes_what_a_killed_write_left(tmp_path):
    out = tmp_path / "s"
    first = rd.sweep(**SMALL, out=out, workers=1)
    victim = sorted((out / "cases").glob("*.json"))[0]
    victim.unlink()
    stale = out / "cases" / f".{victim.name}.k1ll3d.tmp"  # as io's mkstemp names it
    stale.write_text('{"half')
    again = rd.sweep(**SMALL, out=out, workers=1)
    assert again["cases_run"] == 1 and table(again) == table(first)
    assert not stale.exists() and victim.exists()
