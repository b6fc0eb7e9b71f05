"""The report's section "What decides whirl": a global sensitivity study of the paper's rotor
near its threshold (velocity damping at 10 N).

:func:`what_decides_whirl` runs the study (cached and resumable in the report's work folder) on
the sweep engine: Sobol' indices (:mod:`rotordrop.studies.sensitivity`) over the friction
(mu_d, mu_s), the inner ring (Jb, Cb, Cb_psi), the contact (Kc), the clearance (through Rb),
the AMB's force (fm within 10 %) and the spin phase at the drop (psi0, uniform). The ranges are
stated uncertainties of a real machine's values around Table 1's, not fitted to anything.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass

from ..io import write_json_atomic

CONTROL, FORCE = "velocity", 10.0
FACTORS = (
    ("mu_d", "uniform:0.25:0.35", "dynamic friction, Table 1's 0.3 +- 0.05"),
    ("mu_s", "uniform:0.45:0.55", "static friction, 0.5 +- 0.05"),
    ("Jb", "uniform:8e-05:0.00012", "inner ring's inertia, 1e-4 kg m^2 +- 20 %"),
    ("Cb", "uniform:45:135", "ring-to-housing damping, 90 N s/m +- 50 %"),
    ("Cb_psi", "uniform:0.0016:0.0024", "ring's rotational damping, 0.002 N m s +- 20 %"),
    ("Kc", "uniform:400000000:600000000", "contact stiffness, 5e8 N/m +- 20 %"),
    ("Rb", "uniform:0.01499:0.01501", "ring bore: the clearance 0.2 mm +- 5 %"),
    ("fm", "uniform:9:11", "AMB force, 10 N +- 10 %"),
    ("psi0", f"uniform:0:{2 * math.pi!r}", "spin phase at the drop, uniform"),
)


@dataclass(frozen=True)
class WhirlSensitivityPlan:
    """The study's size (``quick`` shrinks it for tests)."""

    samples: int = 128          # Saltelli's N: N (2 D + 2) = 2560 drops for the 9 factors
    duration_s: float = 2.5     # as the uncertainty studies: long enough to decide the whirl
    solver: str = "adaptive"
    seed: int = 0

    @classmethod
    def quick(cls):
        return cls(samples=2, duration_s=0.05)


def _rows(summary: dict, output: str) -> list[dict]:
    """One row a factor, the largest ST first; without indices (an output that did not vary)
    each factor's row holds None."""
    s = summary["indices"].get(output)
    rows = [{"factor": key, "meaning": meaning,
             **{c: None if s is None else s[c][j] for c in ("S1", "S1_conf", "ST", "ST_conf")}}
            for j, (key, _, meaning) in enumerate(FACTORS)]
    return rows if s is None else sorted(rows, key=lambda r: -r["ST"])


def _top_pair(entry: dict) -> dict | None:
    """The pair of factors with the largest second-order index of an output's analysis (the
    first in factor order among equals: a 0/1 output's indices often tie), or None where the
    output has none (it did not vary)."""
    if "S2" not in entry:
        return None
    pairs = [(entry["S2"][j][k], entry["S2_conf"][j][k], j, k)
             for j in range(len(FACTORS)) for k in range(j + 1, len(FACTORS))]
    s2, conf, j, k = max(pairs, key=lambda pair: pair[0])
    return {"factors": (FACTORS[j][0], FACTORS[k][0]), "S2": s2, "S2_conf": conf}


def what_decides_whirl(out, plan: WhirlSensitivityPlan, workers=None) -> dict:
    """Run (or read from the cache) the study; return its tables, figure and reading. Its cost
    (``cost.json`` in the study's folder) is the wall time of the last call that ran drops."""
    from ..studies.sensitivity import indices_figure, sensitivity
    from .figures import svg
    from .runs import study_folder
    folder = study_folder(out, "what-decides-whirl")
    vary = [f"{k}={d}" for k, d, _ in FACTORS]
    summary = sensitivity(control=CONTROL, force=FORCE, vary=vary, samples=plan.samples,
                          seed=plan.seed, duration=plan.duration_s, solver=plan.solver,
                          record_every=1000, out=folder, workers=workers)
    cost_path = folder / "cost.json"
    if summary["drops_run"]:
        write_json_atomic(cost_path, {"wall_s": summary["wall_s"],
                                      "drops_run": summary["drops_run"],
                                      "workers": workers or os.cpu_count()})
    cost = json.loads(cost_path.read_text()) if cost_path.exists() else None
    figure = svg(indices_figure(summary["factor_list"], "sobol", summary["analysis"],
                                f"paper rotor, {CONTROL} {FORCE:g} N, {plan.duration_s:g} s "
                                f"drops: Sobol' indices over {summary['runs']} drops"))
    top_pair = _top_pair(summary["analysis"]["sustained_backward_whirl"])
    whirl = _rows(summary, "sustained_backward_whirl")
    others = [r for r in whirl if r["factor"] != "psi0" and r["ST"] is not None]
    return {"plan": plan, "factors": FACTORS, "control": CONTROL, "force": FORCE,
            "runs": summary["runs"], "drops": summary["drops"], "cost": cost,
            "whirl_fraction": float(summary["outputs"]["sustained_backward_whirl"].mean()),
            "whirl": whirl,
            "mean_force": _rows(summary, "mean_radial_force_N"), "skipped": summary["skipped"],
            "figure": figure,
            "psi0": next((r for r in whirl if r["factor"] == "psi0" and r["ST"] is not None),
                         None),
            "leading_other": others[0] if others else None,
            "top_pair": top_pair,
            "sum_s1_whirl": sum(r["S1"] for r in whirl if r["S1"] is not None)}
