"""The report's runs and where they are kept: the work folder beside the site (each study's
caches), and the drops the page draws, each cached by its inputs and recorded onto the site,
run side by side on the local cores where the cache lacks them."""

from __future__ import annotations

import json
from pathlib import Path

from .._version import __version__
from ..io import write_text_atomic
from ..params import Params
from ..result import Result
from ..simulation import simulate


def work_folder(out: Path) -> Path:
    """Where the report's studies keep their caches (``cases/``): beside the site, not in it,
    so that the published site carries the tables and figures alone."""
    return out.parent / f"{out.name}-work"


def study_folder(out: Path, study: str) -> Path:
    """The work folder of one study of the report (its caches, its tables)."""
    return work_folder(out) / study


def _recorded_files(out: Path, name: str, duration: float, record_every: int, params=None,
                    interval_s: float = 1e-4, on_site: bool = True, **kwargs) -> dict:
    """Where :func:`recorded` keeps run ``name`` (its cache, the cache's key, the site's .rrd)
    and the key of its inputs (the rotor's content among them) and the version."""
    import hashlib
    from ..rotors import Rotor
    params = Params() if params is None else params
    rotor = kwargs.get("rotor")
    inputs = {"params": params.to_dict() if isinstance(params, Params) else dict(params),
              "rotor": Rotor.load(rotor).to_dict() if rotor is not None else None,
              "duration": duration, "record_every": record_every, "interval_s": interval_s,
              "version": __version__,
              **{k: v for k, v in kwargs.items() if k != "rotor"}}
    cache = work_folder(out) / "runs" / f"{name}.npz"
    return {"cache": cache, "stamp": cache.with_suffix(".key"),
            "rrd": out / "runs" / f"{name}.rrd",
            "key": hashlib.sha1(json.dumps(inputs, sort_keys=True, default=str).encode())
            .hexdigest()}


def _cached_run(files: dict, on_site: bool) -> Result | None:
    """The run that :func:`_recorded_files` names, if its cache holds it for these inputs."""
    if files["cache"].exists() and (files["rrd"].exists() or not on_site) \
            and files["stamp"].exists():
        try:
            result = Result.load(files["cache"])
            if files["stamp"].read_text() == files["key"] and result.status == "ok":
                return result
        except (OSError, ValueError, KeyError):
            pass
    return None


def recorded(out: Path, name: str, duration: float, record_every: int, params=None,
             interval_s: float = 1e-4, on_site: bool = True, **kwargs) -> Result:
    """One run of the report with its recording on the site (``out/runs/NAME.rrd``; none with
    ``on_site=False``, for runs the page draws but does not link), cached in the work folder as
    ``runs/NAME.npz`` and run again only when its inputs (the rotor's content among them) or
    the version changed."""
    files = _recorded_files(out, name, duration, record_every, params, interval_s, on_site,
                            **kwargs)
    files["rrd"].parent.mkdir(parents=True, exist_ok=True)
    files["cache"].parent.mkdir(parents=True, exist_ok=True)
    rrd = files["rrd"]
    if not on_site and rrd.exists():
        rrd.unlink()   # an earlier build's
    result = _cached_run(files, on_site)
    if result is not None:
        return result
    result = simulate(Params() if params is None else params, duration=duration, dt=1e-6,
                      record_every=record_every, name=name, rrd=rrd if on_site else False,
                      rrd_interval_s=interval_s, **kwargs)
    result.rrd_path = f"runs/{name}.rrd" if on_site else None
    result.metrics["rrd"] = result.rrd_path
    result.save(files["cache"])
    write_text_atomic(files["stamp"], files["key"])
    return result


def _recorded_job(job: tuple) -> str:
    """A worker's :func:`recorded` (``job`` = (out, name, its keywords)): the run into the
    cache, where the parent reads it."""
    out, name, keywords = job
    recorded(out, name, **keywords)
    return name


def recorded_runs(out: Path, runs: dict, workers=None) -> dict:
    """Several runs of :func:`recorded`, ``runs`` mapping each name to its keywords
    (``duration`` and ``record_every`` among them): those the cache does not hold run side by
    side on ``workers`` local processes (every core when None; one run at a time in this
    process with ``workers=1``), the sweeps' (:func:`rotordrop.studies.sweeps.sweep`, with
    their Ctrl-C). Returns name -> Result, in the order of ``runs``; each run is what
    :func:`recorded` alone gives."""
    import os
    from ..studies.sweeps import CaseExecutor
    missing = [(out, name, keywords) for name, keywords in runs.items()
               if _cached_run(_recorded_files(out, name, **keywords),
                              keywords.get("on_site", True)) is None]
    workers = min(workers or os.cpu_count() or 1, len(missing))
    if workers > 1:
        with CaseExecutor(workers) as executor:
            for _ in executor.map(missing, fn=_recorded_job):
                pass
    return {name: recorded(out, name, **keywords) for name, keywords in runs.items()}
