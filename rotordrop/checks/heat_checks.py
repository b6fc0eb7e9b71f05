"""Verification of the touch-down bearing's heat and life (part of ``nox -s verify``;
:func:`rotordrop.checks.verification.run_checks` calls these; docs/model.md, "Heat and life").

- ``heat_conservation``: the heat put into each station's thermal network equals the friction
  dissipation that the energy audit books (sliding, rolling, the ring's rotational damping), to
  1e-9 relative, on the paper's rotor and on the two-plane flywheel; and each network's own
  balance (heat in = stored + lost to the ambient) closes to 1e-9.
- ``thermal_closed_forms``: an insulated lump rises by its heat over m c; one lump with a
  conductance to the ambient relaxes as exp(-t G / C); the flash temperature's stationary
  limit against the moving rectangular source integrated exactly (:func:`moving_rectangle_max`)
  and, between the limits, the integrators' per-step flash rise (the blend of the two limits,
  :func:`rotordrop.kernels.thermal.flash_rises`) against it (within 5 %).
- ``heat_over_every_step``: the same drops recorded every 1, 10, 100 and 1000 steps on each
  solver (the paper's rotor, velocity damping at 40 N, 0.5 s; the flywheel's two stations at 1
  and 1000, 0.1 s): the flash temperature within 0.5 K, Miner's sum within 0.5 %, the bulk
  temperatures within 0.05 K and the heat identical, since every figure is folded at every
  step, not read from the rows.
- ``thermal_growth``: ``thermal = on`` with no expansion is the run without feedback, row for
  row; with growth (40 times steel's expansion coefficient) the energy audit closes with the
  growth's work booked, and the clearance and the peak force change.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.integrate

from ..materials import STEEL  # the closed forms' contact: the model's steel

STEEL_K = STEEL.k                                     # W/(m K)
STEEL_KAPPA = STEEL.k / (STEEL.density * STEEL.c)     # m^2/s
HEATING = ("sliding_friction_J", "rolling_friction_J", "ring_rotation_damping_J")


def moving_rectangle_max(q, b, w, v, k, kappa):
    """The largest steady surface rise (K) along the centre line under a uniform flux ``q``
    (W/m^2) on a rectangle (2 ``b`` along the motion, ``w`` across, m) moving at ``v`` (m/s)
    over a half-space of conductivity ``k`` and diffusivity ``kappa``: the moving point source
    q dA / (2 pi k r) exp(-v (r - dx) / (2 kappa)) (Carslaw and Jaeger) integrated over the
    rectangle in polar coordinates about the field point, the radial integral exact
    (int_0^R exp(-beta r) dr, beta = v (1 + cos phi) / (2 kappa)), the angle by quadrature.
    An independent computation: it shares nothing with :mod:`rotordrop.thermal`."""
    def at(x):
        def radius(phi):
            c, s_ = math.cos(phi), math.sin(phi)
            out = math.inf
            if c > 1e-15:
                out = min(out, (b - x) / c)
            if c < -1e-15:
                out = min(out, (-b - x) / c)
            if s_ > 1e-15:
                out = min(out, (w / 2) / s_)
            if s_ < -1e-15:
                out = min(out, (-w / 2) / s_)
            return out

        def f(phi):
            r = radius(phi)
            beta = v * (1 + math.cos(phi)) / (2 * kappa)
            return r if beta * r < 1e-12 else -math.expm1(-beta * r) / beta
        corners = sorted(math.atan2(yy, xx - x) % (2 * math.pi)
                         for xx in (-b, b) for yy in (-w / 2, w / 2))
        value, _ = scipy.integrate.quad(f, 0.0, 2 * math.pi, points=corners, limit=400,
                                        epsabs=0.0, epsrel=1e-10)
        return q / (2 * math.pi * k) * value
    if v == 0:
        return at(0.0)
    xs = np.linspace(-b, b, 41)[1:-1]
    return max(at(float(x)) for x in xs)


def _conservation(result) -> list[dict]:
    dissipated = result.metrics["energy"]["dissipated_J"]
    rows = []
    for name, station in result.metrics["stations"].items():
        prefix = "" if result.is_paper else f"tdb.{name}."
        booked = sum(dissipated[prefix + key] for key in HEATING)
        balance = station["heat_balance"]
        rows.append({"run": result.name, "station": name, "booked_J": booked,
                     "into_network_J": balance["into_network_J"],
                     "relative_difference": abs(balance["into_network_J"] - booked) / booked,
                     "network_residual": abs(balance["residual_J"]) / balance["into_network_J"]})
    return rows


def check_heat_conservation(runner, Check):
    """The heat into each network against the audit's friction (module docstring)."""
    rows = []
    paper = runner.simulate("heat-paper-none", control="none", duration=0.5, dt=1e-6,
                            record_every=10, solver="adaptive")
    rows += _conservation(paper)
    flywheel = runner.simulate("heat-flywheel-none", rotor="flywheel", control="none",
                               duration=0.2, dt=1e-6, record_every=10, solver="adaptive")
    rows += _conservation(flywheel)
    worst = max(max(r["relative_difference"], r["network_residual"]) for r in rows)
    return Check("heat_conservation", "the heat into each touch-down bearing's thermal network "
                 "against the friction the energy audit books (paper 0.5 s, flywheel 0.2 s, "
                 "no control)", worst, "largest relative difference or network residual",
                 "<= 1e-9", bool(worst <= 1e-9), {"stations": rows})


