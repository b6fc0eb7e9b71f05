"""Verification of the adaptive solver against RK4 at 1 us, the reference (part of
``nox -s verify``; :func:`rotordrop.checks.verification.run_checks` calls these).

- ``adaptive_order``: Dormand-Prince at fixed steps (tolerances so loose that ``max_step``
  sets every step) on the smooth first 3 ms of the uncontrolled drop, against DOP853 at
  rtol 1e-13: the error must fall as h^5.
- ``adaptive_paper_cases``: the three paper cases, 5 s, against RK4 at 1 us: mean force within
  0.5 %, the same response form and sustained-whirl verdict, backward-whirl time within
  0.05 s, max force within 5 %; with each solver's wall time and right-hand-side evaluations.
- ``adaptive_contact_events``: every contact entry and exit of those runs landed within the
  landing tolerance.
- ``adaptive_stick``: the semi-implicit stick treatment on the uncontrolled whirl, where it
  matters: the default relaxation time against the friction law unchanged (``stick_tau = 0``)
  (at 10x tighter tolerances) and against RK4 at 0.25 us (RK4 at 1 us is beyond the
  friction's stability while sticking).
- ``adaptive_force_sweep``: the force sweep of Figs. 13-14 (velocity and whirl damping,
  0-40 N in 2 N steps, 5 s) with both solvers: the same form and verdict in every run, the
  same threshold bracket, and the numbers outside the criteria above in no more runs than RK4
  at 0.5 us is from RK4 at 1 us: the bouncing is chaotic, and a run is one sample of it.
- ``adaptive_discrepancy``: the discrepancy study on the keys nearest to the paper's numbers
  (Cb, Kb: its refinement's) and those of the contact and the friction (Kc, Cc, mu_d), with
  every switch, with both solvers: the same status, verdict (consistent with the paper or
  not) and uncontrolled form in every change, and the same nearest change; the numbers'
  differences are reported (an uncontrolled peak is a chaotic whirl's).
- ``adaptive_regime_map`` and ``adaptive_recontrol_maps``: the report's regime map and
  recontrol maps with both solvers: a cell may differ only on a map's boundary (one drop there
  is one sample of a chaotic bounce), the recontrol cells that part must not lean one way
  beyond chance (McNemar's exact test), and the smallest capacity's grid brackets must agree.
- ``solver_probability``: the probability of sustained backward whirl over random drop phases
  at 8-12 N, velocity and whirl damping, against RK4 at 0.25 us: Fisher's exact test a cell,
  Holm's correction over the cells (a family-wise 5 %), so that a study's probability does not
  depend on the solver it ran on.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from ..solvers import DEFAULTS

AGREEMENT = {  # metric: (kind, tolerance) of the adaptive solver against RK4 at 1 us
    "mean_radial_force_N": ("relative", 0.005),
    "max_radial_force_N": ("relative", 0.05),
    "backward_whirl_s": ("absolute", 0.05),
    "response_form": ("equal", None),
    "sustained_backward_whirl": ("equal", None),
}
TOLERANCE_TEXT = ("mean force within 0.5 %, max force within 5 %, backward-whirl time within "
                  "0.05 s, the same response form and sustained-whirl verdict")
ORDER_STEPS = (64e-6, 32e-6, 16e-6)   # below 16 us the error reaches DOP853's floor
SWEEP_FORCES = tuple(float(f) for f in range(0, 41, 2))


def agreement(rk4: dict, adaptive: dict) -> tuple[bool, dict]:
    """(all within AGREEMENT, {metric: difference}) of two runs' metrics."""
    ok, diffs = True, {}
    for metric, (kind, tol) in AGREEMENT.items():
        a, b = rk4[metric], adaptive[metric]
        if kind == "equal":
            diffs[metric] = b == a
            ok &= a == b
        elif kind == "relative":
            diffs[metric] = abs(b - a) / abs(a) if a else abs(b)
            ok &= diffs[metric] <= tol
        else:
            diffs[metric] = abs(b - a)
            ok &= diffs[metric] <= tol
    return bool(ok), diffs


def _row(m: dict) -> dict:
    keys = ("mean_radial_force_N", "max_radial_force_N", "backward_whirl_s", "response_form",
            "sustained_backward_whirl", "steps", "rhs_evaluations", "rejected_steps",
            "min_step_s", "max_step_s", "wall_s")
    return {k: m.get(k) for k in keys}


