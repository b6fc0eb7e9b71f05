"""The engine's RK4 on the paper's rotor against the plain
transcription of docs/model.md's eleven equations (verification/plain_transcription.py),
written separately from rotordrop.kernels: the same steps of the same equations must give the
same motion through the first impacts, whatever the kernel's factoring (precomputed inverses,
the disk angle's series, the stick and actuator plumbing, the engine's structure and
stations)."""

import sys
from pathlib import Path

import numpy as np
import pytest

import rotordrop as rd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import plain_transcription as plain  # noqa: E402


def _kernel_rows(control, duration, params=None):
    """time, the transcription's 22 states and N at the recorded rows, read by their names
    (the 11-DOF layout's bare names of the paper's stations)."""
    result = rd.simulate(params, control=control, force=40.0, duration=duration, dt=1e-6,
                         record_every=10, rrd=False)
    return np.column_stack([result.time] + [result[name] for name in plain.STATE_NAMES]
                           + [result["N"]])


@pytest.mark.parametrize("control", ["none", "velocity", "whirl"])
def test_the_kernel_is_the_plain_transcription_through_the_first_impacts(control):
    # 20 ms: the fall (first contact at sqrt(2 c / g) = 6.4 ms) and the first impacts
    ours = _kernel_rows(control, 0.02)
    drop = plain.run(control, 40.0, 0.02, 1e-6, 10)
    theirs = drop.rows
    assert ours.shape == theirs.shape
    assert np.array_equal(ours[:, 0], theirs[:, 0])
    assert theirs[:, 23].max() > 100.0, "the stretch must reach the impacts"
    # two orderings of the same floating-point arithmetic: rounding, grown by the impacts,
    # must stay far below anything physical (a nanometre is 5e-6 of the clearance)
    position = np.abs(ours[:, 1:12] - theirs[:, 1:12])
    for i in (0, 1, 3, 4, 6, 7, 9, 10):  # the translations
        assert position[:, i].max() < 1e-9, plain.STATE_NAMES[i]
    for i in (2, 5, 8):  # the angles (rad)
        assert position[:, i].max() < 1e-9 * (1.0 + np.abs(theirs[:, 1 + i]).max())
    force = np.abs(ours[:, 23] - theirs[:, 23])
    assert force.max() < 1e-6 * theirs[:, 23].max()
    # the mean radial force: the kernels' metric against the transcription's mean over its steps
    mean = rd.simulate(control=control, force=40.0, duration=0.02, dt=1e-6, record_every=1000,
                       rrd=False).metrics["mean_radial_force_N"]
    assert mean == pytest.approx(drop.mean_N, rel=1e-6)
    assert drop.mean_N > 1.0


def test_a_changed_friction_parts_them():
    """The comparison can fail: the transcription with a sliding friction 1 % larger leaves the
    kernel by far more than the bounds above within the first impacts."""
    ours = _kernel_rows("none", 0.02)
    c = plain.constants()
    c[plain.CONSTANTS.index("mu_d")] *= 1.01
    out = np.empty((2001, 24))
    rows, _ = plain.integrate(plain.initial_state(), c, 0, 0.0, 1e-6, 20000, 10, out)
    assert rows == ours.shape[0]
    assert np.abs(ours[:, [4, 5, 7, 8]] - out[:, [4, 5, 7, 8]]).max() > 1e-7


def test_it_refuses_what_it_does_not_transcribe():
    with pytest.raises(ValueError, match="friction_law"):
        plain.constants(rd.Params(friction_law="stribeck"))
    with pytest.raises(ValueError, match="control='pd'"):
        plain.run("pd", duration=1e-5)


def test_the_laws_move_the_journal_within_the_compared_stretch():
    """Each law's force moves the transcription's journal by far more than the bounds the
    kernels are held to above (1e-9 m) within those 20 ms: the comparison sees the laws."""
    rows = {c: plain.run(c, 40.0, 0.02, 1e-6, 10)[0] for c in plain.CONTROLS}
    for control in ("velocity", "whirl"):
        assert np.abs(rows[control][:, [4, 5]] - rows["none"][:, [4, 5]]).max() > 1e-6
    assert np.abs(rows["whirl"][:, [4, 5]] - rows["velocity"][:, [4, 5]]).max() > 1e-6


def test_the_mean_force_is_the_impulse_over_the_duration():
    """The transcription's mean_N: the integral of N over time over the duration, which the
    trapezoid rule over its rows at every step approaches to O(dt^2) where N is smooth (the
    impacts are resolved at 1 us: within 1e-3 here)."""
    drop = plain.run("velocity", 40.0, 0.02, 1e-6, 1)
    t, n = drop.rows[:, 0], drop.rows[:, 23]
    assert drop.mean_N == pytest.approx(np.trapezoid(n, t) / t[-1], rel=1e-3)
