"""Fidelity: is there a single plausible slip in Table 1 that gives the paper's six numbers?

Our controlled cases reproduce the paper; the uncontrolled peak (about 1.6 kN against
11.78 kN) and average (470 N against 562.51 N) do not. :func:`discrepancy` (also
``rotordrop discrepancy``) scales each Table 1 key by each factor (a unit or a power of ten
slipped), and flips each model switch (D1-D8, the contact law, and the ring held still: the
touch-down bearing as a bushing), and runs the paper's three
cases (no control; velocity damping, 40 N; whirl damping, 40 N) for each change. Each change
is scored against the paper's six numbers x_paper,i (max and average radial force of each case)
by the RMS of the log-ratios,

    score = sqrt( (1/6) sum_i ln(x_i / x_paper,i)^2 ),

so 0 is a perfect match and 0.1 is about 10 % off on average. For the best key-factor changes
of the three best keys a bracketing root search on the factor (bisection in log factor between two tried
factors whose uncontrolled peaks straddle 11.78 kN) finds the factor that gives 11.78 kN, if
any, and the other five numbers there.

A change that the RK4 step of 1 us cannot integrate stably is run at the largest step of 0.5,
0.2 or 0.1 us that it can (the row says which), and a case that diverges runs again at the
next smaller step; one that needs less than 0.1 us, whose parameters are not allowed (Rs above
Rb, say), or that diverges at 0.1 us too, is a row with its status. Nothing is tuned
into the defaults: this is a study.

Written to the output folder: ``candidates.csv`` (one row a change, sorted by score, the
unchanged Table 1 included), ``refinement.json`` and ``discrepancy.json`` (the plan, the
conclusion), and ``cases/`` (the shared case engine's resumable cache).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

from ..io import write_csv_atomic, write_json_atomic
from ..paper import PAPER, paper_numbers
from ..params import FIELDS, TABLE1_KEYS, ParameterError, Params
from ..solvers import SolverOptions, solver_options
from .sweeps import case_runner, make_case

CASES = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
FACTORS = (0.01, 0.1, 10.0, 100.0)
STEPS = (1e-6, 5e-7, 2e-7, 1e-7)
# consistent with the paper: each average within 5 % and each maximum within 25 %, the bounds
# the project's paper tests use for the cases it reproduces
CONSISTENT = {"mean_radial_force_N": 0.05, "max_radial_force_N": 0.25}
SWITCHES = [
    ("D1", "journal weight Md g, as printed in the paper", {"journal_gravity": "Md"}),
    ("D2", "the paper's literal contact law (N may pull)", {"contact_force": "literal"}),
    ("D3", "Stribeck friction instead of the regularised Coulomb law",
     {"friction_law": "stribeck"}),
    ("D3", "friction regularisation speed v_eps doubled", {"v_eps": 2e-3}),
    ("D4", "the paper's constant load torque +Td", {"load_torque": "constant"}),
    ("D5", "no inner-ring rotational damping (Cb_psi = 0)", {"Cb_psi": 0.0}),
    ("D6", "spin regularisation w_eps = 0.1 rad/s", {"w_eps": 0.1}),
    ("D7", "gravity on the rings and the housing", {"ring_gravity": True}),
    ("D8", "fully coupled unbalance (energy-conserving)", {"unbalance": "coupled"}),
    ("contact law", "Hunt-Crossley contact (Kc_hc, alpha_hc)", {"contact_law": "hunt_crossley"}),
    # an independent implementation of the ring held still gave the uncontrolled drop a peak
    # of 11.54 kN (the paper: 11.78 kN) and a mean of 287 N (562.51 N): the bushing is that ring
    ("bushing", "the ring held still (a bushing, bearing_model = bushing)",
     {"bearing_model": "bushing"}),
]
COLUMNS = ("change", "key", "factor", "none_max_N", "none_mean_N", "velocity_max_N",
           "velocity_mean_N", "whirl_max_N", "whirl_mean_N", "score", "consistent", "status",
           "dt_s", "none_form", "none_backward_whirl_s", "message")


@dataclass(frozen=True)
class Change:
    """One change to Table 1: a key scaled by a factor, a switch, or none (the baseline)."""

    name: str
    overrides: dict
    key: str | None = None
    factor: float | None = None
    code: str | None = None


def score(numbers: dict) -> float | None:
    """The RMS of ln(x / x_paper) over the six numbers (None if one is missing or not > 0)."""
    terms = []
    for control, paper in PAPER.items():
        for metric, target in paper.items():
            x = numbers.get(f"{control}_{metric.split('_')[0]}_N")
            if x is None or not x > 0:
                return None
            terms.append(math.log(x / target) ** 2)
    return math.sqrt(sum(terms) / len(terms))


def consistent(numbers: dict) -> bool:
    """Every average within 5 % and every maximum within 25 % of the paper."""
    for control, paper in PAPER.items():
        for metric, target in paper.items():
            x = numbers.get(f"{control}_{metric.split('_')[0]}_N")
            if x is None or abs(x / target - 1) > CONSISTENT[metric]:
                return False
    return True


def _check_keys(keys) -> tuple:
    keys = tuple(keys)
    for key in keys or ("",):
        if key not in FIELDS or FIELDS[key].metadata["kind"] in ("choice", "bool"):
            import difflib
            near = difflib.get_close_matches(key, TABLE1_KEYS, n=1, cutoff=0.5)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise ParameterError(f"--keys {key!r} is not allowed: give numeric parameter keys"
                                 f"{hint}")
    return keys


def _check_factors(factors) -> tuple:
    factors = tuple(factors)
    for f in factors or (None,):
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not math.isfinite(f) \
                or not f > 0 or f == 1:
            raise ParameterError(f"--factors value {f!r} is not allowed: give finite factors "
                                 "> 0 other than 1")
    return tuple(float(f) for f in factors)


def changes(keys=TABLE1_KEYS, factors=FACTORS) -> list[Change]:
    """The baseline, each key times each factor (a key whose default is 0 has no scaled
    change), and each switch."""
    defaults = Params()
    out = [Change("Table 1 (unchanged)", {})]
    for key in keys:
        value = getattr(defaults, key)
        if value == 0:
            continue
        for f in factors:
            out.append(Change(f"{key} x{f:g}", {key: value * f}, key, f))
    for code, text, overrides in SWITCHES:
        out.append(Change(f"{code}: {text}", dict(overrides), code=code))
    return out


def _stable_dt(overrides: dict, control: str, force: float, duration: float):
    """The largest step of STEPS that RK4 can take for this change, or (None, the reason)."""
    from ..params import from_mapping
    from ..run_plan import plan
    params = from_mapping(overrides)
    reason = ""
    for dt in STEPS:
        try:
            plan(params, control, force, duration, dt, 1000)
            return dt, ""
        except ParameterError as exc:
            reason = str(exc)
            if "stable only" not in reason:
                raise
    return None, reason


def _cases(change: Change, duration: float, solver: SolverOptions = SolverOptions()):
    """(case or None, dt, status, message) of the three paper cases of one change. With the
    adaptive solver dt is the nominal 1 us: no stability limit applies."""
    out = []
    for control, force in CASES:
        try:
            if solver.adaptive:
                dt, reason = STEPS[0], ""
                make_case(control, force, change.overrides, duration, dt, 1000, solver=solver)
            else:
                dt, reason = _stable_dt(change.overrides, control, force, duration)
        except ParameterError as exc:
            out.append((None, None, "invalid", str(exc)))
            continue
        if dt is None:
            out.append((None, None, "unstable", reason))
            continue
        out.append((make_case(control, force, change.overrides, duration, dt, 1000,
                              solver=solver), dt, "ok", ""))
    return out


def _run_all(planned: list[list[tuple]], run) -> list[list]:
    """Run every planned case (the lists that :func:`_cases` makes); a case that diverges runs
    again at the next smaller step of STEPS, since the friction's stick slope at the loads it
    met can exceed RK4's limit where the static load did not, until it finishes or no step is
    left. Returns the rows (None where no case could be made) and updates the plans' steps."""
    rows = [[None] * len(plan) for plan in planned]
    todo = [(i, j) for i, plan in enumerate(planned) for j, entry in enumerate(plan)
            if entry[0] is not None]
    while todo:
        retry = []
        for (i, j), row in zip(todo, run([planned[i][j][0] for i, j in todo])):
            rows[i][j] = row
            case, dt, status, message = planned[i][j]
            smaller = [step for step in STEPS if step < dt]
            if row["status"] == "diverged" and smaller and "solver" not in case:
                planned[i][j] = (make_case(case["control"], case["force_N"], case["params"],
                                           case["duration_s"], smaller[0], 1000), smaller[0],
                                 status, message)
                retry.append((i, j))
        todo = retry
    return rows


