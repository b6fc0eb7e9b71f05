"""Does the adaptive solver re-levitate more often than RK4 near the recontrol maps' boundaries?

    python verification/recontrol_lean.py --cells 300 --seed 2026 --out runs/recontrol-lean

The grid of the report's recontrol maps (RK4 at 1 us, resumable in OUT/grid) gives each map's
boundary cells (a neighbour with the other verdict). ``--cells`` fresh cells are drawn by seed
near them: a boundary cell chosen uniformly, then its capacity and its outage (outage map) or
unbalance (unbalance map) uniform between its two grid neighbours. Each fresh cell is dropped
with the adaptive solver, RK4 at 1 us and RK4 at 0.25 us (each resumable in OUT/SOLVER), and
the paired verdicts compared by McNemar's exact test; the re-levitated fractions get Wilson
intervals and their paired difference a 95 % interval (Newcombe's method 10, from the Wilson
intervals). Writes OUT/lean.json and prints the table.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from rotordrop.solvers import solver_options
from rotordrop.studies.recontrol_maps import make_plan, recontrol
from rotordrop.studies.sweeps import case_runner
from rotordrop.studies.uncertainty import paired_p, wilson

SETTINGS = {"adaptive": ("adaptive", 1e-6), "rk4_1us": ("rk4", 1e-6),
            "rk4_0.25us": ("rk4", 2.5e-7)}


def draw_cells(rows: list[dict], count: int, seed: int) -> list[dict]:
    """``count`` fresh cells near the boundary cells of ``rows`` (recontrol.csv's rows)."""
    rng = np.random.default_rng(seed)
    boundary = [r for r in rows if r["neighbours_disagree"]]
    axes = {}
    for r in rows:
        axes.setdefault((r["map"], "capacity"), set()).add(r["amb_capacity_N"])
        axes.setdefault((r["map"], "outage"), set()).add(r["amb_off_s"])
        axes.setdefault((r["map"], "ed"), set()).add(r["ed_m"])
    axes = {k: sorted(v) for k, v in axes.items()}

    def around(values, value):
        i = values.index(value)
        return values[max(i - 1, 0)], values[min(i + 1, len(values) - 1)]

    cells = []
    for k in rng.integers(0, len(boundary), count):
        r = boundary[k]
        lo, hi = around(axes[(r["map"], "capacity")], r["amb_capacity_N"])
        cell = {"map": r["map"], "strategy": r["strategy"],
                "amb_capacity_N": float(rng.uniform(lo, hi)), "amb_off_s": r["amb_off_s"],
                "ed_m": r["ed_m"]}
        if r["map"] == "outage":
            lo, hi = around(axes[("outage", "outage")], r["amb_off_s"])
            cell["amb_off_s"] = float(rng.uniform(lo, hi))
        else:
            lo, hi = around(axes[("unbalance", "ed")], r["ed_m"])
            cell["ed_m"] = float(rng.uniform(lo, hi))
        cells.append(cell)
    return cells


def newcombe_difference(a: int, b: int, both: int, n: int) -> tuple[float, float, float]:
    """The paired difference of two proportions (first minus second) with Newcombe's 95 %
    interval (method 10: Wilson intervals of each, with the phi correlation of the pairs).
    ``a``: first only, ``b``: second only, ``both``: both, ``n``: pairs."""
    p1, p2 = (a + both) / n, (b + both) / n
    _, l1, u1 = wilson(a + both, n)
    _, l2, u2 = wilson(b + both, n)
    neither = n - a - b - both
    denominator = math.sqrt((a + both) * (neither + b) * (b + both) * (neither + a))
    phi = 0.0 if denominator == 0 else (both * neither - a * b) / denominator
    d = p1 - p2
    low = d - math.sqrt(max((p1 - l1) ** 2 - 2 * phi * (p1 - l1) * (u2 - p2) + (u2 - p2) ** 2, 0))
    high = d + math.sqrt(max((u1 - p1) ** 2 - 2 * phi * (u1 - p1) * (p2 - l2) + (p2 - l2) ** 2,
                             0))
    return d, low, high


def refine(run, solver: str, dt: float, seed: int, bracket, strategy: str, outage: float,
           resolution: float = 2.0) -> dict:
    """The smallest capacity's bisection inside the grid ``bracket`` (N) as the recontrol study
    does it, but each drop at a spin phase psi0 drawn from ``seed``: one sample of where a
    chaotic drop's outcome turns, so that several seeds give its spread on each solver."""
    rng = np.random.default_rng(seed)
    lo, hi = bracket
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        plan = make_plan(dt=dt, solver=solver_options(solver, None, None, None, None),
                         params={"psi0": float(rng.uniform(0.0, 2.0 * math.pi))})
        row = run([plan.case(strategy, mid, outage, plan.table1_ed)])[0]
        lo, hi = (lo, mid) if row["relevitated"] else (mid, hi)
    return {"seed": seed, "refined_bracket_N": [lo, hi]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cells", type=int, default=300)
    parser.add_argument("--seed", type=int, default=2026)
    parser.add_argument("--out", type=Path, default=Path("runs/recontrol-lean"))
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--refine-seeds", type=int, default=8, metavar="K",
                        help="seeds of whirl-pd's smallest-capacity refinement a solver")
    args = parser.parse_args(argv)
    grid = recontrol(out=args.out / "grid", workers=args.workers, solver="rk4")
    cells = draw_cells(grid["rows"], args.cells, args.seed)
    verdicts = {}
    for label, (solver, dt) in SETTINGS.items():
        plan = make_plan(dt=dt, solver=solver_options(solver, None, None, None, None))
        with case_runner(args.out / label, args.workers, None) as run:
            rows = run([plan.case(c["strategy"], c["amb_capacity_N"], c["amb_off_s"],
                                  c["ed_m"]) for c in cells])
        verdicts[label] = [bool(r["relevitated"]) for r in rows]
        print(f"{label}: {sum(verdicts[label])} of {len(cells)} re-levitated", flush=True)
    n = len(cells)
    rates = {label: dict(zip(("p", "low", "high"), wilson(sum(v), n)))
             for label, v in verdicts.items()}
    pairs = {}
    for first, second in (("adaptive", "rk4_1us"), ("adaptive", "rk4_0.25us"),
                          ("rk4_1us", "rk4_0.25us")):
        a = sum(x and not y for x, y in zip(verdicts[first], verdicts[second]))
        b = sum(y and not x for x, y in zip(verdicts[first], verdicts[second]))
        both = sum(x and y for x, y in zip(verdicts[first], verdicts[second]))
        d, low, high = newcombe_difference(a, b, both, n)
        pairs[f"{first} - {second}"] = {"first_only": a, "second_only": b,
                                         "mcnemar_p": paired_p(a, b), "difference": d,
                                         "difference_95": [low, high]}
    by_map = {}
    for m in ("outage", "unbalance"):
        for strategy in sorted({c["strategy"] for c in cells}):
            idx = [i for i, c in enumerate(cells) if c["map"] == m and c["strategy"] == strategy]
            by_map[f"{m} {strategy}"] = {label: [sum(verdicts[label][i] for i in idx), len(idx)]
                                         for label in verdicts}
    refinements = {}
    entry = next(e for e in grid["smallest_capacity"] if e["strategy"] == "whirl-pd")
    if entry.get("refined_bracket_N"):
        outage = entry["amb_off_s"]
        for label, (solver, dt) in SETTINGS.items():
            with case_runner(args.out / f"refine-{label}", args.workers, None) as run:
                refinements[label] = [refine(run, solver, dt, args.seed + k, entry["bracket_N"],
                                             "whirl-pd", outage)
                                      for k in range(args.refine_seeds)]
            uppers = [r["refined_bracket_N"][1] for r in refinements[label]]
            print(f"whirl-pd smallest capacity, {label}: " + ", ".join(f"{u:.1f}"
                                                                       for u in uppers)
                  + f" N (median {np.median(uppers):.1f})", flush=True)
    out = {"cells": cells, "seed": args.seed, "verdicts": verdicts, "rates": rates,
           "whirl_pd_refinements": refinements,
           "pairs": pairs, "by_map_and_strategy": by_map,
           "grid_boundary_cells": sum(1 for r in grid["rows"] if r["neighbours_disagree"])}
    (args.out / "lean.json").write_text(json.dumps(out, indent=1))
    for label, r in rates.items():
        print(f"{label:<12} {r['p']:.3f} [{r['low']:.3f}, {r['high']:.3f}]")
    for name, p in pairs.items():
        print(f"{name:<24} {p['first_only']:>3} / {p['second_only']:<3} McNemar p "
              f"{p['mcnemar_p']:.3g}, difference {p['difference']:+.3f} "
              f"[{p['difference_95'][0]:+.3f}, {p['difference_95'][1]:+.3f}]")
    for name, counts in by_map.items():
        print(f"  {name:<24} " + ", ".join(f"{k} {v[0]}/{v[1]}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
