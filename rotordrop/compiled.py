"""Compile the Numba kernels once per machine and load them once per process, with Ctrl-C held
off while LLVM runs, and say so when a run has to compile.

Numba compiles a kernel on its first call and calls back into Python from LLVM (to fill its
cache). A KeyboardInterrupt raised inside such a callback cannot propagate: Python prints it
as an "Exception ignored" traceback and the interrupt is lost. :func:`compile_kernels` therefore
calls every kernel once on a one-step problem inside :func:`interrupts_deferred`, which holds a
SIGINT until the compilation is over and then delivers it as usual.

The kernels go into the machine's shared cache (:mod:`rotordrop.kernel_cache`). A run whose
kernels are not there yet prints one line on stderr first ("compiling rotordrop's kernels for
this machine, once: about N s") and, in a terminal, a progress bar; of several processes that
start at once one compiles (under a file lock) and the others then load its kernels.
``rotordrop compile`` (:func:`compile_all`) compiles every path ahead and times each kernel.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time

import numpy as np

from . import kernels as K
from .kernel_cache import compile_lock, compiled_marker, write_marker

_done: set[str] = set()

# every path's kernels, a group of kernels that one kind of run needs (the engine's general
# entries, for any rotor; its pattern entries, for the rotor whose layout header is compiled in,
# the paper's; RK4, the adaptive solver, the scipy reference); no path needs another's (a kernel
# that two paths share compiles in the first and loads in the second)
PATHS = ("simulate", "adaptive", "reference", "pattern-simulate", "pattern-adaptive")
# each path's compile time in s with an empty cache on the 2-core development machine
# (``rotordrop compile`` on both cores, 2026-12-24): the announcement's estimate
TYPICAL_COMPILE_S = {"simulate": 44.0, "adaptive": 109.0, "reference": 7.0,
                     "pattern-simulate": 38.0, "pattern-adaptive": 104.0}


@contextlib.contextmanager
def interrupts_deferred():
    """Hold SIGINT inside the block and deliver it, to the handler in force before, on exit.

    Yields the list of the signals held so far, so that a caller can act on one at a safe
    point of its own (and clear the list, so that it is not delivered again on exit).
    Only the main thread receives signals; elsewhere (Dask worker threads) the block runs as it
    is, and the list stays empty.
    """
    pending: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
    try:
        yield pending
    finally:
        signal.signal(signal.SIGINT, previous)
        if pending:
            signal.raise_signal(signal.SIGINT)


def compile_kernels(reference: bool = False, adaptive: bool = False,
                    pattern: bool = False) -> None:
    """Load (or, the first time on this machine, compile) the kernels that
    :func:`rotordrop.simulate` calls, with ``reference`` those of the scipy reference path, with
    ``adaptive`` those of the adaptive solver and, with ``pattern``, the integrators' pattern
    entries in place of the general ones (a rotor whose ``qi[SI_PATTERN]`` is set); a no-op
    once done in a process."""
    steps = "pattern-" if pattern else ""
    wanted = [steps + "simulate"] + ([steps + "adaptive"] if adaptive else []) \
        + (["reference"] if reference else [])
    todo = [path for path in wanted if path not in _done]
    if todo:
        _run_paths(todo, hint=True)


def compile_all(jobs: int = 1) -> list[dict]:
    """Compile (or load) every path's kernels, as ``rotordrop compile`` does: for images, CI and
    clusters, so that no run and no Dask task compiles. With ``jobs`` > 1 the paths still to
    compile go to that many processes (longest first; each path has a lock of its own). Returns
    one row a kernel: ``path``, ``kernel``, ``seconds`` and ``compiled`` (False where it came
    from the cache)."""
    missing = [p for p in PATHS if not compiled_marker(p).exists()]
    if jobs <= 1 or len(missing) <= 1:
        return _run_paths(list(PATHS))
    import multiprocessing
    order = sorted(missing, key=lambda p: -TYPICAL_COMPILE_S[p])
    _announce(_makespan([TYPICAL_COMPILE_S[p] for p in order], jobs))
    compiled: dict[str, list[dict]] = {}
    pool = multiprocessing.get_context("spawn").Pool(min(jobs, len(order)))
    try:
        with _progress(len(order), unit="path") as advance:
            advance(", ".join(order), False)
            for path, rows in pool.imap_unordered(_compile_path_alone, order):
                compiled[path] = rows
                advance(path, True)
        pool.close()
    except BaseException:
        pool.terminate()     # a Ctrl-C: the children hold theirs until LLVM is done
        raise
    finally:
        pool.join()
    rows = []
    for path in PATHS:
        rows += compiled[path] if path in compiled else _run_paths([path])
    return rows


def _compile_path_alone(path: str) -> tuple[str, list[dict]]:
    """One path in a process of :func:`compile_all`'s pool: no announcement, no progress bar."""
    return path, _run_paths([path], announce=False)


