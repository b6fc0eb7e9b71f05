"""Every run ends, and says why: the adaptive solver's floor and its budget of evaluations, a
run refused up front where its stiffest element leaves no step above the floor, and a sweep in
which one cell ends so while the others finish (issue "Every run ends and says what it found").

The floor's logic is exercised by raising its fixed part to 0.8 us, below the first trial step
(1 us) and the steps of the flight, above the shortest the paper's uncontrolled drop takes in
contact (0.6 us, ``min_step_s`` of its 0.3 s adaptive drop), so that such a step ends it; a run that cannot make progress at all is the
vertical flywheel under an axial load of 1e9 N, whose steps stay near 1e-10 s.
"""

import json
import subprocess
import sys

import pytest

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop import simulation as S
from rotordrop.params import ParameterError
from rotordrop.solvers import default_max_evaluations

ADAPTIVE = dict(solver="adaptive")


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


@pytest.fixture
def high_floor(monkeypatch):
    """The floor's fixed part at 0.8 us (the module's docstring)."""
    fresh = K.initial_solver_state

    def initial(h0, landing_tol, max_evaluations=float("inf")):
        return fresh(h0, landing_tol, max_evaluations, min_step=8e-7)
    monkeypatch.setattr(S.K, "initial_solver_state", initial)
    return 8e-7


def test_a_step_below_the_floor_ends_the_run_and_keeps_what_it_computed(high_floor, tmp_path):
    rrd = tmp_path / "floor.rrd"
    result = rd.simulate(control="none", duration=0.3, rrd=rrd, **ADAPTIVE)
    m = result.metrics
    assert result.status == m["status"] == "step_too_small"
    # in contact, where the steps fall below the floor, and not at the end
    t_end = result.time[-1]
    assert m["first_contact_s"] is not None and m["first_contact_s"] < t_end < 0.3
    assert m["min_step_s"] < high_floor
    assert "floor of 8e-07 s" in m["status_message"]
    assert f"t = {t_end:.3f}" in m["status_message"]
    assert len(result.records) == pytest.approx(t_end / 1e-5, abs=2)  # every row up to there
    assert rrd.stat().st_size > 0


def test_the_floor_through_the_command_exits_3_with_the_json(high_floor, tmp_path,
                                                             monkeypatch, capsys):
    from rotordrop.cli import main
    out = tmp_path / "run.json"
    monkeypatch.chdir(tmp_path)
    code = main(["simulate", "--control", "none", "--duration", "0.3", "--solver", "adaptive",
                 "--no-rrd", "--json", str(out)])
    assert code == 3
    data = json.loads(out.read_text())
    assert data["status"] == "step_too_small"
    assert "step_too_small" in capsys.readouterr().out


