"""The magnetic actuator (eq. 14 with saturation, the current limit and loop), the pd law, the
outage and law sequences, checked against their closed forms, the linearised closed loop and
the scipy reference path."""

import math

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.stations import amb
from rotordrop.actuator import closed_loop_modes, coefficients, operating_current, pencil_modes
from rotordrop.params import prepare

MAGNETIC = dict(actuator="magnetic")


def eq14(p, x, i):
    """Eq. 14 written out again in numpy, independently of the kernel: (f, f_plus, f_minus)."""
    k = p.amb_capacity * p.amb_gap ** 2 / (4 * p.amb_i0 ** 2)
    f_plus = np.minimum(k * (p.amb_i0 + i) ** 2 / (p.amb_gap - x) ** 2, p.amb_capacity)
    f_minus = np.minimum(k * (p.amb_i0 - i) ** 2 / (p.amb_gap + x) ** 2, p.amb_capacity)
    return f_plus - f_minus, f_plus, f_minus


def test_linearisation_of_eq14_gives_ki_and_ks():
    p = rd.Params(**MAGNETIC)
    q = prepare(p)
    h_x, h_i = 1e-9, 1e-6
    k_i = (amb.magnet_pair_force(0.0, h_i, q) - amb.magnet_pair_force(0.0, -h_i, q)) / (2 * h_i)
    k_s = (amb.magnet_pair_force(h_x, 0.0, q) - amb.magnet_pair_force(-h_x, 0.0, q)) / (2 * h_x)
    assert k_i == pytest.approx(p.amb_capacity / p.amb_i0, rel=1e-6)  # F_sat / i0 = 72 N/A
    assert k_s == pytest.approx(p.amb_capacity / p.amb_gap, rel=1e-6)  # F_sat / s0 = 1.8e5 N/m
    # at the current that carries the weight, the stiffness grows by (i / i0)^2 (eq. 15 there)
    i_op = operating_current(p, "X")
    k_s_op = (amb.magnet_pair_force(h_x, i_op, q) - amb.magnet_pair_force(-h_x, i_op, q)) / (2 * h_x)
    assert k_s_op == pytest.approx(coefficients(p, i_op)[1], rel=1e-6)
    assert amb.magnet_pair_force(0.0, i_op, q) == pytest.approx(-(p.Md + p.Ms) * p.g, rel=1e-12)


@given(x=st.floats(-3.9e-4, 3.9e-4), i=st.floats(-1.0, 1.0),
       capacity=st.floats(10.0, 500.0), gap=st.floats(2.5e-4, 1e-3))
@example(x=0.0, i=1.0, capacity=72.0, gap=4e-4)  # full current at the centre: exactly F_sat
def test_eq14_is_odd_saturated_and_matches_its_formula(x, i, capacity, gap):
    x = min(max(x, -0.95 * gap), 0.95 * gap)
    p = rd.Params(**MAGNETIC, amb_capacity=capacity, amb_gap=gap)
    q = prepare(p)
    f = amb.magnet_pair_force(x, i, q)
    expected, f_plus, f_minus = eq14(p, x, i)
    assert f == pytest.approx(expected, rel=1e-12, abs=1e-12 * capacity)
    assert amb.magnet_pair_force(-x, -i, q) == pytest.approx(-f, rel=1e-12, abs=1e-12 * capacity)
    assert 0.0 <= f_plus <= capacity and 0.0 <= f_minus <= capacity
    assert abs(f) <= capacity * (1 + 1e-12)
    if x == 0.0 and i == 1.0:
        assert f == pytest.approx(capacity, rel=1e-12)


def test_current_command_inverts_the_linear_force_and_clips():
    p = rd.Params(**MAGNETIC)
    q = prepare(p)
    k_i, k_s = p.amb_capacity / p.amb_i0, p.amb_capacity / p.amb_gap
    i_cmd, clipped = amb.current_command(30.0, 1e-5, q)
    assert clipped == 0.0 and k_i * i_cmd + k_s * 1e-5 == pytest.approx(30.0, rel=1e-12)
    assert amb.current_command(1e4, 0.0, q) == (p.amb_i0, 1.0)
    assert amb.current_command(-1e4, 0.0, q) == (-p.amb_i0, 1.0)


@pytest.fixture(scope="module")
def levitated():
    """pd with the magnetic actuator, no unbalance, no outage, 2 um offset in Y: 0.3 s."""
    p = rd.Params(**MAGNETIC, ed=0.0, y0=2e-6)
    return p, rd.simulate(p, control="pd", duration=0.3, record_every=100, rrd=False)