def _numbers(rows: list[dict | None]) -> dict:
    numbers = {}
    for (control, _), row in zip(CASES, rows):
        ok = row is not None and row.get("status") == "ok"
        numbers[f"{control}_max_N"] = row["max_radial_force_N"] if ok else None
        numbers[f"{control}_mean_N"] = row["mean_radial_force_N"] if ok else None
    return numbers


def _row(change: Change, planned, rows) -> dict:
    numbers = _numbers(rows)
    statuses = []
    for (case, dt, status, message), row in zip(planned, rows):
        if row is not None and row.get("status") != "ok":
            statuses.append((row["status"], row.get("status_message", "")))
        else:
            statuses.append((status, message))
    bad = [(s, m) for s, m in statuses if s != "ok"]
    none_row = rows[0]
    dts = sorted({dt for _, dt, _, _ in planned if dt is not None})
    value = score(numbers)
    return {"change": change.name, "key": change.key or change.code or "", "factor":
            change.factor, **numbers, "score": value,
            "consistent": bool(value is not None and consistent(numbers)),
            "status": bad[0][0] if bad else "ok", "dt_s": dts[0] if dts else None,
            "none_form": none_row["response_form"] if none_row else None,
            "none_backward_whirl_s": none_row["backward_whirl_s"] if none_row else None,
            "message": bad[0][1] if bad else ""}