RS_TEST = 0.02   # m: the journal radius of the steady contacts below (any would do)
LOAD_TEST = 500.0  # N


def _contact_row(b, w):
    """A parameter row (kernels' q layout) whose contact has half-width ``b`` (m) at
    LOAD_TEST, width ``w`` (m), steel, all the sliding heat into the journal."""
    from .. import kernels as K
    row = np.zeros(K.NQP)
    row[K.Q_RS] = RS_TEST
    row[K.Q_HEAT_HERTZ] = b * b / LOAD_TEST
    row[K.Q_HEAT_WIDTH] = w
    row[K.Q_HEAT_K] = STEEL_K
    row[K.Q_HEAT_KAPPA] = STEEL_KAPPA
    row[K.Q_HEAT_SHARE] = 1.0
    return row


def _step_flash(row, flux, b, w, v):
    """The journal's flash rise (K) that the integrators fold at a step
    (:func:`rotordrop.kernels.thermal.flash_rises`) for a steady contact of ``flux``
    (W/m^2) over 2 b x w swept at ``v`` (m/s): the friction power is the flux times the area."""
    from ..kernels.thermal import flash_rises
    slip = 1.0
    f_mu = flux * 2 * b * w / slip
    return flash_rises(LOAD_TEST, f_mu, slip, v / RS_TEST, 0.0, 0.0, 0.0, 0.0, 0.0, row)[0]


def check_thermal_closed_forms(Check):
    """The network and the flash temperature against closed forms (module docstring)."""
    from ..kernels.thermal import stationary_unit_rise
    from ..thermal import ThermalNetwork
    net = ThermalNetwork((10.0, 184.0, 460.0), 0.0, 0.0, 0.0, 293.15)
    heat = np.zeros((50, 3))
    heat[:, 1] = 2.0
    rise = net.run(heat, 0.01)["temperatures"][-1, 1] - 293.15
    insulated = abs(rise - 100.0 / 184.0) / (100.0 / 184.0)
    c, g = 10.0, 2.0
    net = ThermalNetwork((c, 1.0, 1.0), g, 0.0, 0.0, 300.0)
    out = net.run(np.zeros((40, 3)), 0.25, start=np.array([350.0, 300.0, 300.0]))
    t = 0.25 * np.arange(41)
    exact = 300 + 50 * np.exp(-t * g / c)
    relaxation = float(np.max(np.abs(out["temperatures"][:, 0] - exact) / (exact - 300)))
    q, b, w = 2e7, 1e-3, 0.013
    stationary = abs(q * stationary_unit_rise(b, w, STEEL_K)
                     / moving_rectangle_max(q, b, w, 0.0, STEEL_K, STEEL_KAPPA) - 1)
    step_wise = {}
    row = _contact_row(b, w)
    for peclet in (1e-4, 0.1, 1.0, 3.0, 30.0, 1000.0):
        v = peclet * 2 * STEEL_KAPPA / b
        exact = moving_rectangle_max(q, b, w, v, STEEL_K, STEEL_KAPPA)
        step_wise[str(peclet)] = float(_step_flash(row, q, b, w, v) / exact - 1)
    worst_exact = max(insulated, relaxation)
    worst_blend = max(abs(e) for e in step_wise.values())
    passed = worst_exact <= 1e-9 and stationary <= 1e-5 and worst_blend <= 0.05
    return Check("thermal_closed_forms", "the thermal network and the flash temperature "
                 "against closed forms and the moving source integrated exactly", worst_exact,
                 "largest relative error of the network's closed forms",
                 "network <= 1e-9; stationary flash rise <= 1e-5; the integrator's per-step "
                 "flash rise (the blend of the two limits) within 5 % of the moving source at "
                 "Peclet numbers 1e-4 to 1000", bool(passed),
                 {"insulated_lump": insulated, "relaxation": relaxation,
                  "stationary_flash": stationary, "step_wise_error_by_peclet": step_wise,
                  "contact": "b = 1 mm, w = 13 mm, steel"})