def test_levitated_rotor_stays_at_the_centre_with_the_weight_carried(levitated):
    p, r = levitated
    m = r.metrics
    assert m["max_radial_force_N"] <= 0.0 and m["first_contact_s"] is None
    assert abs(r["Xs"].mean()) < 1e-6
    assert abs(r["Xs"][-1]) < 1e-7 and abs(r["Ys"][-1]) < 1e-8
    # the AMB carries the weight: i_x settles where k_i i = -(Md + Ms) g
    assert r["i_x"][-1] == pytest.approx(operating_current(p, "X"), rel=1e-4)
    assert r["fx"][-1] == pytest.approx(-(p.Md + p.Ms) * p.g, rel=1e-4)
    assert m["relevitated"] and m["relevitation_time_s"] == 0.0
    assert m["amb_saturated_fraction"] == 0.0


@pytest.mark.parametrize("axis, position, disk", [("Y", "Ys", "Yd"), ("X", "Xs", "Xd")])
def test_offset_decays_as_the_linearised_closed_loop_predicts(levitated, axis, position, disk):
    """The slowest mode identified from the run (matrix pencil on journal and disk) against the
    eigenvalues of the hand-derived 5-state model of that axis: frequency and damping ratio
    within 5 % (Y: 47.2 Hz and 0.355; X, which carries the weight, has more negative
    stiffness)."""
    p, r = levitated
    signals = np.vstack([r[position] - r[position][-1], r[disk] - r[disk][-1]])
    found = pencil_modes(r.time, signals, order=5)[0]
    predicted = closed_loop_modes(p, axis)[0]
    assert found.frequency_hz == pytest.approx(predicted.frequency_hz, rel=0.05)
    assert found.damping_ratio == pytest.approx(predicted.damping_ratio, rel=0.05)
    if axis == "Y":
        assert predicted.frequency_hz == pytest.approx(47.2, abs=0.1)
        assert predicted.damping_ratio == pytest.approx(0.355, abs=0.001)


def test_paper_amb_cannot_hold_the_table1_rotor_at_speed():
    """docs/model.md: the G30 unbalance sends ~120 N through the shaft, above 72 N."""
    r = rd.simulate(rd.Params(**MAGNETIC), control="pd", duration=0.3, rrd=False)
    assert not r.metrics["relevitated"]
    assert r.metrics["first_contact_s"] is not None
    assert r.metrics["amb_saturated_fraction"] > 0.5
    assert r.metrics["max_control_current_A"] == pytest.approx(1.0, abs=1e-9)  # |i| <= i0


def test_outage_gives_free_fall_then_the_law_starts_from_zero_current():
    p = rd.Params(**MAGNETIC, amb_off_s=0.05, amb_capacity=150.0, ed=0.0)
    r = rd.simulate(p, control="pd", duration=0.1, record_every=1, rrd=False)
    off = r.time < 0.05
    assert np.all(r["fx"][off] == 0.0) and np.all(r["i_x"][off] == 0.0)
    assert np.all(r["law"][off] == K.LAW_OFF) and np.all(r["law"][~off] == K.CONTROL_PD)
    # before the first contact the journal falls as a free body: sqrt(2 c / g)
    assert r.metrics["first_contact_s"] == pytest.approx(math.sqrt(2 * p.clearance / p.g),
                                                         rel=1e-3)
    assert np.any(r["i_x"][~off] != 0.0)


def test_fixed_switch_runs_each_law_on_its_side():
    r = rd.simulate(rd.Params(**MAGNETIC, amb_capacity=150.0), control="velocity", force=40.0,
                    then="pd", switch_at=0.02, duration=0.04, record_every=10, rrd=False)
    before = r.time < 0.02
    assert np.all(r["law"][before] == K.CONTROL_VELOCITY)
    assert np.all(r["law"][~before] == K.CONTROL_PD)
    assert r.metrics["switch_time_s"] == 0.02
    assert r.metrics["then"] == "pd" and r.metrics["switch_at"] == 0.02


def test_auto_switch_waits_for_the_journal_to_stay_low():
    p = rd.Params(**MAGNETIC, amb_capacity=150.0, ed=0.0, amb_off_s=0.02)
    r = rd.simulate(p, control="velocity", force=40.0, then="pd", switch_at="auto",
                    duration=0.5, record_every=10, rrd=False)
    t_switch = r.metrics["switch_time_s"]
    assert t_switch is not None and t_switch >= p.amb_off_s + p.switch_hold_s
    window = (r.time >= t_switch - p.switch_hold_s) & (r.time < t_switch)
    assert np.all(r["Xs"][window] > 0.0)
    assert np.all(r["law"][r.time >= t_switch] == K.CONTROL_PD)
    assert r.metrics["relevitated"]


def test_energy_balance_closes_with_the_amb_work_booked():
    p = rd.Params(**MAGNETIC, amb_capacity=150.0, amb_off_s=0.02)
    r = rd.simulate(p, control="velocity", force=40.0, then="pd", switch_at=0.05,
                    duration=0.1, rrd=False)
    energy = r.metrics["energy"]
    assert abs(energy["external_work_J"]["amb_J"]) > 1e-3
    assert abs(energy["relative_residual"]) < 1e-6


