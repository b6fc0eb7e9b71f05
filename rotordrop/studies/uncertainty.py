"""Uncertainty: drops at random conditions, and the probability of each outcome with its
confidence interval.

A real drop happens at a random moment (the unbalance phase ``psi0`` is uniform), at a speed
and with a friction known only roughly, and whether it whirls is decided by its first, chaotic
impacts: one run per force is one sample. :func:`rotordrop.sweep` with ``samples`` runs each
grid point ``samples`` times with parameters drawn from the distributions of ``vary``; this
module parses those distributions, makes the draws, and reduces the rows to probabilities.

Draws use common random numbers: sample j is the same draw at every grid point (its generator
is seeded with ``(seed, j)`` alone), so that curves over force are comparable and a table does
not depend on the number of workers or on a resume. ``probability.csv`` gives, per grid point,
the count and the probability of sustained backward whirl and of each response form with the
Wilson score interval at 95 %; ``design_force.json`` the smallest grid force of each strategy
whose upper bound ``p_high`` is below 5 % and below 1 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..forms import FORMS
from ..io import write_csv_atomic, write_json_atomic
from ..params import FIELDS, ParameterError

DISTRIBUTIONS = ("uniform", "normal", "lognormal")
Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile
DESIGN_LEVELS = (0.05, 0.01)


@dataclass(frozen=True)
class Distribution:
    """A parameter's distribution: ``uniform:LOW:HIGH``, ``normal:MEAN:SD`` or
    ``lognormal:MEDIAN:SIGMA`` (SIGMA of the logarithm)."""

    key: str
    kind: str
    a: float
    b: float

    def draw(self, rng: np.random.Generator) -> float:
        if self.kind == "uniform":
            return float(rng.uniform(self.a, self.b))
        if self.kind == "normal":
            return float(rng.normal(self.a, self.b))
        return float(self.a * math.exp(rng.normal(0.0, self.b)))

    @property
    def text(self) -> str:
        return f"{self.key}={self.kind}:{self.a:g}:{self.b:g}"


def parse_distribution(text: str, rotor=None, also=()) -> Distribution:
    """``KEY=DIST`` (from ``--vary``) into a Distribution; ParameterError on anything else."""
    if "=" not in text:
        raise ParameterError(f"--vary {text!r} is not allowed: write KEY=uniform:LOW:HIGH, "
                             "KEY=normal:MEAN:SD or KEY=lognormal:MEDIAN:SIGMA")
    key, spec = (part.strip() for part in text.split("=", 1))
    return make_distribution(key, spec, rotor, also)


def make_distribution(key: str, spec: str, rotor=None, also=()) -> Distribution:
    """The Distribution of parameter ``key`` given as ``DIST`` text, checked; with a rotor,
    ``key`` may be one of its dotted keys (``rotor.psi0``, ``tdb.A.mu_d``); a key in ``also``
    (the sensitivity study's ``fm``) is taken as it is."""
    if key in also:
        pass
    elif "." in key or rotor is not None:
        from ..rotors import Rotor
        from ..rotors.description import key_kind
        try:
            kind = key_kind(key, rotor if rotor is not None else Rotor.paper())
        except ParameterError as exc:
            raise ParameterError(f"--vary key {key!r} is not allowed: {exc}") from None
        if kind in ("choice", "bool", "node"):
            raise ParameterError(f"--vary key {key!r} is not allowed: give a numeric key "
                                 "(not a choice, a switch or a node)")
    elif key not in FIELDS or FIELDS[key].metadata["kind"] in ("choice", "bool"):
        import difflib
        numeric = [k for k, f in FIELDS.items() if f.metadata["kind"] not in ("choice", "bool")]
        near = difflib.get_close_matches(key, numeric, n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"--vary key {key!r} is not allowed: give a numeric parameter "
                             f"key{hint}")
    parts = str(spec).split(":")
    if len(parts) != 3 or parts[0] not in DISTRIBUTIONS:
        raise ParameterError(f"--vary {key}={spec!r} is not allowed: the distribution is one "
                             "of uniform:LOW:HIGH, normal:MEAN:SD, lognormal:MEDIAN:SIGMA")
    kind = parts[0]
    try:
        a, b = float(parts[1]), float(parts[2])
    except ValueError:
        raise ParameterError(f"--vary {key}={spec!r} is not allowed: its two numbers must be "
                             "numbers") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ParameterError(f"--vary {key}={spec!r} is not allowed: give finite numbers")
    if kind == "uniform" and not a <= b:
        raise ParameterError(f"--vary {key}={spec!r} is not allowed: LOW={a:g} > HIGH={b:g}")
    if kind == "normal" and not b > 0:
        raise ParameterError(f"--vary {key}={spec!r} is not allowed: SD={b:g} must be > 0")
    if kind == "lognormal" and not (a > 0 and b > 0):
        raise ParameterError(f"--vary {key}={spec!r} is not allowed: MEDIAN={a:g} and "
                             f"SIGMA={b:g} must be > 0")
    return Distribution(key, kind, a, b)


def distributions(vary, rotor=None, also=()) -> tuple[Distribution, ...]:
    """``vary`` as a dict {key: "DIST"} or a sequence of "KEY=DIST" texts, checked (against
    ``rotor``'s keys when given; a key in ``also`` is taken as it is)."""
    if vary is None:
        return ()
    if isinstance(vary, dict):
        items = [make_distribution(k, v, rotor, also) for k, v in vary.items()]
    elif isinstance(vary, (str, bytes)):
        items = [parse_distribution(vary, rotor, also)]
    else:
        items = [v if isinstance(v, Distribution) else parse_distribution(v, rotor, also)
                 for v in vary]
    keys = [d.key for d in items]
    if len(set(keys)) != len(keys):
        raise ParameterError(f"--vary keys {keys} are not allowed: each key once")
    return tuple(items)


def draws(dists: tuple[Distribution, ...], samples: int, seed: int) -> list[dict]:
    """The drawn values of each sample, [{key: value}] of length ``samples``: sample j from a
    generator seeded with (seed, j), the keys in the order given."""
    out = []
    for j in range(samples):
        rng = np.random.default_rng([seed, j])
        out.append({d.key: d.draw(rng) for d in dists})
    return out


def check_sampling(samples, seed) -> tuple[int, int]:
    """``samples`` (a whole number >= 1) and ``seed`` (a whole number >= 0), checked."""
    for name, value, low in (("samples", samples, 1), ("seed", seed, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise ParameterError(f"{name}={value!r} is not allowed: give a whole number >= {low}")
    return int(samples), int(seed)


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float, float]:
    """(p, low, high): the observed proportion and its Wilson score interval,
    (p + z^2/2n -+ z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n)."""
    if n == 0:
        return math.nan, 0.0, 1.0
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    # at no success (all successes) the bound is 0 (1) exactly, not its rounding
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return p, low, high


PROBABILITY_FIELDS = ("samples", "backward_whirl", "p", "p_low", "p_high")


def probability_rows(rows: list[dict], grid_keys: list[str]) -> list[dict]:
    """One row a grid point (``control``, ``force_N``, the other grid keys), in the order the
    grid points first appear: its sample count, the count and probability of sustained
    backward whirl with the Wilson interval, and the same for each response form
    (``form_<name>``, ``form_<name>_p``, ``..._p_low``, ``..._p_high``)."""
    groups: dict[tuple, list[dict]] = {}
    others = [k for k in grid_keys if k != "force"]
    for row in rows:
        label = (row["control"], row["force_N"]) + tuple(row[k] for k in others)
        groups.setdefault(label, []).append(row)
    out = []
    for label, members in groups.items():
        n = len(members)
        whirl = sum(bool(r["sustained_backward_whirl"]) for r in members)
        p, low, high = wilson(whirl, n)
        entry = {"control": label[0], "force_N": label[1], **dict(zip(others, label[2:])),
                 "samples": n, "backward_whirl": whirl, "p": p, "p_low": low, "p_high": high}
        for form in FORMS:
            count = sum(r["response_form"] == form for r in members)
            fp, flow, fhigh = wilson(count, n)
            entry.update({f"form_{form}": count, f"form_{form}_p": fp,
                          f"form_{form}_p_low": flow, f"form_{form}_p_high": fhigh})
        out.append(entry)
    return out


def design_forces(table: list[dict], grid_keys: list[str], samples: int) -> dict:
    """For each strategy (and each combination of the other grid keys), the smallest grid force
    whose ``p_high`` is below 5 % and below 1 % (None where none is), and the smallest force
    from which every larger grid force stays below."""
    others = [k for k in grid_keys if k != "force"]
    groups: dict[tuple, list[dict]] = {}
    for row in table:
        if row["control"] == "none":
            continue
        groups.setdefault((row["control"],) + tuple(row[k] for k in others), []).append(row)
    out = {}
    for label, members in groups.items():
        members = sorted(members, key=lambda r: r["force_N"])
        entry = {**dict(zip(others, label[1:])), "samples": samples, "confidence": 0.95}
        for level in DESIGN_LEVELS:
            tag = f"{level * 100:g}pct"
            below = [r["force_N"] for r in members if r["p_high"] < level]
            entry[f"force_N_p_high_below_{tag}"] = below[0] if below else None
            stays = None
            for i in range(len(members)):
                if all(r["p_high"] < level for r in members[i:]):
                    stays = members[i]["force_N"]
                    break
            entry[f"force_N_stays_below_{tag}"] = stays
        # with no whirl among n samples p_high is z^2 / (n + z^2): the smallest level n resolves
        entry["smallest_resolvable_p_high"] = Z95 ** 2 / (samples + Z95 ** 2)
        key = label[0] if not others else "|".join(str(v) for v in label)
        out[key] = entry
    return out


def write_probability(out, rows: list[dict], grid_keys: list[str], samples: int) -> dict:
    """Write ``probability.csv`` and ``design_force.json`` into ``out``; return both."""
    from pathlib import Path
    out = Path(out)
    table = probability_rows(rows, grid_keys)
    write_csv_atomic(out / "probability.csv", table, list(table[0]))
    design = design_forces(table, grid_keys, samples)
    write_json_atomic(out / "design_force.json", design)
    return {"probability": table, "design_force": design}


# --- two studies of the same cells compared: do two solvers agree in distribution? ----------------
def two_proportion_p(x1: int, n1: int, x2: int, n2: int) -> float:
    """The two-sided p-value of Fisher's exact test that ``x1`` of ``n1`` and ``x2`` of ``n2``
    come from one proportion (scipy.stats.fisher_exact: exact at the sample sizes of a
    verification check, where the normal approximation is not)."""
    import scipy.stats
    return float(scipy.stats.fisher_exact([[x1, n1 - x1], [x2, n2 - x2]])[1])


def paired_p(first_only: int, second_only: int) -> float:
    """The two-sided p-value of McNemar's exact test on paired verdicts (the same cells run
    twice): of the cells where they part, ``first_only`` have the verdict in the first run
    only and ``second_only`` in the second only; under one distribution each such cell goes
    either way with probability 1/2 (scipy.stats.binomtest). 1 when none part."""
    import scipy.stats
    n = first_only + second_only
    return 1.0 if n == 0 else float(scipy.stats.binomtest(first_only, n, 0.5).pvalue)


def holm_adjusted(pvalues) -> list[float]:
    """Holm's adjusted p-values: the k-th smallest of the m p-values times (m - k + 1), made
    non-decreasing in that order and capped at 1. Holm's step-down correction rejects exactly
    the hypotheses whose adjusted p-value is at most the family-wise error (Holm 1979)."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: pvalues[i])
    adjusted = [1.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def holm(pvalues, alpha: float = 0.05) -> list[bool]:
    """Holm's step-down correction for many comparisons: which hypotheses are rejected at
    family-wise error ``alpha`` (the smallest p-value against alpha / m, the next against
    alpha / (m - 1), ..., stopping at the first that is not rejected)."""
    return [p <= alpha for p in holm_adjusted(pvalues)]


def compare_studies(first: list[dict], second: list[dict], alpha: float = 0.05) -> list[dict]:
    """Cell by cell (``control``, ``force_N``) of two ``probability.csv`` tables: both counts,
    Fisher's p-value and whether Holm's correction over every cell rejects the same
    proportion."""
    other = {(r["control"], r["force_N"]): r for r in second}
    rows = []
    for r in first:
        s = other[(r["control"], r["force_N"])]
        rows.append({"control": r["control"], "force_N": r["force_N"],
                     "first": [r["backward_whirl"], r["samples"]],
                     "second": [s["backward_whirl"], s["samples"]],
                     "p_value": two_proportion_p(r["backward_whirl"], r["samples"],
                                                 s["backward_whirl"], s["samples"])})
    for row, rejected in zip(rows, holm([row["p_value"] for row in rows], alpha)):
        row["differ"] = rejected
    return rows


def compare_paired(first: list[dict], second: list[dict], alpha: float = 0.05) -> list[dict]:
    """Cell by cell (``control``, ``force_N``) of two studies' rows (``results.csv``) drawn
    with one seed, so that sample j is the same draw in both: the samples whose verdict
    (sustained backward whirl) is in the first only and in the second only, McNemar's exact
    p-value (:func:`paired_p`) and whether Holm's correction over every cell rejects one
    distribution. The pairing removes what the draws themselves vary (a chaotic drop's verdict
    depends strongly on its phase), so it resolves a smaller difference than
    :func:`compare_studies` from the same runs."""
    def key(row):
        return row["control"], float(row["force_N"])

    def whirled(row):
        return str(row["sustained_backward_whirl"]) == "True"

    other = {(key(r), int(r["sample"])): r for r in second}
    cells: dict = {}
    for r in first:
        s = other.get((key(r), int(r["sample"])))
        if s is None:
            raise ValueError(f"sample {r['sample']} of {key(r)} is in the first study only")
        counts = cells.setdefault(key(r), [0, 0, 0])
        counts[0] += whirled(r) and not whirled(s)
        counts[1] += whirled(s) and not whirled(r)
        counts[2] += 1
    rows = [{"control": control, "force_N": force, "samples": n,
             "first_only": a, "second_only": b, "p_value": paired_p(a, b)}
            for (control, force), (a, b, n) in cells.items()]
    for row, rejected in zip(rows, holm([row["p_value"] for row in rows], alpha)):
        row["differ"] = rejected
    return rows
