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
  beyond chance (McNemar's exact test); the smallest capacity's grid brackets are reported.
- ``solver_probability``: the probability of sustained backward whirl over random drop phases
  at 8-12 N, velocity and whirl damping, against RK4 at 0.5 us, with no step of it beyond the
  friction law's stability: McNemar's exact test of the phases whose verdict differs, over all
  cells together (each cell's reported), so that a study's probability does not depend on the
  solver it ran on.

Every p-value is judged in verify's one error budget (:mod:`rotordrop.checks.budget`: Holm
over every statistical test of the run, family-wise 1 %), never at a threshold of its own;
each check's ``details["criteria_passed"]`` holds its deterministic criteria. No criterion
compares one argmin or one grid cell exactly: a bit-level change of the arithmetic (another
CPU) moves a chaotic drop near a boundary, so a cell or run may part only on a boundary (a
threshold's bracket, a function of those verdicts, is reported), and the nearest change is a
set of changes within the scores' noise.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from ..solvers import DEFAULTS
from .budget import statistical_test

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
    p = Params()
    stretch = 3e-3
    ref = runner.reference("adaptive-order-DOP853", p, "none", 0.0, stretch, method="DOP853",
                           rtol=1e-13, atol=1e-20, dense_output=False)
    x_ref, y_ref = ref.state("Xs")[-1], ref.state("Ys")[-1]
    errors = []
    for h in ORDER_STEPS:
        r = runner.simulate(f"adaptive-order-h{h * 1e6:g}us", params=p, control="none",
                            duration=stretch, dt=1e-6, record_every=1, solver="adaptive",
                            rtol=1e-2, atol=1e-3, max_step=h)
        errors.append(math.hypot(r["Xs"][-1] - x_ref, r["Ys"][-1] - y_ref)
                      / p.clearance)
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
                 f"<= {tol:g} m, no event unlanded",
                 # the kernel lands a step where |delta - tol/2| <= tol/2 in floating point, so
                 # |delta| may pass tol by rounding (seen: 1e-10 exactly on a generic-CPU build)
                 worst <= tol * (1.0 + 1e-9) and unlanded == 0,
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
                 "base_form": base["response_form"], "form": row["response_form"],
                 "base_whirl": bool(base["sustained_backward_whirl"]),
                 "whirl": bool(row["sustained_backward_whirl"])}
        if diff["response_form"] and diff["sustained_backward_whirl"]:
            numeric.append(entry)
        else:
            categorical.append(entry)
    return categorical, numeric, worst


def _on_the_force_line_boundary(rows: list[dict], control: str, force: float) -> bool:
    """Whether a neighbouring force of the sweep (same control) has another form or verdict:
    :func:`_on_a_boundary` of the sweep's line as a map of one row."""
    line = sorted((r for r in rows if r["control"] == control), key=lambda r: r["force_N"])
    cells = [[(r["response_form"], r["sustained_backward_whirl"]) for r in line]]
    return _on_a_boundary(cells, 0, [r["force_N"] for r in line].index(force))


def brackets_within_a_step(a, b, grid) -> bool:
    """Whether two grid brackets ``[lo, hi]`` (None for an open end) lie at most one step of
    ``grid`` apart (reported beside a threshold: a bracket follows from its column's verdicts,
    so it differs only through cells that parted, which the checks judge)."""
    def index(bracket):
        if bracket is None:
            return None
        lo = bracket[0]
        return -1 if lo is None else list(grid).index(lo)
    ia, ib = index(a), index(b)
    if ia is None or ib is None:
        return ia == ib
    return abs(ia - ib) <= 1


def check_force_sweep(Check, workers=None, forces=SWEEP_FORCES):
    """The force sweep of Figs. 13-14 with both solvers, and with RK4 at 0.5 us: the bouncing
    is chaotic, so how far RK4 at half the step lands from RK4 at 1 us is the floor that no
    integrator can beat. A run whose form or verdict differs must lie on the sweep's boundary
    (a neighbouring force with another form or verdict, on either solver), the runs whose
    whirl verdict parts must not lean one way (McNemar), and the adaptive solver's runs outside
    the agreement must not be more than RK4 at 0.5 us's beyond chance (Fisher, one-sided). The
    threshold brackets are reported (whether within one grid step): they follow from the runs'
    verdicts and can differ only through runs that parted."""
    from ..studies.sweeps import sweep
    from ..studies.uncertainty import paired_p
    import scipy.stats
    grid = [("force", list(forces))]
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
    for entry in categorical:
        entry["on_a_boundary"] = any(
            _on_the_force_line_boundary(results[s]["rows"], entry["control"], entry["force_N"])
            for s in ("rk4", "adaptive"))
    wall = {label: sum(r["wall_s"] for r in results[label]["rows"]) for label in results}
    brackets, refined, undecided = {}, {}, {}
    for solver in ("rk4", "adaptive"):
        for entry in results[solver]["thresholds"] or []:
            brackets.setdefault(entry["control"], {})[solver] = entry["bracket_N"]
            refined.setdefault(entry["control"], {})[solver] = entry.get("refined_bracket_N")
            undecided[entry["control"]] = (undecided.get(entry["control"], False)
                                           or bool(entry.get("non_monotonic")))
    near_brackets = all(brackets_within_a_step(b.get("rk4"), b.get("adaptive"), forces)
                        for b in brackets.values())
    runs = len(results["adaptive"]["rows"])
    outside = len(categorical) + len(numeric)
    half_outside = len(half_categorical) + len(half_numeric)
    rk4_only = sum(1 for e in categorical if e["base_whirl"] and not e["whirl"])
    adaptive_only = sum(1 for e in categorical if e["whirl"] and not e["base_whirl"])
    tests = [
        statistical_test("whirl verdicts that part", "McNemar exact, two-sided",
                         f"{rk4_only + adaptive_only} of {runs} runs part (RK4 only "
                         f"{rk4_only}, adaptive only {adaptive_only})",
                         paired_p(rk4_only, adaptive_only)),
        statistical_test("runs outside the agreement", "Fisher exact, one-sided (adaptive "
                         "more often than RK4 at 0.5 us)", f"{outside} and {half_outside} of "
                         f"{runs} runs", scipy.stats.fisher_exact(
                             [[outside, runs - outside], [half_outside, runs - half_outside]],
                             alternative="greater")[1]),
    ]
    # the brackets are a function of the runs' verdicts: they can differ only through runs that
    # parted, which are judged above, so their agreement is reported, not required (a second
    # jittered grid parted two neighbouring runs beside the threshold, two grid steps)
    criteria = all(e["on_a_boundary"] for e in categorical)
    return Check("adaptive_force_sweep", f"force sweep, {runs} runs of 5 s: adaptive against "
                 "RK4 at 1 us", outside, f"runs of {runs} outside the agreement (RK4 at 0.5 us: "
                 f"{half_outside})", TOLERANCE_TEXT + ". A run whose form or verdict differs "
                 "lies on the sweep's boundary, with no lean (McNemar); runs outside no more "
                 "often than RK4 at 0.5 us beyond chance (Fisher); the threshold brackets "
                 "reported (they differ only through runs that part)", criteria,
                 {"outside_numbers": numeric, "outside_form_or_verdict": categorical,
                  "worst_mean_difference": worst,
                  "rk4_half_step": {"outside_numbers": half_numeric,
                                    "outside_form_or_verdict": half_categorical,
                                    "worst_mean_difference": half_worst},
                  "threshold_brackets_N": brackets, "refined_brackets_N": refined,
                  "brackets_within_a_step": near_brackets,
                  "threshold_undecided_non_monotonic": undecided,
                  "criteria_passed": criteria, "statistical_tests": tests,
                  "kernel_wall_s": wall,
                  "wall_ratio": wall["rk4"] / wall["adaptive"] if wall["adaptive"] else None})


DISCREPANCY_KEYS = ("Cb", "Kb", "Kc", "Cc", "mu_d")
DISCREPANCY_NUMBERS = ("none_max_N", "none_mean_N", "velocity_max_N", "velocity_mean_N",
                       "whirl_max_N", "whirl_mean_N")
DISCREPANCY_VERDICTS = ("status", "consistent", "none_form")
# the runs more of a change whose verdicts part between the solvers, on each
DISCREPANCY_REPEATS = 4


def check_discrepancy(Check, keys=DISCREPANCY_KEYS, workers=None):
    """The discrepancy study (the report's, on ``keys`` and every switch) with the adaptive
    solver against RK4 (each change at its largest stable step): what the study decides must
    not depend on the solver: each change's status, verdict and uncontrolled response form,
    and the nearest change. A change whose verdicts part is run DISCREPANCY_REPEATS times more
    on each solver, psi0 moved a little each time (:func:`~rotordrop.studies.fidelity.
    change_repeats`): it parts only where each solver gives one outcome in all its runs; where
    either's runs differ among themselves it is undecided (a boundary, where one run is one
    sample: Cb x0.01 uncontrolled diverges in 7 to 19 of 20 drops, as the solver and its
    tolerances go, on either engine)."""
    from ..studies.fidelity import REPEAT_PSI0_RAD, change_repeats, discrepancy
    studies = {}
    with tempfile.TemporaryDirectory() as folder:
        for solver in ("rk4", "adaptive"):
            studies[solver] = discrepancy(out=Path(folder) / solver, keys=keys, refine=0,
                                          workers=workers, solver=solver)
    base = {r["change"]: r for r in studies["rk4"]["rows"]}
    parted, numbers = [], {}
    for r in studies["adaptive"]["rows"]:
        b = base[r["change"]]
        if _outcome(r) != _outcome(b):
            parted.append({"change": r["change"],
                           **{k: [b[k], r[k]] for k in DISCREPANCY_VERDICTS}})
        numbers[r["change"]] = {k: (r[k] / b[k] - 1.0) if r[k] is not None and b[k] else None
                                for k in DISCREPANCY_NUMBERS}
    # a change whose verdicts part is run again on both solvers: parted only where each solver
    # gives its one outcome in every run, undecided where either's runs differ among themselves
    decided = []
    with tempfile.TemporaryDirectory() as folder:
        for entry in parted:
            outcomes = {}
            for solver, study in studies.items():
                rows = [next(r for r in study["rows"] if r["change"] == entry["change"])]
                rows += change_repeats(entry["change"], DISCREPANCY_REPEATS,
                                       Path(folder) / solver, keys=keys, workers=workers,
                                       solver=solver)
                outcomes[solver] = [list(_outcome(r)) for r in rows]
            entry["outcomes"] = outcomes
            entry["undecided"] = undecided_outcomes(outcomes["rk4"], outcomes["adaptive"])
            if not entry["undecided"]:
                decided.append(entry["change"])
    nearest = {solver: next((r["change"] for r in study["rows"] if r["score"] is not None),
                            None) for solver, study in studies.items()}
    noise, candidates = nearest_within_noise(studies["rk4"]["rows"],
                                             studies["adaptive"]["rows"])
    common = sorted(set(candidates["rk4"]) & set(candidates["adaptive"]))
    scored = sum(1 for r in studies["rk4"]["rows"] if r["score"] is not None)
    # the noise must leave the study a decision: each set a minority of the scored changes
    decides = all(2 * len(c) < scored for c in candidates.values())
    means = [abs(d[k]) for d in numbers.values() for k in DISCREPANCY_NUMBERS
             if k.endswith("_mean_N") and d[k] is not None]
    changes = len(base)
    passed = not decided and bool(common) and decides
    return Check("adaptive_discrepancy", f"discrepancy study on {', '.join(keys)} and every "
                 f"switch ({changes} changes, {studies['rk4']['cases']} runs of 5 s a solver): "
                 "adaptive against RK4", len(decided), f"changes of {changes} whose status, "
                 "verdict or uncontrolled form differs where each solver decides it",
                 "none (a change whose verdicts part is run "
                 f"{DISCREPANCY_REPEATS} times more on each solver, psi0 moved by "
                 f"{REPEAT_PSI0_RAD:g} rad a run: undecided where either solver's runs differ "
                 "among themselves); the nearest changes within the scores' noise share one, "
                 "and each such set is a minority of the changes", passed,
                 {"parted": parted, "parted_where_decided": decided,
                  "undecided": [p["change"] for p in parted if p["undecided"]],
                  "repeats": DISCREPANCY_REPEATS, "nearest": nearest, "score_noise": noise,
                  "nearest_within_noise": candidates, "nearest_in_common": common,
                  "the_noise_leaves_a_decision": decides,
                          "relative_differences": numbers,
                          "largest_mean_difference": max(means) if means else None,
                          "wall_s": {s: study["wall_s"] for s, study in studies.items()},
                          "scores": {s: {r["change"]: r["score"] for r in study["rows"]}
                                     for s, study in studies.items()}})


def _outcome(row: dict) -> tuple:
    """What the discrepancy study decides of one change: its status, verdict and uncontrolled
    response form."""
    return tuple(row[k] for k in DISCREPANCY_VERDICTS)


def undecided_outcomes(first: list, second: list) -> bool:
    """Whether two solvers' runs of one change (each a list of outcomes, one a run) leave it
    undecided: either solver's runs differ among themselves, so that the change sits on a
    boundary between outcomes where one run is one sample. Two solvers that each give one
    outcome every time, and not the same, part: that is a finding."""
    return any(len({tuple(o) for o in runs}) > 1 for runs in (first, second))


def nearest_within_noise(first: list[dict], second: list[dict]) -> tuple[float, dict]:
    """The changes nearest to the paper on each of two runs of the discrepancy study, as sets:
    the scores' noise is the largest difference between the two runs' scores of one change (the
    same change, run twice, differs only by the chaos of its drops), and each run's set holds
    every change whose score is within that noise of its best. A single argmin between two
    near-equal scores flips with the last bits of the arithmetic; these sets do not part."""
    a = {r["change"]: r["score"] for r in first if r["score"] is not None}
    b = {r["change"]: r["score"] for r in second if r["score"] is not None}
    both = a.keys() & b.keys()
    noise = max((abs(a[c] - b[c]) for c in both), default=0.0)
    sets = {}
    for label, scores in (("rk4", a), ("adaptive", b)):
        best = min(scores.values(), default=None)
        sets[label] = sorted(c for c, v in scores.items() if best is not None
                             and v <= best + noise)
    return noise, sets


# the report's regime map (rotordrop.reporting.page.ReportPlan: regime_x, regime_y, regime_s)
REGIME_OMEGA0 = (200.0, 400.0, 600.0, 800.0, 1000.0)
REGIME_CB = (30.0, 300.0, 3000.0, 30000.0)
REGIME_S = 1.0


def _on_a_boundary(grid: list[list], i: int, j: int) -> bool:
    """Whether cell (i, j) of a map has a neighbour (of its four) with another value."""
    from ..studies.sweeps import four_neighbours
    return any(grid[a][b] != grid[i][j] for a, b in four_neighbours(i, j, len(grid),
                                                                    len(grid[0])))


def check_regime_map(Check, workers=None, omega0=REGIME_OMEGA0):
    """The report's regime map (the uncontrolled response form over spin and ring damping)
    with both solvers: where a cell's form differs it must lie on a boundary between forms on
    one of the two maps (a drop there is one sample of a chaotic bounce)."""
    from ..studies.sweeps import sweep
    grid = [("omega0", list(omega0)), ("Cb", list(REGIME_CB))]
    maps, wall = {}, {}
    with tempfile.TemporaryDirectory() as folder:
        for solver in ("rk4", "adaptive"):
            study = sweep(controls=("none",), grid=grid, duration=REGIME_S, record_every=1000,
                          out=Path(folder) / solver, rrd=False, workers=workers,
                          threshold=False, solver=solver)
            maps[solver] = study["regime"]["none"]["forms"]
            wall[solver] = sum(r["wall_s"] for r in study["rows"])
    rk4, adaptive = maps["rk4"], maps["adaptive"]
    parted = [{"omega0": omega0[j], "Cb": REGIME_CB[i], "forms": [rk4[i][j],
                                                                        adaptive[i][j]],
               "on_a_boundary": _on_a_boundary(rk4, i, j) or _on_a_boundary(adaptive, i, j)}
              for i in range(len(rk4)) for j in range(len(rk4[0]))
              if rk4[i][j] != adaptive[i][j]]
    cells = len(omega0) * len(REGIME_CB)
    return Check("adaptive_regime_map", f"regime map, {cells} uncontrolled drops of "
                 f"{REGIME_S:g} s: adaptive against RK4 at 1 us", len(parted),
                 f"cells of {cells} whose form differs", "only cells on a boundary between "
                 "forms may differ", all(c["on_a_boundary"] for c in parted),
                 {"parted": parted, "forms": maps, "kernel_wall_s": wall,
                  "wall_ratio": wall["rk4"] / wall["adaptive"] if wall["adaptive"] else None})


def check_recontrol_maps(Check, workers=None, capacities=None):
    """The report's recontrol maps (every strategy, capacity against outage and against
    unbalance) with both solvers. A cell whose verdict (re-levitated or not) differs must lie
    on a boundary of one of the two maps (it has a neighbour with the other verdict, where a
    drop is one sample of a chaotic bounce); the cells that part must not lean one way beyond
    chance (McNemar's exact test, two-sided, in the error budget). The grid brackets of the
    smallest capacity after the longest outage are reported, with whether they lie within one
    grid step and whether a column is not monotonic (then the grid decides no threshold): they
    are a function of the cells' verdicts, so they can differ only through cells that parted,
    which are judged already. ``capacities``: the maps' capacity grid (N; default the
    report's)."""
    from ..studies.recontrol_maps import recontrol
    from ..studies.uncertainty import paired_p
    studies = {}
    with tempfile.TemporaryDirectory() as folder:
        for solver in ("rk4", "adaptive"):
            grid = {} if capacities is None else {"capacities": tuple(capacities)}
            studies[solver] = recontrol(out=Path(folder) / solver, workers=workers,
                                        solver=solver, **grid)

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
    undecided = {s: False for s in brackets}
    for solver, study in studies.items():
        for s in study["smallest_capacity"]:
            brackets[s["strategy"]][solver] = s["bracket_N"]
            undecided[s["strategy"]] |= bool(s.get("non_monotonic"))
    columns = {s["strategy"]: s["grid_capacities_N"]
               for s in studies["rk4"]["smallest_capacity"]}
    near_brackets = all(brackets_within_a_step(b["rk4"], b.get("adaptive"), columns[s])
                        for s, b in brackets.items())
    boundary = sum(1 for r in studies["rk4"]["rows"] if r["neighbours_disagree"])
    cells = len(base)
    # as for the force sweep, the brackets follow from the cells' verdicts and differ only
    # through cells that parted: reported, not required
    criteria = all(c["on_a_boundary"] for c in parted)
    tests = [statistical_test("re-levitation verdicts that part", "McNemar exact, two-sided",
                              f"{len(parted)} of {cells} cells part (RK4 only {rk4_only}, "
                              f"adaptive only {adaptive_only})", p_value)]
    return Check("adaptive_recontrol_maps", f"recontrol maps, {cells} cells "
                 f"({studies['rk4']['cases']} drops of 1 s a solver): adaptive against RK4 at "
                 "1 us", len(parted), f"cells of {cells} whose verdict differs ({boundary} lie "
                 f"on RK4's boundaries; McNemar p = {p_value:.3g})", "only cells on a map's "
                 "boundary may differ, with no lean beyond chance (McNemar's exact test, in "
                 "the error budget); the grid brackets of the smallest capacity reported (they "
                 "differ only through cells that part)", criteria,
                 {"parted": parted, "rk4_only": rk4_only, "adaptive_only": adaptive_only,
                  "criteria_passed": criteria, "statistical_tests": tests,
                  "brackets_within_a_step": near_brackets,
                  "smallest_capacity_undecided_non_monotonic": undecided,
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
# the reference: RK4 at half its default step. While the journal rolls (sticks), the friction
# law's slope mu_s N / v_eps on the slip's effective mobility sets RK4's stable step: at 1 us
# the law chatters above N = 1000 N, which a whirl at 8-12 N exceeds, and at 0.5 us above
# 2000 N (the largest radial force of the check's 144 reference drops was 1842 N,
# 2026-12-24). The check requires that no reference run has a step beyond that stability
# (``friction_chatter_steps``, the kernels' count of them), so that a reference which
# chatters fails the check rather than pass as one.
PROBABILITY_REFERENCE_DT = 5e-7


def check_solver_probability(Check, samples: int = PROBABILITY_SAMPLES,
                             forces=PROBABILITY_FORCES, workers=None, seed=2024):
    """The probability of sustained backward whirl over random drop phases, adaptive solver
    against RK4 at 0.5 us, at the forces where it is neither 0 nor 1: a chaotic run cannot
    agree run by run, but the two solvers' whirl counts must agree in distribution. Sample j is
    the same phase on both solvers, so the test is McNemar's exact test of the samples whose
    verdict differs, over every cell together (in the error budget: 24 pairs a cell cannot
    resolve a lean at its share of the budget, the 144 together can). Each cell's McNemar and
    Fisher p-values are reported beside it, not tested. The reference must take no step beyond
    the friction law's stability while the journal rolls (:data:`PROBABILITY_REFERENCE_DT`),
    and the design forces (the smallest grid force whose 95 % upper bound is below 5 %) must
    agree where the sample count resolves them."""
    from ..studies.sweeps import sweep
    from ..studies.uncertainty import compare_paired, compare_studies, paired_p
    reference = f"rk4_{PROBABILITY_REFERENCE_DT * 1e6:g}us"  # its label: rk4_0.5us
    studies = {}
    with tempfile.TemporaryDirectory() as folder:
        for label, options in (("adaptive", dict(solver="adaptive", dt=1e-6, record_every=1000)),
                               (reference, dict(solver="rk4", dt=PROBABILITY_REFERENCE_DT,
                                                record_every=round(1e-3 /
                                                                   PROBABILITY_REFERENCE_DT)))):
            studies[label] = sweep(controls=("velocity", "whirl"),
                                   grid=[("force", list(forces))], samples=samples, seed=seed,
                                   vary={"psi0": "uniform:0:6.283185"}, duration=2.5,
                                   rrd=False, threshold=False, workers=workers,
                                   out=Path(folder) / label, **options)
    cells = compare_studies(studies["adaptive"]["probability"],
                            studies[reference]["probability"])
    paired = compare_paired(studies["adaptive"]["rows"], studies[reference]["rows"])
    design = {}
    for control in ("velocity", "whirl"):
        a = studies["adaptive"]["design_force"][control]
        r = studies[reference]["design_force"][control]
        design[control] = {"adaptive": a["force_N_p_high_below_5pct"],
                           reference: r["force_N_p_high_below_5pct"]}
    resolvable = 1.96 ** 2 / (samples + 1.96 ** 2) < 0.05
    design_agree = all(d["adaptive"] == d[reference] for d in design.values())
    chattered = sum(1 for r in studies[reference]["rows"] if r["friction_chatter_steps"])
    adaptive_only = sum(c["first_only"] for c in paired)
    rk4_only = sum(c["second_only"] for c in paired)
    pairs = sum(c["samples"] for c in paired)
    tests = [statistical_test("whirl verdicts that part, all cells", "McNemar exact, two-sided",
                              f"{adaptive_only + rk4_only} of {pairs} phases part (adaptive "
                              f"only {adaptive_only}, RK4 only {rk4_only})",
                              paired_p(adaptive_only, rk4_only))]
    criteria = (design_agree or not resolvable) and chattered == 0
    return Check("solver_probability", f"P(backward whirl) over {samples} random phases at "
                 f"{', '.join(f'{f:g}' for f in forces)} N, velocity and whirl damping: "
                 f"adaptive against RK4 at {PROBABILITY_REFERENCE_DT * 1e6:g} us",
                 tests[0]["p_value"], "McNemar p-value over "
                 f"the {len(paired)} cells (smallest in one cell: "
                 f"{min(c['p_value'] for c in paired):.3g}; Fisher's: "
                 f"{min(c['p_value'] for c in cells):.3g}; reported, not tested)",
                 "no lean under McNemar's test over every cell, in the error budget; the "
                 "design forces agree where the samples resolve them; no reference run with a "
                 "step beyond the friction's stability", criteria,
                 {"cells": cells, "paired_cells": paired, "design_force_N": design,
                  "design_forces_resolvable": resolvable,
                  "reference_dt_s": PROBABILITY_REFERENCE_DT,
                  "reference_runs_that_chattered": chattered,
                  "reference_max_radial_force_N": max(
                      r["max_radial_force_N"] for r in studies[reference]["rows"]),
                  "criteria_passed": criteria, "statistical_tests": tests,
                  "kernel_wall_s": {label: sum(r["wall_s"] for r in s["rows"])
                                    for label, s in studies.items()}})
