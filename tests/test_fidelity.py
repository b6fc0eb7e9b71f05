"""The discrepancy study: its score, its table, its handling of changes that cannot run, its
refinement and its validation."""

import csv
import math
import subprocess
import sys

import pytest

import rotordrop as rd
from rotordrop.paper import PAPER
from rotordrop.studies.fidelity import COLUMNS, consistent, score
from rotordrop.params import ParameterError

SMALL = dict(keys=("Jb", "Rs", "Cb_psi"), factors=(0.01, 10.0), duration=0.02, refine=1,
             iterations=2, workers=1)


def numbers(scale_none=1.0, scale_rest=1.0):
    out = {}
    for control, paper in PAPER.items():
        k = scale_none if control == "none" else scale_rest
        out[f"{control}_max_N"] = paper["max_radial_force_N"] * k
        out[f"{control}_mean_N"] = paper["mean_radial_force_N"] * k
    return out


def test_score_is_the_rms_of_the_log_ratios():
    assert score(numbers()) == 0.0
    assert score(numbers(math.e, math.e)) == pytest.approx(1.0)
    # two of six numbers off by a factor e: sqrt(2/6)
    assert score(numbers(math.e, 1.0)) == pytest.approx(math.sqrt(2 / 6))
    assert score({**numbers(), "whirl_max_N": None}) is None
    assert consistent(numbers()) and consistent(numbers(1.04, 1.04))
    assert not consistent(numbers(1.06, 1.0))  # an average 6 % off


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("discrepancy")
    return out, rd.discrepancy(out=out, **SMALL)


def test_table_has_every_change_sorted_by_score(small):
    out, result = small
    with open(out / "candidates.csv", newline="") as handle:
        reader = csv.DictReader(handle)
        assert tuple(reader.fieldnames) == COLUMNS
        rows = list(reader)
    changes = [r["change"] for r in rows]
    # the baseline, 3 keys x 2 factors, and the eleven switches (the ring held still, a
    # bushing, among them)
    assert len(rows) == 1 + 3 * 2 + 11 and "Table 1 (unchanged)" in changes
    assert "bushing: the ring held still (a bushing, bearing_model = bushing)" in changes
    assert {"Jb x0.01", "Jb x10", "Rs x10", "Cb_psi x0.01"} <= set(changes)
    scores = [float(r["score"]) for r in rows if r["score"]]
    assert scores == sorted(scores)
    assert all(not r["score"] for r in rows[len(scores):])  # those that could not run, last
    baseline = next(r for r in result["rows"] if r["change"] == "Table 1 (unchanged)")
    assert baseline["score"] == pytest.approx(score(baseline))


def test_changes_that_cannot_run_are_rows_with_their_status(small):
    _, result = small
    by_name = {r["change"]: r for r in result["rows"]}
    assert by_name["Rs x10"]["status"] == "invalid"  # the journal would not fit the ring
    assert "Rs=" in by_name["Rs x10"]["message"]
    # Jb x0.01 makes the ring's slip mobility 100 times larger: 1 us is beyond RK4's limit
    small_ring = by_name["Jb x0.01"]
    assert small_ring["status"] == "unstable" or small_ring["dt_s"] < 1e-6


def test_refinement_of_the_best_change(small):
    out, result = small
    (entry,) = result["refinement"]
    best = next(r for r in result["rows"] if r["factor"] is not None and r["score"] is not None)
    assert entry["change"] == best["change"]
    assert set(entry["tried"]) == {"0.01", "1", "10"}
    assert entry["root_factor"] is None or entry["bracket"][0] <= entry["root_factor"] \
        <= entry["bracket"][1]
    assert (out / "refinement.json").exists() and result["conclusion"]


def test_a_second_run_resumes(small):
    out, first = small
    before = sorted(p.name for p in (out / "cases").iterdir())
    again = rd.discrepancy(out=out, **SMALL)
    assert sorted(p.name for p in (out / "cases").iterdir()) == before
    assert [r["change"] for r in again["rows"]] == [r["change"] for r in first["rows"]]


@pytest.mark.parametrize("kwargs, words", [
    (dict(keys=("Jbb",)), ["--keys 'Jbb'", "did you mean 'Jb'"]),
    (dict(keys=("friction_law",)), ["--keys 'friction_law'", "numeric"]),
    (dict(factors=(0.0,)), ["--factors value 0.0"]),
    (dict(factors=(1.0,)), ["other than 1"]),
    (dict(duration=-1.0), ["duration=-1.0"]),
])
def test_bad_studies_are_refused_before_any_run(tmp_path, kwargs, words):
    with pytest.raises(ParameterError) as info:
        rd.discrepancy(out=tmp_path / "d", **{**SMALL, **kwargs})
    for word in words:
        assert word in str(info.value)
    assert not (tmp_path / "d").exists()


def test_the_command_refuses_bad_factors_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "rotordrop", "discrepancy", "--factors",
                           "10,x", "--out", str(tmp_path / "d")], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "--factors='10,x'" in proc.stderr


def test_a_diverged_case_runs_again_at_smaller_steps():
    """A stub engine: diverges at 1 us, finishes at 0.5 us; another diverges at every step."""
    from rotordrop.studies.fidelity import STEPS, Change, _cases, _run_all
    plans = [_cases(Change("a", {}), 0.01), _cases(Change("b", {"Cb": 9.0}), 0.01)]
    seen = []

    def run(cases):
        seen.append([c["dt_s"] for c in cases])
        return [{"status": "diverged" if c["dt_s"] == 1e-6 or c["params"] else "ok",
                 "max_radial_force_N": 1.0, "mean_radial_force_N": 1.0} for c in cases]

    rows = _run_all(plans, run)
    assert [r["status"] for r in rows[0]] == ["ok"] * 3
    assert [dt for _, dt, _, _ in plans[0]] == [5e-7] * 3
    assert [r["status"] for r in rows[1]] == ["diverged"] * 3
    assert [dt for _, dt, _, _ in plans[1]] == [STEPS[-1]] * 3
    assert seen == [[1e-6] * 6, [5e-7] * 6, [2e-7] * 3, [1e-7] * 3]


def test_a_change_runs_again_with_its_initial_angle_moved(tmp_path):
    """change_repeats runs one change's three cases again, the k-th time with psi0 moved by k
    REPEAT_PSI0_RAD: the drops are the same to far better than a per mille (physically
    nothing has changed), and not the same to the bit (each run is another sample)."""
    from rotordrop.studies.fidelity import change_repeats
    rows = change_repeats("Cb x0.01", 2, tmp_path, keys=("Cb",), factors=(0.01,),
                          duration=0.02, workers=1)
    assert [r["change"] for r in rows] == ["Cb x0.01"] * 2
    assert all(r["status"] == "ok" for r in rows)
    a, b = (r["none_max_N"] for r in rows)
    assert a != b
    assert a == pytest.approx(b, rel=1e-3)
    with pytest.raises(ParameterError, match="change='Cb x3'"):
        change_repeats("Cb x3", 1, tmp_path, keys=("Cb",), factors=(0.01,))


def test_a_change_is_undecided_where_a_solvers_own_runs_differ():
    from rotordrop.checks.adaptive_checks import undecided_outcomes
    ok, diverged = ("ok", True, "bouncing"), ("diverged", False, None)
    assert undecided_outcomes([ok, diverged, ok], [diverged] * 3)
    assert undecided_outcomes([ok] * 3, [diverged, ok, diverged])
    assert not undecided_outcomes([ok] * 3, [diverged] * 3)  # both decided, and part
    assert not undecided_outcomes([ok] * 3, [ok] * 3)