# the repeats of one change (:func:`change_repeats`): its cases again, the k-th with the initial
# spin angle psi0 moved by k times this (rad). Physically nothing; but a change whose drops sit
# on a boundary between outcomes (a case that diverges in some runs and not in others, a form
# on the edge) shows then the spread of which one run is one sample.
REPEAT_PSI0_RAD = 1e-6


def change_repeats(name: str, count: int, out, keys=TABLE1_KEYS, factors=FACTORS,
                   duration: float = 5.0, workers=None, solver="rk4", rtol=None, atol=None,
                   max_step=None, stick_tau=None) -> list[dict]:
    """The rows (as in ``candidates.csv``) of change ``name`` of the study on ``keys`` and
    ``factors``, run ``count`` times more, the k-th (k = 1 .. count) with psi0 moved by k
    :data:`REPEAT_PSI0_RAD`; each as the study runs its cases (RK4 at the change's largest
    stable step, again at a smaller one where a case diverges). ``out`` is the cases' folder
    (resumable), the other arguments as for :func:`discrepancy`."""
    base = next((c for c in changes(_check_keys(keys), _check_factors(factors))
                 if c.name == name), None)
    if base is None:
        raise ParameterError(f"change={name!r} is not allowed: give a change of the study "
                             "(a row of candidates.csv)")
    options = solver_options(solver, rtol, atol, max_step, stick_tau)
    psi0 = base.overrides.get("psi0", Params().psi0)
    todo = [Change(base.name, {**base.overrides, "psi0": psi0 + k * REPEAT_PSI0_RAD},
                   base.key, base.factor, base.code) for k in range(1, count + 1)]
    planned = [_cases(c, duration, options) for c in todo]
    with case_runner(Path(out), workers, None) as run:
        return [_row(change, plan, rows)
                for change, plan, rows in zip(todo, planned, _run_all(planned, run))]