def test_reference_path_integrates_the_same_recontrol():
    """An outage of 10 ms, the drop, and pd's catch: RK4 at 1 us against DOP853."""
    from rotordrop.reference import solve_reference
    p = rd.Params(**MAGNETIC, amb_capacity=150.0, amb_off_s=0.01, ed=0.0)
    r = rd.simulate(p, control="velocity", force=40.0, then="pd", switch_at=0.015,
                    duration=0.03, record_every=1, rrd=False)
    ref = solve_reference(p, "velocity", 40.0, 0.03, method="DOP853", rtol=1e-10, atol=1e-14,
                          then="pd", switch_at=0.015)
    assert ref.status == 0
    y = ref.sol(r.time)
    worst = np.max(np.hypot(r["Xs"] - ref.state("Xs", y), r["Ys"] - ref.state("Ys", y)))
    assert worst / p.clearance < 0.01
    assert np.max(np.abs(r["i_x"] - ref.state("amb.A.i_x", y))) < 1e-3 * p.amb_i0
    aux = ref.auxiliaries(y, r.time)
    assert np.max(np.abs(r["fx"] - aux[:, ref.station("amb.A"), K.A_FX])) \
        < 0.01 * p.amb_capacity


@given(capacity=st.floats(40.0, 300.0), off=st.floats(0.0, 0.01), ed=st.floats(0.0, 3e-5),
       law=st.sampled_from(("pd", "velocity", "whirl")), psi0=st.floats(0.0, 2 * math.pi))
@example(capacity=40.0, off=0.0, ed=3e-5, law="pd", psi0=0.0)  # saturated from the start
def test_delivered_force_never_exceeds_eq14(capacity, off, ed, law, psi0):
    p = rd.Params(**MAGNETIC, amb_capacity=capacity, amb_off_s=off, ed=ed, psi0=psi0)
    r = rd.simulate(p, control=law, force=40.0, duration=0.02, record_every=1, rrd=False)
    on = r["law"] != K.LAW_OFF
    for pos, cur, force in (("Xs", "i_x", "fx"), ("Ys", "i_y", "fy")):
        expected, _, _ = eq14(p, r[pos][on], r[cur][on])
        assert np.allclose(r[force][on], expected, rtol=1e-10, atol=1e-10 * capacity)
        assert np.all(np.abs(r[force]) <= capacity * (1 + 1e-12))
        assert np.all(np.abs(r[cur]) <= p.amb_i0 * (1 + 1e-12))
    assert r.metrics["max_amb_force_N"] <= math.sqrt(2) * capacity * (1 + 1e-12)


@pytest.mark.parametrize("changes, message", [
    (dict(amb_gap=2e-4), "parameter amb_gap=0.0002 is not allowed: the air gap must exceed"),
    (dict(amb_capacity=-1.0), "parameter amb_capacity=-1.0 is not allowed: it must be > 0"),
    (dict(amb_bandwidth_hz=0.0), "parameter amb_bandwidth_hz=0.0 is not allowed"),
    (dict(amb_off_s=float("nan")), "parameter amb_off_s=nan is not allowed: give a finite"),
    (dict(pd_P=-5.0), "parameter pd_P=-5.0 is not allowed: it must be >= 0"),
    (dict(actuator="piezo"), "parameter actuator='piezo' is not allowed: choose one of ideal"),
])
def test_bad_actuator_parameters_are_refused(changes, message):
    with pytest.raises(rd.ParameterError, match=message.replace("(", r"\(")):
        rd.Params(**changes)


@pytest.mark.parametrize("kwargs, message", [
    (dict(then="pd"), "then='pd' is not allowed without switch_at"),
    (dict(switch_at=0.3), "switch_at=0.3 is not allowed without then"),
    (dict(then="pid", switch_at=0.3), "then='pid' is not allowed: choose one of"),
    (dict(then="pd", switch_at=-1.0), "switch_at=-1.0 is not allowed: give a time >= 0"),
    (dict(then="pd", switch_at="soon"), "switch_at='soon' is not allowed"),
])
def test_bad_sequences_are_refused(kwargs, message):
    with pytest.raises(rd.ParameterError, match=message):
        rd.simulate(duration=0.001, rrd=False, **kwargs)


@pytest.mark.parametrize("duration, relevitated", [(0.1999, False), (0.2, True)])
def test_relevitation_needs_0_2_s_after_t_r(duration, relevitated):
    """A levitated rotor from t = 0 counts as re-levitated once 0.2 s of the run follow t_r = 0
    (the run's end, steps times dt, is rounded: 200000 x 1e-6 is below 0.2)."""
    r = rd.simulate(rd.Params(**MAGNETIC, ed=0.0), control="pd", duration=duration, rrd=False)
    assert r.metrics["relevitated"] is relevitated
    assert r.metrics["relevitation_time_s"] == (0.0 if relevitated else None)
