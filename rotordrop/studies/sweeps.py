"""Sweeps: many drops over a grid of parameters, control laws and forces, on all local cores or
on a Dask cluster, resumable, with the backward-whirl threshold and a regime map.

:func:`sweep` (also ``rotordrop sweep``) expands the grid into cases, runs the missing ones and
writes, in the output folder:

``cases/<key>.json``
    one file a finished case, written atomically as it completes and keyed by a hash of its
    inputs: a sweep killed at any moment and started again runs only the missing cases;
``results.csv``, ``results.jsonl``
    one row a grid case in grid order: its inputs (``control``, ``force_N``, each swept key) and
    the metrics under the keys of ``rotordrop simulate --json`` (the CSV holds the scalar ones);
``thresholds.json``
    for each strategy (and each combination of the other swept keys), the smallest force that
    prevents sustained backward whirl, bracketed on the grid and refined by bisection;
``regime.json``, ``regime_<control>.svg``
    with two swept keys, the response form over the 2-D grid, drawn as a map;
``rrd/<key>.rrd``
    each case's Rerun recording, unless ``rrd=False``.

The table does not depend on the number of workers: each case is a deterministic function of its
inputs and rows are written in grid order.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..compiled import interrupts_deferred
from ..io import (OutputError, check_folder, folder_lock, json_safe, remove_stale_temporaries,
                 write_json_atomic, write_svg_atomic, write_text_atomic)
from ..params import CONTROLS, FIELDS, ParameterError, Params
from ..solvers import ENDED_EARLY, SolverOptions, solver_options

GRID_KEYS_EXTRA = ("force",)
TIMING_KEYS = ("wall_s", "ns_per_step", "rrd")
CSV_SKIP = ("forms", "energy", "params", "invariants", "form_time_s", "longest_stretch_s",
            "warnings", "stations", "amb_stations", "final_spins_rad_s", "final_ring_spins_rad_s")


def tied_keys(key: str) -> list[str]:
    """The parameter keys of a grid key: ``Chx=Chy`` sets both to the same value."""
    return key.split("=")


def parse_grid(text: str) -> tuple[str, list[float]]:
    """``KEY=START:STOP:STEP`` (inclusive), ``KEY=START:STOP:logN`` (N log-spaced values) or
    ``KEY=V1,V2,...`` into the key and its values. ``KEY1=KEY2=SPEC`` ties keys to one axis
    (``Chx=Chy=1:1000:log4``: housing damping, the same in X and Y)."""
    if "=" not in text:
        raise ParameterError(f"--grid {text!r} is not allowed: write KEY=START:STOP:STEP, "
                             "KEY=START:STOP:logN or KEY=V1,V2,...")
    key, spec = (part.strip() for part in text.rsplit("=", 1))
    for part in tied_keys(key):
        _check_grid_key(part)
    _, values = _grid_values(tied_keys(key)[0], spec)
    return key, values


def _check_grid_key(key: str, rotor=None) -> None:
    """A grid key: ``force``, a parameter key, or (with a rotor) one of its dotted keys; the
    rotor, when given, checks the key is its own."""
    if key in GRID_KEYS_EXTRA:
        return
    if rotor is not None:
        from ..rotors.description import key_kind
        try:
            key_kind(key, rotor)
        except ParameterError as exc:
            raise ParameterError(f"--grid key '{key}' is not allowed: {exc}") from None
        return
    if "." in key:  # a rotor's key: checked against the rotor by make_plan
        return
    if key not in FIELDS:
        import difflib
        near = difflib.get_close_matches(key, list(FIELDS) + list(GRID_KEYS_EXTRA), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise ParameterError(f"--grid key '{key}' is not allowed: give force, a parameter "
                             f"key or a rotor key (tdb.NAME.KEY, rotor.KEY){hint}")


def _grid_values(key: str, spec: str) -> tuple[str, list]:
    last = key.rsplit(".", 1)[-1]  # a station's key has its parameter's kind
    if last in FIELDS and FIELDS[last].metadata["kind"] in ("choice", "bool"):
        values = [v.strip() for v in spec.split(",") if v.strip()]
        if not values:
            raise ParameterError(f"--grid {key}={spec!r} is not allowed: give V1,V2,...")
        return key, values

    def number(s):
        try:
            value = float(s)
        except ValueError:
            raise ParameterError(f"--grid {key}={spec!r} is not allowed: {s!r} is not a "
                                 "number") from None
        if not math.isfinite(value):
            raise ParameterError(f"--grid {key}={spec!r} is not allowed: {s!r} is not finite")
        return value

    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise ParameterError(f"--grid {key}={spec!r} is not allowed: write START:STOP:STEP "
                                 "or START:STOP:logN")
        start, stop = number(parts[0]), number(parts[1])
        if parts[2].startswith("log"):
            try:
                count = int(parts[2][3:])
            except ValueError:
                count = 0
            if count < 2 or start <= 0 or stop <= start:
                raise ParameterError(f"--grid {key}={spec!r} is not allowed: a log grid needs "
                                     "0 < START < STOP and logN with N >= 2")
            return key, [float(v) for v in np.geomspace(start, stop, count)]
        step = number(parts[2])
        if step <= 0 or stop < start:
            raise ParameterError(f"--grid {key}={spec!r} is not allowed: the range is empty or "
                                 "inverted (need START <= STOP and STEP > 0)")
        count = int(math.floor((stop - start) / step + 1e-9)) + 1
        return key, [float(round(start + i * step, 12)) for i in range(count)]
    values = [number(v) for v in spec.split(",") if v.strip()]
    if not values:
        raise ParameterError(f"--grid {key}={spec!r} is not allowed: no values")
    return key, values


@dataclass(frozen=True)
class SweepPlan:
    """The cases of a sweep and what they share."""

    base: dict                    # parameter overrides common to every case
    controls: tuple
    force: float
    grid: tuple                   # ((key, values), ...)
    duration: float
    dt: float
    record_every: int
    cases: tuple = field(default=())
    then: str | None = None
    switch_at: float | str | None = None
    samples: int | None = None    # with sampling: each grid point runs this many times
    seed: int = 0
    vary: tuple = ()              # uncertainty.Distribution, one a varied key
    solver: SolverOptions = SolverOptions()
    rotor: object = None          # the Rotor; None: the paper's


def case_key(case: dict) -> str:
    """A short, stable key of a case's inputs."""
    text = json.dumps(case, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _case(plan: SweepPlan, control: str, combo: dict, sample: int | None = None,
          drawn: dict | None = None) -> dict:
    """The validated case of one grid point ``combo`` ({grid key: value}); with sampling, its
    sample index and the values drawn for it go into the parameters and the label."""
    overrides = dict(plan.base)
    force = plan.force
    for key, value in combo.items():
        if key == "force":
            force = value
        else:
            for part in tied_keys(key):
                overrides[part] = value
    label = dict(combo)
    if sample is not None:
        overrides.update(drawn)
        label.update({"sample": sample, **drawn})
    try:
        return make_case(control, force, overrides, plan.duration, plan.dt, plan.record_every,
                         label=label, then=plan.then, switch_at=plan.switch_at,
                         solver=plan.solver, rotor=plan.rotor)
    except ParameterError as exc:
        if sample is None:
            raise
        dists = ", ".join(d.text for d in plan.vary)
        raise ParameterError(f"--vary {dists}: sample {sample} (seed {plan.seed}) drew a "
                             f"value that is not allowed: {exc}") from None


def make_plan(controls=("velocity",), force=40.0, grid=(), base=None, duration=5.0, dt=1e-6,
              record_every=10, then=None, switch_at=None, samples=None, seed=0,
              vary=None, solver: SolverOptions | None = None, rotor=None) -> SweepPlan:
    """Validate a sweep and expand its cases (every value, and every draw, is checked before
    any run). With ``samples``, each grid point runs ``samples`` times, sample j with the
    values that :func:`rotordrop.studies.uncertainty.draws` gives it."""
    from . import uncertainty as U
    controls = tuple(controls)
    if not controls:
        raise ParameterError("--control '' is not allowed: give one or more of "
                             + ", ".join(CONTROLS))
    for control in controls:
        if control not in CONTROLS:
            raise ParameterError(f"--control {control!r} is not allowed: choose from "
                                 + ", ".join(CONTROLS))
    base = dict(base or {})
    from ..rotors import Rotor
    rotor = None if rotor is None else Rotor.load(rotor)
    grid = tuple((key, tuple(_grid_axis(key, values, rotor or Rotor.paper())))
                 for key, values in grid)
    keys = [key for key, _ in grid]
    if len(set(keys)) != len(keys):
        raise ParameterError(f"--grid keys {keys} are not allowed: each key once")
    dists = U.distributions(vary, rotor)
    if samples is None and dists:
        raise ParameterError("--vary is not allowed without --samples N: give how many draws "
                             "each grid point runs")
    if samples is not None:
        samples, seed = U.check_sampling(samples, seed)
        grid_parts = {part for key in keys for part in tied_keys(key)}
        for d in dists:
            if d.key in grid_parts:
                raise ParameterError(f"--vary key {d.key!r} is not allowed: it is a grid key "
                                     "too")
    sweep_plan = SweepPlan(base, controls, float(force), grid, duration, dt, record_every,
                           then=then, switch_at=switch_at, samples=samples, seed=int(seed),
                           vary=dists, solver=solver or SolverOptions(),
                           rotor=None if rotor is None or rotor.is_paper else rotor)
    drawn = U.draws(dists, samples, seed) if samples is not None else [None]
    cases = []
    for control in controls:
        for values in itertools.product(*[v for _, v in grid]) if grid else [()]:
            for j, values_j in enumerate(drawn):
                cases.append(_case(sweep_plan, control, dict(zip(keys, values)),
                                   None if samples is None else j, values_j))
    return dataclasses.replace(sweep_plan, cases=tuple(cases))


def _grid_axis(key, values, rotor=None) -> list:
    """Check one grid axis given in Python: a known key and a non-empty list of values."""
    if not isinstance(key, str):
        raise ParameterError(f"grid key {key!r} is not allowed: give force or a parameter key")
    for part in tied_keys(key):
        _check_grid_key(part, rotor)
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ParameterError(f"grid {key}={values!r} is not allowed: give a list of values")
    values = list(values)
    if not values:
        raise ParameterError(f"grid {key}=[] is not allowed: give one value or more")
    first = tied_keys(key)[0]
    last = first.rsplit(".", 1)[-1]
    if first == "force" or last not in FIELDS or FIELDS[last].metadata["kind"] not in (
            "choice", "bool"):
        for value in values:
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ParameterError(f"grid {key} value {value!r} is not allowed: give finite "
                                     "numbers")
            if first == "force" and value < 0:
                raise ParameterError(f"grid force value {value!r} is not allowed: give forces "
                                     ">= 0 in N")
    return values


def _case_rotor(case: dict):
    """The rotor of a case (its description travels with it, so that a worker needs no file),
    or None for the paper's."""
    if "rotor" not in case:
        return None
    from ..rotors import Rotor
    return Rotor.from_dict(case["rotor"], name=case["rotor_name"], source="case")


def run_case(case: dict, rrd_dir: str | None = None, rrd_interval_s: float = 1e-3) -> dict:
    """Run one case and return its row: inputs, then the metrics of ``simulate``.

    In a sweep's worker process the case stops at the next chunk once the parent has set the
    stop event (Ctrl-C): an interrupted case is not a result, it raises KeyboardInterrupt and
    runs again on resume.
    """
    from ..simulation import simulate
    if _stop is not None and _stop.is_set():
        raise KeyboardInterrupt
    key = case_key(case)
    params = case["params"]
    rrd = False if rrd_dir is None else Path(rrd_dir) / f"{key}.rrd"
    result = simulate(params, control=case["control"], force=case["force_N"],
                      duration=case["duration_s"], dt=case["dt_s"],
                      record_every=case["record_every"], name=f"{case['control']}-{key}",
                      rrd=rrd, rrd_interval_s=rrd_interval_s,
                      on_chunk=None if _stop is None else _stop_if_asked,
                      then=case.get("then"), switch_at=case.get("switch_at"),
                      rotor=_case_rotor(case), **case.get("solver", {}))
    if result.status == "interrupted":
        raise KeyboardInterrupt
    row = {"case": key, "control": case["control"], "force_N": case["force_N"]}
    row.update({k: v for k, v in case["swept"].items() if k != "force"})
    row.update({k: v for k, v in result.metrics.items() if k not in row})
    return json_safe(row)


# A sweep's local worker process ignores SIGINT from its first instruction (the mask is
# inherited from the parent's main thread, which blocks SIGINT while it starts workers): a
# Ctrl-C reaching the whole process group must not raise inside Numba's compiler or an import.
# The parent alone handles Ctrl-C and tells the workers through this event.
_stop = None


def _start_worker(stop) -> None:
    global _stop
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    _stop = stop


def _stop_if_asked(result, first, end) -> None:
    if _stop.is_set():
        raise KeyboardInterrupt


@contextlib.contextmanager
def _sigint_blocked():
    """Block SIGINT in this thread inside the block (processes started inside inherit the
    mask). Python runs a signal's handler in the main thread alone, at its next safe moment."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


class CaseExecutor:
    """Runs cases on local processes or on a Dask cluster, yielding rows as they finish: the
    one executor of the sweeps, the report's side-by-side drops
    (:func:`rotordrop.reporting.page.recorded_runs`) and verify's side-by-side checks
    (:func:`rotordrop.checks.verification.side_by_side`).

    On Ctrl-C (KeyboardInterrupt in the parent) the local workers finish their current chunk,
    close their recordings and drop their case; one still busy after ``STOP_GRACE_S`` (compiling
    the kernels, which opens no file) is terminated. Dask futures are cancelled.

    With local workers the parent's SIGINT is held (:func:`~rotordrop.compiled.interrupts_deferred`)
    for the executor's lifetime, and the executor raises KeyboardInterrupt itself at its safe
    points (between rows); one held to the end is delivered on leaving the block. A
    KeyboardInterrupt raised by Python's own handler can land inside a callback (an import
    lock's, a weak reference's), where Python prints "Exception ignored" and drops it, and the
    sweep would run on to its end and exit 0.
    """

    STOP_GRACE_S = 10.0
    POLL_S = 0.05  # how often (s) the parent looks for a Ctrl-C while it waits for rows

    def __init__(self, workers=None, scheduler=None):
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self.client = None
        self.pool = None
        self.stop = None
        self.sigints: list[int] = []
        self.deferral = contextlib.ExitStack()

    def _raise_if_interrupted(self) -> None:
        if self.sigints:
            self.sigints.clear()
            raise KeyboardInterrupt

    def __enter__(self):
        if self.scheduler:
            try:
                from dask.distributed import Client
            except ImportError:
                raise ParameterError(f"--scheduler {self.scheduler!r} needs dask.distributed: "
                                     "pip install 'rotordrop[dask]'") from None
            try:
                self.client = Client(self.scheduler, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise ParameterError(f"--scheduler {self.scheduler!r} cannot be reached: "
                                     f"{exc}") from None
        elif self.workers > 1:
            self.sigints = self.deferral.enter_context(interrupts_deferred())
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor
            context = multiprocessing.get_context("spawn")
            self.stop = context.Event()
            self.pool = ProcessPoolExecutor(self.workers, mp_context=context,
                                            initializer=_start_worker, initargs=(self.stop,))
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if self.pool is not None:
                if exc_type is None and not self.sigints:
                    self.pool.shutdown(wait=True)
                if exc_type is not None or self.sigints:
                    self._stop_workers()
            if self.client is not None:
                self.client.close()
        finally:
            self.deferral.close()  # the handler before it again, and a held SIGINT delivered

    def _stop_workers(self) -> None:
        self.stop.set()
        processes = list((getattr(self.pool, "_processes", None) or {}).values())  # no public API
        self.pool.shutdown(wait=False, cancel_futures=True)
        deadline = time.monotonic() + self.STOP_GRACE_S
        for process in processes:
            process.join(max(0.0, deadline - time.monotonic()))
            if process.is_alive():
                process.terminate()
                process.join()

    def map(self, cases, *args, fn=None):
        """``fn(case, *args)`` (a module's function: :func:`run_case` when None) for each case,
        its results as they finish."""
        job = run_case if fn is None else fn
        if self.client is not None:
            from dask.distributed import as_completed
            futures = [self.client.submit(job, case, *args, pure=False) for case in cases]
            try:
                for future in as_completed(futures):
                    yield future.result()
            finally:
                self.client.cancel([f for f in futures if not f.done()])
        elif self.pool is not None:
            from concurrent.futures import FIRST_COMPLETED, wait
            # Blocked while workers start: the workers inherit the blocked mask (and ignore
            # SIGINT from their first instruction); a SIGINT here waits and is noted on release.
            with _sigint_blocked():
                futures = [self.pool.submit(job, case, *args) for case in cases]
            pending = set(futures)
            while pending:
                self._raise_if_interrupted()
                done, pending = wait(pending, timeout=self.POLL_S, return_when=FIRST_COMPLETED)
                for future in done:
                    self._raise_if_interrupted()
                    yield future.result()
            self._raise_if_interrupted()
        else:
            for case in cases:
                yield job(case, *args)


def _run_missing(cases, cases_dir: Path, executor, rrd_dir, rrd_interval_s, progress):
    for folder in (cases_dir, cases_dir.parent):
        remove_stale_temporaries(folder)  # a killed sweep's unfinished writes
    rows = {}
    missing = []
    for case in cases:
        key = case_key(case)
        path = cases_dir / f"{key}.json"
        if path.exists():
            try:
                rows[key] = json.loads(path.read_text())
                continue
            except (json.JSONDecodeError, OSError):
                pass  # an unreadable case is run again
        missing.append(case)
    from tqdm import tqdm
    with tqdm(total=len(missing), disable=not progress or not missing, unit="case",
              file=sys.stderr, dynamic_ncols=True) as bar:
        for row in executor.map(missing, rrd_dir, rrd_interval_s):
            if row.get("write_errors"):  # its recording failed (a full disk): not a result
                raise OutputError(row["write_errors"][0])
            write_json_atomic(cases_dir / f"{row['case']}.json", row)
            rows[row["case"]] = row
            bar.update()
    return rows, len(missing)


def _write_tables(out: Path, rows: list[dict]) -> None:
    buffer = io.StringIO()
    for row in rows:
        buffer.write(json.dumps(row, sort_keys=False) + "\n")
    write_text_atomic(out / "results.jsonl", buffer.getvalue())
    scalar_keys = [k for k in rows[0] if k not in CSV_SKIP and k not in TIMING_KEYS]
    table = io.StringIO()
    writer = csv.DictWriter(table, fieldnames=scalar_keys + ["energy_relative_residual"],
                            extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({**row, "energy_relative_residual": row["energy"]["relative_residual"]})
    write_text_atomic(out / "results.csv", table.getvalue())


def _thresholds(sweep_plan, rows_by_key, cases_dir, executor, rrd_dir, rrd_interval_s,
                resolution) -> list[dict]:
    """Bracket the backward-whirl threshold force on the grid, then bisect to ``resolution``."""
    other_keys = [k for k, _ in sweep_plan.grid if k != "force"]
    groups = {}
    for case in sweep_plan.cases:
        if case["control"] == "none":
            continue
        label = (case["control"],) + tuple(case["swept"].get(k) for k in other_keys)
        groups.setdefault(label, []).append(case)
    out = []
    brackets = {}
    for label, cases in groups.items():
        cases = sorted(cases, key=lambda c: c["force_N"])
        whirl = [rows_by_key[case_key(c)]["sustained_backward_whirl"] for c in cases]
        forces = [c["force_N"] for c in cases]
        entry = {"control": label[0], **dict(zip(other_keys, label[1:])),
                 "grid_forces_N": forces, "grid_backward_whirl": whirl}
        # the smallest grid force above which no grid point whirls
        last_whirl = max((i for i, w in enumerate(whirl) if w), default=None)
        if last_whirl is None:
            entry.update(threshold_N=forces[0], bracket_N=[None, forces[0]],
                         note="no grid point whirls: the threshold is at or below the "
                              "smallest force")
        elif last_whirl == len(forces) - 1:
            non_monotonic = any(not w for w in whirl[:-1])
            entry.update(threshold_N=None, bracket_N=[forces[-1], None],
                         non_monotonic=non_monotonic,
                         note="the largest force whirls" + (
                             " (some smaller ones do not: a chaotic boundary)" if non_monotonic
                             else ", and every one below it"))
        else:
            brackets[label] = [forces[last_whirl], forces[last_whirl + 1], cases[0]]
            entry.update(bracket_N=[forces[last_whirl], forces[last_whirl + 1]],
                         non_monotonic=any(not w for w in whirl[:last_whirl]))
        out.append((label, entry))
    history = {label: [] for label in brackets}
    while True:
        todo = {label: b for label, b in brackets.items() if b[1] - b[0] > resolution}
        if not todo:
            break
        cases = []
        for label, (lo, hi, template) in todo.items():
            case = dict(template, force_N=0.5 * (lo + hi),
                        swept={**template["swept"], **({"force": 0.5 * (lo + hi)}
                                                       if "force" in template["swept"]
                                                       else {})})
            cases.append((label, case))
        rows, _ = _run_missing([c for _, c in cases], cases_dir, executor, rrd_dir,
                               rrd_interval_s, False)
        for label, case in cases:
            row = rows[case_key(case)]
            history[label].append({"force_N": case["force_N"],
                                   "backward_whirl": row["sustained_backward_whirl"]})
            if row["sustained_backward_whirl"]:
                brackets[label][0] = case["force_N"]
            else:
                brackets[label][1] = case["force_N"]
    result = []
    for label, entry in out:
        if label in brackets:
            lo, hi, _ = brackets[label]
            entry.update(threshold_N=hi, refined_bracket_N=[lo, hi], resolution_N=resolution,
                         bisection=history[label])
        result.append(entry)
    return result


def _value(row: dict, key: str):
    return row["force_N"] if key == "force" else row[key]


def four_neighbours(i: int, j: int, rows: int, columns: int) -> list[tuple[int, int]]:
    """The cells of a map of ``rows`` x ``columns`` that share a side with cell (i, j): the
    neighbours that decide whether a cell lies on a boundary between verdicts or forms."""
    return [(a, b) for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
            if 0 <= a < rows and 0 <= b < columns]


def _regime(out: Path, sweep_plan, rows: list[dict]) -> dict | None:
    keys = [k for k, _ in sweep_plan.grid]
    if len(keys) != 2:
        return None
    from ..forms import FORMS
    (kx, xs), (ky, ys) = sweep_plan.grid
    maps = {}
    for control in sweep_plan.controls:
        grid = [[None] * len(xs) for _ in ys]
        ended = []   # the cells whose run ended before its duration: no form, marked
        for row in rows:
            if row["control"] != control:
                continue
            i, j = ys.index(_value(row, ky)), xs.index(_value(row, kx))
            if row.get("status", "ok") in ENDED_EARLY:
                ended.append([i, j, row["status"]])
            else:
                grid[i][j] = row["response_form"]
        examples = {}
        for form in FORMS:
            for row in rows:
                if row["control"] == control and row["response_form"] == form:
                    examples[form] = {kx: _value(row, kx), ky: _value(row, ky)}
                    break
        maps[control] = {"x_key": kx, "x": list(xs), "y_key": ky, "y": list(ys),
                         "forms": grid, "examples": examples, "ended_early": ended}
        _draw_regime(out / f"regime_{control}.svg", maps[control], control)
    write_json_atomic(out / "regime.json", maps)
    return maps


FORM_COLOURS = {"free_flight": "#dddddd", "oscillation": "#4c9f4c", "jump": "#e0b040",
                "forward_whirl": "#5b8bd0", "backward_whirl": "#c83232"}


def regime_figure(regime: dict, title: str):
    """A matplotlib figure of a regime map (categorical colours by response form)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from ..forms import FORMS
    codes = np.array([[FORMS.index(f) if f else np.nan for f in row] for row in regime["forms"]],
                     dtype=float)
    fig, ax = plt.subplots(figsize=(5.5, 4.0))
    cmap = ListedColormap([FORM_COLOURS[f] for f in FORMS])
    ax.imshow(codes, origin="lower", cmap=cmap, vmin=-0.5, vmax=len(FORMS) - 0.5,
              aspect="auto", interpolation="nearest")
    ax.set_xticks(range(len(regime["x"])), [f"{v:.3g}" for v in regime["x"]], rotation=45)
    ax.set_yticks(range(len(regime["y"])), [f"{v:.3g}" for v in regime["y"]])
    ax.set_xlabel(regime["x_key"])
    ax.set_ylabel(regime["y_key"])
    ax.set_title(title)
    handles = [Patch(color=FORM_COLOURS[f], label=f.replace("_", " ")) for f in FORMS]
    ended = regime.get("ended_early", [])
    if ended:  # runs that stopped before their duration: no form, a cross
        ax.scatter([j for _, j, _ in ended], [i for i, _, _ in ended], marker="x", c="k")
        handles.append(Line2D([], [], marker="x", color="k", linestyle="",
                              label="ended early (status)"))
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return fig


def _draw_regime(path: Path, regime: dict, control: str) -> None:
    write_svg_atomic(path, regime_figure(regime, f"response form, control = {control}"))


@contextlib.contextmanager
def case_runner(out, workers=None, scheduler=None, rrd_dir=None, rrd_interval_s=1e-3,
                progress=False):
    """The shared case engine of the studies: inside the block, ``run(cases)`` runs the cases
    (dicts as made by :func:`make_case`) that ``out/cases`` does not hold yet, on one set of
    local workers or a Dask cluster kept for the whole block, and returns every case's row in
    the order given. Cases that appear twice run once; ``run.ran`` counts the cases run so far
    (those ``out/cases`` did not hold)."""
    cases_dir = check_folder(out, "--out") / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    with folder_lock(out), CaseExecutor(workers, scheduler) as executor:
        def run(cases):
            unique = list({case_key(c): c for c in cases}.values())
            rows, ran = _run_missing(unique, cases_dir, executor, rrd_dir, rrd_interval_s,
                                     progress)
            run.ran += ran
            return [rows[case_key(c)] for c in cases]
        run.ran = 0
        yield run


def run_cases(cases: list[dict], out, workers=None, scheduler=None, rrd_dir=None,
              rrd_interval_s=1e-3, progress=False) -> list[dict]:
    """Run explicit cases (dicts as made by :func:`make_case`), resumably, into ``out/cases``;
    return their rows in the order given."""
    with case_runner(out, workers, scheduler, rrd_dir, rrd_interval_s, progress) as run:
        return run(cases)


def make_case(control="none", force=40.0, params: dict | None = None, duration=5.0, dt=1e-6,
              record_every=10, label: dict | None = None, then=None, switch_at=None,
              solver: SolverOptions | None = None, rotor=None) -> dict:
    """One validated case for :func:`run_cases`; ``label`` goes into its row as inputs. A
    sequence (``then``, ``switch_at``), the adaptive solver's options and a rotor other than
    the paper's are part of the case only when given, so that the keys of single-law RK4
    cases of the paper's rotor, and their caches, stay as they were. ``params`` may hold the
    rotor's dotted keys (``tdb.B.offset_x``)."""
    from ..rotors import Rotor
    from ..run_plan import plan as plan_run
    case = {"control": control, "force_N": float(force), "params": dict(params or {}),
            "duration_s": duration, "dt_s": dt, "record_every": record_every,
            "swept": dict(label or {})}
    rotor = None if rotor is None else Rotor.load(rotor)
    if rotor is not None and not rotor.is_paper:
        case["rotor"] = rotor.to_dict()
        case["rotor_name"] = rotor.name
    run = plan_run(case["params"], control, force, duration, dt, record_every,
                   then=then, switch_at=switch_at, solver=solver, rotor=rotor)
    if run.then is not None:
        case.update(then=run.then, switch_at=run.switch_at)
    if run.solver.adaptive:
        case["solver"] = run.solver.to_dict()
    return case


def overrides_of(params) -> dict:
    """The parameters shared by a study's cases as overrides of Table 1: a Params' changed
    keys, or a dict as it is."""
    if isinstance(params, Params):
        defaults = Params().to_dict()
        return {k: v for k, v in params.to_dict().items() if v != defaults[k]}
    return dict(params or {})


def check_workers(workers) -> None:
    """``workers``: None (every core) or a whole number >= 1."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise ParameterError(f"workers={workers!r} is not allowed: give a whole number >= 1")


def sweep(controls=("velocity",), force=40.0, grid=(), params: Params | dict | None = None,
          duration=5.0, dt=1e-6, record_every=10, out="runs/sweep", rrd=True, name="sweep",
          rrd_interval_s=1e-3, workers=None, scheduler=None, threshold=True,
          threshold_resolution=0.25, progress=False, then=None, switch_at=None, samples=None,
          seed=0, vary=None, solver="rk4", rtol=None, atol=None, max_step=None,
          stick_tau=None, rotor=None) -> dict:
    """Run a sweep (see the module docstring) and return its summary.

    Parameters
    ----------
    controls : sequence of {"none", "velocity", "whirl"}
    force : float
        AMB force (N) when ``force`` is not a grid key.
    grid : sequence of (key, values)
        Grid axes: ``force`` or parameter keys (see :func:`parse_grid`).
    params : Params or dict, optional
        Parameters shared by every case (a Params, or overrides of Table 1).
    duration, dt, record_every
        As for :func:`rotordrop.simulate`.
    out : path-like
        Output folder (created; an existing one is resumed).
    rrd : bool or path-like
        Write each case's Rerun recording to ``out/rrd`` (True) or to this folder.
    name : str
        Name of the sweep (in ``summary.json``).
    rrd_interval_s : float
        Simulated time between the rows streamed to each recording.
    workers : int, optional
        Local processes (default: every core); ignored with ``scheduler``.
    scheduler : str, optional
        Address of an existing Dask scheduler, e.g. ``tcp://10.0.0.5:8786``.
    threshold : bool
        Search the backward-whirl threshold force when ``force`` is swept.
    threshold_resolution : float
        Bisection resolution (N).
    then, switch_at
        A second law for every case and when it takes over, as for :func:`rotordrop.simulate`.
    samples : int, optional
        Run each grid point this many times with the parameters of ``vary`` drawn at random
        (:mod:`rotordrop.studies.uncertainty`); writes ``probability.csv`` and ``design_force.json``
        instead of the threshold search and the regime map.
    seed : int
        Seed of the draws: the same seed gives the same table.
    vary : dict or sequence, optional
        ``{"psi0": "uniform:0:6.283185"}`` or ``["psi0=uniform:0:6.283185", ...]``; the
        distributions are ``uniform:LOW:HIGH``, ``normal:MEAN:SD``, ``lognormal:MEDIAN:SIGMA``.
    solver, rtol, atol, max_step, stick_tau
        The integrator of every case, as for :func:`rotordrop.simulate`.
    rotor : Rotor, str or path-like, optional
        The rotor of every case (default ``paper``); a grid or ``vary`` key may be one of its
        dotted keys (``tdb.B.offset_x``, ``rotor.Jt``).

    Returns
    -------
    dict
        ``rows`` (grid order; with sampling, the samples of each grid point in turn),
        ``thresholds``, ``regime``, ``probability`` and ``design_force`` (with sampling),
        ``cases_run`` (how many were missing), ``wall_s``, ``out``.
    """
    base = overrides_of(params)
    check_workers(workers)
    if not (isinstance(threshold_resolution, (int, float)) and threshold_resolution > 0):
        raise ParameterError(f"threshold_resolution={threshold_resolution!r} is not allowed: "
                             "give a force > 0 in N")
    options = solver_options(solver, rtol, atol, max_step, stick_tau)
    sweep_plan = make_plan(controls, force, grid, base, duration, dt, record_every, then,
                           switch_at, samples, seed, vary, options, rotor)
    sampled = sweep_plan.samples is not None
    out = check_folder(out, "--out")
    cases_dir = out / "cases"
    rrd_dir = None
    if rrd is not False and rrd is not None:
        rrd_dir = str(check_folder(out / "rrd" if rrd is True else rrd, "--rrd"))
    start = time.perf_counter()
    with folder_lock(out), CaseExecutor(workers, scheduler) as executor:
        cases_dir.mkdir(parents=True, exist_ok=True)
        if rrd_dir is not None:
            from ..recording import save_blueprint
            save_blueprint(Path(rrd_dir) / "rotordrop.rbl")
        rows_by_key, ran = _run_missing(sweep_plan.cases, cases_dir, executor, rrd_dir,
                                        rrd_interval_s, progress)
        rows = [rows_by_key[case_key(c)] for c in sweep_plan.cases]
        swept = [k for k, _ in sweep_plan.grid]
        _write_tables(out, rows)
        thresholds = None
        if threshold and "force" in swept and not sampled:
            thresholds = _thresholds(sweep_plan, rows_by_key, cases_dir, executor, rrd_dir,
                                     rrd_interval_s, threshold_resolution)
            write_json_atomic(out / "thresholds.json", thresholds)
    regime = None if sampled else _regime(out, sweep_plan, rows)
    probability = None
    if sampled:
        from .uncertainty import write_probability
        probability = write_probability(out, rows, swept, sweep_plan.samples)
    summary = {"name": name, "cases": len(rows), "cases_run": ran,
               "wall_s": time.perf_counter() - start, "out": str(out),
               "workers": None if scheduler else (workers or os.cpu_count()),
               "scheduler": scheduler, "grid": [[k, list(v)] for k, v in sweep_plan.grid],
               "controls": list(sweep_plan.controls), "thresholds": thresholds,
               "rotor": sweep_plan.rotor.name if sweep_plan.rotor is not None else "paper",
               "samples": sweep_plan.samples, "seed": sweep_plan.seed if sampled else None,
               "vary": [d.text for d in sweep_plan.vary],
               "design_force": probability["design_force"] if sampled else None,
               "ended_early": [{"case": row["case"], "status": row["status"],
                                "status_message": row["status_message"]}
                               for row in rows if row.get("status", "ok") in ENDED_EARLY]}
    write_json_atomic(out / "summary.json", summary)
    return {**summary, "rows": rows, "regime": regime,
            "probability": probability["probability"] if sampled else None}
