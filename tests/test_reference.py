"""The scipy reference path: every solve_ivp method on the same compiled right-hand side agrees
with RK4 on a smooth stretch, and its contact events agree with the kernel's first contact."""

import math
from pathlib import Path

import numpy as np
import pytest

import rotordrop as rd
from rotordrop.params import ParameterError
from rotordrop.reference import METHODS, solve_reference

STRETCH = 3e-3  # spinning, unbalanced, falling: no contact before 4.4 ms


@pytest.fixture(scope="module")
def rk4():
    return rd.simulate(control="none", duration=STRETCH, dt=1e-6, record_every=1, rrd=False)


@pytest.mark.parametrize("method", METHODS)
def test_every_method_agrees_with_rk4_on_a_smooth_stretch(rk4, method):
    ref = solve_reference(None, "none", 0.0, STRETCH, method=method, rtol=1e-10, atol=1e-15,
                          dense_output=True)
    assert ref.status == 0, ref.message
    y = ref.sol(rk4.time)
    gap = np.hypot(ref.state("Xs", y) - rk4["Xs"], ref.state("Ys", y) - rk4["Ys"]).max()
    assert gap < 1e-6 * rd.Params().clearance
    assert np.allclose(ref.state("psi_d_dot", y), rk4["psi_d_dot"], rtol=1e-9)


def test_contact_events_find_the_first_contact(tmp_path):
    rk4 = rd.simulate(control="velocity", force=40.0, duration=0.012, rrd=False)
    ref = solve_reference(None, "velocity", 40.0, 0.012, method="DOP853", rtol=1e-10,
                          atol=1e-14, events=True)
    assert ref.status == 0
    assert ref.contact_onsets[0] == pytest.approx(rk4.metrics["first_contact_s"], abs=1e-7)
    assert len(ref.separations) >= 1
    assert ref.separations[0] > ref.contact_onsets[0]
    assert math.isclose(ref.mean_radial_force_N, rk4.metrics["mean_radial_force_N"],
                        rel_tol=1e-3)


def test_unknown_method_is_refused():
    with pytest.raises(ParameterError, match="BDF2"):
        solve_reference(method="BDF2")


def test_verification_records_every_run_it_makes(tmp_path):
    from rerun.chunk import RrdReader

    from rotordrop.checks.verification import run_checks
    results = run_checks(rrd_dir=tmp_path, quick=True, log=lambda *_: None)
    audits = next(c["details"]["audits"] for c in results["checks"]
                  if c["id"] == "energy_balance")
    runs = audits + results["reference_runs"]
    assert {r["method"] for r in results["reference_runs"]} == {"DOP853"}
    assert len(results["reference_runs"]) == 4  # the order check and three first impacts
    for run in runs:
        assert run["rrd"] == str(tmp_path / f"{run['run']}.rrd")
        assert RrdReader(run["rrd"]).store() is not None, run["run"]  # closed properly
    assert len({r["rrd"] for r in runs}) == len(runs)  # no run overwrote another's recording


def test_checks_side_by_side_are_the_checks_one_after_the_other(tmp_path):
    """Checks run at once on two worker processes (``side_by_side``, as verify runs its single
    drops) give what they give one after the other here: the same figures and verdicts, the
    same runs audited and solved, in the jobs' order whichever finished first, each run
    recorded."""
    from functools import partial

    from rotordrop.checks import rotor_checks as R
    from rotordrop.checks.verification import Check, Runner, check_first_impacts, side_by_side
    jobs = [partial(check_first_impacts, control="velocity", force=40.0, duration=0.01),
            partial(R.check_rigid_symmetric, Check=Check, duration=0.05),
            partial(check_first_impacts, control="none", force=0.0, duration=0.005)]
    for folder in ("alone", "together"):
        (tmp_path / folder).mkdir()
    alone, together = Runner(tmp_path / "alone"), Runner(tmp_path / "together")
    expected = [job(alone) for job in jobs]
    outcomes = side_by_side(together, jobs, workers=2)
    assert len(outcomes) == len(jobs)
    for want, (got, wall_s) in zip(expected, outcomes):
        assert (got.id, got.figure, got.passed) == (want.id, want.figure, want.passed)
        assert wall_s > 0.0
    assert [(a["run"], a["relative_residual"]) for a in together.audits] == \
        [(a["run"], a["relative_residual"]) for a in alone.audits]
    assert [(r["run"], r["steps"]) for r in together.references] == \
        [(r["run"], r["steps"]) for r in alone.references]
    assert all(Path(a["rrd"]).parent == tmp_path / "together" for a in together.audits)