def check_adaptive_order(runner, Check):
    from ..params import Params
    from .. import kernels as K
    p = Params()
    stretch = 3e-3
    ref = runner.reference("adaptive-order-DOP853", p, "none", 0.0, stretch, method="DOP853",
                           rtol=1e-13, atol=1e-20, dense_output=False)
    y_ref = ref.y[:, -1]
    errors = []
    for h in ORDER_STEPS:
        r = runner.simulate(f"adaptive-order-h{h * 1e6:g}us", params=p, control="none",
                            duration=stretch, dt=1e-6, record_every=1, solver="adaptive",
                            rtol=1e-2, atol=1e-3, max_step=h)
        y = r.records[-1, K.REC_Y:K.REC_Y + K.NY]
        errors.append(math.hypot(y[K.XS] - y_ref[K.XS], y[K.YS] - y_ref[K.YS]) / p.clearance)
    slope = math.log(errors[0] / errors[-1]) / math.log(ORDER_STEPS[0] / ORDER_STEPS[-1])
    return Check("adaptive_order", "Dormand-Prince 5(4) order at fixed steps (smooth stretch)",
                 slope, "", "5 +/- 0.3", abs(slope - 5.0) <= 0.3,
                 {"h_s": list(ORDER_STEPS), "journal_error_over_clearance": errors,
                  "reference": "DOP853 rtol 1e-13", "stretch_s": stretch})


def check_adaptive_paper_cases(runner, Check, cases, rk4_runs: dict):
    """``rk4_runs``: {control: metrics of the 5 s RK4 run at 1 us}."""
    rows, verdicts, diffs, adaptive = {}, {}, {}, {}
    for control, force in cases:
        result = runner.simulate(f"paper-{control}-adaptive", control=control, force=force,
                                 duration=5.0, dt=1e-6, record_every=10, solver="adaptive")
        adaptive[control] = result.metrics
        ok, diff = agreement(rk4_runs[control], result.metrics)
        verdicts[control] = ok
        diffs[control] = diff
        rk4 = rk4_runs[control]
        rows[control] = {"rk4": _row(rk4), "adaptive": _row(result.metrics),
                         "wall_ratio": rk4["wall_s"] / result.metrics["wall_s"],
                         "evaluation_ratio": rk4["rhs_evaluations"]
                         / result.metrics["rhs_evaluations"]}
    worst = max(d["mean_radial_force_N"] for d in diffs.values())
    check = Check("adaptive_paper_cases", "the three paper cases: adaptive against RK4 at 1 us",
                  worst, "relative difference of the mean radial force", TOLERANCE_TEXT,
                  all(verdicts.values()), {"rows": rows, "differences": diffs,
                                           "verdicts": verdicts,
                                           "defaults": dict(DEFAULTS)})
    return check, adaptive


def check_contact_events(Check, runs: dict):
    """``runs``: {name: metrics of an adaptive run}."""
    tol = DEFAULTS["landing_tol"]
    rows = {name: {k: m[k] for k in ("contact_events", "event_retakes", "unlanded_events",
                                     "max_landing_delta_m")} for name, m in runs.items()}
    worst = max(r["max_landing_delta_m"] for r in rows.values())
    unlanded = sum(r["unlanded_events"] for r in rows.values())
    events = sum(r["contact_events"] for r in rows.values())
    return Check("adaptive_contact_events", f"contact entries and exits landed ({events} in "
                 f"{len(rows)} runs)", worst, "m, largest |delta| at a landed step",
                 f"<= {tol:g} m, no event unlanded", worst <= tol and unlanded == 0,
                 {"runs": rows, "unlanded": unlanded, "events": events})


