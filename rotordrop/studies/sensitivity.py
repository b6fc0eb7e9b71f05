"""Global sensitivity: which varied parameter decides backward whirl, the forces and the heat.

Every ``--vary KEY=DIST`` is a factor (the distributions of :mod:`.uncertainty`; ``fm``, the AMB
force per plane, is a factor too). SALib makes the samples and analyses them; this module turns
each sample into a drop on the sweep engine (:func:`rotordrop.studies.sweeps.case_runner`: every
local core or a Dask cluster, one case file per drop, resumable, locked) and the drops' metrics
into the outputs SALib analyses.

Methods
-------
``sobol``
    Saltelli's scheme (SALib ``sample.sobol``, scrambled Sobol' points, second order included):
    N (2 D + 2) drops for D factors, N a power of 2. Indices S1, ST (and S2) with the bootstrap's
    95 % intervals (SALib ``analyze.sobol``).
``morris``
    N trajectories of D + 1 drops on a 4-level grid (SALib ``sample.morris``), for screening many
    factors; mu_star (the mean absolute elementary effect, in the output's unit per unit of the
    factor's range), its 95 % interval and sigma. Uniform factors only: the grid's end levels
    are the distribution's 0 and 1 quantiles.

Outputs
-------
Each output is named by the JSON key it comes from: ``sustained_backward_whirl`` (0 or 1),
``backward_whirl_s``, ``max_radial_force_N``, ``mean_radial_force_N``, ``friction_heat_J`` (the
sum of its sliding, rolling and ring-rotation parts) and ``max_flash_temperature_K``; on a rotor
with two or more touch-down bearings also each station's, prefixed with its name
(``A.max_radial_force_N``). An output that does not vary over the drops has no indices (the
variance they divide is zero): its rows are empty and ``summary.json`` names it. A factor that
cannot change a drop (``T_ambient`` on the forces with ``thermal = off``) changes no output by a
bit, so its S1, ST and mu_star are exactly zero: nothing in the pipeline adds noise of its own.

Files in ``--out``: ``problem.json`` (SALib's problem, the method, N, the seed), ``samples.csv``
(one row a drop: its case key and factor values), ``outputs.csv`` (the outputs of each drop),
``results.jsonl`` and ``results.csv`` (every drop's metrics), ``cases/`` (the resumable case
files), ``indices.csv``, ``second_order.csv`` (Sobol'), ``indices.svg`` and ``summary.json``.
"""

from __future__ import annotations

import math
import time
import warnings
from pathlib import Path

import numpy as np

from ..io import check_folder, write_csv_atomic, write_json_atomic, write_svg_atomic
from ..params import ParameterError

METHODS = ("sobol", "morris")
FORCE_FACTOR = "fm"          # the AMB force per plane, as --force
MORRIS_LEVELS = 4
BOOTSTRAP_RESAMPLES = 1000
CONFIDENCE = 0.95
OUTPUT_KEYS = ("sustained_backward_whirl", "backward_whirl_s", "max_radial_force_N",
               "mean_radial_force_N", "friction_heat_J", "max_flash_temperature_K")
SALIB_DISTS = {"uniform": "unif", "normal": "norm", "lognormal": "lognorm"}
INDEX_COLUMNS = {"sobol": ("S1", "S1_conf", "ST", "ST_conf"),
                 "morris": ("mu_star", "mu_star_conf", "sigma")}


# --- the problem and its samples -------------------------------------------------------------
def factors_of(vary, rotor=None) -> tuple:
    """The factors (:class:`~.uncertainty.Distribution`) of ``vary``, checked: at least two,
    each a numeric parameter key, a rotor's dotted key or ``fm``."""
    from .uncertainty import distributions
    dists = distributions(vary, rotor, also=(FORCE_FACTOR,))
    if len(dists) < 2:
        raise ParameterError(f"--vary given {len(dists)} time(s) is not allowed: a sensitivity "
                             "study needs two factors or more")
    return dists


