"""Property tests (hypothesis) over random drop conditions within documented physical ranges.

The strategies draw Table 1 rotors with the drop conditions varied: spin 0-1500 rad/s, unbalance
0-100 um at any phase, friction 0.05-0.5 (static up to 0.3 above dynamic), support, ring and
contact damping, contact stiffness 1e8-2e9 N/m, any control law at 0-80 N, an initial offset up to
half the clearance and an initial velocity up to 0.05 m/s. Each run lasts 20 ms at 1 us: the
first impacts, where the forces are largest. Failures that hypothesis shrank are pinned with
@example.
"""

import math

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.recording import energy_rows

DURATION = 0.02
CONTROLS = ("none", "velocity", "whirl")


@st.composite
def drop_conditions(draw, power_free=False, zero_gravity=False):
    """(Params, control, force) of a random drop. ``power_free``: no unbalance and no load
    torque, so that only the dissipative AMB laws can do work. ``zero_gravity``: g = 0."""
    clearance = rd.Params().clearance
    mu_d = draw(st.floats(0.05, 0.5))
    radius = draw(st.floats(0.0, 0.5)) * clearance
    angle = draw(st.floats(0.0, 2 * math.pi))
    damping = draw(st.floats(0.0, 500.0))
    params = rd.Params(
        omega0=draw(st.floats(0.0, 1500.0)),
        ed=0.0 if power_free else draw(st.floats(0.0, 1e-4)),
        Td=0.0 if power_free else rd.Params().Td,
        psi0=draw(st.floats(0.0, 2 * math.pi)),
        mu_d=mu_d, mu_s=mu_d + draw(st.floats(0.0, 0.3)),
        Chx=damping, Chy=damping,
        Cb=draw(st.floats(0.0, 500.0)), Cc=draw(st.floats(0.0, 5000.0)),
        Kc=draw(st.floats(1e8, 2e9)),
        x0=radius * math.cos(angle), y0=radius * math.sin(angle),
        vx0=draw(st.floats(-0.05, 0.05)), vy0=draw(st.floats(-0.05, 0.05)),
        g=0.0 if zero_gravity else 9.81,
    )
    control = draw(st.sampled_from(CONTROLS))
    force = draw(st.floats(0.0, 80.0))
    return params, control, force


def run(params, control, force, **kwargs):
    return rd.simulate(params, control=control, force=force, duration=DURATION, dt=1e-6,
                       record_every=kwargs.pop("record_every", 10), rrd=False, **kwargs)


def run_adaptive(params, control, force, **kwargs):
    """The same drop with the adaptive solver at its defaults (dt the recording's unit)."""
    return run(params, control, force, solver="adaptive", **kwargs)


def residual_bound(result):
    """The energy balance's tolerance: 1e-3 of the drop's energy budget (what flowed, the
    initial kinetic energy and the weight over the clearance). The contact force is continuous
    at onset but its slope is not, so RK4 is locally second order there, and a rotor that
    bounces without damping (Cb = Cc = Chx = 0) accumulates that error without any energy
    flowing: the worst hypothesis found is 1.0e-4 of the budget at 1 us, shrinking as dt^2.3
    (1.3e-6 J at 1 us, 2.5e-7 J at 0.5 us, 2.4e-8 J at 0.25 us). The paper's damped cases close
    to 1e-9 of the energy that flowed (verification/results.json)."""
    p = result.params
    energy = result.metrics["energy"]
    kinetic = sum(v for k, v in energy["initial_J"].items() if k.startswith("kinetic"))
    budget = energy["flow_J"] + kinetic + (p.Md + p.Ms) * p.g * p.clearance
    return 1e-3 * budget


def assert_energy_never_increases(result):
    energy = energy_rows(result, result.records).sum(axis=1)
    scale = np.abs(energy_rows(result, result.records)).sum(axis=1).max()
    tolerance = 10 * abs(result.metrics["energy"]["residual_J"]) + 1e-12 * scale
    assert np.max(np.diff(energy)) <= tolerance
    assert energy[-1] <= energy[0] + tolerance


