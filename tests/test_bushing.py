"""The touch-down bearing as a bushing (docs/model.md, "The touch-down bearing as a bushing"):
the lumped ring held still, worn by Archard's law.

References: the lumped ring with Jb = 1e12 kg m^2 (its drag and all: it then turns by less than
1e-12 rad), an independent way to hold the ring still; Archard's law on the energy audit's
sliding friction over mu_d (the friction is mu_d N wherever |u| >> v_eps, and the journal
slides at Rs W, about 12 m/s, against v_eps = 1 mm/s); the energy and heat audits.
"""

import json
import math
from importlib import resources
import subprocess
import sys

import numpy as np
import pytest

import rotordrop as rd
from rotordrop.params import ParameterError
from rotordrop.stations import bushing

BUSHING = {"bearing_model": "bushing"}
DROP = dict(control="none", duration=0.03, dt=1e-6, record_every=10, rrd=False)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


@pytest.fixture(scope="module")
def paper_bushing():
    return rd.simulate(BUSHING, **DROP)


def test_its_trajectory_is_the_lumped_rings_held_still(paper_bushing):
    held = rd.simulate({"Jb": 1e12}, **DROP)
    clearance = rd.Params().clearance
    assert paper_bushing.metrics["first_contact_s"] is not None   # it did touch
    for key in ("Xs", "Ys", "Xb", "Yb", "Xh", "Yh", "Xd", "Yd"):
        gap = np.max(np.abs(paper_bushing[key] - held[key]))
        assert gap < 1e-6 * clearance, (key, gap)
    assert np.max(np.abs(held["psi_b"])) < 1e-12
    assert np.all(paper_bushing["psi_b"] == 0.0) and np.all(paper_bushing["psi_b_dot"] == 0.0)


def test_its_wear_is_archards_law_on_the_sliding_friction(paper_bushing):
    p = rd.Params(**BUSHING)
    m = paper_bushing.metrics
    sliding = m["energy"]["dissipated_J"]["tdb.A.sliding_friction_J"]
    assert sliding > 0.0
    archard = p.k_wear / p.H_bushing * sliding / p.mu_d
    assert m["wear_volume_m3"] == pytest.approx(archard, rel=0.01)
    depth = m["wear_volume_m3"] / (2 * math.pi * p.Rb * p.L_bushing)
    assert m["wear_depth_m"] == pytest.approx(depth, rel=1e-12)
    assert m["wear_fraction"] == pytest.approx(depth / p.wear_limit, rel=1e-12)
    assert m["drops_to_wear_limit"] == pytest.approx(1.0 / m["wear_fraction"], rel=1e-12)
    assert m["face_wear_volume_m3"] is None            # the paper's rotor has no face
    station = m["stations"]["A"]
    assert station["wear_volume_m3"] == m["wear_volume_m3"]


def test_a_bushing_has_no_fatigue_life_and_a_ring_no_wear(paper_bushing):
    for key in bushing.LIFE_KEYS:
        assert paper_bushing.metrics[key] is None, key
    assert paper_bushing.metrics["friction_heat_J"]["rolling"] == 0.0
    assert paper_bushing.metrics["friction_heat_J"]["ring_rotation"] == 0.0
    ring = rd.simulate(**{**DROP, "duration": 0.01})
    for key in bushing.OUTPUT_KEYS:
        assert ring.metrics[key] is None and ring.metrics["stations"]["A"][key] is None
    assert ring.metrics["l10_fraction"] is not None


@pytest.mark.parametrize("solver", ["rk4", "adaptive"])
def test_the_energy_and_heat_audits_close_on_a_bushing(solver):
    """A spinning drop with velocity damping onto the bushing: every joule booked, and the heat
    network's balance closed."""
    r = rd.simulate(BUSHING, control="velocity", force=40.0, duration=0.2, solver=solver,
                    record_every=100, rrd=False)
    m = r.metrics
    assert m["max_radial_force_N"] > 0.0
    assert abs(m["energy"]["relative_residual"]) < 1e-6, m["energy"]
    balance = m["heat_balance"]
    assert abs(balance["residual_J"]) <= 1e-9 * max(1.0, balance["into_network_J"])
    assert balance["into_network_J"] == pytest.approx(m["friction_heat_J"]["sliding"],
                                                      rel=1e-6)