RECORDINGS = (1, 10, 100, 1000)


def _spread(runs: list[dict]) -> dict:
    """The largest differences between runs' heat figures, by station."""
    out = {"flash_K": 0.0, "l10_relative": 0.0, "bulk_K": 0.0, "heat_identical": True}
    first = runs[0]["stations"]
    for m in runs[1:]:
        for name, a in first.items():
            b = m["stations"][name]
            out["flash_K"] = max(out["flash_K"], abs(a["max_flash_temperature_K"]
                                                     - b["max_flash_temperature_K"]))
            out["l10_relative"] = max(out["l10_relative"], abs(
                b["l10_fraction"] / a["l10_fraction"] - 1.0))
            out["bulk_K"] = max(out["bulk_K"], *(abs(a[k] - b[k]) for k in (
                "max_journal_temperature_K", "max_ring_temperature_K")))
            out["heat_identical"] &= a["friction_heat_J"] == b["friction_heat_J"]
    return out


def check_heat_over_every_step(Check):
    """The heat figures against the recording's interval (module docstring)."""
    from ..simulation import simulate
    cases = {}
    for solver in ("rk4", "adaptive"):
        cases[f"paper-{solver}"] = [
            simulate(control="velocity", force=40.0, duration=0.5, dt=1e-6, record_every=k,
                     rrd=False, solver=solver).metrics for k in RECORDINGS]
    cases["flywheel-rk4"] = [simulate(rotor="flywheel", control="velocity", force=40.0,
                                      duration=0.1, dt=1e-6, record_every=k, rrd=False).metrics
                             for k in (1, 1000)]
    spreads = {name: _spread(runs) for name, runs in cases.items()}
    figures = {name: [{"record_every": m["record_every"], **{
        f"{station}.{key}": s[key] for station, s in m["stations"].items() for key in (
            "max_flash_temperature_K", "max_flash_temperature_time_s", "l10_fraction",
            "max_journal_temperature_K", "max_ring_temperature_K")}} for m in runs]
        for name, runs in cases.items()}
    worst_flash = max(s["flash_K"] for s in spreads.values())
    passed = all(s["flash_K"] <= 0.5 and s["l10_relative"] <= 5e-3 and s["bulk_K"] <= 0.05
                 and s["heat_identical"] for s in spreads.values())
    return Check("heat_over_every_step", "the heat and life folded at every step: the same "
                 "drops recorded every 1, 10, 100 and 1000 steps, RK4 and adaptive (paper "
                 "0.5 s, velocity 40 N; the flywheel's stations 0.1 s)", worst_flash,
                 "largest spread of the flash temperature (K)", "flash <= 0.5 K, l10_fraction "
                 "<= 0.5 %, bulk temperatures <= 0.05 K, heat identical", bool(passed),
                 {"spreads": spreads, "figures": figures})


def check_thermal_growth(runner, Check):
    """thermal = on against off (module docstring)."""
    from ..params import Params
    kwargs = dict(control="whirl", force=10.0, duration=0.05, dt=1e-6, record_every=10)
    off = runner.simulate("growth-nil-off", params=Params(alpha_thermal=0.0), **kwargs)
    on = runner.simulate("growth-nil-on", params=Params(alpha_thermal=0.0, thermal="on"),
                         **kwargs)
    identical = bool(np.array_equal(off.records, on.records))
    kwargs = dict(control="none", duration=0.1, dt=1e-6, record_every=10, solver="adaptive")
    grown_off = runner.simulate("growth-off", params=Params(alpha_thermal=5e-4), **kwargs)
    grown = runner.simulate("growth-on", params=Params(alpha_thermal=5e-4, thermal="on"),
                            **kwargs)
    energy = grown.metrics["energy"]
    residual = abs(energy["relative_residual"])
    closes = grown.metrics["min_clearance_m"] / grown.params.clearance
    passed = (identical and residual < 1e-6 and closes < 0.95
              and grown.metrics["max_radial_force_N"] != grown_off.metrics["max_radial_force_N"])
    return Check("thermal_growth", "thermal = on: no expansion gives the run without feedback; "
                 "with growth the energy audit closes", residual,
                 "energy residual with growth / energy that flowed",
                 "< 1e-6; no expansion row for row the run without feedback; the clearance "
                 "closes and the peak force changes", bool(passed),
                 {"no_expansion_identical": identical,
                  "growth_work_J": energy["external_work_J"]["thermal_growth_J"],
                  "least_clearance_over_clearance": closes,
                  "max_radial_force_off_N": grown_off.metrics["max_radial_force_N"],
                  "max_radial_force_on_N": grown.metrics["max_radial_force_N"],
                  "alpha_thermal": 5e-4})