def check_method(method, samples, factors) -> tuple[str, int]:
    """``method`` and ``samples`` checked against what SALib accepts for ``factors``."""
    if method not in METHODS:
        raise ParameterError(f"--method {method!r} is not allowed: choose from "
                             + ", ".join(METHODS))
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
        raise ParameterError(f"--samples {samples!r} is not allowed: give a whole number")
    samples = int(samples)
    if method == "sobol" and not (samples >= 2 and samples & (samples - 1) == 0):
        raise ParameterError(f"--samples {samples} is not allowed with --method sobol: "
                             "Saltelli's scheme needs a power of 2 >= 2 (2, 4, 8, ...)")
    if method == "morris":
        if samples < 2:
            raise ParameterError(f"--samples {samples} is not allowed with --method morris: "
                                 "give 2 trajectories or more")
        for d in factors:
            if d.kind != "uniform":
                raise ParameterError(f"--vary {d.text} is not allowed with --method morris: "
                                     "its grid needs uniform factors (uniform:LOW:HIGH)")
    for d in factors:
        if d.kind == "uniform" and not d.a < d.b:
            raise ParameterError(f"--vary {d.text} is not allowed: a factor needs LOW < HIGH")
    return method, samples


def problem(factors) -> dict:
    """SALib's problem of ``factors``: names, bounds and distributions (a lognormal's bounds
    are the mean and the standard deviation of its logarithm)."""
    bounds = []
    for d in factors:
        bounds.append([math.log(d.a), d.b] if d.kind == "lognormal" else [d.a, d.b])
    return {"num_vars": len(factors), "names": [d.key for d in factors], "bounds": bounds,
            "dists": [SALIB_DISTS[d.kind] for d in factors]}


def sample(factors, samples: int, method: str, seed: int) -> np.ndarray:
    """The factor values of every drop, shape (runs, D): Saltelli's N (2 D + 2) rows or Morris'
    N (D + 1), from SALib with ``seed``."""
    spec = problem(factors)
    if method == "sobol":
        from SALib.sample import sobol as saltelli
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a warning about the points' balance is a defect
            return saltelli.sample(spec, samples, calc_second_order=True, seed=seed)
    from SALib.sample import morris
    return morris.sample(spec, samples, num_levels=MORRIS_LEVELS, seed=seed)


def analyse(factors, x: np.ndarray, outputs: dict, method: str, seed: int) -> dict:
    """SALib's indices of each output over the drops.

    Parameters
    ----------
    factors : sequence of Distribution
    x : ndarray, shape (runs, D)
        The samples, as :func:`sample` made them.
    outputs : dict of str to ndarray, shape (runs,)
    method : {"sobol", "morris"}
    seed : int
        Seed of the study: the bootstrap's generator is seeded with ``seed + 1`` (the same
        seed gives the same intervals).

    Returns
    -------
    dict
        ``{output: {"indices": {column: list over factors}, "S2": (D, D) list or None}}``; an
        output that is constant, or undefined in some drop, maps to ``{"skipped": reason}``.
    """
    spec = problem(factors)
    # SALib's analyze.sobol seeds its bootstrap only when ``if seed:`` holds, so a seed of 0
    # would resample from numpy's global state: the bootstrap takes seed + 1
    bootstrap = int(seed) + 1
    result = {}
    for name, y in outputs.items():
        y = np.asarray(y, dtype=float)
        if not np.all(np.isfinite(y)):
            result[name] = {"skipped": f"undefined in {int(np.sum(~np.isfinite(y)))} of "
                                       f"{len(y)} drops"}
            continue
        if np.all(y == y[0]):
            result[name] = {"skipped": f"the same in every drop ({y[0]:g})"}
            continue
        if method == "sobol":
            from SALib.analyze import sobol
            s = sobol.analyze(spec, y, calc_second_order=True,
                              num_resamples=BOOTSTRAP_RESAMPLES, conf_level=CONFIDENCE,
                              seed=bootstrap)
            result[name] = {"indices": {c: [float(v) for v in s[c]]
                                        for c in INDEX_COLUMNS["sobol"]},
                            "S2": np.asarray(s["S2"]).tolist(),
                            "S2_conf": np.asarray(s["S2_conf"]).tolist()}
        else:
            from SALib.analyze import morris
            s = morris.analyze(spec, x, y, num_resamples=BOOTSTRAP_RESAMPLES,
                               conf_level=CONFIDENCE, num_levels=MORRIS_LEVELS,
                               seed=bootstrap)
            result[name] = {"indices": {c: [float(v) for v in s[c]]
                                        for c in INDEX_COLUMNS["morris"]}, "S2": None}
    return result