def check_stick(runner, Check, rk4_1us: dict):
    """The stick treatment on the uncontrolled whirl (5 s)."""
    fine = runner.simulate("paper-none-dt0.25us", control="none", force=0.0, duration=5.0,
                           dt=2.5e-7, record_every=40)
    # the law unchanged, as a reference at 10x tighter tolerances (its steps are set by the
    # stick's stability, 1.95 million either way; its energy audit then closes to 2e-8)
    off = runner.simulate("paper-none-adaptive-stick-off", control="none", force=0.0,
                          duration=5.0, dt=1e-6, record_every=10, solver="adaptive",
                          stick_tau=0.0, rtol=DEFAULTS["rtol"] / 10,
                          atol=DEFAULTS["atol"] / 10)
    on = runner.simulate("paper-none-adaptive", control="none", force=0.0, duration=5.0,
                         dt=1e-6, record_every=10, solver="adaptive")
    ok_fine, diff_fine = agreement(fine.metrics, on.metrics)
    ok_off, diff_off = agreement(off.metrics, on.metrics)
    rows = {"RK4 0.25 us": _row(fine.metrics), "RK4 1 us": _row(rk4_1us),
            "adaptive, stick_tau = 0, tolerances / 10": _row(off.metrics),
            f"adaptive, stick_tau = {DEFAULTS['stick_tau']:g} s": _row(on.metrics)}
    return Check("adaptive_stick", "stick treatment on the uncontrolled whirl, 5 s",
                 diff_fine["mean_radial_force_N"], "relative difference of the mean force "
                 "against RK4 at 0.25 us", TOLERANCE_TEXT + " (against RK4 0.25 us and "
                 "against stick_tau = 0)", ok_fine and ok_off,
                 {"rows": rows, "against_rk4_0.25us": diff_fine,
                  "against_stick_off": diff_off,
                  "steps_ratio_off_over_on": off.metrics["steps"] / on.metrics["steps"],
                  "wall_ratio_off_over_on": off.metrics["wall_s"] / on.metrics["wall_s"]})


def _outside(base_rows: dict, rows: list[dict]) -> tuple[list[dict], list[dict], float]:
    """Rows outside AGREEMENT against ``base_rows`` ({(control, force): row}): those whose form
    or verdict differs, those whose numbers alone differ, and the worst mean difference."""
    categorical, numeric, worst = [], [], 0.0
    for row in rows:
        base = base_rows[(row["control"], row["force_N"])]
        ok, diff = agreement(base, row)
        worst = max(worst, diff["mean_radial_force_N"])
        if ok:
            continue
        entry = {"control": row["control"], "force_N": row["force_N"], **diff,
                 "base_form": base["response_form"], "form": row["response_form"]}
        if diff["response_form"] and diff["sustained_backward_whirl"]:
            numeric.append(entry)
        else:
            categorical.append(entry)
    return categorical, numeric, worst


def check_force_sweep(Check, workers=None):
    """The force sweep of Figs. 13-14 with both solvers, and with RK4 at 0.5 us: the bouncing
    is chaotic, so how far RK4 at half the step lands from RK4 at 1 us is the floor that no
    integrator can beat."""
    from ..studies.sweeps import sweep
    grid = [("force", list(SWEEP_FORCES))]
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        for label, solver, dt in (("rk4", "rk4", 1e-6), ("adaptive", "adaptive", 1e-6),
                                  ("rk4_half", "rk4", 5e-7)):
            results[label] = sweep(controls=("velocity", "whirl"), grid=grid, duration=5.0,
                                   dt=dt, record_every=1000, out=Path(folder) / label,
                                   rrd=False, workers=workers, threshold=label != "rk4_half",
                                   solver=solver)
    base = {(r["control"], r["force_N"]): r for r in results["rk4"]["rows"]}
    categorical, numeric, worst = _outside(base, results["adaptive"]["rows"])
    half_categorical, half_numeric, half_worst = _outside(base, results["rk4_half"]["rows"])
    wall = {label: sum(r["wall_s"] for r in results[label]["rows"]) for label in results}
    brackets, refined = {}, {}
    for solver in ("rk4", "adaptive"):
        for entry in results[solver]["thresholds"] or []:
            brackets.setdefault(entry["control"], {})[solver] = entry["bracket_N"]
            refined.setdefault(entry["control"], {})[solver] = entry.get("refined_bracket_N")
    same_bracket = all(b.get("rk4") == b.get("adaptive") for b in brackets.values())
    runs = len(results["adaptive"]["rows"])
    outside = len(categorical) + len(numeric)
    half_outside = len(half_categorical) + len(half_numeric)
    passed = not categorical and same_bracket and outside <= half_outside
    return Check("adaptive_force_sweep", f"force sweep, {runs} runs of 5 s: adaptive against "
                 "RK4 at 1 us", outside, f"runs of {runs} outside the agreement (RK4 at 0.5 us: "
                 f"{half_outside})", TOLERANCE_TEXT + "; the same threshold bracket. The same "
                 "form and verdict in every run; numbers outside in no more runs than RK4 at "
                 "0.5 us is from RK4 at 1 us (the bouncing's chaos)", passed,
                 {"outside_numbers": numeric, "outside_form_or_verdict": categorical,
                  "worst_mean_difference": worst,
                  "rk4_half_step": {"outside_numbers": half_numeric,
                                    "outside_form_or_verdict": half_categorical,
                                    "worst_mean_difference": half_worst},
                  "threshold_brackets_N": brackets, "refined_brackets_N": refined,
                  "kernel_wall_s": wall,
                  "wall_ratio": wall["rk4"] / wall["adaptive"] if wall["adaptive"] else None})


