"""Every clearance of the rotor watched: each AMB's air gap and each ``[[gap]]`` (a seal, an
impeller's eye), folded at every step without contact. The seal's case on both solvers is the
verification check ``gap_watch``; here the paper's own kernel, the rotor file and the command."""

import json
import subprocess
import sys

import numpy as np
import pytest

from rotordrop import Params, simulate
from rotordrop.checks.bearing_checks import gap_rotor, recorded_gap
from rotordrop.errors import ParameterError
from rotordrop.rotors.description import Rotor


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=900)


def _with_gaps(gaps, **amb):
    data = Rotor.load("rigid-symmetric").to_dict()
    data["gap"] = gaps
    for name, values in amb.items():
        data["amb"][name].update(values)
    return Rotor.from_dict(data, name="gaps")


def test_the_paper_rotor_flags_its_air_gap_at_the_step_the_journal_passes_it():
    # an air gap just beyond the clearance: the journal, resting on the ring, passes it
    p = Params().replace(amb_gap=1.01 * Params().clearance)
    r = simulate(params=p, control="none", force=0.0, duration=0.01, record_every=1)
    radius = np.hypot(r["Xs"], r["Ys"])
    past = np.flatnonzero(radius > p.amb_gap)
    assert len(past), "the case must pass the gap for the test to mean anything"
    gap = r.metrics["gaps"]["amb.A"]
    assert gap["first_rub_s"] == float(r.time[past[0]])
    assert gap["min_clearance_m"] == pytest.approx(p.amb_gap - radius.max(), abs=1e-15)
    assert any(w.startswith("amb.A: the rotor passed") for w in r.metrics["warnings"])
    # a clearance passed says nothing of the integration: the audit is not loosened for it
    assert not r.metrics["integration_warned"]


def test_a_run_within_every_gap_is_not_flagged():
    r = simulate(control="velocity", force=40.0, duration=0.02, record_every=1)
    gap = r.metrics["gaps"]["amb.A"]
    assert gap["first_rub_s"] is None
    assert gap["min_clearance_m"] == pytest.approx(
        Params().amb_gap - np.hypot(r["Xs"], r["Ys"]).max(), abs=1e-15)
    assert gap["min_clearance_m"] > 0
    assert not any("passed this clearance" in w for w in r.metrics["warnings"])


def test_a_gap_centred_on_the_levitated_flexible_rotor():
    # ross-example sags on its AMBs: a gap at a node is centred where the levitated rotor is,
    # so a run that stays levitated (pd, no unbalance) leaves it nearly whole
    data = Rotor.load("ross-example").to_dict()
    node = data["amb"][next(iter(data["amb"]))]["node"]
    data["gap"] = [{"name": "seal", "node": node, "clearance": 1e-4}]
    rotor = Rotor.from_dict(data, name="ross-gap", source="shipped")
    r = simulate(rotor=rotor, control="pd", force=0.0, duration=0.005, dt=5e-7,
                 record_every=100,
                 params={"amb_off_s": 0.0, "rotor.unbalance_scale": 0.0})
    seal = r.metrics["gaps"]["seal"]
    assert seal["first_rub_s"] is None and seal["min_clearance_m"] > 0.9e-4


def test_the_rigid_rotors_gap_from_its_recorded_state_on_the_adaptive_solver():
    rotor = gap_rotor()
    r = simulate(rotor=rotor, control="none", force=0.0, duration=0.012, record_every=1,
                 solver="adaptive")
    # the solver watches at its steps; the rows, every 1 us, are its dense output in between
    # and may pass a little further than any step's end: by less than 0.1 um here
    rows = recorded_gap(r, 0.25, 2.1e-4)
    folded = r.metrics["gaps"]["seal"]["min_clearance_m"]
    assert rows["min_clearance_m"] - 1e-12 <= folded <= rows["min_clearance_m"] + 1e-7
    assert rows["first_rub_s"] <= r.metrics["gaps"]["seal"]["first_rub_s"]


@pytest.mark.parametrize("gap, words", [
    ({"name": "seal", "z": 0.1, "clearance": 0.0}, "clearance=0.0 is not allowed"),
    ({"name": "seal", "z": 0.1}, "clearance is missing"),
    ({"z": 0.1, "clearance": 1e-4}, "name is missing"),
    ({"name": "1seal", "z": 0.1, "clearance": 1e-4}, "name='1seal' is not allowed"),
    ({"name": "seal", "node": 3, "clearance": 1e-4}, "key 'node' is not allowed"),
    ({"name": "seal", "z": "far", "clearance": 1e-4}, "z='far' is not allowed"),
])
def test_a_bad_gap_is_refused_in_one_line(gap, words):
    with pytest.raises(ParameterError, match=words.replace("(", r"\(")):
        _with_gaps([gap])


def test_two_gaps_of_one_name_are_refused():
    with pytest.raises(ParameterError, match="another gap has it"):
        _with_gaps([{"name": "seal", "z": 0.1, "clearance": 1e-4},
                    {"name": "seal", "z": -0.1, "clearance": 1e-4}])


def test_air_gap_is_the_actuators_gap_and_set_changes_it():
    rotor = _with_gaps([], A={"air_gap": 5e-4})
    assert rotor.amb["A"]["amb_gap"] == 5e-4 and "air_gap" not in rotor.amb["A"]
    changed = rotor.replace({"amb.B.air_gap": 6e-4})
    assert changed.station_params("amb", "B", Params()).amb_gap == 6e-4
    with pytest.raises(ParameterError, match="they are one key"):
        _with_gaps([], A={"air_gap": 5e-4, "amb_gap": 6e-4})


def test_set_changes_a_gap_and_the_file_round_trips(tmp_path):
    rotor = gap_rotor().replace({"gap.seal.clearance": 3e-4})
    assert [g["clearance"] for g in rotor.gaps] == [3e-4, 5e-4]
    again = Rotor.load(rotor.save(tmp_path / "r.toml"))
    assert again.gaps == rotor.gaps
    with pytest.raises(ParameterError, match="has no gap 'eye'"):
        rotor.replace({"gap.eye.clearance": 1e-4})


def test_a_rigid_rotor_on_one_touch_down_bearing_loads_with_a_warning(tmp_path):
    data = Rotor.load("rigid-symmetric").to_dict()
    del data["tdb"]["B"]
    path = Rotor.from_dict(data, name="one").save(tmp_path / "one.toml")
    proc = run("rotor", "show", str(path))
    assert proc.returncode == 0
    assert "warning: rotor 'one' is rigid on one touch-down bearing" in proc.stderr
    assert "amb.A, amb.B" in proc.stderr
    assert Rotor.load("rigid-symmetric").warnings() == []


def test_the_command_says_a_rub_in_its_summary_and_json(tmp_path):
    path = gap_rotor().save(tmp_path / "gaps.toml")
    proc = run("simulate", "--rotor", str(path), "--control", "none", "--duration", "0.01",
               "--json", str(tmp_path / "m.json"), "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "clearances watched" in proc.stdout and "seal" in proc.stdout
    assert "warning                seal: the rotor passed this clearance" in proc.stdout
    gaps = json.loads((tmp_path / "m.json").read_text())["gaps"]
    assert set(gaps) == {"amb.A", "amb.B", "seal", "impeller"}
    assert gaps["seal"]["first_rub_s"] > 0 and gaps["impeller"]["first_rub_s"] is None