# --- the outputs of the drops ----------------------------------------------------------------
def _number(value) -> float:
    if value is None:
        return math.nan
    if isinstance(value, dict):  # friction_heat_J: its sources' sum
        return float(sum(value.values()))
    return float(value)


def outputs_of(rows: list[dict]) -> dict:
    """Each output (module docstring) over the drops' rows: {name: ndarray (runs,)}; a
    station's outputs where the rotor has two touch-down bearings or more."""
    out = {key: np.array([_number(row[key]) for row in rows]) for key in OUTPUT_KEYS}
    stations = rows[0].get("stations") or {}
    if len(stations) > 1:
        for station in stations:
            for key in OUTPUT_KEYS:
                out[f"{station}.{key}"] = np.array(
                    [_number(row["stations"][station].get(key)) for row in rows])
    return out


def ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    """The Ishigami function sin x1 + a sin^2 x2 + b x3^4 sin x1 of the first three columns of
    ``x`` (further columns are dummies), shape (runs,)."""
    return (np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2
            + b * x[:, 2] ** 4 * np.sin(x[:, 0]))


def ishigami_indices(a: float = 7.0, b: float = 0.1) -> dict:
    """The Ishigami function's analytic first-order and total indices over U(-pi, pi)^3."""
    pi = math.pi
    v1 = 0.5 * (1.0 + b * pi ** 4 / 5.0) ** 2
    v2 = a * a / 8.0
    v13 = b * b * pi ** 8 * (1.0 / 18.0 - 1.0 / 50.0)
    total = v1 + v2 + v13
    return {"S1": [v1 / total, v2 / total, 0.0],
            "ST": [(v1 + v13) / total, v2 / total, v13 / total]}


# --- files -----------------------------------------------------------------------------------
def write_indices(out: Path, factors, method: str, analysis: dict) -> None:
    """``indices.csv`` and, for Sobol', ``second_order.csv``."""
    names = [d.key for d in factors]
    columns = INDEX_COLUMNS[method]
    rows = []
    for output, entry in analysis.items():
        for j, name in enumerate(names):
            row = {"output": output, "parameter": name}
            for c in columns:
                row[c] = entry["indices"][c][j] if "indices" in entry else ""
            rows.append(row)
    write_csv_atomic(out / "indices.csv", rows, ["output", "parameter", *columns])
    if method != "sobol":
        return
    rows = []
    for output, entry in analysis.items():
        for j in range(len(names)):
            for k in range(j + 1, len(names)):
                skipped = "indices" not in entry
                rows.append({"output": output, "parameter_1": names[j],
                             "parameter_2": names[k],
                             "S2": "" if skipped else entry["S2"][j][k],
                             "S2_conf": "" if skipped else entry["S2_conf"][j][k]})
    write_csv_atomic(out / "second_order.csv", rows,
                     ["output", "parameter_1", "parameter_2", "S2", "S2_conf"])