DISCREPANCY_KEYS = ("Cb", "Kb", "Kc", "Cc", "mu_d")
DISCREPANCY_NUMBERS = ("none_max_N", "none_mean_N", "velocity_max_N", "velocity_mean_N",
                       "whirl_max_N", "whirl_mean_N")


def check_discrepancy(Check, keys=DISCREPANCY_KEYS, workers=None):
    """The discrepancy study (the report's, on ``keys`` and every switch) with the adaptive
    solver against RK4 (each change at its largest stable step): what the study decides must
    not depend on the solver: each change's status, verdict and uncontrolled response form,
    and the nearest change."""
    from ..studies.fidelity import discrepancy
    studies = {}
    with tempfile.TemporaryDirectory() as folder:
        for solver in ("rk4", "adaptive"):
            studies[solver] = discrepancy(out=Path(folder) / solver, keys=keys, refine=0,
                                          workers=workers, solver=solver)
    base = {r["change"]: r for r in studies["rk4"]["rows"]}
    verdicts = ("status", "consistent", "none_form")
    parted, numbers = [], {}
    for r in studies["adaptive"]["rows"]:
        b = base[r["change"]]
        if any(r[k] != b[k] for k in verdicts):
            parted.append({"change": r["change"], **{k: [b[k], r[k]] for k in verdicts}})
        numbers[r["change"]] = {k: (r[k] / b[k] - 1.0) if r[k] is not None and b[k] else None
                                for k in DISCREPANCY_NUMBERS}
    nearest = {solver: next((r["change"] for r in study["rows"] if r["score"] is not None),
                            None) for solver, study in studies.items()}
    means = [abs(d[k]) for d in numbers.values() for k in DISCREPANCY_NUMBERS
             if k.endswith("_mean_N") and d[k] is not None]
    changes = len(base)
    passed = not parted and nearest["rk4"] == nearest["adaptive"]
    return Check("adaptive_discrepancy", f"discrepancy study on {', '.join(keys)} and every "
                 f"switch ({changes} changes, {studies['rk4']['cases']} runs of 5 s a solver): "
                 "adaptive against RK4", len(parted), f"changes of {changes} whose status, "
                 "verdict or uncontrolled form differs", "none; the same nearest change",
                 passed, {"parted": parted, "nearest": nearest,
                          "relative_differences": numbers,
                          "largest_mean_difference": max(means) if means else None,
                          "wall_s": {s: study["wall_s"] for s, study in studies.items()},
                          "scores": {s: {r["change"]: r["score"] for r in study["rows"]}
                                     for s, study in studies.items()}})


# the report's regime map (rotordrop.reporting.page.ReportPlan: regime_x, regime_y, regime_s)
REGIME_OMEGA0 = (200.0, 400.0, 600.0, 800.0, 1000.0)
REGIME_CB = (30.0, 300.0, 3000.0, 30000.0)
REGIME_S = 1.0


def _on_a_boundary(grid: list[list], i: int, j: int) -> bool:
    """Whether cell (i, j) of a map has a neighbour (of its four) with another value."""
    from ..studies.sweeps import four_neighbours
    return any(grid[a][b] != grid[i][j] for a, b in four_neighbours(i, j, len(grid),
                                                                    len(grid[0])))


