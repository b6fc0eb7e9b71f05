"""The adaptive solver (Dormand-Prince 5(4)): order, contact events, metrics, chunking, options.

References: DOP853 at rtol 1e-13 on a smooth stretch; RK4 at small fixed steps through the first
impacts (where the drop is not yet chaotic); closed forms (the free fall to first contact, the
energy balance). The agreement over whole 5 s drops lives in ``nox -s verify``
(:mod:`rotordrop.checks.adaptive_checks`); here the runs are short.
"""

import math

import numpy as np
import pytest

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.params import ParameterError
from rotordrop.reference import solve_reference

ADAPTIVE = dict(solver="adaptive", rrd=False)
FIRST_IMPACTS = dict(control="velocity", force=40.0, duration=0.03, dt=1e-6, record_every=10)


def _journal_error(result, ref, clearance):
    """The journal's distance at the run's end from the reference's (``ref``, a
    :class:`~rotordrop.reference.Reference`), over the clearance."""
    return math.hypot(result["Xs"][-1] - ref.state("Xs")[-1],
                      result["Ys"][-1] - ref.state("Ys")[-1]) / clearance


def test_fifth_order_at_fixed_steps():
    """With tolerances so loose that max_step sets every step, the error of the smooth first
    2 ms (falling, spinning, unbalanced, no contact) falls as h^5."""
    p = rd.Params()
    ref = solve_reference(p, "none", 0.0, 2e-3, method="DOP853", rtol=1e-13, atol=1e-20,
                          dense_output=False)
    steps = (64e-6, 32e-6)
    errors = [_journal_error(rd.simulate(p, control="none", duration=2e-3, record_every=1,
                                         rtol=1e-2, atol=1e-3, max_step=h, **ADAPTIVE),
                             ref, p.clearance) for h in steps]
    order = math.log(errors[0] / errors[1]) / math.log(2.0)
    assert 4.7 < order < 5.3


def test_tighter_tolerance_gives_smaller_error():
    p = rd.Params()
    ref = solve_reference(p, "none", 0.0, 2e-3, method="DOP853", rtol=1e-13, atol=1e-20,
                          dense_output=False)
    loose, tight = (_journal_error(rd.simulate(p, control="none", duration=2e-3,
                                               record_every=1, rtol=r, atol=a, max_step=1e-3,
                                               **ADAPTIVE), ref, p.clearance)
                    for r, a in ((1e-4, 1e-7), (1e-8, 1e-11)))
    assert tight < loose / 100


@pytest.fixture(scope="module")
def first_impacts():
    """The first 30 ms of the velocity-damped drop: adaptive, and RK4 at 0.25 us."""
    return (rd.simulate(**FIRST_IMPACTS, **ADAPTIVE),
            rd.simulate(**{**FIRST_IMPACTS, "dt": 2.5e-7, "record_every": 40}, rrd=False))


def test_every_contact_entry_and_exit_lands_on_the_ring(first_impacts):
    adaptive, _ = first_impacts
    m = adaptive.metrics
    assert m["contact_events"] >= 2 * m["contact_onsets"] - 1
    assert m["unlanded_events"] == 0
    assert 0 < m["max_landing_delta_m"] <= 1e-10


def test_first_impacts_match_a_fine_rk4(first_impacts):
    """Before the drop turns chaotic: first contact, the first impact's peak (refined between
    steps on the dense output) and the impacts' count. The peaks get 0.3 %: RK4's own first
    peak moves by 0.08 % between 1, 0.25 and 0.125 us (1127.3, 1128.3, 1127.8 N), and the
    adaptive solver at its default tolerances gives 1126.1 N (1128.1 N at rtol 1e-9)."""
    adaptive, fine = first_impacts
    a, f = adaptive.metrics, fine.metrics
    assert a["first_contact_s"] == pytest.approx(f["first_contact_s"], abs=1e-8)
    assert a["impacts"] == f["impacts"]
    assert adaptive.impacts[0][K.IMP_PEAK] == pytest.approx(fine.impacts[0][K.IMP_PEAK],
                                                              rel=3e-3)
    assert a["max_radial_force_N"] == pytest.approx(f["max_radial_force_N"], rel=3e-3)
    assert a["mean_radial_force_N"] == pytest.approx(f["mean_radial_force_N"], rel=1e-3)


