"""Compile the Numba kernels once per process, with Ctrl-C held off while LLVM runs.

Numba compiles a kernel on its first call and calls back into Python from LLVM (to fill its
cache). A KeyboardInterrupt raised inside such a callback cannot propagate: Python prints it
as an "Exception ignored" traceback and the interrupt is lost. :func:`compile_kernels` therefore
calls every kernel once on a one-step problem inside :func:`interrupts_deferred`, which holds a
SIGINT until the compilation is over and then delivers it as usual.
"""

from __future__ import annotations

import contextlib
import signal
import threading

import numpy as np

from . import kernels as K

_done: set[str] = set()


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
                    structure: bool = False) -> None:
    """Compile (or load from Numba's cache) the kernels that :func:`rotordrop.simulate` calls,
    with ``reference`` those of the scipy reference path, with ``adaptive`` those of the
    adaptive solver, with ``structure`` the structure engine's (for every rotor but the
    paper's own kernels); a no-op once done in a process."""
    wanted = ({"simulate"} | ({"reference"} if reference else set())
              | ({"adaptive"} if adaptive else set()))
    if structure:
        wanted = {f"structure-{w}" for w in wanted}
    if wanted <= _done:
        return
    if structure:
        with interrupts_deferred():
            _compile_structure(wanted)
        return
    from .params import Params, initial_state, prepare
    with interrupts_deferred():
        q = prepare(Params(), "velocity", 40.0)
        y = initial_state(Params())
        if "simulate" not in _done:
            rec = np.zeros((2, K.NREC))
            m = K.initial_metrics()
            windows = np.zeros((1, K.NWIN))
            impacts = np.zeros((1, K.NIMP))
            work = np.zeros((K.NWORK, K.NY))
            K.integrate_chunk(y.copy(), q, 1e-6, 0, 1, 1, rec, m, windows, 1, impacts, work)
            K.finish(y.copy(), q, 1e-6, 1, 1, rec, m, windows, impacts)
            K.energy_terms(y, q, np.zeros(K.NEN))
            K.energy_series(rec, q, np.zeros((2, K.NEN)))
            _compile_heat()
            _done.add("simulate")
        if adaptive and "adaptive" not in _done:
            rec = np.zeros((2, K.NREC))
            m = K.initial_metrics()
            windows = np.zeros((1, K.NWIN))
            impacts = np.zeros((1, K.NIMP))
            st = K.initial_solver_state(1e-6, 1e-10)
            tol = np.full((2, K.NMOTION), 1e-6)
            work = np.zeros((K.NWORK_DP, K.NY))
            K.integrate_adaptive(y.copy(), q, 1e-6, 1e-6, tol, 1e-4, 1e-6, 1e-6, rec, m,
                                 windows, 0.01, impacts, work, st)
            K.finish_adaptive(y.copy(), q, 1e-6, 1e-6, 1e-6, rec, m, windows, impacts, st)
            _done.add("adaptive")
        if reference and "reference" not in _done:
            K.rhs_ode(0.0, y, q, K.CONTROL_VELOCITY)
            K.auxiliary(y, q, K.CONTROL_VELOCITY, np.zeros(K.NAUX))
            K.auxiliary_series(np.zeros(2), np.ascontiguousarray(np.column_stack([y, y])), q,
                               np.inf, np.zeros((2, K.NAUX)))
            _done.add("reference")


def _compile_heat() -> None:
    """The contact's heat row by row and the thermal network's recurrence, which every run's
    heat and life passes through."""
    K.network_steps(np.eye(3), np.eye(3), np.zeros((1, 3)), np.ones(3), np.zeros((2, 3)))
    K.station_rows(np.zeros((2, K.NHS)), np.arange(K.NHS), np.zeros((2, 4)), np.arange(4),
                   np.ones(K.NHC), np.zeros((1, 3)), np.zeros((2, 2)))


def _compile_structure(wanted: set) -> None:
    """The structure engine's kernels, on the paper's rotor as a structure (every rotor has
    the same argument types)."""
    from .params import Params
    from .rotors.structure import Layout, initial_state, paper_structure, prepare
    s = paper_structure(Params())
    lay = Layout.of(s)
    qf, qi, qs = prepare(s, "velocity", 40.0)
    y = initial_state(s)
    n_st = lay.nt + lay.na
    rec = np.zeros((2, 1 + lay.ny + n_st * K.NAUX))
    mt = np.array([K.initial_metrics()])
    ma = np.array([K.initial_metrics()])
    windows = np.zeros((1, 1, K.NWIN))
    impacts = np.zeros((1, 1, K.NIMP))
    aux = np.zeros((4, n_st, K.NAUX))
    scr = np.zeros(lay.nscratch)
    trig = np.zeros((2, lay.m, 2))
    if "structure-simulate" not in _done:
        mg = K.initial_metrics()
        work = np.zeros((6, lay.ny))
        K.integrate_structure_chunk(y.copy(), qf, qi, qs, 1e-6, 0, 1, 1, rec, mt, ma, mg,
                                    windows, 1, impacts, work, aux[:2], scr, trig)
        K.finish_structure(y.copy(), qf, qi, qs, 1e-6, 1, 1, rec, mt, ma, mg, windows, impacts,
                           aux[:2], scr, trig)
        K.structure_energy_terms(y, qf, qi, qs, np.zeros(K.NSE))
        K.structure_energy_series(rec, qf, qi, qs, np.zeros((2, K.NSE)))
        _compile_heat()
        _done.add("structure-simulate")
    if "structure-adaptive" in wanted and "structure-adaptive" not in _done:
        mg = K.initial_metrics()
        st = K.initial_solver_state(1e-6, 1e-10)
        tol = np.full((2, lay.nmotion), 1e-6)
        work = np.zeros((11, lay.ny))
        ev = np.zeros((3, lay.nt))
        K.integrate_structure_adaptive(y.copy(), qf, qi, qs, 1e-6, 1e-6, tol, 1e-4, 1e-6, 1e-6,
                                       rec, mt, ma, mg, windows, 0.01, impacts, work, aux, scr,
                                       trig, ev, st)
        K.finish_structure_adaptive(y.copy(), qf, qi, qs, 1e-6, 1e-6, 1e-6, rec, mt, ma, mg,
                                    windows, impacts, aux, scr, trig, st)
        _done.add("structure-adaptive")
    if "structure-reference" in wanted and "structure-reference" not in _done:
        K.structure_rhs_ode(0.0, y, qf, qi, qs, K.CONTROL_VELOCITY)
        K.structure_auxiliary_series(np.zeros(2), np.ascontiguousarray(np.column_stack([y, y])),
                                     qf, qi, qs, np.inf, np.zeros((2, n_st, K.NAUX)))
        _done.add("structure-reference")