def check_regime_map(Check, workers=None):
    """The report's regime map (the uncontrolled response form over spin and ring damping)
    with both solvers: where a cell's form differs it must lie on a boundary between forms on
    one of the two maps (a drop there is one sample of a chaotic bounce)."""
    from ..studies.sweeps import sweep
    grid = [("omega0", list(REGIME_OMEGA0)), ("Cb", list(REGIME_CB))]
    maps, wall = {}, {}
    with tempfile.TemporaryDirectory() as folder:
        for solver in ("rk4", "adaptive"):
            study = sweep(controls=("none",), grid=grid, duration=REGIME_S, record_every=1000,
                          out=Path(folder) / solver, rrd=False, workers=workers,
                          threshold=False, solver=solver)
            maps[solver] = study["regime"]["none"]["forms"]
            wall[solver] = sum(r["wall_s"] for r in study["rows"])
    rk4, adaptive = maps["rk4"], maps["adaptive"]
    parted = [{"omega0": REGIME_OMEGA0[j], "Cb": REGIME_CB[i], "forms": [rk4[i][j],
                                                                        adaptive[i][j]],
               "on_a_boundary": _on_a_boundary(rk4, i, j) or _on_a_boundary(adaptive, i, j)}
              for i in range(len(rk4)) for j in range(len(rk4[0]))
              if rk4[i][j] != adaptive[i][j]]
    cells = len(REGIME_OMEGA0) * len(REGIME_CB)
    return Check("adaptive_regime_map", f"regime map, {cells} uncontrolled drops of "
                 f"{REGIME_S:g} s: adaptive against RK4 at 1 us", len(parted),
                 f"cells of {cells} whose form differs", "only cells on a boundary between "
                 "forms may differ", all(c["on_a_boundary"] for c in parted),
                 {"parted": parted, "forms": maps, "kernel_wall_s": wall,
                  "wall_ratio": wall["rk4"] / wall["adaptive"] if wall["adaptive"] else None})


def check_recontrol_maps(Check, workers=None):
    """The report's recontrol maps (every strategy, capacity against outage and against
    unbalance) with both solvers. A cell whose verdict (re-levitated or not) differs must lie
    on a boundary of one of the two maps (it has a neighbour with the other verdict, where a
    drop is one sample of a chaotic bounce); the cells that part must not lean one way beyond
    chance (McNemar's exact test, two-sided, at 5 %); and the grid bracket of the smallest
    capacity after the longest outage must be the same for every strategy."""
    from ..studies.recontrol_maps import recontrol
    from ..studies.uncertainty import paired_p
    studies = {}
    with tempfile.TemporaryDirectory() as folder:
        for solver in ("rk4", "adaptive"):
            studies[solver] = recontrol(out=Path(folder) / solver, workers=workers,
                                        solver=solver)

    def key(r):
        return (r["map"], r["strategy"], r["amb_capacity_N"], r["amb_off_s"], r["ed_m"])

    base = {key(r): r for r in studies["rk4"]["rows"]}
    parted = []
    for r in studies["adaptive"]["rows"]:
        b = base[key(r)]
        if r["relevitated"] != b["relevitated"]:
            parted.append({"cell": list(key(r)), "relevitated": [b["relevitated"],
                                                                 r["relevitated"]],
                           "on_a_boundary": bool(b["neighbours_disagree"]
                                                 or r["neighbours_disagree"])})
    # where both re-levitate: does one solver re-levitate earlier? (differences beyond 1 ms)
    shifts = [r["relevitation_time_s"] - base[key(r)]["relevitation_time_s"]
              for r in studies["adaptive"]["rows"]
              if r["relevitated"] and base[key(r)]["relevitated"]]
    earlier = sum(1 for d in shifts if d < -1e-3)
    later = sum(1 for d in shifts if d > 1e-3)
    rk4_only = sum(1 for c in parted if c["relevitated"][0])
    adaptive_only = len(parted) - rk4_only
    p_value = paired_p(rk4_only, adaptive_only)
    brackets = {s["strategy"]: {} for s in studies["rk4"]["smallest_capacity"]}
    for solver, study in studies.items():
        for s in study["smallest_capacity"]:
            brackets[s["strategy"]][solver] = s["bracket_N"]
    same_brackets = all(b["rk4"] == b.get("adaptive") for b in brackets.values())
    boundary = sum(1 for r in studies["rk4"]["rows"] if r["neighbours_disagree"])
    cells = len(base)
    passed = all(c["on_a_boundary"] for c in parted) and p_value >= 0.05 and same_brackets
    return Check("adaptive_recontrol_maps", f"recontrol maps, {cells} cells "
                 f"({studies['rk4']['cases']} drops of 1 s a solver): adaptive against RK4 at "
                 "1 us", len(parted), f"cells of {cells} whose verdict differs ({boundary} lie "
                 f"on RK4's boundaries; McNemar p = {p_value:.3g})", "only cells on a map's "
                 "boundary may differ, with no lean beyond chance (McNemar's exact test at "
                 "5 %); the same grid brackets of the smallest capacity", passed,
                 {"parted": parted, "rk4_only": rk4_only, "adaptive_only": adaptive_only,
                  "mcnemar_p": p_value, "rk4_boundary_cells": boundary,
                  "relevitation_time_shift": {
                      "both_relevitated": len(shifts), "adaptive_earlier": earlier,
                      "adaptive_later": later, "sign_test_p": paired_p(earlier, later),
                      "median_s": float(np.median(shifts)) if shifts else None},
                  "grid_brackets_N": brackets,
                  "refined_brackets_N": {s["strategy"]: {solver: next(
                      e.get("refined_bracket_N") for e in st["smallest_capacity"]
                      if e["strategy"] == s["strategy"]) for solver, st in studies.items()}
                      for s in studies["rk4"]["smallest_capacity"]},
                  "wall_s": {solver: st["wall_s"] for solver, st in studies.items()}})


