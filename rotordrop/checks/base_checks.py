"""Verification of the base's motion (part of ``nox -s verify``;
:func:`rotordrop.checks.verification.run_checks` calls it; :mod:`rotordrop.base_motion`).

- ``base_shock``: pulses of every shape (a 20 g half-sine and a sine across Y, a haversine and
  a sawtooth along X) shake the paper's rotor with no AMB force and no damping to the base;
  before any contact it moves, relative to the base, by minus the pulses' double integral
  (integrated here in closed form) on top of its motion without them, disk and journal alike:
  within 1e-9 m on the adaptive solver, which lands a step on each pulse's edges, and 1e-10 m
  on RK4 at 1 us for the shapes without a jump (a uniform field moves a free linear system
  rigidly; RK4 carries the sawtooth's terminal jump inside one step, a first-order error). The
  flywheel held by pd under a 30 g, 5 ms half-sine across Y, on both solvers: the audits, with
  the inertial forces' work booked as ``base_J``, close (the check ``energy_balance`` reads
  them), and RK4 and the adaptive solver give the same first contact (within 5 us) where the
  shock makes one.
"""

from __future__ import annotations

import math

import numpy as np

from .. import base_motion

PULSES = [{"axis": "Y", "shape": "half-sine", "peak_g": 20.0, "duration": 0.002, "start": 5e-4},
          {"axis": "X", "shape": "haversine", "peak": -50.0, "duration": 0.003},
          {"axis": "X", "shape": "sawtooth", "peak": 30.0, "duration": 8e-4, "start": 2e-4},
          {"axis": "Y", "shape": "sine", "peak": 15.0, "duration": 7e-4, "start": 1e-4}]
SMOOTH = [p for p in PULSES if p["shape"] != "sawtooth"]
TOLERANCE = {"rk4": 1e-10, "adaptive": 1e-9}
SHOCK = [{"axis": "Y", "shape": "half-sine", "peak_g": 30.0, "duration": 0.005, "start": 0.002}]


def double_integral(shape: str, peak: float, tau: float, start: float, t) -> np.ndarray:
    """The displacement (m) that a pulse of a_B builds from rest by the times ``t`` (s): the
    shape of docs/model.md integrated twice in closed form."""
    s = np.clip(np.asarray(t, dtype=float) - start, 0.0, None)
    w = math.pi / tau
    if shape == "sine":
        return peak * (s / (2 * w) - np.sin(2 * w * s) / (2 * w) ** 2)
    if shape == "half-sine":
        inside = peak * (s / w - np.sin(w * s) / w ** 2)
        x_end, v_end = peak * tau / w, 2.0 * peak / w
    elif shape == "haversine":
        inside = peak * (s ** 2 / 4 - (1.0 - np.cos(2 * w * s)) / (8 * w ** 2))
        x_end, v_end = peak * tau ** 2 / 4, peak * tau / 2
    else:  # sawtooth
        inside = peak * s ** 3 / (6 * tau)
        x_end, v_end = peak * tau ** 2 / 6, peak * tau / 2
    return np.where(s <= tau, inside, x_end + v_end * (s - tau))


def check_base_shock(runner, Check):
    """The base's motion against closed forms and the audit (module docstring)."""
    free = {"Cd": 0.0, "Cs": 0.0}
    errors = {}
    for solver in ("rk4", "adaptive"):
        common = dict(control="none", force=0.0, duration=0.0015, record_every=1,
                      solver=solver)
        pulses = PULSES if solver == "adaptive" else SMOOTH
        shaken = runner.simulate(f"base-free-{solver}", params=free, base=pulses, **common)
        still = runner.simulate(f"still-free-{solver}", params=free, **common)
        t = shaken.time
        moved = {"X": np.zeros_like(t), "Y": np.zeros_like(t)}
        for p in base_motion.resolve(pulses):
            moved[p.axis] -= double_integral(p.shape, p.peak, p.duration, p.start, t)
        contact = (shaken.metrics["first_contact_s"], still.metrics["first_contact_s"])
        errors[solver] = (max(float(np.abs(shaken[n] - still[n] - moved[n[0]]).max())
                              for n in ("Xd", "Xs", "Yd", "Ys"))
                          if contact == (None, None) else math.inf)
    shocks = {solver: runner.simulate(f"base-shock-flywheel-{solver}", rotor="flywheel",
                                      control="pd", force=0.0, duration=0.02, base=SHOCK,
                                      solver=solver).metrics
              for solver in ("rk4", "adaptive")}
    first = [m["first_contact_s"] for m in shocks.values()]
    same_contact = (first[0] is None and first[1] is None) or (
        None not in first and abs(first[0] - first[1]) <= 5e-6)
    audits = max(abs(m["energy"]["relative_residual"]) for m in shocks.values())
    booked = all(m["energy"]["external_work_J"]["base_J"] != 0.0 for m in shocks.values())
    worst = max(errors.values())
    passed = (all(errors[s] <= TOLERANCE[s] for s in errors) and same_contact and booked
              and audits <= 1e-6)
    return Check("base_shock", "the base's pulses: a free rotor moves by their double "
                 "integral; the audit books their work; RK4 and the adaptive solver agree",
                 worst, "m (largest error against the closed form)",
                 "RK4 <= 1e-10 m (no sawtooth), adaptive <= 1e-9 m; audits within 1e-6 "
                 "with base_J booked; the same first contact within 5 us", bool(passed),
                 {"closed_form_error_m": errors, "first_contact_s": first,
                  "relative_residual": audits,
                  "max_radial_force_N": [m["max_radial_force_N"] for m in shocks.values()],
                  "base": shocks["rk4"]["base"]})
