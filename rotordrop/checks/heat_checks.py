"""Verification of the touch-down bearing's heat and life (part of ``nox -s verify``;
:func:`rotordrop.checks.verification.run_checks` calls these; docs/model.md, "Heat and life").

- ``heat_conservation``: the heat put into each station's thermal network equals the friction
  dissipation that the energy audit books (sliding, rolling, the ring's rotational damping), to
  1e-9 relative, on the paper's rotor and on the two-plane flywheel; and each network's own
  balance (heat in = stored + lost to the ambient) closes to 1e-9.
- ``thermal_closed_forms``: an insulated lump rises by its heat over m c; one lump with a
  conductance to the ambient relaxes as exp(-t G / C); the flash temperature's stationary
  limit against the moving rectangular source integrated exactly (:func:`moving_rectangle_max`)
  and, between the limits, the blend against it (within 5 %).
- ``thermal_growth``: ``thermal = on`` with no expansion is the run without feedback, row for
  row; with growth (40 times steel's expansion coefficient) the energy audit closes with the
  growth's work booked, and the clearance and the peak force change.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.integrate

STEEL_K = 46.0                      # W/(m K)
STEEL_KAPPA = 46.0 / (7850 * 460)   # m^2/s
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


def check_thermal_closed_forms(Check):
    """The network and the flash temperature against closed forms (module docstring)."""
    from ..thermal import ThermalNetwork, flash_temperature, stationary_rectangle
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
    stationary = abs(stationary_rectangle(q, b, w, STEEL_K)
                     / moving_rectangle_max(q, b, w, 0.0, STEEL_K, STEEL_KAPPA) - 1)
    blend = {}
    for peclet in (1e-4, 0.1, 1.0, 3.0, 30.0, 1000.0):
        v = peclet * 2 * STEEL_KAPPA / b
        blend[str(peclet)] = float(flash_temperature(q, b, w, v, STEEL_K, STEEL_KAPPA)
                                   / moving_rectangle_max(q, b, w, v, STEEL_K, STEEL_KAPPA) - 1)
    worst_exact = max(insulated, relaxation)
    worst_blend = max(abs(e) for e in blend.values())
    passed = worst_exact <= 1e-9 and stationary <= 1e-5 and worst_blend <= 0.05
    return Check("thermal_closed_forms", "the thermal network and the flash temperature "
                 "against closed forms and the moving source integrated exactly", worst_exact,
                 "largest relative error of the network's closed forms",
                 "network <= 1e-9; stationary flash rise <= 1e-5; the blend within 5 % of the "
                 "moving source at Peclet numbers 1e-4 to 1000", bool(passed),
                 {"insulated_lump": insulated, "relaxation": relaxation,
                  "stationary_flash": stationary, "blend_error_by_peclet": blend,
                  "contact": "b = 1 mm, w = 13 mm, steel"})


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