def _makespan(seconds: list[float], jobs: int) -> float:
    """The wall time of tasks of ``seconds`` (longest first) handed to ``jobs`` processes, each
    to the one that frees first."""
    loads = [0.0] * jobs
    for task in seconds:
        loads[loads.index(min(loads))] += task
    return max(loads)


def _announce(seconds: float, hint: bool = False) -> None:
    """Say on stderr that kernels compile, and for about how long (``seconds``); with ``hint``,
    in a terminal, that ``rotordrop compile`` would compile every path still missing ahead,
    on every core, and in about how long against the first drops of each kind one after the
    other."""
    text = f"compiling rotordrop's kernels for this machine, once: about {seconds:.0f} s"
    jobs = os.cpu_count() or 1
    if hint and jobs > 1 and sys.stderr.isatty():
        missing = sorted((TYPICAL_COMPILE_S[p] for p in PATHS
                          if not compiled_marker(p).exists()), reverse=True)
        text += (f"\n  (`rotordrop compile` compiles every kernel ahead on all {jobs} cores: "
                 f"about {_makespan(missing, jobs):.0f} s for all of them, against "
                 f"{sum(missing):.0f} s for the first drops of each kind one after the other)")
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def _run_paths(paths: list[str], announce: bool = True, hint: bool = False) -> list[dict]:
    """Call every kernel of ``paths`` once on a one-step problem; where a path is not yet
    compiled for this machine, announce it (unless ``announce`` is False; with ``hint``, as a
    run does, with :func:`_announce`'s word on ``rotordrop compile``), compile under the
    path's lock and mark it done."""
    rows: list[dict] = []
    with interrupts_deferred():
        steps = {path: _steps(path) for path in paths}
        missing = [p for p in paths if not compiled_marker(p).exists()]
        if missing and announce:
            _announce(sum(TYPICAL_COMPILE_S[p] for p in missing), hint)
        total = sum(len(steps[p]) for p in missing) if announce else 0
        with _progress(total) as advance:
            for path in paths:
                if path not in missing:
                    rows += _timed(path, steps[path], compiled=False)
                    _done.add(path)
                    continue
                with compile_lock(path):
                    # another process may have compiled it while this one waited for the lock
                    fresh = not compiled_marker(path).exists()
                    path_rows = _timed(path, steps[path], compiled=fresh, advance=advance)
                    if fresh:
                        write_marker(path, {r["kernel"]: r["seconds"] for r in path_rows})
                rows += path_rows
                _done.add(path)
    return rows


def _timed(path, steps, compiled, advance=None) -> list[dict]:
    """Run each (name, thunk) of ``steps``, timed; ``advance(description, done)`` is told of
    each kernel before (``done`` False) and after."""
    rows = []
    for name, thunk in steps:
        if advance is not None:
            advance(f"{path}: {name}", False)
        start = time.perf_counter()
        thunk()
        rows.append({"path": path, "kernel": name, "seconds": time.perf_counter() - start,
                     "compiled": compiled})
        if advance is not None:
            advance(f"{path}: {name}", True)
    return rows


@contextlib.contextmanager
def _progress(total: int, unit: str = "kernel"):
    """In a terminal, a progress bar over ``total`` kernels (or paths), redrawn every half
    second (a kernel takes up to a minute); elsewhere, or for nothing to do, nothing. Yields
    ``advance(description, done)``: the item now under way, and whether it is done."""
    if total == 0 or not sys.stderr.isatty():
        yield lambda description, done=True: None
        return
    from tqdm import tqdm
    bar = tqdm(total=total, file=sys.stderr, unit=unit, leave=False,
               bar_format="  {desc} {n_fmt}/{total_fmt} " + unit + "s, {elapsed}")
    stop = threading.Event()

    def redraw():
        while not stop.wait(0.5):
            bar.refresh()

    thread = threading.Thread(target=redraw, daemon=True)
    thread.start()

    def advance(description, done=True):
        if done:
            bar.update(1)
        else:
            bar.set_description_str(description)

    try:
        yield advance
    finally:
        stop.set()
        thread.join()
        bar.close()


