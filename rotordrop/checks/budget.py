"""The verification's one error budget: every statistical test of ``nox -s verify`` in one family.

A chaotic drop near a boundary is one sample, so several checks compare the two solvers in
distribution (McNemar's and Fisher's exact tests). Each at 5 % would make a correct build fail
by chance alone in a good share of runs, and a p-value near its threshold would flip with the
last bits of the arithmetic (another CPU, another compiler target). So every such test is
listed in its check's ``details["statistical_tests"]`` and judged here, once, by Holm's
step-down correction over all of them at a family-wise false-alarm rate of
:data:`FAMILY_ALPHA` (1 %) per verify run. A check passes when its deterministic criteria
(``details["criteria_passed"]``) hold and none of its tests is rejected.
"""

from __future__ import annotations

from ..studies.uncertainty import holm_adjusted

FAMILY_ALPHA = 0.01


def statistical_test(name: str, test: str, sample: str, p_value: float, **extra) -> dict:
    """One entry of a check's ``details["statistical_tests"]``: its ``name``, the ``test``
    (e.g. "McNemar exact, two-sided"), what its ``sample`` is, and its raw ``p_value``."""
    return {"name": name, "test": test, "sample": sample, "p_value": float(p_value), **extra}


def apply_budget(checks: list, alpha: float = FAMILY_ALPHA) -> dict:
    """Judge every check's statistical tests together (Holm at family-wise ``alpha``), write
    each test's ``holm_adjusted_p`` and ``rejected`` into it, and set each statistical
    check's ``passed`` to its criteria and its tests together. Returns the budget table:
    ``family_alpha``, ``method``, ``tests`` (check, name, test, sample, p, adjusted p, share,
    rejected) and ``rejected``."""
    entries = [(check, test) for check in checks
               for test in check.details.get("statistical_tests", [])]
    adjusted = holm_adjusted([test["p_value"] for _, test in entries])
    rows = []
    for (check, test), p_adj in zip(entries, adjusted):
        test["holm_adjusted_p"] = p_adj
        test["rejected"] = bool(p_adj <= alpha)
        rows.append({"check": check.id, **test, "share_of_budget": alpha / len(entries)})
    for check in checks:
        tests = check.details.get("statistical_tests")
        if tests is not None:
            check.passed = bool(check.details["criteria_passed"]
                                and not any(t["rejected"] for t in tests))
    return {"family_alpha": alpha, "method": "Holm's step-down over every test of the run",
            "tests": rows, "rejected": sum(r["rejected"] for r in rows)}