def discrepancy(out="runs/discrepancy", keys=TABLE1_KEYS, factors=FACTORS, duration=5.0,
                refine=3, workers=None, scheduler=None, progress=False,
                iterations=10, solver="rk4", rtol=None, atol=None, max_step=None,
                stick_tau=None) -> dict:
    """Run the discrepancy study (see the module docstring) and return its summary.

    Parameters
    ----------
    out : path-like
        Output folder (created; an existing one is resumed).
    keys : sequence of str
        Parameter keys to scale (default: every key of Table 1).
    factors : sequence of float
        Factors to scale them by (default 0.01, 0.1, 10, 100).
    duration : float
        Simulated time of each case (s; the paper's 5).
    refine : int
        How many keys get the root search on the factor of their best change.
    iterations : int
        Bisection steps of each root search (in log factor).
    workers, scheduler
        As for :func:`rotordrop.sweep`.
    solver, rtol, atol, max_step, stick_tau
        The integrator of every case, as for :func:`rotordrop.simulate` (with RK4 each change
        runs at the largest stable step of 1, 0.5, 0.25 us).

    Returns
    -------
    dict
        ``rows`` (candidates.csv, sorted by score), ``refinement``, ``conclusion``, ``cases``,
        ``wall_s``, ``out``.
    """
    keys = _check_keys(keys)
    factors = _check_factors(factors)
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) \
            or not math.isfinite(duration) or duration <= 0:
        raise ParameterError(f"duration={duration!r} is not allowed: give a finite duration "
                             "> 0 in s")
    if isinstance(refine, bool) or not isinstance(refine, int) or refine < 0:
        raise ParameterError(f"refine={refine!r} is not allowed: give a whole number >= 0")
    start = time.perf_counter()
    todo = changes(keys, factors)
    options = solver_options(solver, rtol, atol, max_step, stick_tau)
    planned = [_cases(c, duration, options) for c in todo]
    out = Path(out)
    with case_runner(out, workers, scheduler, progress=progress) as run:
        table = [_row(change, plan, rows)
                 for change, plan, rows in zip(todo, planned, _run_all(planned, run))]
        flat = [case for plan in planned for case, _, _, _ in plan if case is not None]
        table.sort(key=lambda r: (r["score"] is None, r["score"] if r["score"] is not None
                                  else 0.0))
        write_csv_atomic(out / "candidates.csv", table, COLUMNS)  # before the refinement: kept if it fails
        best_of_each_key = {}
        for r in table:  # sorted: the first row of a key is its best
            if r["factor"] is not None and r["score"] is not None:
                best_of_each_key.setdefault(r["key"], r)
        refinement = [_refine(row, keys, factors, duration, run, iterations, options)
                      for row in list(best_of_each_key.values())[:refine]]
    from .sweeps import case_key
    cases = len({case_key(c) for c in flat}) + sum(r.get("runs", 0) for r in refinement)
    conclusion = _conclusion(table, refinement)
    summary = {"keys": list(keys), "factors": list(factors), "duration_s": duration,
               **options.to_dict(),
               "changes": len(table), "cases": cases, "paper": PAPER,
               "score": "sqrt(mean over the six numbers of ln(x / x_paper)^2)",
               "consistent_if": "each average within 5 % and each maximum within 25 %",
               "conclusion": conclusion, "refinement": refinement,
               "wall_s": time.perf_counter() - start, "out": str(out)}
    write_json_atomic(out / "refinement.json", refinement)
    write_json_atomic(out / "discrepancy.json", summary)
    return {**summary, "rows": table}