def assert_penetration_within_the_energy_that_entered(params, metrics):
    kinetic = sum(v for k, v in metrics["energy"]["initial_J"].items()
                  if k.startswith("kinetic"))
    # gravity can release at most the weight over the clearance plus the deflections (< c)
    fall = (params.Md + params.Ms) * params.g * 2 * params.clearance
    work_in = sum(max(0.0, v) for v in metrics["energy"]["external_work_J"].values())
    e_in = kinetic + fall + work_in
    assert metrics["max_penetration_m"] <= math.sqrt(2 * e_in / params.Kc)


@given(drop_conditions(power_free=True))
def test_mechanical_energy_never_increases_without_power(case):
    assert_energy_never_increases(run(*case))


@given(drop_conditions())
@example((rd.Params(Kc=296265270.0, Cb=0.0, Cc=0.0, Chx=0.0, Chy=0.0, ed=0.0, omega0=0.0,
                    mu_d=0.5, mu_s=0.5), "none", 0.0))
@example((rd.Params(Kc=978001011.0, Cb=0.0, Cc=1.0, Chx=0.0, Chy=0.0, ed=0.0, omega0=0.0,
                    mu_d=0.125, mu_s=0.125), "none", 0.0))  # the worst undamped bounce found
@example((rd.Params(Kc=246218753.0, Cb=0.0, Cc=0.0, Chx=0.0, Chy=0.0, ed=0.0, omega0=0.0,
                    mu_d=0.5, mu_s=0.5, x0=6.753778823351706e-06, y0=1.0518387310098642e-05),
          "none", 0.0))  # sticks under N > 1000 N: the friction chatters, and the run warns
def test_energy_balance_closes_or_the_run_says_why(case):
    """The balance closes to 1e-3 of the budget, or the run counted the steps where its
    friction was beyond RK4's stability limit (and warned): there the error is the step's."""
    result = run(*case)
    energy = result.metrics["energy"]
    if abs(energy["residual_J"]) > residual_bound(result) + 1e-12:
        assert result.metrics["friction_chatter_steps"] > 0
        assert any("stability limit of the friction law" in w
                   for w in result.metrics["warnings"])
        assert result.metrics["integration_warned"]


@given(drop_conditions())
def test_penetration_within_the_energy_that_entered(case):
    assert_penetration_within_the_energy_that_entered(case[0], run(*case).metrics)


@given(drop_conditions())
@example((rd.Params(), "none", 0.0))
def test_penetration_under_5_percent_of_clearance_with_table_1(case):
    """Table 1's rotor (stiffness, damping, unbalance) dropped at up to the paper's 1000 rad/s,
    any phase, friction, control, offset and velocity. Outside that envelope the bound is not
    a property: an undamped contact (Cb = Cc = Chx = 0) with 85 um of unbalance at 875 rad/s
    reaches 10.6 um (hypothesis found it), and Table 1 with 100 um at 1500 rad/s 15.2 um."""
    drawn, control, force = case
    table_1 = rd.Params()
    params = table_1.replace(omega0=min(drawn.omega0, 1000.0), psi0=drawn.psi0,
                             mu_d=drawn.mu_d, mu_s=drawn.mu_s, x0=drawn.x0, y0=drawn.y0,
                             vx0=drawn.vx0, vy0=drawn.vy0)
    result = run(params, control, force)
    assert result.metrics["max_penetration_m"] < 0.05 * params.clearance


@given(drop_conditions())
def test_contact_force_and_friction_laws_at_every_step(case):
    result = run(*case)
    inv = result.metrics["invariants"]
    mu_s = case[0].mu_s
    if inv["min_N_in_contact_N"] is not None:
        assert inv["min_N_in_contact_N"] >= 0.0                      # N >= 0
        assert inv["max_friction_excess_N"] <= 1e-9 * mu_s * max(1.0, result.metrics[
            "max_radial_force_N"])                                    # |F_mu| <= mu_s N
        assert inv["min_friction_power_W"] >= 0.0                    # friction opposes slip
    assert inv["max_N_out_of_contact_N"] == 0.0                      # N = 0 when delta <= 0


def _rotate(x, y, angle):
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y