def indices_figure(factors, method: str, analysis: dict, title: str = ""):
    """A matplotlib figure: per output, each factor's ST and S1 (Sobol') or mu_star (Morris,
    scaled by the output's largest) with their 95 % intervals."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    shown = [(k, v) for k, v in analysis.items() if "indices" in v]
    names = [d.key for d in factors]
    columns = max(1, min(3, len(shown)))
    rows = max(1, math.ceil(len(shown) / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(3.3 * columns, 0.35 * len(names) * rows
                                                     + 1.0 * rows), squeeze=False)
    at = np.arange(len(names))
    for ax, (output, entry) in zip(axes.flat, shown):
        s = entry["indices"]
        if method == "sobol":
            ax.barh(at + 0.2, s["ST"], 0.4, xerr=s["ST_conf"], color="#c44e52", label="ST",
                    error_kw={"lw": 0.8})
            ax.barh(at - 0.2, s["S1"], 0.4, xerr=s["S1_conf"], color="#4c72b0", label="S1",
                    error_kw={"lw": 0.8})
            ax.set_xlim(-0.1, 1.1)
        else:
            ax.barh(at, s["mu_star"], 0.6, xerr=s["mu_star_conf"], color="#4c72b0",
                    label="mu*", error_kw={"lw": 0.8})
            ax.plot(s["sigma"], at, "k|", ms=8, label="sigma")
        ax.set_yticks(at, names, fontsize=7)
        ax.invert_yaxis()
        ax.set_title(output, fontsize=8)
        ax.tick_params(axis="x", labelsize=7)
        ax.axvline(0.0, color="k", lw=0.5)
    for ax in list(axes.flat)[len(shown):]:
        ax.axis("off")
    if shown:
        axes.flat[0].legend(fontsize=6, loc="lower right")
    if title:
        fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    return fig


def write_study(out: Path, factors, method: str, samples: int, seed: int, x: np.ndarray,
                keys: list, outputs: dict, analysis: dict, extra: dict | None = None) -> dict:
    """Write the study's files (module docstring) and return its summary."""
    names = [d.key for d in factors]
    write_json_atomic(out / "problem.json", {**problem(factors), "method": method,
                                             "samples": samples, "seed": seed,
                                             "runs": len(x),
                                             "factors": [d.text for d in factors]})
    write_csv_atomic(out / "samples.csv",
                     [{"run": i, "case": keys[i], **dict(zip(names, map(float, row)))}
                      for i, row in enumerate(x)], ["run", "case", *names])
    write_csv_atomic(out / "outputs.csv",
                     [{"run": i, "case": keys[i], **{k: float(v[i]) for k, v in outputs.items()}}
                      for i in range(len(x))], ["run", "case", *outputs])
    write_indices(out, factors, method, analysis)
    write_svg_atomic(out / "indices.svg", indices_figure(factors, method, analysis))
    summary = {"method": method, "samples": samples, "seed": seed, "runs": len(x),
               "factors": [d.text for d in factors],
               "skipped": {k: v["skipped"] for k, v in analysis.items() if "skipped" in v},
               "indices": {k: v["indices"] for k, v in analysis.items() if "indices" in v},
               **(extra or {})}
    write_json_atomic(out / "summary.json", summary)
    return summary


def ishigami_study(out, samples: int = 1024, method: str = "sobol", seed: int = 0,
                   dummy: bool = True) -> dict:
    """The pipeline on the Ishigami function (factors x1, x2, x3 uniform on [-pi, pi], and a
    dummy x4 that the function does not read): the sampling, the analysis and the files that
    a drop study writes, with the function in place of the drops."""
    from .uncertainty import make_distribution
    names = ["x1", "x2", "x3"] + (["x4"] if dummy else [])
    factors = tuple(make_distribution(n, f"uniform:{-math.pi!r}:{math.pi!r}", also=names)
                    for n in names)
    method, samples = check_method(method, samples, factors)
    out = check_folder(out, "--out")
    x = sample(factors, samples, method, seed)
    outputs = {"ishigami": ishigami(x)}
    analysis = analyse(factors, x, outputs, method, seed)
    return write_study(out, factors, method, samples, seed, x, [""] * len(x), outputs,
                       analysis, {"function": "ishigami", "analytic": ishigami_indices()})


# --- the drops -------------------------------------------------------------------------------
def make_cases(factors, x: np.ndarray, control: str, force: float, base: dict, duration: float,
               dt: float, record_every: int, solver, rotor) -> list[dict]:
    """One validated case per sample row (``fm`` sets the force; any other factor a
    parameter); every row is checked before any drop."""
    from .sweeps import make_case
    cases = []
    for i, row in enumerate(x):
        values = {d.key: float(v) for d, v in zip(factors, row)}
        overrides = dict(base)
        overrides.update({k: v for k, v in values.items() if k != FORCE_FACTOR})
        try:
            cases.append(make_case(control, values.get(FORCE_FACTOR, force), overrides,
                                   duration, dt, record_every, label=values, solver=solver,
                                   rotor=rotor))
        except ParameterError as exc:
            raise ParameterError(f"--vary {', '.join(d.text for d in factors)}: sample {i} "
                                 f"drew a value that is not allowed: {exc}") from None
    return cases


