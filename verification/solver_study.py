"""The 400-phase study behind the check ``solver_probability`` (issue 21): P(sustained backward
whirl) over random drop phases at 8-14 N, velocity and whirl damping, on the adaptive solver at
its defaults and ten times tighter, and on RK4 at 0.25 us; then, a cell each and with Holm's
correction over the cells, Fisher's exact test of the two counts
(rotordrop.studies.uncertainty.compare_studies) and McNemar's exact test of the samples whose
verdict differs (compare_paired: sample j is the same phase on every setting).

Not part of ``nox -s verify``: RK4 at 0.25 us costs about 2 s a 2.5 s drop, 3200 drops about
an hour on two cores (the adaptive settings a few minutes each). Resumable: each setting's
sweep keeps its cases in ``OUT/SETTING/cases``. Usage::

    python verification/solver_study.py [--out runs/solver-study] [--samples 400]
        [--forces 8,10,12,14] [--controls velocity,whirl] [--settings adaptive,rk4-0.25us]

A subset of forces, controls or settings (in a folder of its own: a sweep's folder holds one
grid) runs those cells alone, and sample j is the same phase in every cell, so a cell run
alone is that cell of the whole study; each setting run is compared with ``adaptive``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

SETTINGS = {
    "adaptive": dict(solver="adaptive", dt=1e-6, record_every=1000),
    "adaptive-tight": dict(solver="adaptive", dt=1e-6, record_every=1000, rtol=1e-8,
                           atol=1e-11),
    "rk4-0.25us": dict(solver="rk4", dt=2.5e-7, record_every=4000),
}


def main(argv=None) -> int:
    import rotordrop as rd
    from rotordrop.io import write_json_atomic
    from rotordrop.studies.uncertainty import compare_paired, compare_studies
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/solver-study"))
    parser.add_argument("--samples", type=int, default=400)
    parser.add_argument("--forces", default="8,10,12,14")
    parser.add_argument("--controls", default="velocity,whirl")
    parser.add_argument("--settings", default=",".join(SETTINGS))
    args = parser.parse_args(argv)
    forces = [float(f) for f in args.forces.split(",")]
    controls = tuple(args.controls.split(","))
    names = args.settings.split(",")
    unknown = [name for name in names if name not in SETTINGS]
    if unknown or "adaptive" not in names:
        parser.error(f"--settings {args.settings!r}: a comma-separated choice of "
                     f"{', '.join(SETTINGS)}, with adaptive among them")
    tables = {}
    for name in names:
        options = SETTINGS[name]
        study = rd.sweep(controls=controls, grid=[("force", forces)],
                         samples=args.samples, seed=2024,
                         vary={"psi0": "uniform:0:6.283185307179586"}, duration=2.5,
                         rrd=False, threshold=False, out=args.out / name, **options)
        tables[name] = study
        for row in study["probability"]:
            print(f"{name:15} {row['control']:9} {row['force_N']:5g} N  "
                  f"{row['backward_whirl']:4d} of {row['samples']}  p = {row['p']:.3f} "
                  f"[{row['p_low']:.3f}, {row['p_high']:.3f}]")
    summary = {}
    for other in (name for name in names if name != "adaptive"):
        summary[other] = compare_studies(tables["adaptive"]["probability"],
                                         tables[other]["probability"])
        summary[f"{other}_paired"] = compare_paired(tables["adaptive"]["rows"],
                                                    tables[other]["rows"])
        by_cell = {(c["control"], c["force_N"]): c for c in summary[f"{other}_paired"]}
        for cell in summary[other]:
            paired = by_cell[(cell["control"], float(cell["force_N"]))]
            print(f"adaptive against {other}: {cell['control']} {cell['force_N']:g} N "
                  f"Fisher p = {cell['p_value']:.3f}"
                  + ("  DIFFER (Holm)" if cell["differ"] else "")
                  + f"; {paired['first_only']} whirl on adaptive only, "
                  f"{paired['second_only']} on {other} only, McNemar p = "
                  f"{paired['p_value']:.3f}" + ("  DIFFER (Holm)" if paired["differ"] else ""))
    summary["design_force"] = {name: t["design_force"] for name, t in tables.items()}
    write_json_atomic(args.out / "comparison.json", summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