def test_first_contact_after_the_free_fall():
    """From the centre at rest without spin or unbalance, the journal falls freely (the shaft
    carries the disk along) until it meets the ring: t = sqrt(2 c / g) to the ring's sag."""
    p = rd.Params(omega0=0.0, ed=0.0)
    m = rd.simulate(p, control="none", duration=0.01, **ADAPTIVE).metrics
    t_fall = math.sqrt(2 * p.clearance / p.g)
    assert m["first_contact_s"] == pytest.approx(t_fall, rel=0.02)


def test_recording_on_rk4s_grid(first_impacts):
    adaptive, _ = first_impacts
    rows = round(FIRST_IMPACTS["duration"] / FIRST_IMPACTS["dt"]) // 10 + 1
    assert adaptive.records.shape == (rows, len(adaptive.names))
    assert np.allclose(adaptive.time, np.arange(rows) * 1e-5, rtol=0, atol=1e-15)
    # each row's auxiliary values belong to its state: N > 0 only in contact
    assert np.all(adaptive["N"][adaptive["delta"] <= 0] == 0)


def test_energy_balance_closes():
    m = rd.simulate(control="whirl", force=40.0, duration=0.1, **ADAPTIVE).metrics
    assert abs(m["energy"]["relative_residual"]) < 1e-6


@pytest.mark.parametrize("chunk_steps", [997, 20_000])
def test_chunking_does_not_change_the_run(first_impacts, chunk_steps):
    adaptive, _ = first_impacts
    again = rd.simulate(**FIRST_IMPACTS, **ADAPTIVE, chunk_steps=chunk_steps)
    assert np.array_equal(again.records, adaptive.records)
    assert np.array_equal(again.windows, adaptive.windows)
    drop = ("wall_s", "ns_per_step")
    assert ({k: v for k, v in again.metrics.items() if k not in drop}
            == {k: v for k, v in adaptive.metrics.items() if k not in drop})


def test_counts_are_times(first_impacts):
    """The weighted counts make the contact fraction a fraction of time, as RK4's."""
    adaptive, fine = first_impacts
    assert adaptive.metrics["contact_fraction"] == pytest.approx(
        fine.metrics["contact_fraction"], abs=0.01)
    assert adaptive.windows.reshape(-1, K.NWIN)[:, K.WIN_STEPS].sum() == pytest.approx(
        FIRST_IMPACTS["duration"] / FIRST_IMPACTS["dt"], rel=1e-9)


def test_json_keys(first_impacts):
    adaptive, fine = first_impacts
    for m in (adaptive.metrics, fine.metrics):
        for key in ("rhs_evaluations", "rejected_steps", "min_step_s", "max_step_s", "solver"):
            assert key in m
    assert fine.metrics["rhs_evaluations"] == 4 * fine.metrics["steps"] + 1
    assert fine.metrics["min_step_s"] == fine.metrics["max_step_s"] == 2.5e-7
    a = adaptive.metrics
    assert a["solver"] == "adaptive" and a["rtol"] == 1e-7 and a["atol"] == 1e-10
    assert a["min_step_s"] <= a["max_step_s"] <= 1e-4
    assert a["rhs_evaluations"] >= 6 * (a["steps"] + a["rejected_steps"])


def test_stick_treatment_keeps_the_slow_motion():
    """An uncontrolled whirl (sticking at 1-1.6 kN): with and without the stick treatment the
    same mean force, and many fewer steps with it."""
    runs = [rd.simulate(control="none", duration=0.3, stick_tau=tau, **ADAPTIVE).metrics
            for tau in (0.0, 1e-5)]
    off, on = runs
    assert on["mean_radial_force_N"] == pytest.approx(off["mean_radial_force_N"], rel=1e-3)
    assert on["response_form"] == off["response_form"] == "backward_whirl"
    assert off["steps"] > 5 * on["steps"]