def sensitivity(control="velocity", force=40.0, vary=None, samples=64, method="sobol", seed=0,
                params=None, duration=5.0, dt=1e-6, record_every=10, solver="rk4", rtol=None,
                atol=None, max_step=None, stick_tau=None, rotor=None, out="runs/sensitivity",
                workers=None, scheduler=None, progress=False) -> dict:
    """Run a global sensitivity study of the drop (module docstring) and return its summary.

    Parameters
    ----------
    control : {"none", "velocity", "whirl", ...}
        The control law of every drop.
    force : float
        AMB force fm (N) of every drop, unless ``fm`` is a factor.
    vary : dict or sequence
        The factors: ``{"mu_d": "uniform:0.25:0.35", ...}`` or ``["mu_d=uniform:0.25:0.35",
        ...]`` (two or more; :mod:`rotordrop.studies.uncertainty`'s distributions).
    samples : int
        Sobol': N, a power of 2 (N (2 D + 2) drops); Morris: trajectories (N (D + 1) drops).
    method : {"sobol", "morris"}
    seed : int
        Seed of the samples and of the bootstrap: the same seed gives the same files.
    params : Params or dict, optional
        Parameters shared by every drop.
    duration, dt, record_every, solver, rtol, atol, max_step, stick_tau, rotor
        As for :func:`rotordrop.simulate`.
    out : path-like
        Output folder (created; an existing one is resumed).
    workers, scheduler
        As for :func:`rotordrop.sweep`.

    Returns
    -------
    dict
        The summary (``summary.json``: ``runs`` the samples) with ``drops`` (the distinct
        cases among them), ``drops_run`` (those missing from ``out/cases``), ``wall_s``,
        ``out``, and what the files hold as objects: ``factor_list`` (the Distributions),
        ``outputs`` ({name: ndarray (runs,)}) and ``analysis`` (:func:`analyse`'s, second
        order included).
    """
    from ..rotors import Rotor
    from ..solvers import solver_options
    from .sweeps import _write_tables, case_key, case_runner, check_workers, overrides_of
    base = overrides_of(params)
    check_workers(workers)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"--seed {seed!r} is not allowed: give a whole number >= 0")
    rotor = None if rotor is None else Rotor.load(rotor)
    factors = factors_of(vary, rotor)
    method, samples = check_method(method, samples, factors)
    options = solver_options(solver, rtol, atol, max_step, stick_tau)
    x = sample(factors, samples, method, int(seed))
    cases = make_cases(factors, x, control, force, base, duration, dt, record_every, options,
                       rotor)
    out = check_folder(out, "--out")
    start = time.perf_counter()
    with case_runner(out, workers, scheduler, progress=progress) as run:
        rows = run(cases)
    _write_tables(out, rows)
    outputs = outputs_of(rows)
    analysis = analyse(factors, x, outputs, method, int(seed))
    extra = {"control": control,
             "force_N": None if any(d.key == FORCE_FACTOR for d in factors) else float(force),
             "rotor": rotor.name if rotor is not None else "paper", "duration_s": duration,
             "solver": options.to_dict() if options.adaptive else {"solver": "rk4", "dt_s": dt}}
    summary = write_study(out, factors, method, samples, int(seed), x,
                          [case_key(c) for c in cases], outputs, analysis, extra)
    # Saltelli's rows repeat where D = 2: the distinct cases are the drops
    return {**summary, "drops": len({row["case"] for row in rows}), "drops_run": run.ran,
            "wall_s": time.perf_counter() - start, "out": str(out), "factor_list": factors,
            "outputs": outputs, "analysis": analysis}
