"""Recontrol maps: can the magnetic bearing, with the force it really has, bring a dropped rotor
back into suspension?

:func:`recontrol` (also ``rotordrop recontrol``) runs drops with the magnetic actuator
(``actuator = magnetic``) over two maps, for each strategy:

``outage``
    AMB capacity F_sat against the outage that dropped the rotor (``amb_off_s``), at the
    unbalance of the parameters (Table 1: ed = 30 um, 1000 rad/s);
``unbalance``
    AMB capacity against the disk unbalance ed, after the outage ``unbalance_outage_s``.

Strategies: ``pd`` (the pd law from the AMB's return), ``velocity-pd`` and ``whirl-pd`` (the
paper's damping law from the return, then pd once the journal has stayed in the lower half of
the bearing for ``switch_hold_s``: ``--switch-at auto``). The damping law asks for the magnet's
whole capacity unless ``damping_force`` fixes it; through the magnets it gets only what they
give at that position and current.

A case has re-levitated when, from a time t_r to the end of the run, the contact force is zero
and the journal stays within half the clearance of the centre, with at least 0.2 s after t_r
(:mod:`rotordrop.simulation`). Near the boundary of a map one drop is one sample of a chaotic
process (the phase of a bounce decides it), so every cell records how many of its four
neighbours disagree with it, and the figures outline those cells.

Written to the output folder: ``recontrol.csv`` (one row a case), ``recontrol.json`` (the
plan, its size, the smallest capacity per strategy after the longest outage, refined by
bisection, and the answers for the paper's own AMB), ``recontrol_<strategy>.svg`` (both maps of
a strategy) and ``cases/`` (the resumable cache of the shared case engine).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io import write_csv_atomic, write_json_atomic, write_svg_atomic
from ..params import ParameterError, Params, from_mapping
from ..run_metrics import RELEVITATION_HOLD_S
from ..solvers import SolverOptions, solver_options
from .sweeps import case_runner, four_neighbours, make_case

STRATEGIES = {"pd": ("pd", None), "velocity-pd": ("velocity", "pd"),
              "whirl-pd": ("whirl", "pd")}
CAPACITIES_N = (50.0, 60.0, 72.0, 85.0, 100.0, 115.0, 130.0, 150.0, 175.0, 200.0, 250.0, 300.0)
OUTAGES_S = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5)
UNBALANCES_M = (0.0, 5e-6, 10e-6, 15e-6, 20e-6, 25e-6, 30e-6)
# a rotor other than the paper's: the unbalance map's axis scales every unbalance of its file
UNBALANCE_SCALES = (0.0, 0.25, 0.5, 0.75, 1.0)
PAPER_CAPACITY_N = 72.0
CSV_COLUMNS = ("map", "strategy", "amb_capacity_N", "amb_off_s", "ed_m", "relevitated",
               "relevitation_time_s", "time_to_relevitate_s", "max_radial_force_N",
               "mean_radial_force_N", "max_amb_force_N", "max_control_current_A",
               "amb_saturated_fraction", "switch_time_s", "backward_whirl_s",
               "sustained_backward_whirl", "response_form", "status", "neighbours",
               "neighbours_disagree", "case", "unbalance_scale")


@dataclass(frozen=True)
class RecontrolPlan:
    """The validated inputs of a recontrol study."""

    strategies: tuple = tuple(STRATEGIES)
    capacities: tuple = CAPACITIES_N
    outages: tuple = OUTAGES_S
    unbalances: tuple = UNBALANCES_M
    unbalance_outage_s: float = 0.5
    duration: float = 1.0
    dt: float = 1e-6
    damping_force: float | None = None
    base: dict = field(default_factory=dict)
    resolution: float = 2.0
    solver: SolverOptions = SolverOptions()
    rotor: object = None  # a Rotor other than the paper's, or None

    @property
    def unbalance_key(self) -> str:
        """The unbalance map's key: the paper's disk eccentricity ed (m), or another rotor's
        ``rotor.unbalance_scale`` (its file's unbalances times this)."""
        return "ed" if self.rotor is None else "rotor.unbalance_scale"

    @property
    def unbalance_column(self) -> str:
        return "ed_m" if self.rotor is None else "unbalance_scale"

    def case(self, strategy: str, capacity: float, outage: float, ed: float) -> dict:
        """The drop of one cell; the same physical drop in both maps is the same case."""
        control, then = STRATEGIES[strategy]
        force = capacity if self.damping_force is None else self.damping_force
        params = {**self.base, "actuator": "magnetic", "amb_capacity": float(capacity),
                  "amb_off_s": float(outage), self.unbalance_key: float(ed)}
        return make_case(control, force if control != "pd" else 0.0, params, self.duration,
                         self.dt, 1000, label={"strategy": strategy},
                         then=then, switch_at="auto" if then else None, solver=self.solver,
                         rotor=self.rotor)

    @property
    def table1_ed(self) -> float:
        """The unbalance of the outage map: Table 1's ed, or another rotor's own scale."""
        if self.rotor is not None:
            return float(self.rotor.values.get("unbalance_scale", 1.0))
        return from_mapping(self.base).ed


def _values(name: str, values, low: float, low_ok: bool, unit: str) -> tuple:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ParameterError(f"{name}={values!r} is not allowed: give a list of values in {unit}")
    values = tuple(values)
    if not values:
        raise ParameterError(f"{name}=() is not allowed: give one value or more in {unit}")
    for v in values:
        ok = (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
              and (v >= low if low_ok else v > low))
        if not ok:
            bound = f">= {low:g}" if low_ok else f"> {low:g}"
            raise ParameterError(f"{name} value {v!r} is not allowed: give finite values "
                                 f"{bound} in {unit}")
    return tuple(sorted(float(v) for v in set(values)))


def make_plan(strategies=tuple(STRATEGIES), capacities=CAPACITIES_N, outages=OUTAGES_S,
              unbalances=UNBALANCES_M, unbalance_outage_s=0.5, duration=1.0, dt=1e-6,
              damping_force=None, params=None, resolution=2.0,
              solver: SolverOptions | None = None, rotor=None) -> RecontrolPlan:
    """Validate a recontrol study before any run; raise ParameterError on the first problem.
    With a ``rotor`` other than the paper's, ``unbalances`` are scales of its unbalances
    (default UNBALANCE_SCALES)."""
    from ..rotors import Rotor
    rotor = None if rotor is None else Rotor.load(rotor)
    if rotor is not None and rotor.is_paper:
        rotor = None
    if rotor is not None and tuple(unbalances) == UNBALANCES_M:
        unbalances = UNBALANCE_SCALES
    strategies = tuple(strategies)
    for s in strategies or ("",):
        if s not in STRATEGIES:
            raise ParameterError(f"strategy {s!r} is not allowed: choose from "
                                 + ", ".join(STRATEGIES))
    if isinstance(params, Params):
        defaults = Params().to_dict()
        base = {k: v for k, v in params.to_dict().items() if v != defaults[k]}
    else:
        base = dict(params or {})
    from_mapping(base)
    capacities = _values("capacities", capacities, 0.0, False, "N")
    outages = _values("outages", outages, 0.0, True, "s")
    unbalances = _values("unbalances", unbalances, 0.0, True, "m" if rotor is None else "1")
    longest = max(max(outages), float(unbalance_outage_s))
    if not (isinstance(duration, (int, float)) and math.isfinite(duration)
            and duration >= longest + RELEVITATION_HOLD_S):
        raise ParameterError(f"duration={duration!r} is not allowed: a re-levitation needs "
                             f"{RELEVITATION_HOLD_S:g} s after it, so give at least the "
                             f"longest outage + {RELEVITATION_HOLD_S:g} s = "
                             f"{longest + RELEVITATION_HOLD_S:g} s")
    if damping_force is not None and not (isinstance(damping_force, (int, float))
                                          and math.isfinite(damping_force)
                                          and damping_force >= 0):
        raise ParameterError(f"damping_force={damping_force!r} is not allowed: give a force "
                             ">= 0 in N, or none for the magnet's capacity")
    if not (isinstance(resolution, (int, float)) and resolution > 0):
        raise ParameterError(f"resolution={resolution!r} is not allowed: give a force > 0 in N")
    plan = RecontrolPlan(strategies, capacities, outages, unbalances, float(unbalance_outage_s),
                         float(duration), dt, damping_force, base, float(resolution),
                         solver or SolverOptions(), rotor)
    for strategy in strategies:  # every combination of inputs is checked by make_case
        plan.case(strategy, capacities[0], longest, unbalances[-1])
    return plan


def _cells(plan: RecontrolPlan) -> list[tuple]:
    """(map, strategy, capacity, outage, ed) of every cell of both maps."""
    cells = []
    for strategy in plan.strategies:
        for outage in plan.outages:
            for capacity in plan.capacities:
                cells.append(("outage", strategy, capacity, outage, plan.table1_ed))
        for ed in plan.unbalances:
            for capacity in plan.capacities:
                cells.append(("unbalance", strategy, capacity, plan.unbalance_outage_s, ed))
    return cells


def _row(cell, case_row: dict, column: str = "ed_m") -> dict:
    where, strategy, capacity, outage, ed = cell
    t_r = case_row["relevitation_time_s"]
    return {"map": where, "strategy": strategy, "amb_capacity_N": capacity, "amb_off_s": outage,
            "ed_m": None, "unbalance_scale": None, column: ed,
            "relevitated": bool(case_row["relevitated"]),
            "relevitation_time_s": t_r,
            "time_to_relevitate_s": None if t_r is None else max(0.0, t_r - outage),
            **{k: case_row.get(k) for k in CSV_COLUMNS[8:-4]}, "case": case_row["case"]}


def mark_disagreement(rows: list[dict]) -> None:
    """Give every row ``neighbours`` (how many of its four grid neighbours exist) and
    ``neighbours_disagree`` (how many of them re-levitate where it does not, or the reverse)."""
    groups = {}
    for row in rows:
        axis = ("amb_off_s" if row["map"] == "outage" else
                "ed_m" if row.get("ed_m") is not None else "unbalance_scale")
        groups.setdefault((row["map"], row["strategy"]), {})[
            (row["amb_capacity_N"], row[axis])] = row
    for cells in groups.values():
        xs = sorted({x for x, _ in cells})
        ys = sorted({y for _, y in cells})
        for (x, y), row in cells.items():
            i, j = xs.index(x), ys.index(y)
            near = [cells.get((xs[a], ys[b])) for a, b in four_neighbours(i, j, len(xs),
                                                                           len(ys))]
            near = [n for n in near if n is not None]
            row["neighbours"] = len(near)
            row["neighbours_disagree"] = sum(n["relevitated"] != row["relevitated"]
                                             for n in near)


def smallest_capacity(rows: list[dict], strategy: str, outage: float, run, plan) -> dict:
    """The smallest capacity (N) from which every capacity of the grid re-levitates the rotor
    after ``outage``, bracketed on the grid and refined by bisection to ``plan.resolution``."""
    column = sorted((r for r in rows if r["map"] == "outage" and r["strategy"] == strategy
                     and r["amb_off_s"] == outage), key=lambda r: r["amb_capacity_N"])
    capacities = [r["amb_capacity_N"] for r in column]
    ok = [r["relevitated"] for r in column]
    entry = {"strategy": strategy, "amb_off_s": outage, "grid_capacities_N": capacities,
             "grid_relevitated": ok}
    failing = [i for i, v in enumerate(ok) if not v]
    if not failing:
        return {**entry, "smallest_capacity_N": capacities[0], "bracket_N": [None, capacities[0]],
                "note": "every grid capacity re-levitates: the smallest is at or below the "
                        "grid's first"}
    last = failing[-1]
    if last == len(ok) - 1:
        non_monotonic = any(ok[:-1])
        return {**entry, "smallest_capacity_N": None, "bracket_N": [capacities[-1], None],
                "non_monotonic": non_monotonic,
                "note": "the largest grid capacity does not re-levitate the rotor" + (
                    " (some smaller ones do: a chaotic boundary)" if non_monotonic
                    else ", nor does any below it")}
    lo, hi = capacities[last], capacities[last + 1]
    history = []
    while hi - lo > plan.resolution:
        mid = 0.5 * (lo + hi)
        row = run([plan.case(strategy, mid, outage, plan.table1_ed)])[0]
        history.append({"amb_capacity_N": mid, "relevitated": bool(row["relevitated"])})
        lo, hi = (lo, mid) if row["relevitated"] else (mid, hi)
    return {**entry, "smallest_capacity_N": hi, "bracket_N": [capacities[last],
                                                               capacities[last + 1]],
            "refined_bracket_N": [lo, hi], "resolution_N": plan.resolution,
            "bisection": history, "non_monotonic": any(ok[:last]),
            "note": "a single drop a capacity: near the bracket the outcome depends on the phase "
                    "of the bounces"}


def paper_questions(plan: RecontrolPlan) -> list[tuple]:
    """The questions the report answers for the paper's own AMB: (question, strategy, capacity,
    outage, ed)."""
    ed, longest = plan.table1_ed, max(plan.outages)
    questions = [
        ("paper AMB (72 N), Table 1 unbalance: pd holds the rotor at 1000 rad/s (no outage)",
         "pd", PAPER_CAPACITY_N, 0.0, ed),
        (f"paper AMB, Table 1: pd re-levitates after a {longest:g} s outage",
         "pd", PAPER_CAPACITY_N, longest, ed),
        ("paper AMB, no unbalance (ed = 0): pd holds the rotor", "pd", PAPER_CAPACITY_N, 0.0, 0.0),
        (f"paper AMB, ed = 0: pd re-levitates after a {longest:g} s outage",
         "pd", PAPER_CAPACITY_N, longest, 0.0),
        ("150 N AMB, Table 1: pd holds the rotor", "pd", 150.0, 0.0, ed),
        (f"150 N AMB, Table 1: pd re-levitates after a {longest:g} s outage",
         "pd", 150.0, longest, ed),
    ]
    if plan.rotor is None:
        return questions
    # another rotor: the same questions for its own unbalance, the capacity at every plane
    words = {"Table 1 unbalance": "its unbalance", "Table 1": "its unbalance",
             "ed = 0": "unbalance scale 0", "paper AMB": "72 N AMBs"}
    out = []
    for text, *cell in questions:
        for old, new in words.items():
            text = text.replace(old, new)
        out.append((f"rotor {plan.rotor.name}, {text}", *cell))
    return out


def recontrol(out="runs/recontrol", strategies=tuple(STRATEGIES), capacities=CAPACITIES_N,
              outages=OUTAGES_S, unbalances=UNBALANCES_M, unbalance_outage_s=0.5,
              duration=1.0, dt=1e-6, damping_force=None, params=None, resolution=2.0,
              workers=None, scheduler=None, progress=False, solver="rk4", rtol=None, atol=None,
              max_step=None, stick_tau=None, rotor=None) -> dict:
    """Run the recontrol maps (see the module docstring) and return their summary.

    Parameters
    ----------
    out : path-like
        Output folder (created; an existing one is resumed).
    strategies : sequence of {"pd", "velocity-pd", "whirl-pd"}
    capacities : sequence of float
        AMB capacities F_sat (N), both maps' x axis.
    outages : sequence of float
        Outages (s), the first map's y axis.
    unbalances : sequence of float
        Disk eccentricities ed (m), the second map's y axis.
    unbalance_outage_s : float
        The outage of the second map (s).
    duration, dt : float
        Each drop's simulated time and RK4 step (s); the duration must leave 0.2 s after the
        longest outage.
    damping_force : float, optional
        Force the damping laws ask for (N); by default the magnet's capacity.
    params : Params or dict, optional
        Parameters shared by every case (Table 1 by default); the study sets ``actuator``,
        ``amb_capacity``, ``amb_off_s`` and ``ed``.
    resolution : float
        Bisection resolution of the smallest capacity (N).
    workers, scheduler
        As for :func:`rotordrop.sweep`.
    solver, rtol, atol, max_step, stick_tau
        The integrator of every drop, as for :func:`rotordrop.simulate`.
    rotor : Rotor, str or path-like, optional
        The rotor (default ``paper``); with another, the unbalance map's axis is
        ``rotor.unbalance_scale`` (column ``unbalance_scale``, the file's unbalances times it,
        default 0 to 1) and every AMB plane gets the capacity.

    Returns
    -------
    dict
        ``rows`` (one a cell, the columns of ``recontrol.csv``), ``smallest_capacity``,
        ``answers``, ``cases``, ``wall_s``, ``out``.
    """
    plan = make_plan(strategies, capacities, outages, unbalances, unbalance_outage_s, duration,
                     dt, damping_force, params, resolution,
                     solver_options(solver, rtol, atol, max_step, stick_tau), rotor)
    out = Path(out)
    start = time.perf_counter()
    cells = _cells(plan)
    questions = paper_questions(plan)
    with case_runner(out, workers, scheduler, progress=progress) as run:
        case_rows = run([plan.case(s, c, o, e) for _, s, c, o, e in cells]
                        + [plan.case(s, c, o, e) for _, s, c, o, e in questions])
        rows = [_row(cell, r, plan.unbalance_column) for cell, r in zip(cells, case_rows)]
        mark_disagreement(rows)
        smallest = [smallest_capacity(rows, s, max(plan.outages), run, plan)
                    for s in plan.strategies]
    answers = []
    for (question, *cell), r in zip(questions, case_rows[len(cells):]):
        answers.append({"question": question, **_row(("answer", *cell), r,
                                                       plan.unbalance_column)})
    unique = len({r["case"] for r in rows} | {a["case"] for a in answers})
    summary = {"plan": {"strategies": list(plan.strategies), "capacities_N": list(plan.capacities),
                        "outages_s": list(plan.outages), "unbalances_m": list(plan.unbalances),
                        "unbalance_outage_s": plan.unbalance_outage_s,
                        "duration_s": plan.duration, "dt_s": plan.dt,
                        "damping_force_N": plan.damping_force, "params": plan.base,
                        "rotor": plan.rotor.name if plan.rotor is not None else "paper",
                        **plan.solver.to_dict()},
               "cells": len(rows), "cases": unique + sum(len(s.get("bisection", []))
                                                         for s in smallest),
               "smallest_capacity": smallest, "answers": answers,
               "wall_s": time.perf_counter() - start, "out": str(out)}
    write_csv_atomic(out / "recontrol.csv", rows, CSV_COLUMNS)
    write_json_atomic(out / "recontrol.json", summary)
    for strategy in plan.strategies:
        write_svg_atomic(out / f"recontrol_{strategy}.svg", map_figure(rows, strategy,
                                                                      plan.unbalance_column))
    return {**summary, "rows": rows}


def map_figure(rows: list[dict], strategy: str, unbalance_column: str = "ed_m"):
    """Both maps of one strategy as a matplotlib figure: colour is the time from the AMB's
    return to re-levitation, grey where the rotor stays down; the number in a cell is the peak
    radial force (kN); a black outline marks a cell that a neighbour disagrees with."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.6), layout="constrained")
    image = None
    for ax, (where, key, scale, label) in zip(axes, (
            ("outage", "amb_off_s", 1.0, "outage amb_off_s (s)"),
            ("unbalance", unbalance_column, 1e6 if unbalance_column == "ed_m" else 1.0,
             "disk unbalance ed (um)" if unbalance_column == "ed_m" else
             "unbalance scale (the rotor's unbalances times)"))):
        sub = [r for r in rows if r["map"] == where and r["strategy"] == strategy]
        if not sub:
            ax.set_visible(False)
            continue
        xs = sorted({r["amb_capacity_N"] for r in sub})
        ys = sorted({r[key] for r in sub})
        grid = np.full((len(ys), len(xs)), np.nan)
        for r in sub:
            i, j = ys.index(r[key]), xs.index(r["amb_capacity_N"])
            if r["relevitated"]:
                grid[i, j] = r["time_to_relevitate_s"]
            edge = r["neighbours_disagree"] > 0
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=np.isnan(grid[i, j]),
                                   facecolor="#d9d9d9", edgecolor="k" if edge else "none",
                                   lw=1.6 if edge else 0, zorder=1 if not edge else 3))
            peak = r["max_radial_force_N"]
            if peak is not None and peak > 0:
                ax.text(j, i, f"{peak / 1e3:.1f}", ha="center", va="center", fontsize=5.5,
                        zorder=4)
        image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto",
                          cmap="viridis", vmin=0.0, zorder=2,
                          vmax=max(0.05, np.nanmax(grid)) if np.isfinite(grid).any() else 1.0)
        ax.set_xlim(-0.5, len(xs) - 0.5)
        ax.set_ylim(-0.5, len(ys) - 0.5)
        ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs], rotation=45)
        ax.set_yticks(range(len(ys)), [f"{v * scale:g}" for v in ys])
        ax.set_xlabel("AMB capacity F_sat (N)")
        ax.set_ylabel(label)
        ax.set_title(f"{strategy}: {where} map", fontsize=8)
        ax.grid(False)
    if image is not None:
        fig.colorbar(image, ax=list(axes), label="time to re-levitate (s)", shrink=0.9)
    fig.suptitle("colour: time from the AMB's return to re-levitation; grey: stays down; "
                 "numbers: peak radial force (kN); outlined: a neighbour disagrees", fontsize=7)
    return fig
