"""Validation against closed-form physics: a pure gravity drop and its resting state.

With no spin and no unbalance (omega0 = 0, ed = 0) and no damping to ground on the disk (Cd = 0,
so that nothing slows the free fall), rotor and journal fall freely and first touch the ring at
t = sqrt(2 c / g). At rest the journal carries the whole weight (Md + Ms) g (D1): the contact is
compressed by N / Kc, the inner ring displaced by N / Kb + N / Khx and the housing by N / Khx,
and the shaft spring by Md g / Ks. Every spring's sign is checked by one run.
"""

import math

import pytest

import rotordrop as rd


@pytest.fixture(scope="module")
def gravity_drop():
    params = rd.Params(omega0=0.0, ed=0.0, Cd=0.0)
    return params, rd.simulate(params, control="none", duration=2.0, dt=1e-6, record_every=1000,
                               rrd=False)


def test_first_contact_at_free_fall_time(gravity_drop):
    params, result = gravity_drop
    expected = math.sqrt(2.0 * params.clearance / params.g)
    assert abs(result.metrics["first_contact_s"] - expected) <= result.dt


@pytest.mark.parametrize("quantity", ["N", "delta", "Xb", "Xh", "Xs", "shaft"])
def test_rest_state(gravity_drop, quantity):
    p, result = gravity_drop
    load = (p.Md + p.Ms) * p.g
    expected = {
        "N": load,
        "delta": load / p.Kc,
        "Xb": load / p.Kb + load / p.Khx,
        "Xh": load / p.Khx,
        "Xs": p.clearance + load / p.Kc + load / p.Kb + load / p.Khx,
        "shaft": p.Md * p.g / p.Ks,
    }[quantity]
    if quantity == "shaft":
        measured = result["Xd"][-1] - result["Xs"][-1]
    else:
        measured = result[quantity][-1]
    assert measured == pytest.approx(expected, rel=1e-4)


def test_rest_is_at_the_bottom(gravity_drop):
    _, result = gravity_drop
    assert abs(result["Ys"][-1]) < 1e-12
    assert abs(result["Xs_dot"][-1]) < 1e-6
    assert result.metrics["response_form"] != "backward_whirl"


def test_mean_force_tends_to_the_weight():
    """The time average of N over a long rest is the weight: momentum balance."""
    p = rd.Params(omega0=0.0, ed=0.0)
    result = rd.simulate(p, control="none", duration=1.0, record_every=1000)
    assert result.metrics["mean_radial_force_N"] == pytest.approx((p.Md + p.Ms) * p.g, rel=0.02)
