"""The axial direction: touch-down bearing faces, thrust loads and vertical rotors (docs/model.md,
"The axial direction and vertical rotors"). The closed forms of a landing, a settled face and a
frictionless one are the check ``axial_landing`` of ``nox -s verify``; here the keys, their
validation, the thrust AMB, the audit and what a rotor without faces keeps."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import rotordrop as rd
from rotordrop.errors import ParameterError
from rotordrop.rotors.description import Rotor


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=900)


@pytest.mark.parametrize("changes, words", [
    ({"tdb.A.axial": "sideways"}, "axial='sideways' is not allowed"),
    ({"tdb.A.c_axial": 0.0}, "c_axial=0.0 is not allowed"),
    ({"tdb.A.R_face": -0.01}, "R_face=-0.01 is not allowed"),
    ({"tdb.A.axial": "up"}, "orientation='vertical' is not allowed with no face that stops it"),
    ({"rotor.axial_load": 100.0}, "rotor.axial_load=100 is not allowed: it pushes toward +z"),
    ({"rotor.orientation": "sideways"}, "orientation='sideways' is not allowed"),
    ({"thrust.P_z": -1.0}, "P_z=-1.0 is not allowed"),
])
def test_bad_axial_keys_are_refused_in_one_line(changes, words):
    with pytest.raises(ParameterError) as error:
        Rotor.load("vertical-flywheel").replace(changes)
    assert words in str(error.value) and "\n" not in str(error.value)


def test_a_horizontal_rotor_with_a_load_but_no_face_that_way_is_refused():
    with pytest.raises(ParameterError, match="toward -z and no face stops the rotor downward"):
        Rotor.load("flywheel").replace({"tdb.A.axial": "up", "rotor.axial_load": -50.0})


def test_the_paper_rotor_has_no_face():
    with pytest.raises(ParameterError, match="rotor 'paper': it has no axial coordinate"):
        rd.simulate(params={"axial": "down"}, duration=0.001)


def test_the_command_refuses_before_any_work(tmp_path):
    proc = run("simulate", "--rotor", "vertical-flywheel", "--set", "tdb.A.axial=none",
               "--json", str(tmp_path / "m.json"))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "no face that stops it downward" in proc.stderr
    assert not (tmp_path / "m.json").exists()


def test_a_rotor_without_faces_keeps_its_state_and_its_json():
    r = rd.simulate(rotor="flywheel", control="velocity", force=40.0, duration=0.002,
                    record_every=100, rrd=False)
    assert "Zc" not in r.names and "min_axial_displacement_m" not in r.metrics
    assert "max_axial_force_N" not in r.metrics["stations"]["A"]
    assert "face" not in r.metrics["stations"]["A"]["friction_heat_J"]


def test_the_vertical_flywheel_lands_on_its_face_and_its_audit_closes():
    r = rd.simulate(rotor="vertical-flywheel", control="velocity", force=40.0, duration=0.05,
                    record_every=10, rrd=False)
    m = r.metrics
    a, b = m["stations"]["A"], m["stations"]["B"]
    assert a["first_axial_contact_s"] == pytest.approx(np.sqrt(2 * 2.5e-4 / 9.81), rel=1e-3)
    assert b["first_axial_contact_s"] is None and b["max_axial_force_N"] == 0.0
    assert a["max_axial_force_N"] > 22 * 9.81        # the landing's impact
    assert m["min_axial_displacement_m"] < -2.5e-4 < m["max_axial_displacement_m"] + 1e-3
    assert a["friction_heat_J"]["face"] > 0          # the face spins the ring up
    assert abs(m["energy"]["relative_residual"]) < 1e-6
    # the face's friction turns the inner ring with the rotor
    assert r["tdb.A.psi_b_dot"][-1] > r["tdb.B.psi_b_dot"][-1]


def test_the_adaptive_solver_lands_a_step_on_the_face_s_contact():
    # the face is an event as the radial contacts are: a step ends where the falling rotor
    # meets it, so the first axial contact is free fall's sqrt(2 c / g) to the landing
    # tolerance, not to the error control's step (2.3e-5 relative before the event); still:
    # no lateral velocity, unbalance or axial damping, so that the fall is free
    rotor = Rotor.load("vertical-flywheel").replace(
        {"rotor.VX0": 0.0, "unbalance.1.me": 0.0, "rotor.Cd_axial": 0.0})
    r = rd.simulate(rotor=rotor, control="none", force=0.0, duration=0.01, solver="adaptive",
                    rrd=False)
    a = r.metrics["stations"]["A"]
    assert a["first_axial_contact_s"] == pytest.approx(np.sqrt(2 * 2.5e-4 / 9.81), rel=1e-9)
    assert a["first_contact_s"] is None   # no radial contact: the only event is the face's
    assert r.metrics["contact_events"] >= 1 and r.metrics["unlanded_events"] == 0


def test_a_sweep_s_grid_and_vary_take_the_axial_keys(tmp_path):
    # a grid over c_axial and a drawn axial load (toward the down face): each case falls
    # freely under g + |F| / M onto its face, at sqrt(2 c_axial / (g + |F| / M))
    rotor = Rotor.load("vertical-flywheel").replace(
        {"rotor.VX0": 0.0, "unbalance.1.me": 0.0, "rotor.Cd_axial": 0.0})
    mass = rotor.values["M"]
    path = rotor.save(tmp_path / "still.toml")
    proc = run("sweep", "--rotor", str(path), "--control", "none", "--force", "0",
               "--duration", "0.012", "--solver", "adaptive", "--grid",
               "tdb.A.c_axial=1e-4,3e-4", "--samples", "2", "--vary",
               "rotor.axial_load=uniform:-100:-50", "--no-rrd", "--no-threshold",
               "--workers", "1", "--out", str(tmp_path / "sweep"), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    cases = [json.loads(line) for line in (tmp_path / "sweep" / "results.jsonl").open()]
    assert len(cases) == 4 and {c["tdb.A.c_axial"] for c in cases} == {1e-4, 3e-4}
    loads = {c["rotor.axial_load"] for c in cases}   # the same two draws at each grid point
    assert len(loads) == 2 and all(-100 <= f <= -50 for f in loads)
    for c in cases:
        expected = math.sqrt(2 * c["tdb.A.c_axial"] / (9.81 - c["rotor.axial_load"] / mass))
        assert c["stations"]["A"]["first_axial_contact_s"] == pytest.approx(expected, rel=1e-9)


def test_the_thrust_amb_lifts_the_rotor_back_under_pd():
    # pd after a 10 ms outage: the thrust AMB comes back with the radial ones and holds Zc = 0
    r = rd.simulate(rotor="vertical-flywheel", control="pd", force=0.0, duration=0.3,
                    record_every=100, rrd=False, params={"amb_off_s": 0.01})
    assert r.metrics["stations"]["A"]["first_axial_contact_s"] is None or \
        r.metrics["stations"]["A"]["first_axial_contact_s"] > 0.0
    assert abs(r["Zc"][-1]) < 1e-6
    assert abs(r.metrics["energy"]["relative_residual"]) < 1e-6


def test_axial_keys_set_from_the_command_line_and_the_json(tmp_path):
    out = tmp_path / "m.json"
    proc = run("simulate", "--rotor", "vertical-flywheel", "--control", "none",
               "--duration", "0.012", "--set", "tdb.A.axial=both", "--set", "rotor.VX0=0",
               "--json", str(out), "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    m = json.loads(out.read_text())
    assert set(m["stations"]["A"]) >= {"max_axial_force_N", "mean_axial_force_N",
                                       "first_axial_contact_s", "axial_contact_fraction"}
    assert m["stations"]["A"]["first_axial_contact_s"] > 0.007
    assert m["params"]["axial"] == "none"           # the run's; the station's is its own
    assert "min_axial_displacement_m" in m and "max_axial_displacement_m" in m


# --- any rotor with faces ----------------------------------------------------------------------
from hypothesis import given, settings, strategies as st  # noqa: E402


@st.composite
def rotors_with_faces(draw):
    """A rigid rotor on two bearings with faces that validate: vertical (a face stops it
    downward) or horizontal, with an axial load only toward a face that stops it."""
    mass = draw(st.floats(2.0, 40.0))
    jt = draw(st.floats(0.01, 0.3))
    jp = draw(st.floats(0.1, 1.9)) * jt
    vertical = draw(st.booleans())
    a = draw(st.sampled_from(["down", "both"] if vertical else ["none", "down", "up", "both"]))
    b = draw(st.sampled_from(["none", "down", "up", "both"] if a != "none"
                             else ["down", "up", "both"]))
    toward = [1.0] * (a in ("up", "both") or b in ("up", "both")) + \
        [-1.0] * (a in ("down", "both") or b in ("down", "both"))
    load = draw(st.sampled_from([0.0] + [t * 100.0 for t in toward]))
    data = {"rotor": {"kind": "rigid", "M": mass, "Jp": jp, "Jt": jt, "omega0": 500.0,
                      "orientation": "vertical" if vertical else "horizontal",
                      "axial_load": load, "VX0": draw(st.floats(0.0, 0.05))},
            "tdb": {"A": {"z": -0.15, "axial": a, "c_axial": draw(st.floats(5e-5, 5e-4))},
                    "B": {"z": 0.15, "axial": b}},
            "amb": {"A": {"z": -0.1}, "B": {"z": 0.1}}}
    return Rotor.from_dict(data, name="faces")


@given(rotors_with_faces(), st.sampled_from(["none", "velocity"]))
@settings(max_examples=10, deadline=None)
def test_any_rotor_with_faces_runs_and_presses_its_faces_no_deeper_than_its_energy(rotor,
                                                                                   control):
    from rotordrop.rotors.structure import Layout
    r = rd.simulate(rotor=rotor, control=control, force=40.0, duration=0.02, rrd=False,
                    solver="adaptive", record_every=1)
    m = r.metrics
    assert m["status"] == "ok", m["status_message"]
    energy = m["energy"]
    s = r.structure()
    kinetic = sum(v for k, v in energy["initial_J"].items() if k.startswith("kinetic"))
    p = rd.Params()
    drop = max(f["c"] for f in s.axial["faces"]) + 1e-3       # any face's travel, with margin
    potential = (s.axial["mass"] * s.axial["g_z"] + abs(s.axial["axial_load"])) * drop
    work_in = sum(max(0.0, v) for v in energy["external_work_J"].values())
    e_in = kinetic + potential + rotor.values["M"] * p.g * 2 * p.clearance + work_in
    assert abs(energy["residual_J"]) <= 1e-3 * (energy["flow_J"] + e_in)
    lay = Layout.of(s)
    y = r.records[:, 1:]
    for k, f in enumerate(s.axial["faces"]):
        dz = y[:, lay.axial] - y[:, lay.axial + 1 + k]
        deepest = max((-dz - f["c"]).max() if f["down"] else -np.inf,
                      (dz - f["c"]).max() if f["up"] else -np.inf)
        assert deepest <= math.sqrt(2 * e_in / f["kc"])


def test_modes_give_the_thrust_amb_s_axial_mode_at_its_closed_form():
    from rotordrop.closed_loop import campbell
    from rotordrop.rotors.structure import build
    rows = campbell(build(Rotor.load("vertical-flywheel"), rd.Params()), [0.0, 2000.0])
    axial = [r for r in rows if r["kind"] == "axial"]
    m, c, k = 22.0, 2.0 + 2000.0, 2e6          # M, Cd_axial + D_z, P_z
    zeta = c / (2 * math.sqrt(k * m))
    assert len(axial) == 2 and all(r["whirl"] == "none" for r in axial)
    for r in axial:                               # the spin does not enter
        assert r["frequency_hz"] == pytest.approx(
            math.sqrt(k / m) * math.sqrt(1 - zeta ** 2) / (2 * math.pi), rel=1e-12)
        assert r["damping_ratio"] == pytest.approx(zeta, rel=1e-12)


def test_a_recording_of_the_vertical_flywheel_has_its_axial_motion(tmp_path):
    from rerun.chunk import RrdReader
    from rotordrop.recording import structure_magnification
    path = tmp_path / "vertical.rrd"
    r = rd.simulate(rotor="vertical-flywheel", control="velocity", force=40.0, duration=0.012,
                    rrd=path)
    assert r.status == "ok"
    chunks = list(RrdReader(str(path)).stream())
    assert {"/axial/position", "/force/axial/A", "/axis/line"} <= {c.entity_path
                                                                   for c in chunks}
    face = np.concatenate([c.to_record_batch().column("Scalars:scalars").to_pylist()
                           for c in chunks if c.entity_path == "/force/axial/A"
                           and not c.is_static], axis=None)
    assert max(np.ravel(face)) > 22 * 9.81             # the landing at 7.14 ms
    # the kernel's face force, recorded, is the face law of docs/model.md on the recorded states
    from rotordrop.rotors.structure import face_forces
    expected = face_forces(r.structure(), r.records[:, 1:])[:, 0]
    stride = (len(expected) - 1) // (len(np.ravel(face)) - 1)   # the recording's decimation
    assert np.ravel(face) == pytest.approx(expected[::stride], rel=1e-12, abs=1e-9)
    # the 3-D axis moves along z by Zc, magnified as the lateral displacements
    shaft = [c for c in chunks if c.entity_path == "/axis/line" and not c.is_static][-1]
    last = shaft.to_record_batch().column("LineStrips3D:strips").to_pylist()[-1][0]
    mag = structure_magnification(r.structure())
    z0 = sorted({-0.2, 0.2, -0.14, 0.14, -0.22, 0.22})[0]
    assert last[0][2] == pytest.approx(z0 + r["Zc"][-1] * mag, abs=1e-6)


def test_the_face_s_heat_goes_into_the_bearing_s_thermal_network():
    # the vertical flywheel landing on its face: every joule of friction at A, the face's
    # among it, enters A's network (half the face's into the journal, half into the ring)
    r = rd.simulate(rotor="vertical-flywheel", control="velocity", force=40.0, duration=0.1,
                    record_every=100, rrd=False)
    a = r.metrics["stations"]["A"]
    heat = a["friction_heat_J"]
    assert heat["face"] > 10.0
    assert a["heat_balance"]["into_network_J"] == pytest.approx(sum(heat.values()), rel=1e-6)
    b = r.metrics["stations"]["B"]
    assert b["heat_balance"]["into_network_J"] == pytest.approx(
        sum(b["friction_heat_J"].values()), rel=1e-6)


def test_a_face_station_s_life_and_static_safety_take_the_axial_load():
    # the symmetric rigid rotor pressed by 150 N onto B's up face, B out of radial contact
    # at rest: Miner's sum grows as the pair's equivalent load 0.93 Fa (Fa > 1.14 Fr) cubed,
    # and the static safety is C0 / (Fr + 0.52 Fa) at the largest loads
    rotor = Rotor.load("rigid-symmetric").replace({"tdb.B.axial": "up",
                                                   "rotor.axial_load": 150.0})
    r = rd.simulate(rotor=rotor, control="velocity", force=40.0, duration=0.2,
                    record_every=100, rrd=False, solver="adaptive")
    b = r.metrics["stations"]["B"]
    p = rd.Params()
    assert b["static_safety"] == pytest.approx(
        p.bearing_C0 / (b["max_radial_force_N"] + 0.52 * b["max_axial_force_N"]), rel=1e-12)
    # Miner's rate against the radial load alone: the axial load adds to it
    alone = rd.simulate(rotor=Rotor.load("rigid-symmetric"), control="velocity", force=40.0,
                        duration=0.2, record_every=100, rrd=False, solver="adaptive")
    assert b["l10_fraction"] > alone.metrics["stations"]["B"]["l10_fraction"]