PROBABILITY_FORCES = (8.0, 10.0, 12.0)
PROBABILITY_SAMPLES = 24


def check_solver_probability(Check, samples: int = PROBABILITY_SAMPLES,
                             forces=PROBABILITY_FORCES, workers=None):
    """The probability of sustained backward whirl over random drop phases, adaptive solver
    against RK4 at 0.25 us (which does not chatter while the journal rolls), at the forces
    where it is neither 0 nor 1: a chaotic run cannot agree run by run, but the two solvers'
    whirl counts must agree in distribution. In each cell Fisher's exact test of the two
    counts and McNemar's exact test of the samples whose verdict differs (sample j is the same
    phase on both solvers), each with Holm's correction over the cells at a family-wise 5 %;
    and the design forces (the smallest grid force whose 95 % upper bound is below 5 %), where
    the sample count resolves them."""
    from ..studies.sweeps import sweep
    from ..studies.uncertainty import compare_paired, compare_studies
    studies = {}
    with tempfile.TemporaryDirectory() as folder:
        for label, options in (("adaptive", dict(solver="adaptive", dt=1e-6, record_every=1000)),
                               ("rk4_0.25us", dict(solver="rk4", dt=2.5e-7,
                                                   record_every=4000))):
            studies[label] = sweep(controls=("velocity", "whirl"),
                                   grid=[("force", list(forces))], samples=samples, seed=2024,
                                   vary={"psi0": "uniform:0:6.283185"}, duration=2.5,
                                   rrd=False, threshold=False, workers=workers,
                                   out=Path(folder) / label, **options)
    cells = compare_studies(studies["adaptive"]["probability"],
                            studies["rk4_0.25us"]["probability"])
    paired = compare_paired(studies["adaptive"]["rows"], studies["rk4_0.25us"]["rows"])
    design = {}
    for control in ("velocity", "whirl"):
        a = studies["adaptive"]["design_force"][control]
        r = studies["rk4_0.25us"]["design_force"][control]
        design[control] = {"adaptive": a["force_N_p_high_below_5pct"],
                           "rk4_0.25us": r["force_N_p_high_below_5pct"]}
    resolvable = 1.96 ** 2 / (samples + 1.96 ** 2) < 0.05
    design_agree = all(d["adaptive"] == d["rk4_0.25us"] for d in design.values())
    differ = [c for c in cells + paired if c["differ"]]
    smallest = min(c["p_value"] for c in cells)
    smallest_paired = min(c["p_value"] for c in paired)
    return Check("solver_probability", f"P(backward whirl) over {samples} random phases at "
                 f"{', '.join(f'{f:g}' for f in forces)} N, velocity and whirl damping: "
                 "adaptive against RK4 at 0.25 us", smallest, "smallest Fisher p-value of the "
                 f"{len(cells)} cells (McNemar's: {smallest_paired:.3g})", "no cell differs "
                 "under either test with Holm's correction at a family-wise 5 %; the design "
                 "forces agree where the samples resolve them",
                 not differ and (design_agree or not resolvable),
                 {"cells": cells, "paired_cells": paired, "design_force_N": design,
                  "design_forces_resolvable": resolvable,
                  "kernel_wall_s": {label: sum(r["wall_s"] for r in s["rows"])
                                    for label, s in studies.items()}})