def test_stick_slope_matches_the_friction_law():
    """friction_slope is d mu / d u of friction_coefficient, for both laws."""
    for law in ("coulomb", "stribeck"):
        q = rd.params.prepare(rd.Params(friction_law=law))
        for u in (-3e-3, -5e-4, 1e-5, 7e-4, 2e-3, 0.05):
            h = 1e-9
            numeric = (K.friction_coefficient(u + h, q) - K.friction_coefficient(u - h, q)) / (
                2 * h)
            assert K.friction_slope(u, q) == pytest.approx(numeric, rel=1e-5, abs=1e-6)


def test_rk4_is_the_default_and_unchanged_by_the_option():
    a = rd.simulate(duration=0.01, rrd=False)
    b = rd.simulate(duration=0.01, rrd=False, solver="rk4")
    assert a.metrics["solver"] == "rk4"
    assert np.array_equal(a.records, b.records)


@pytest.mark.parametrize("kwargs, message", [
    (dict(solver="rk4", rtol=1e-6), "rtol=1e-06 is not allowed with solver=rk4"),
    (dict(solver="bdf"), "solver='bdf' is not allowed"),
    (dict(solver="adaptive", rtol=0.5), "rtol=0.5 is not allowed"),
    (dict(solver="adaptive", atol=0.0), "atol=0.0 is not allowed"),
    (dict(solver="adaptive", max_step=-1e-4), "max_step=-0.0001 is not allowed"),
    (dict(solver="adaptive", stick_tau=float("nan")), "stick_tau=nan is not allowed"),
])
def test_bad_options_are_refused(kwargs, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(")):
        rd.simulate(duration=0.01, rrd=False, **kwargs)


def test_adaptive_needs_no_rk4_stability():
    """A stiff contact that RK4 refuses at 1 us runs adaptively."""
    stiff = rd.Params(Kc=5e12)
    with pytest.raises(ParameterError, match="RK4 is stable only"):
        rd.simulate(stiff, duration=0.01, rrd=False)
    m = rd.simulate(stiff, duration=0.01, **ADAPTIVE).metrics
    assert m["status"] == "ok" and m["min_step_s"] < 1e-6


def test_sweep_case_carries_the_solver_only_when_adaptive(tmp_path):
    from rotordrop.solvers import solver_options
    from rotordrop.studies.sweeps import make_case
    assert "solver" not in make_case("velocity", 40.0)
    case = make_case("velocity", 40.0, solver=solver_options("adaptive", rtol=1e-6))
    assert case["solver"]["solver"] == "adaptive" and case["solver"]["rtol"] == 1e-6
    out = rd.sweep(controls=("velocity",), grid=[("force", [20.0, 40.0])], duration=0.02,
                   out=tmp_path / "s", rrd=False, workers=1, threshold=False,
                   solver="adaptive")
    assert [r["solver"] for r in out["rows"]] == ["adaptive", "adaptive"]


def test_recontrol_sequence_matches_rk4():
    """A 150 N magnet, a 0.5 s outage, velocity damping, then pd from the automatic switch: the
    same switch, re-levitation, peak force and AMB force as RK4 at 1 us (the sequence runs
    through the law changes, which the adaptive steps land on)."""
    p = rd.Params(actuator="magnetic", amb_capacity=150.0, amb_off_s=0.5)
    rk4, adaptive = (rd.simulate(p, control="velocity", force=150.0, then="pd",
                                 switch_at="auto", duration=1.0, rrd=False, solver=s).metrics
                     for s in ("rk4", "adaptive"))
    assert rk4["relevitated"] and adaptive["relevitated"]
    assert adaptive["switch_time_s"] == pytest.approx(rk4["switch_time_s"], abs=1e-3)
    assert adaptive["relevitation_time_s"] == pytest.approx(rk4["relevitation_time_s"],
                                                            abs=1e-3)
    assert adaptive["max_radial_force_N"] == pytest.approx(rk4["max_radial_force_N"], rel=0.01)
    assert adaptive["max_amb_force_N"] == pytest.approx(rk4["max_amb_force_N"], rel=0.01)
    assert abs(adaptive["energy"]["relative_residual"]) < 1e-6