def test_the_budget_of_evaluations_ends_the_run(tmp_path):
    """The paper's uncontrolled 0.3 s drop takes about 51000 evaluations: a budget of 20000
    ends it, within one trial step (6 evaluations) and the closing sample of the budget."""
    out = tmp_path / "run.json"
    proc = run("simulate", "--control", "none", "--duration", "0.3", "--solver", "adaptive",
               "--max-evaluations", "20000", "--no-rrd", "--json", str(out), cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    data = json.loads(out.read_text())
    assert data["status"] == "evaluations_exhausted"
    assert data["max_evaluations"] == 20000
    assert 20000 <= data["rhs_evaluations"] <= 20000 + 7
    assert "20000 right-hand-side evaluations" in data["status_message"]
    assert "evaluations_exhausted" in proc.stdout


def test_the_default_budget_grows_with_the_duration():
    result = rd.simulate(control="none", duration=0.01, rrd=False, **ADAPTIVE)
    assert result.metrics["max_evaluations"] == default_max_evaluations(0.01)
    assert default_max_evaluations(2.0) - default_max_evaluations(1.0) == pytest.approx(7e7)
    assert result.metrics["rhs_evaluations"] < 1e-2 * result.metrics["max_evaluations"]


def test_a_run_that_cannot_progress_ends_by_itself_within_seconds(tmp_path):
    """An axial load of 1e9 N: the default budget ends it in about a second of CPU."""
    proc = run("simulate", "--rotor", "vertical-flywheel", "--duration", "0.01", "--no-rrd",
               "--solver", "adaptive", "--set", "rotor.axial_load=-1e9", "--json",
               str(tmp_path / "run.json"), cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    data = json.loads((tmp_path / "run.json").read_text())
    assert data["status"] in ("evaluations_exhausted", "step_too_small")
    assert data["wall_s"] < 20.0
    assert data["steps"] > 0 and data["params"] is not None


def test_the_issue_run_is_refused_up_front_in_one_line(tmp_path):
    """rotor.axial_load = -1e12: the face's friction regularisation leaves an explicit step of
    2e-15 s, below the floor, and the adaptive run is refused as the RK4 one is."""
    proc = run("simulate", "--rotor", "vertical-flywheel", "--duration", "0.01", "--no-rrd",
               "--solver", "adaptive", "--set", "rotor.axial_load=-1e12", cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "solver='adaptive'" in lines[0] and "face friction regularisation" in lines[0]
    assert "1e-12 s" in lines[0]


@pytest.mark.parametrize("kwargs, words", [
    (dict(max_evaluations=0, solver="adaptive"), ["max_evaluations=0", ">= 1"]),
    (dict(max_evaluations=2.5, solver="adaptive"), ["max_evaluations=2.5", "whole number"]),
    (dict(max_evaluations=1000), ["max_evaluations=1000", "solver=rk4"]),
])
def test_bad_budgets_are_refused(kwargs, words):
    with pytest.raises(ParameterError) as info:
        rd.simulate(duration=0.01, rrd=False, **kwargs)
    for word in words:
        assert word in str(info.value)


def test_a_sweep_whose_one_cell_cannot_progress_finishes_the_others(tmp_path):
    result = rd.sweep(controls=["velocity"], grid=[("rotor.axial_load", [-1e9, 0.0])],
                      rotor="vertical-flywheel", duration=0.01, out=tmp_path / "sweep",
                      rrd=False, workers=1, threshold=False, **ADAPTIVE)
    by_load = {row["rotor.axial_load"]: row for row in result["rows"]}
    assert by_load[0.0]["status"] == "ok"
    assert by_load[-1e9]["status"] in ("evaluations_exhausted", "step_too_small")
    ended = result["ended_early"]
    assert [e["case"] for e in ended] == [by_load[-1e9]["case"]]
    summary = json.loads((tmp_path / "sweep" / "summary.json").read_text())
    assert summary["ended_early"] == ended


def test_the_summary_shows_each_face_as_the_radial_stations_are(tmp_path):
    """The vertical flywheel's drop: its face station's peak and mean face force, first axial
    contact, contact fraction and face heat, the largest axial displacement, and every heat
    source on the heat line, as the JSON has them."""
    out = tmp_path / "run.json"
    proc = run("simulate", "--rotor", "vertical-flywheel", "--duration", "0.05", "--no-rrd",
               "--json", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["face_stations"] == ["A"]
    face = data["stations"]["A"]
    assert face["max_axial_force_N"] > 0.0 and face["first_axial_contact_s"] is not None
    lines = proc.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if line.strip().startswith("face "))
    row = lines[header + 1].split()
    assert row[0] == "A"
    assert float(row[1]) == pytest.approx(face["max_axial_force_N"], abs=0.05)
    assert float(row[2]) == pytest.approx(face["mean_axial_force_N"], abs=0.005)
    assert float(row[3]) == pytest.approx(face["first_axial_contact_s"] * 1e3, abs=5e-4)
    assert float(row[5]) == pytest.approx(face["axial_contact_fraction"], abs=5e-4)
    assert float(row[6]) == pytest.approx(face["friction_heat_J"]["face"], abs=0.05)
    reach = max(abs(data["min_axial_displacement_m"]), abs(data["max_axial_displacement_m"]))
    shown = next(line for line in lines if "max axial displacement" in line).split()
    assert float(shown[3]) == pytest.approx(reach * 1e6, abs=0.005)
    heat = next(line for line in lines if "friction heat" in line)
    for source in ("sliding", "rolling", "ring damping", "face"):
        assert f"J {source}" in heat
    assert f"{data['friction_heat_J']['face']:.1f} J face" in heat


def test_the_announcement_names_rotordrop_compile_in_a_terminal(monkeypatch, capsys):
    from rotordrop import compiled
    monkeypatch.setattr(compiled.sys.stderr, "isatty", lambda: True, raising=False)
    monkeypatch.setattr(compiled.os, "cpu_count", lambda: 2)
    compiled._announce(100.0, hint=True)
    text = capsys.readouterr().err
    assert "once: about 100 s" in text and "`rotordrop compile`" in text and "2 cores" in text
    compiled._announce(100.0)
    assert "rotordrop compile" not in capsys.readouterr().err
