"""The report's section "A vertical flywheel": the shipped ``vertical-flywheel`` dropped with
each strategy (its landing on the lower bearing's face, the inner ring spun up by the face's
friction, the radial contacts that follow), the threshold force per strategy, and a horizontal
rotor pushed onto a face by a thrust load (docs/model.md, "The axial direction and vertical
rotors").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ROTOR = "vertical-flywheel"
STRATEGIES = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
STATION_KEYS = ("max_radial_force_N", "mean_radial_force_N", "first_contact_s",
                "max_axial_force_N", "mean_axial_force_N", "first_axial_contact_s",
                "axial_contact_fraction", "response_form", "backward_whirl_s",
                "sustained_backward_whirl", "friction_heat_J", "max_flash_temperature_K",
                "max_ring_temperature_K")
THRUST_LOAD = 150.0   # N, along +z: onto the symmetric rigid rotor's up face at B
SPUN_UP = 0.95        # the inner ring is spun up at this share of the rotor's spin


@dataclass(frozen=True)
class VerticalPlan:
    """The section's size (``quick`` shrinks it for tests): the drops' length and solver, the
    force sweep's grid (N per plane) and drop length, the thrust case's length (s)."""

    drop_s: float = 2.0
    solver: str = "adaptive"
    sweep_forces: tuple = (0.0, 10.0, 20.0, 30.0, 40.0, 60.0, 80.0)
    sweep_s: float = 1.0
    thrust_s: float = 1.0

    @classmethod
    def quick(cls):
        return cls(drop_s=0.05, sweep_forces=(0.0, 40.0), sweep_s=0.05, thrust_s=0.05)


def spin_up_time(result, station: str = "A") -> float | None:
    """When the station's inner ring first turns at SPUN_UP of the rotor's spin (s; None if
    it never does in the run)."""
    ring = result[f"tdb.{station}.psi_b_dot"]
    spin = result["psi_dot"]
    up = np.flatnonzero(ring >= SPUN_UP * spin)
    return float(result.time[up[0]]) if len(up) else None


def _rows(label: str, result) -> list[dict]:
    m = result.metrics
    return [{"case": label, "station": name, **{k: st.get(k) for k in STATION_KEYS},
             "audit": m["energy"]["relative_residual"]}
            for name, st in m["stations"].items()]


def vertical_flywheel(out, plan: VerticalPlan, workers=None) -> dict:
    """Run (or read) the section's drops and sweep; return its rows."""
    from ..rotors import Rotor
    from ..studies.sweeps import sweep
    from .runs import recorded, study_folder
    drops, spin_up, axial = [], {}, {}
    for control, force in STRATEGIES:
        r = recorded(out, f"vertical-flywheel-{control}", plan.drop_s, 1000, interval_s=1e-3,
                     on_site=False, rotor=ROTOR, control=control, force=force,
                     solver=plan.solver)
        label = control + (f" {force:g} N per plane" if force else "")
        drops += _rows(label, r)
        spin_up[control] = spin_up_time(r)
        axial[control] = {"min_m": r.metrics["min_axial_displacement_m"],
                          "max_m": r.metrics["max_axial_displacement_m"],
                          "wall_s": r.metrics["wall_s"], "steps": r.metrics["steps"]}
    swept = sweep(controls=("velocity", "whirl"), grid=[("force", list(plan.sweep_forces))],
                  duration=plan.sweep_s, rotor=ROTOR, out=study_folder(out, "vertical-sweep"),
                  rrd=False, workers=workers, record_every=1000, solver=plan.solver,
                  name="vertical flywheel force sweep")
    thrust_rotor = Rotor.load("rigid-symmetric").replace(
        {"tdb.B.axial": "up", "rotor.axial_load": THRUST_LOAD})
    pushed = recorded(out, "rigid-symmetric-thrust", plan.thrust_s, 1000, interval_s=1e-3,
                      on_site=False, rotor=thrust_rotor, control="velocity", force=40.0,
                      solver=plan.solver)
    return {"plan": plan, "drops": drops, "spin_up_s": spin_up, "axial": axial,
            "thresholds": {t["control"]: t for t in swept["thresholds"]},
            "sweep_cases": len(swept["rows"]), "thrust_load_N": THRUST_LOAD,
            "thrust": _rows("velocity 40 N per plane", pushed)}