def _refine(row: dict, keys, factors, duration: float, run, iterations: int,
            options: SolverOptions = SolverOptions()) -> dict:
    """Bisect log(factor) of ``row``'s key between the two tried factors nearest to its own
    whose uncontrolled peaks straddle 11.78 kN; then the paper's three cases at the root."""
    key = row["key"]
    default = getattr(Params(), key)
    target = PAPER["none"]["max_radial_force_N"]

    def peak(f):
        """The uncontrolled peak (N) with the key times ``f``, or None if it cannot run."""
        change = Change(f"{key} x{f:.6g}", {key: default * f} if f != 1 else {}, key, f)
        plan = _cases(change, duration, options)[:1]
        row = _run_all([plan], run)[0][0]
        return row["max_radial_force_N"] if row is not None and row["status"] == "ok" else None

    tried = sorted(set(factors) | {1.0})
    values = {f: peak(f) for f in tried}
    runs = len(tried)
    best = row["factor"]
    brackets = [(a, b) for a, b in zip(tried[:-1], tried[1:])
                if values[a] is not None and values[b] is not None
                and (values[a] - target) * (values[b] - target) <= 0]
    entry = {"change": row["change"], "key": key, "factor": best,
             "tried": {f"{f:g}": values[f] for f in tried}}
    if not brackets:
        return {**entry, "root_factor": None, "runs": runs,
                "note": f"no two tried factors of {key} straddle {target:g} N: the uncontrolled "
                        "peak does not reach the paper's in this range"}
    lo, hi = min(brackets, key=lambda ab: abs(math.log(math.sqrt(ab[0] * ab[1]) / best)))
    v_lo = values[lo]
    history = []
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        v_mid = peak(mid)
        runs += 1
        history.append({"factor": mid, "none_max_N": v_mid})
        if v_mid is None:
            break
        if (v_lo - target) * (v_mid - target) <= 0:
            hi = mid
        else:
            lo, v_lo = mid, v_mid
    root = math.sqrt(lo * hi)
    change = Change(f"{key} x{root:.4g}", {key: default * root}, key, root)
    plan = _cases(change, duration, options)
    numbers_row = _row(change, plan, _run_all([plan], run)[0])
    runs += sum(c is not None for c, _, _, _ in plan)
    return {**entry, "bracket": [lo, hi], "root_factor": root, "bisection": history,
            "at_root": numbers_row, "runs": runs,
            "note": "the uncontrolled peak is the peak of a chaotic whirl: it is not monotonic "
                    "in the factor, and the root is one crossing of 11.78 kN"}


def _n(value, spec: str = ".0f") -> str:
    """A number for the conclusion's text, or "n/a" where a case could not run."""
    return "n/a" if value is None else format(value, spec)


def _conclusion(table: list[dict], refinement: list[dict]) -> str:
    good = [r["change"] for r in table if r["consistent"]]
    at_roots = [r for r in refinement if r.get("at_root")]
    root_good = [r["at_root"]["change"] for r in at_roots if r["at_root"]["consistent"]]
    best = next((r for r in table if r["score"] is not None), None)
    parts = []
    if good or root_good:
        parts.append("Consistent with all six numbers (averages within 5 %, maxima within "
                     f"25 %): {', '.join(good + root_good)}.")
    else:
        parts.append("No single change of those tried is consistent with all six of the "
                     "paper's numbers (averages within 5 %, maxima within 25 %).")
    if best is not None:
        parts.append(f"The nearest is {best['change']} (score {best['score']:.3f}): "
                     f"uncontrolled {_n(best['none_max_N'])} N / {_n(best['none_mean_N'], '.1f')}"
                     f" N, velocity {_n(best['velocity_max_N'])} N / "
                     f"{_n(best['velocity_mean_N'], '.2f')} N, whirl {_n(best['whirl_max_N'])} N"
                     f" / {_n(best['whirl_mean_N'], '.2f')} N, against the paper's "
                     f"{paper_numbers()}.")
    for r in at_roots:
        a = r["at_root"]
        parts.append(f"{r['key']} x{r['root_factor']:.3g} gives the paper's 11.78 kN "
                     f"(there: {_n(a['none_max_N'])} N; uncontrolled average "
                     f"{_n(a['none_mean_N'], '.1f')} N; velocity {_n(a['velocity_max_N'])} N / "
                     f"{_n(a['velocity_mean_N'], '.2f')} N; whirl {_n(a['whirl_max_N'])} N / "
                     f"{_n(a['whirl_mean_N'], '.2f')} N; score {_n(a['score'], '.3f')}"
                     f"{'' if a['status'] == 'ok' else ', ' + a['status']}).")
    return " ".join(parts)
