"""The base's motion (docs/model.md, "Base motion, shocks and sudden loads"): pulses of the
base's acceleration, felt by every body, relative to the base, as -m a_B.

References: the pulse shapes' definitions, integrated twice in closed form
(``rotordrop.checks.base_checks.double_integral``, written by hand: a free rotor, no
AMB force and no contact, moves relative to the base by minus the double integral of a_B on top
of what it does without the base's motion: the system is linear there and a uniform field
moves every body alike); the energy audit, which books the inertial forces' work and closes;
the one-line refusals of bad input.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

import rotordrop as rd
from rotordrop import base_motion, kernels as K
from rotordrop.checks.base_checks import PULSES, double_integral   # its closed forms, by hand
from rotordrop.kernels.base import pulse_value
from rotordrop.params import ParameterError

G = base_motion.G_STANDARD
FREE = {"Cd": 0.0, "Cs": 0.0}       # the paper's rotor with no damping to the base
DROP = dict(control="none", duration=0.0015, record_every=1, rrd=False)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


@pytest.mark.parametrize("shape", list(base_motion.SHAPES))
def test_each_shape_is_its_definition(shape):
    code = base_motion.SHAPES[shape]
    peak, tau, start = 3.0, 0.01, 0.002
    rate = base_motion.Pulse("X", shape, peak, tau, start).record()[K.BP_RATE]
    for s in (0.0, 0.001, 0.0025, 0.005, 0.0099, 0.01):
        expected = {"half-sine": peak * math.sin(math.pi * s / tau),
                    "haversine": peak * math.sin(math.pi * s / tau) ** 2,
                    "sawtooth": peak * s / tau,
                    "sine": peak * math.sin(2 * math.pi * s / tau)}[shape]
        assert pulse_value(code, peak, tau, start, rate, start + s) == pytest.approx(
            expected, abs=1e-12)
    assert pulse_value(code, peak, tau, start, rate, start - 1e-6) == 0.0   # before its start
    after = pulse_value(code, peak, tau, start, rate, start + 1.25 * tau)
    assert after == (pytest.approx(peak) if shape == "sine" else 0.0)  # a sine goes on
    pulse = base_motion.Pulse("X", shape, peak, tau, start)
    t = start + np.array([0.0, 0.001, 0.0025, 0.0099, 0.0125])
    assert np.allclose(pulse.value(t), [pulse_value(code, peak, tau, start, rate, x)
                                        for x in t], rtol=0, atol=1e-12)


SMOOTH = [p for p in PULSES if p["shape"] != "sawtooth"]
SAWTOOTH = [p for p in PULSES if p["shape"] == "sawtooth"]
# RK4 at dt carries a jump J of a_B inside one step as an error of up to J dt in the velocity:
# up to J dt (T - t_jump) in position by the run's end T
SAWTOOTH_RK4 = abs(SAWTOOTH[0]["peak"]) * 1e-6 * (
    DROP["duration"] - SAWTOOTH[0]["start"] - SAWTOOTH[0]["duration"])


@pytest.mark.parametrize("solver, pulses, tol", [
    ("rk4", SMOOTH, 1e-10), ("rk4", SAWTOOTH, SAWTOOTH_RK4), ("adaptive", PULSES, 1e-9)])
def test_a_free_rotor_moves_by_the_pulses_double_integral(solver, pulses, tol):
    """The paper's rotor, no AMB, no contact, no damping to the base: the run with the base's
    motion less the run without is minus the pulses' double integral, disk and journal alike
    (to 1e-9 m on the adaptive solver, which lands on the pulses' edges; RK4 at 1 us to 1e-10
    m on the continuous shapes, and within the first-order bound of its step across the
    sawtooth's jump)."""
    shaken = rd.simulate(FREE, base=pulses, solver=solver, **DROP)
    still = rd.simulate(FREE, solver=solver, **DROP)
    assert shaken.metrics["first_contact_s"] is None and still.metrics["first_contact_s"] is None
    t = shaken.time
    moved = {"X": np.zeros_like(t), "Y": np.zeros_like(t)}
    for p in base_motion.resolve(pulses):
        moved[p.axis] -= double_integral(p.shape, p.peak, p.duration, p.start, t)
    assert max(np.abs(moved["X"]).max(), np.abs(moved["Y"]).max()) > 5e-6   # it did move
    for name, axis in (("Xd", "X"), ("Xs", "X"), ("Yd", "Y"), ("Ys", "Y")):
        error = np.abs(shaken[name] - still[name] - moved[axis]).max()
        assert error < tol, (name, error)
    work = shaken.metrics["energy"]["external_work_J"]["base_J"]
    assert work != 0.0 and still.metrics["energy"]["external_work_J"]["base_J"] == 0.0


@pytest.mark.parametrize("rotor, axis, control", [
    ("paper", "X", "velocity"), ("flywheel", "Y", "pd"), ("vertical-flywheel", "Z", "none"),
    ("vertical-flywheel", "X", "pd"), ("ross-example", "Y", "none")])
def test_the_audit_books_the_base_work_and_closes(rotor, axis, control):
    """A 30 g, 2 ms half-sine on every rotor kind (a contact where it follows): the energy
    audit, with the inertial forces' work as an external work, closes as a drop's does."""
    pulse = [{"axis": axis, "shape": "half-sine", "peak_g": 30.0, "duration": 0.002,
              "start": 0.001}]
    r = rd.simulate(None, rotor=None if rotor == "paper" else rotor, control=control,
                    duration=0.02, rrd=False, base=pulse, solver="adaptive")
    energy = r.metrics["energy"]
    assert energy["external_work_J"]["base_J"] != 0.0
    assert abs(energy["residual_J"]) <= 1e-6 * energy["flow_J"], energy
    assert r.metrics["base"]["max_accel_m_s2"] == pytest.approx(30 * G, rel=1e-9)


def test_rk4_and_the_adaptive_solver_agree_on_a_shock():
    """The paper's rotor on velocity control under a 50 g, 11 ms half-sine across Y: the
    peak force of the contact it causes, RK4 at 1 us against the adaptive solver."""
    pulse = [{"axis": "Y", "shape": "half-sine", "peak_g": 50.0, "duration": 0.011}]
    runs = [rd.simulate(None, control="velocity", duration=0.02, rrd=False, base=pulse,
                        solver=solver) for solver in ("rk4", "adaptive")]
    first = [r.metrics["first_contact_s"] for r in runs]
    assert first[0] is not None and first[0] == pytest.approx(first[1], abs=2e-6)
    assert runs[0].metrics["max_radial_force_N"] == pytest.approx(
        runs[1].metrics["max_radial_force_N"], rel=0.005)


@settings(max_examples=12, deadline=None)
@given(shape=st.sampled_from(list(base_motion.SHAPES)),
       peak_g=st.floats(-10.0, 10.0), duration=st.floats(5e-4, 0.02),
       start=st.floats(0.0, 0.01))
@example(shape="sawtooth", peak_g=10.0, duration=5e-4, start=0.0)
@example(shape="sine", peak_g=-10.0, duration=0.015625, start=0.0)
def test_any_pulse_keeps_the_audit_closed(shape, peak_g, duration, start):
    """Pulses of up to 10 g across the paper's falling rotor (impacts of several kN, a drop's
    peak is 1.6 kN); at 20 g and more a shock can drive the journal through its 0.2 mm
    clearance (below), and there the audit's residual reaches 1e-6 of the flow."""
    pulse = [{"axis": "Y", "shape": shape, "peak_g": peak_g, "duration": duration,
              "start": start}]
    r = rd.simulate(None, control="velocity", duration=0.015, rrd=False, base=pulse,
                    solver="adaptive", record_every=100)
    energy = r.metrics["energy"]
    assert r.status == "ok"
    assert abs(energy["residual_J"]) <= 1e-6 * energy["flow_J"], energy
    # no contact goes deeper than the energy that flowed could press it: Kc delta^2 / 2 <= flow
    p = rd.Params()
    assert 0.5 * p.Kc * max(r.metrics["max_penetration_m"], 0.0) ** 2 <= energy["flow_J"]


def test_a_shock_through_the_clearance_ends_the_run_as_diverged():
    """A 29 g, 3.9 ms half-sine across the paper's falling rotor (found by the test above when
    it ranged to 60 g): the journal is driven through the clearance at about 100 kN, beyond
    what the contact law models, and the run ends there as diverged, its audit closed up to
    that point."""
    pulse = [{"axis": "Y", "shape": "half-sine", "peak_g": -29.0, "duration": 0.00390625}]
    r = rd.simulate(None, control="velocity", duration=0.015, rrd=False, base=pulse,
                    solver="adaptive", record_every=100)
    assert r.status == "diverged"
    assert "penetration beyond the clearance" in r.metrics["status_message"]
    assert r.metrics["max_penetration_m"] >= rd.Params().clearance
    assert abs(r.metrics["energy"]["relative_residual"]) <= 1e-6


def test_a_rotor_file_holds_its_base_and_set_reaches_every_key(tmp_path):
    body = rd.Rotor.load("flywheel").to_dict()
    body["base"] = {"pulse": [{"axis": "X", "shape": "haversine", "peak_g": 5.0,
                               "duration": 0.01}]}
    rotor = rd.Rotor.from_dict(body, name="shaken")
    assert rotor.base == base_motion.resolve(body["base"])
    changed = rotor.replace({"base.pulse.1.peak_g": "30", "base.pulse.1.start": 0.002})
    assert changed.base[0].peak == pytest.approx(30 * G) and changed.base[0].start == 0.002
    assert rd.Rotor.from_dict(changed.to_dict(), name="again").base == changed.base
    paper = rd.Rotor.load("paper")
    with pytest.raises(ParameterError, match="has 0 pulses"):
        paper.replace({"base.pulse.1.peak_g": 3})


def test_the_command_takes_a_base_file_and_its_keys(tmp_path):
    (tmp_path / "shock.toml").write_text(
        '[[base.pulse]]\naxis = "Y"\nshape = "half-sine"\npeak_g = 10\nduration = 0.011\n')
    done = run("simulate", "--base", "shock.toml", "--set", "base.pulse.1.peak_g=40",
               "--control", "velocity", "--duration", "0.005", "--no-rrd", "--json", "m.json",
               cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    base = json.loads((tmp_path / "m.json").read_text())["base"]
    assert base["max_accel_m_s2"] == pytest.approx(40 * G * math.sin(math.pi * 0.005 / 0.011),
                                                   rel=1e-6)
    assert base["pulses"] == [{"axis": "Y", "shape": "half-sine", "peak_g": 40.0,
                               "duration": 0.011, "start": 0.0}]
    assert base["max_angle_rad"] == 0.0
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert "base motion            1 pulse, peak |a_B|" in done.stdout
    first = metrics["first_contact_s"]
    assert f"touched                yes, tdb.A first at t = {first:.6f} s" in done.stdout
    assert "not recovered" in done.stdout and metrics["relevitated"] is False


@pytest.mark.parametrize("text, fragment", [
    ('axis = "W"\nshape = "half-sine"\npeak = 1\nduration = 0.01', "axis='W' is not allowed"),
    ('axis = "X"\nshape = "square"\npeak = 1\nduration = 0.01', "shape='square' is not allowed"),
    ('axis = "X"\nshape = "sine"\npeak = 1\nduration = 0', "duration=0 is not allowed"),
    ('axis = "X"\nshape = "sine"\npeak = 1\npeak_g = 1\nduration = 1', "peak is not allowed"),
    ('axis = "X"\nshape = "sine"\npeak = "a"\nduration = 1', "peak='a' is not allowed"),
])
def test_bad_pulses_are_refused_in_one_line(tmp_path, text, fragment):
    (tmp_path / "b.toml").write_text("[[base.pulse]]\n" + text + "\n")
    done = run("simulate", "--base", "b.toml", "--duration", "0.001", "--no-rrd", cwd=tmp_path)
    assert done.returncode == 2
    assert fragment in done.stderr and "base.pulse.1." in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr


def test_a_missing_base_file_and_the_base_rotation_are_refused(tmp_path):
    done = run("simulate", "--base", "nowhere.toml", "--no-rrd", cwd=tmp_path)
    assert done.returncode == 2 and "nowhere.toml" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    (tmp_path / "r.toml").write_text('[[base.rotation]]\naxis = "X"\npeak = 0.1\n')
    done = run("simulate", "--base", "r.toml", "--no-rrd", cwd=tmp_path)
    assert done.returncode == 2 and "base.rotation is not allowed" in done.stderr
    with pytest.raises(ParameterError, match="base=3 is not allowed"):
        rd.simulate(None, duration=0.001, rrd=False, base=3)


def test_a_reduction_without_the_rigid_translation_is_refused():
    from dataclasses import replace
    from rotordrop.rotors import structure as S
    s = S.build(rd.Rotor.load("flywheel"), rd.Params())
    base = (base_motion.resolve(PULSES[:1])[0].record(),)
    S.prepare(replace(s, base=base))                     # the rigid rotor moves as a body
    with pytest.raises(ParameterError, match="unit rigid translation"):
        S.prepare(replace(s, base=base, translation=0.5 * s.translation))


@pytest.mark.parametrize("rotor", [None, "flywheel"])
def test_the_recording_logs_the_base_acceleration(tmp_path, rotor):
    """``/base/accel`` holds a_B (X, Y, Z) at the streamed rows' times: the pulses' definition
    there (the paper's recorder and any other rotor's)."""
    from test_recording import column
    pulse = [{"axis": "Y", "shape": "haversine", "peak_g": 3.0, "duration": 0.004,
              "start": 0.001}]
    path = tmp_path / "shaken.rrd"
    rd.simulate(None, rotor=rotor, control="none", duration=0.006, rrd=path, base=pulse,
                rrd_interval_s=1e-4)
    t, values = column(str(path), "/base/accel")
    assert len(t) >= 50
    a = np.array(values)
    expected = base_motion.acceleration(base_motion.resolve(pulse), t)
    assert np.allclose(a, expected, rtol=0, atol=1e-9)
    assert a[:, 1].max() == pytest.approx(3 * G, rel=0.01)   # the haversine's peak, sampled
