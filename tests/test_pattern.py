"""The straight-line code for the paper rotor's pattern (kernels/pattern.py): current, taken by
the paper's rotor and by no other, the dense loops' answer to the bit, and its constant header
(the integrators' pattern entries) the general entries' answer to the bit."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.rotors import Rotor
from rotordrop.rotors.structure import Layout, build, initial_state, paper_structure, prepare

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
from write_pattern import MODULE, paper_pattern, pattern_source  # noqa: E402

LAWS = {"none": K.CONTROL_NONE, "velocity": K.CONTROL_VELOCITY, "whirl": K.CONTROL_WHIRL}


def test_the_module_is_what_the_generator_writes():
    """An edit of the layout or the generator without writing the module again fails here
    (``python verification/write_pattern.py`` writes it)."""
    assert MODULE.read_text() == pattern_source(*paper_pattern())


@pytest.mark.parametrize("control", sorted(LAWS))
def test_the_paper_rotor_takes_the_straight_line_code(control):
    _, qi, _ = prepare(paper_structure(rd.Params()), control, 40.0)
    assert qi[K.SI_PATTERN] == K.PATTERN_PAPER


def test_another_pattern_takes_the_dense_loops():
    """Another rotor, and the paper's rotor with a coefficient the pattern holds non-zero made
    zero (no shaft damping), run the dense loops."""
    p = rd.Params()
    _, qi, _ = prepare(build(Rotor.load("flywheel"), p), "velocity", 40.0)
    assert qi[K.SI_PATTERN] == K.PATTERN_GENERAL
    _, qi, _ = prepare(paper_structure(rd.Params(Cs=0.0)), "velocity", 40.0)
    assert qi[K.SI_PATTERN] == K.PATTERN_GENERAL


@given(st.integers(0, 2**32 - 1), st.sampled_from(sorted(LAWS)), st.booleans())
@settings(max_examples=40, deadline=None)
def test_the_same_bits_as_the_dense_loops(seed, control, touching):
    """At any state, in contact or not: every derivative of the straight-line code equal to the
    dense loops' (the same qf with SI_PATTERN cleared), bit for bit."""
    p = rd.Params()
    s = paper_structure(p)
    qf, qi, qs = prepare(s, control, 40.0)
    assert qi[K.SI_PATTERN] == K.PATTERN_PAPER
    dense = qi.copy()
    dense[K.SI_PATTERN] = K.PATTERN_GENERAL
    lay = Layout.of(s)
    rng = np.random.default_rng(seed)
    y = initial_state(s)
    c = p.clearance
    y[:lay.npos] += rng.uniform(-1, 1, lay.npos) * c * (1.05 if touching else 0.5)
    y[lay.npos:lay.npos + lay.npos] = rng.uniform(-0.05, 0.05, lay.npos)
    y[lay.npos + lay.n:lay.npos + lay.n + lay.m] = rng.uniform(-2000, 2000, lay.m)
    fast = K.structure_rhs_ode(0.0, y, qf, qi, qs, LAWS[control])
    slow = K.structure_rhs_ode(0.0, y, qf, dense, qs, LAWS[control])
    assert np.all(np.isfinite(fast))
    assert fast.tobytes() == slow.tobytes()


@pytest.mark.parametrize("solver", ["rk4", "adaptive"])
def test_the_pattern_entries_step_as_the_general_entries(solver, monkeypatch):
    """The integrators' pattern entries (the header a compile-time constant) give a drop of the
    paper's rotor through its impacts to the bit as the general entries (the header read from
    ``qi``, the same straight-line code) do: the constant changes the speed alone."""
    p = rd.Params()

    def drop():
        r = rd.simulate(p, control="velocity", force=40.0, duration=0.1,
                        solver=solver, rrd=False)
        metrics = {k: v for k, v in r.metrics.items() if k not in ("wall_s", "ns_per_step")}
        return np.asarray(r.records), metrics

    records, metrics = drop()
    assert metrics["max_radial_force_N"] > 0.0  # through contact
    monkeypatch.setattr(K, "integrate_pattern_chunk", K.integrate_structure_chunk)
    monkeypatch.setattr(K, "integrate_pattern_adaptive", K.integrate_structure_adaptive)
    general_records, general_metrics = drop()
    assert records.tobytes() == general_records.tobytes()
    # as text: a metric that is NaN (no such event) equals its NaN
    assert json.dumps(metrics, sort_keys=True) == json.dumps(general_metrics, sort_keys=True)


@pytest.mark.parametrize("rotor, takes, leaves", [
    ("paper", "pattern", "structure"), ("flywheel", "structure", "pattern")])
def test_a_drop_loads_only_the_entries_its_rotor_takes(rotor, takes, leaves):
    """A first drop compiles only its own entries: after an RK4 and an adaptive drop of the
    paper's rotor on the engine, a fresh process has loaded the pattern entries and not the
    general ones; after the flywheel's, the general ones and not the pattern entries (their
    paths, ``pattern-*`` and the general ones, each hold one integrator)."""
    import subprocess
    import sys
    script = (
        "import json, rotordrop as rd; from rotordrop import kernels as K\n"
        "for solver in ('rk4', 'adaptive'):\n"
        f"    rd.simulate(rotor={rotor!r}, control='none',"
        " duration=1e-4, solver=solver, rrd=False)\n"
        "print(json.dumps({name: len(getattr(K, name).signatures) for name in ("
        "'integrate_pattern_chunk', 'integrate_pattern_adaptive',"
        " 'integrate_structure_chunk', 'integrate_structure_adaptive')}))\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    loaded = json.loads(proc.stdout.splitlines()[-1])
    assert loaded == {f"integrate_{takes}_chunk": 1, f"integrate_{takes}_adaptive": 1,
                      f"integrate_{leaves}_chunk": 0, f"integrate_{leaves}_adaptive": 0}