@given(drop_conditions(zero_gravity=True), st.floats(0.0, 2 * math.pi))
def test_rotating_the_initial_state_rotates_the_trajectory(case, angle):
    params, control, force = case
    x0, y0 = _rotate(params.x0, params.y0, angle)
    vx0, vy0 = _rotate(params.vx0, params.vy0, angle)
    turned = params.replace(x0=x0, y0=y0, vx0=vx0, vy0=vy0, psi0=params.psi0 + angle)
    a = run(params, control, force, record_every=100)
    b = run(turned, control, force, record_every=100)
    # The drop is chaotic after its first impact: rounding differences between the two runs
    # (1e-24 m at the start) grow by orders of magnitude at each violent impact (hypothesis
    # found 84 kN undamped impacts taking them from 7e-13 m to 2e-8 m). Compare through the
    # end of the first impact, where they are still at rounding level.
    end = a.impacts[0][K.IMP_T_END] if len(a.impacts) else DURATION
    upto = a.time <= end
    xs, ys = _rotate(a["Xs"][upto], a["Ys"][upto], angle)
    assert np.max(np.hypot(xs - b["Xs"][upto], ys - b["Ys"][upto])) < 1e-6 * params.clearance
    if len(a.impacts):
        assert math.isclose(a.impacts[0][K.IMP_PEAK], b.impacts[0][K.IMP_PEAK], rel_tol=1e-6)


@given(drop_conditions())
def test_same_inputs_give_bit_identical_metrics(case):
    a = run(*case)
    b = run(*case)
    assert np.array_equal(a.records, b.records)
    for key in ("max_radial_force_N", "mean_radial_force_N", "max_penetration_m", "energy",
                "forms", "backward_whirl_revolutions", "invariants"):
        assert a.metrics[key] == b.metrics[key]


# --- the adaptive solver: the same properties ------------------------------------------------
# Not the rotation test: the adaptive solver's error norm weighs X and Y by their own magnitudes,
# so a rotated drop takes other steps and the two agree to the tolerance (1e-10 m), not to
# rounding.

@given(drop_conditions(power_free=True))
def test_adaptive_mechanical_energy_never_increases_without_power(case):
    assert_energy_never_increases(run_adaptive(*case))


@given(drop_conditions())
@example((rd.Params(Kc=246218753.0, Cb=0.0, Cc=0.0, Chx=0.0, Chy=0.0, ed=0.0, omega0=0.0,
                    mu_d=0.5, mu_s=0.5, x0=6.753778823351706e-06, y0=1.0518387310098642e-05),
          "none", 0.0))  # sticks under N > 1000 N, where RK4 at 1 us chatters
def test_adaptive_energy_balance_closes(case):
    """No step of the adaptive solver is beyond its stability (error control), so its balance
    closes without the exception that RK4's chatter needs."""
    result = run_adaptive(*case)
    assert abs(result.metrics["energy"]["residual_J"]) <= residual_bound(result) + 1e-12


@given(drop_conditions())
def test_adaptive_penetration_within_the_energy_that_entered(case):
    assert_penetration_within_the_energy_that_entered(case[0], run_adaptive(*case).metrics)


@given(drop_conditions())
def test_adaptive_contact_and_friction_laws_and_landings(case):
    """N >= 0 in contact and 0 outside, |F_mu| <= mu_s N, every contact entry and exit landed
    within 1e-10 m. Friction power: the stick treatment takes the force at the slip that the
    implicit step predicts, which can point against the slip that is while it relaxes; it acts
    only on the Coulomb ramp (|u| <= v_eps) and is clamped to mu_s N, so the power it can feed
    back is at most mu_s N v_eps (and the energy audit books it)."""
    result = run_adaptive(*case)
    m = result.metrics
    inv = m["invariants"]
    mu_s = case[0].mu_s
    if inv["min_N_in_contact_N"] is not None:
        assert inv["min_N_in_contact_N"] >= 0.0
        assert inv["max_friction_excess_N"] <= 1e-9 * mu_s * max(1.0, m["max_radial_force_N"])
        assert inv["min_friction_power_W"] >= -mu_s * m["max_radial_force_N"] * case[0].v_eps
    assert inv["max_N_out_of_contact_N"] == 0.0
    assert m["unlanded_events"] == 0
    assert m["max_landing_delta_m"] <= 1e-10


@given(drop_conditions())
def test_adaptive_same_inputs_give_bit_identical_runs(case):
    a = run_adaptive(*case)
    b = run_adaptive(*case)
    assert np.array_equal(a.records, b.records)
    for key in ("max_radial_force_N", "mean_radial_force_N", "energy", "forms",
                "rhs_evaluations", "rejected_steps", "invariants"):
        assert a.metrics[key] == b.metrics[key]