def _steps(path: str) -> list[tuple[str, object]]:
    """(kernel name, a call of it on a one-step problem) for every kernel of ``path``: the
    engine's kernels, on the paper's rotor as a structure (every rotor has the same argument
    types); the ``pattern-`` paths call the integrators' pattern entries where the others call
    the general ones, and both the kernels they share."""
    from .params import Params
    from .rotors.structure import Layout, initial_state, paper_structure, prepare
    s = paper_structure(Params())
    lay = Layout.of(s)
    qf, qi, qs = prepare(s, "velocity", 40.0)
    y = initial_state(s)
    n_st = lay.nt + lay.na
    rec = np.zeros((2, 1 + lay.ny + n_st * K.NAUX))
    windows = np.zeros((1, 1, K.NWIN))
    impacts = np.zeros((1, 1, K.NIMP))
    aux = np.zeros((4, n_st, K.NAUX))
    scr = np.zeros(lay.nscratch)
    trig = np.zeros((2, lay.m, 2))

    def metrics():
        return np.array([K.initial_metrics()]), np.array([K.initial_metrics()])

    pattern = path.startswith("pattern-")
    if path.endswith("simulate"):
        work = np.zeros((6, lay.ny))
        name, chunk = (("integrate_pattern_chunk", K.integrate_pattern_chunk) if pattern
                       else ("integrate_structure_chunk", K.integrate_structure_chunk))
        return [
            (name, lambda: chunk(
                y.copy(), qf, qi, qs, 1e-6, 0, 1, 1, rec, *metrics(), K.initial_metrics(),
                windows, 1, impacts, work, aux[:2], scr, trig, False)),
            ("structure_energy_terms", lambda: K.structure_energy_terms(
                y, qf, qi, qs, np.zeros(K.NSE))),
            ("structure_energy_series", lambda: K.structure_energy_series(
                rec, qf, qi, qs, np.zeros((2, K.NSE)))),
            ("structure_face_series", lambda: K.structure_face_series(
                rec, qf, qi, np.zeros((2, 0)))),
        ] + _heat_steps()
    if path.endswith("adaptive"):
        tol = np.full((2, lay.nmotion), 1e-6)
        work = np.zeros((11, lay.ny))
        ev = np.zeros((3, lay.nt))
        name, integrate = (("integrate_pattern_adaptive", K.integrate_pattern_adaptive)
                           if pattern else
                           ("integrate_structure_adaptive", K.integrate_structure_adaptive))
        return [
            (name, lambda: integrate(
                y.copy(), qf, qi, qs, 1e-6, 1e-6, tol, 1e-4, 1e-6, 1e-6, rec, *metrics(),
                K.initial_metrics(), windows, 0.01, impacts, work, aux, scr, trig, ev,
                K.initial_solver_state(1e-6, 1e-10))),
            ("finish_structure_adaptive", lambda: K.finish_structure_adaptive(
                y.copy(), qf, qi, qs, 1e-6, 1e-6, 1e-6, rec, *metrics(), K.initial_metrics(),
                windows, impacts, aux, scr, trig, K.initial_solver_state(1e-6, 1e-10))),
        ]
    return [
        ("structure_rhs_ode", lambda: K.structure_rhs_ode(0.0, y, qf, qi, qs,
                                                          K.CONTROL_VELOCITY)),
        ("structure_auxiliary_series", lambda: K.structure_auxiliary_series(
            np.zeros(2), np.ascontiguousarray(np.column_stack([y, y])), qf, qi, qs, np.inf,
            np.zeros((2, n_st, K.NAUX)))),
    ]


def _heat_steps() -> list[tuple[str, object]]:
    """The contact's heat row by row and the thermal network's recurrence, which every run's
    heat and life passes through."""
    return [
        ("network_steps", lambda: K.network_steps(np.eye(3), np.eye(3), np.zeros((1, 3)),
                                                  np.ones(3), np.zeros((2, 3)))),
        ("station_rows", lambda: K.station_rows(
            np.zeros((2, K.NHS)), np.arange(K.NHS), np.zeros((2, 4)), np.arange(4),
            np.ones(K.NHC), np.zeros((1, 3)), np.zeros((2, 2)))),
    ]
