"""Verify's statistical checks alone, for comparing their verdicts across builds and grids.

    python verification/statistical_checks.py --out host.json
    NUMBA_CPU_NAME=generic python verification/statistical_checks.py --out generic.json
    python verification/statistical_checks.py --jitter 1 --out jitter1.json

runs ``adaptive_force_sweep``, ``adaptive_discrepancy``, ``adaptive_regime_map``,
``adaptive_recontrol_maps`` and ``solver_probability`` as ``nox -s verify`` does, judges their
tests in the one error budget (:mod:`rotordrop.checks.budget`) and writes each check's
verdict, criteria and tests' p-values. ``--jitter SEED`` moves every grid: the sweep's forces
and the regime map's speeds by a uniform draw of up to a quarter of a grid step, the recontrol
maps' capacities by up to 2 %, and the probability's phases by another seed. ``--skip`` leaves
checks out by id.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from rotordrop.checks import adaptive_checks as A
from rotordrop.checks.budget import apply_budget
from rotordrop.checks.verification import Check
from rotordrop.studies.recontrol_maps import CAPACITIES_N


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--jitter", type=int, default=None, metavar="SEED")
    parser.add_argument("--skip", nargs="*", default=[])
    args = parser.parse_args(argv)
    grids = {}
    if args.jitter is not None:
        rng = np.random.default_rng(args.jitter)
        grids["forces"] = tuple(float(round(abs(f + rng.uniform(-0.5, 0.5)), 3))
                                for f in A.SWEEP_FORCES)
        grids["omega0"] = tuple(float(round(w + rng.uniform(-50, 50), 1))
                                for w in A.REGIME_OMEGA0)
        grids["capacities"] = tuple(float(round(c * (1 + rng.uniform(-0.02, 0.02)), 2))
                                    for c in CAPACITIES_N)
        grids["seed"] = 2024 + args.jitter
    runs = [
        ("adaptive_force_sweep", lambda: A.check_force_sweep(
            Check, forces=grids.get("forces", A.SWEEP_FORCES))),
        ("adaptive_discrepancy", lambda: A.check_discrepancy(Check)),
        ("adaptive_regime_map", lambda: A.check_regime_map(
            Check, omega0=grids.get("omega0", A.REGIME_OMEGA0))),
        ("adaptive_recontrol_maps", lambda: A.check_recontrol_maps(
            Check, capacities=grids.get("capacities"))),
        ("solver_probability", lambda: A.check_solver_probability(
            Check, seed=grids.get("seed", 2024))),
    ]
    checks, wall = [], {}
    for name, run in runs:
        if name in args.skip:
            continue
        start = time.perf_counter()
        checks.append(run())
        wall[name] = time.perf_counter() - start
        print(f"{name}: {time.perf_counter() - start:.0f} s", flush=True)
    budget = apply_budget(checks)
    out = {"build": {"NUMBA_CPU_NAME": os.environ.get("NUMBA_CPU_NAME", "host"),
                     "NUMBA_OPT": os.environ.get("NUMBA_OPT", "default")},
           "grids": grids, "wall_s": wall, "error_budget": budget,
           "checks": [{"id": c.id, "passed": c.passed, "figure": c.figure, "unit": c.unit,
                       "criteria_passed": c.details.get("criteria_passed", c.passed),
                       "details": c.details} for c in checks]}
    args.out.write_text(json.dumps(out, indent=1, default=str))
    for c in checks:
        tests = c.details.get("statistical_tests", [])
        ps = ", ".join(f"{t['p_value']:.3g}" for t in tests)
        print(f"{'pass' if c.passed else 'FAIL'}  {c.id:<26} figure {c.figure:.4g}"
              f"{'; p ' + ps if ps else ''}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
