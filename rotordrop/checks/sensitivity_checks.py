"""Verification of the global sensitivity pipeline (part of ``nox -s verify``;
:func:`rotordrop.checks.verification.run_checks` calls it; :mod:`rotordrop.studies.sensitivity`).

- ``sensitivity_ishigami``: the pipeline that a drop study runs (SALib's Saltelli sampling, the
  analysis with its bootstrap, the files), with the Ishigami function sin x1 + 7 sin^2 x2 +
  0.1 x3^4 sin x1 in place of the drops and a fourth, dummy factor that the function does not
  read: each estimated S1 and ST of x1, x2, x3 holds the analytic value (S1 = 0.314, 0.442, 0;
  ST = 0.558, 0.442, 0.244) within its 95 % interval, the dummy's S1, ST and Morris mu_star are
  exactly zero, and a second run with the same seed writes the same ``indices.csv`` byte for
  byte.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

ISHIGAMI_SAMPLES = 1024   # N: 1024 (2 D + 2) = 10240 evaluations of the function
MORRIS_TRAJECTORIES = 50


def check_sensitivity_ishigami(Check):
    """The Ishigami function through the pipeline (module docstring)."""
    from ..studies.sensitivity import ishigami_indices, ishigami_study
    exact = ishigami_indices()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        first = ishigami_study(tmp / "a", samples=ISHIGAMI_SAMPLES, seed=0)
        again = ishigami_study(tmp / "b", samples=ISHIGAMI_SAMPLES, seed=0)
        same_file = (tmp / "a" / "indices.csv").read_bytes() == \
            (tmp / "b" / "indices.csv").read_bytes()
        morris = ishigami_study(tmp / "m", samples=MORRIS_TRAJECTORIES, method="morris", seed=0)
    est = first["indices"]["ishigami"]
    rows, worst = [], 0.0
    for index in ("S1", "ST"):
        for j in range(3):
            ratio = abs(est[index][j] - exact[index][j]) / est[index + "_conf"][j]
            worst = max(worst, ratio)
            rows.append({"index": index, "factor": f"x{j + 1}", "analytic": exact[index][j],
                         "estimate": est[index][j], "conf_95": est[index + "_conf"][j],
                         "error_over_conf": ratio})
    dummy = {"S1": est["S1"][3], "ST": est["ST"][3],
             "mu_star": morris["indices"]["ishigami"]["mu_star"][3]}
    passed = worst <= 1.0 and all(v == 0.0 for v in dummy.values()) and same_file
    return Check("sensitivity_ishigami", "the sensitivity pipeline on the Ishigami function "
                 f"(Saltelli N = {ISHIGAMI_SAMPLES}, 3 factors and a dummy; Morris "
                 f"{MORRIS_TRAJECTORIES} trajectories)", worst,
                 "largest |estimate - analytic| over its 95 % interval",
                 "<= 1 for S1 and ST of x1..x3; the dummy's S1, ST, mu_star exactly 0; the "
                 "same seed gives the same indices.csv", bool(passed),
                 {"indices": rows, "dummy": dummy, "same_file_for_the_same_seed": same_file,
                  "evaluations": first["runs"]})