def vertical_flywheel_on_a_bushing(tmp_path, collar: str = "R_face = 0.02\n"):
    """The shipped vertical flywheel with its lower station A a bushing (the ring's drag keys
    it sets dropped), with ``collar`` among A's keys; the rotor file's path."""
    shipped = resources.files("rotordrop.rotors").joinpath("shipped/vertical-flywheel.toml")
    text = shipped.read_text()
    head, rest = text.split("[tdb.B]", 1)
    head = "\n".join(line for line in head.splitlines()
                     if not line.startswith(("mu_psi", "Cb_psi")))
    path = tmp_path / "vertical-bushing.toml"
    path.write_text(head.replace("[tdb.A]", f'[tdb.A]\nbearing_model = "bushing"\n{collar}', 1)
                    + "\n[tdb.B]" + rest)
    return str(path)


def test_a_flywheel_station_on_a_bushing_with_a_face_wears_both(tmp_path):
    """The vertical flywheel's lower station as a bushing with a thrust collar: the bore and
    the collar wear, each its own; the other station stays a ring (no wear keys)."""
    r = rd.simulate(rotor=vertical_flywheel_on_a_bushing(tmp_path), duration=0.05, rrd=False)
    a, b = r.metrics["stations"]["A"], r.metrics["stations"]["B"]
    assert a["wear_volume_m3"] > 0.0 and a["face_wear_volume_m3"] > 0.0
    assert a["l10_fraction"] is None and b["wear_volume_m3"] is None
    assert b["l10_fraction"] is not None
    assert abs(r.metrics["energy"]["relative_residual"]) < 1e-6


def test_the_summary_gives_the_wear_and_the_drops_it_allows(tmp_path):
    out = tmp_path / "run.json"
    proc = run("simulate", "--set", "bearing_model=bushing", "--control", "none",
               "--duration", "0.03", "--no-rrd", "--json", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    line = next(x for x in proc.stdout.splitlines() if "bushing wear" in x)
    assert f"{data['wear_depth_m'] * 1e6:.4g} um" in line
    assert f"{data['drops_to_wear_limit']:.3g} such drops" in line


@pytest.mark.parametrize("args, words", [
    (["--set", "bearing_model=bushing", "--set", "Jb=1e-3"], ["Jb=", "bushing"]),
    (["--set", "bearing_model=bushing", "--set", "mu_psi=0.01"], ["mu_psi=", "bushing"]),
    (["--set", "k_wear=0"], ["k_wear=0.0", "> 0"]),
    (["--set", "H_bushing=-1e9"], ["H_bushing=-1000000000.0", "> 0"]),
    (["--set", "L_bushing=inf"], ["L_bushing=inf", "finite"]),
    (["--set", "wear_limit=nan"], ["wear_limit=nan", "finite"]),
])
def test_bad_bushing_input_is_one_line_exit_2(tmp_path, args, words):
    proc = run("simulate", "--no-rrd", "--duration", "0.01", *args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for word in words:
        assert word in lines[0]


@pytest.mark.parametrize("key, value", [("Jb", 1e-3), ("N0", 5.0), ("Cb_psi", 1e-4),
                                        ("Rm", 0.02), ("mu_psi", 0.01)])
def test_ring_keys_on_a_bushing_station_of_a_rotor_file_are_refused(tmp_path, key, value):
    shipped = resources.files("rotordrop.rotors").joinpath("shipped/flywheel.toml")
    path = tmp_path / "rotor.toml"
    path.write_text(shipped.read_text().replace(
        "[tdb.A]\n", f'[tdb.A]\nbearing_model = "bushing"\n{key} = {value}\n', 1))
    with pytest.raises(ParameterError) as info:
        rd.simulate(rotor=str(path), duration=0.01, rrd=False)
    assert f"{key}=" in str(info.value) and "bushing" in str(info.value)


def test_a_face_on_a_bushing_needs_its_collar_radius(tmp_path):
    with pytest.raises(ParameterError, match="R_face=0.0"):
        rd.simulate(rotor=vertical_flywheel_on_a_bushing(tmp_path, collar=""), duration=0.01,
                    rrd=False)


def test_a_shipped_station_with_drag_keys_cannot_become_a_bushing_by_a_dotted_key():
    """The vertical flywheel's file gives tdb.A a ball bearing's drag (mu_psi, Cb_psi): made a
    bushing by --set, those keys are refused with the station named."""
    with pytest.raises(ParameterError, match="tdb.A: mu_psi=0.002 is not allowed"):
        rd.simulate({"tdb.A.bearing_model": "bushing", "tdb.A.R_face": 0.02},
                    rotor="vertical-flywheel", duration=0.01, rrd=False)
