"""Reference integration with scipy's adaptive solvers, on the same compiled right-hand side.

:func:`solve_reference` integrates the model's equations (docs/model.md) with ``scipy.integrate.solve_ivp``
(RK45, DOP853, Radau or LSODA), calling :func:`rotordrop.kernels.rhs_ode`, the right-hand side
that the RK4 kernel uses, with dense output and, optionally, events at contact onset and
separation. It exists to check the fixed-step RK4, not to replace it: it is 20 or more times
slower on a 5 s drop.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from . import kernels as K
from .compiled import compile_kernels
from .params import Params, initial_state, prepare
from .recording import DEFAULT_INTERVAL_S, RunRecording
from .simulation import Result, plan

METHODS = ("RK45", "DOP853", "Radau", "LSODA")


@dataclass
class Reference:
    """A solve_ivp solution with the radial force at its steps.

    ``t`` (shape (n,)) and ``y`` (shape (NY, n)) are the solver's own steps; ``sol`` the dense
    output (or None); ``contact_onsets`` and ``separations`` the event times (s).
    """

    method: str
    rtol: float
    atol: float
    t: np.ndarray
    y: np.ndarray
    sol: object
    contact_onsets: np.ndarray
    separations: np.ndarray
    nfev: int
    status: int
    message: str
    wall_s: float
    q: np.ndarray
    params: Params
    control: str
    force: float
    then: str | None = None
    switch_t: float = np.inf


    def auxiliaries(self, y: np.ndarray | None = None, t: np.ndarray | None = None
                    ) -> np.ndarray:
        """The auxiliary values (``kernels.A_*``: N, F_mu, slip, delta, ...) at each column of
        ``y`` (default: the solver's steps) at times ``t`` (s; they decide the control law in
        force; default: the solver's times, or the last law for other states), shape
        (n, NAUX)."""
        if y is None:
            y, t = self.y, self.t
        y = np.ascontiguousarray(y)
        if t is None:
            t = np.full(y.shape[1], self.t[-1])
        out = np.empty((y.shape[1], K.NAUX))
        K.auxiliary_series(np.ascontiguousarray(t, dtype=float), y, self.q, self.switch_t, out)
        return out

    def radial_force(self, y: np.ndarray | None = None, t: np.ndarray | None = None
                     ) -> np.ndarray:
        """N (N) at each column of ``y`` (default: the solver's steps), shape (n,)."""
        return self.auxiliaries(y, t)[:, K.A_N]

    def records(self, interval_s: float) -> np.ndarray:
        """Rows laid out as ``Result.records`` (time, the NY states, the NAUX auxiliary values)
        at the solver's steps, thinned to one step per ``interval_s`` (s) of simulated time (the
        first and the last step always kept), shape (n, NREC)."""
        keep = np.unique(np.floor(self.t / interval_s), return_index=True)[1]
        keep = np.union1d(keep, [self.t.size - 1])
        rows = np.empty((keep.size, K.NREC))
        rows[:, K.REC_T] = self.t[keep]
        rows[:, K.REC_Y:K.REC_Y + K.NY] = self.y[:, keep].T
        rows[:, K.REC_AUX:] = self.auxiliaries(self.y[:, keep], self.t[keep])
        return rows

    def impacts(self, radial_force: np.ndarray | None = None,
                resolution_s: float = 1e-6) -> np.ndarray:
        """Each contact episode seen at the solver's steps (N > 0 on consecutive steps): onset
        time, time of the largest N, that N (N), end time; shape (k, NIMP) as
        ``Result.impacts``. With dense output the peak is searched on a ``resolution_s`` grid
        between the steps around the episode; without, it is the largest N at the steps (a
        lower bound). ``radial_force`` is N at the steps when the caller has it."""
        n = self.radial_force() if radial_force is None else radial_force
        touching = np.concatenate([[False], n > 0.0, [False]])
        edges = np.flatnonzero(np.diff(touching.astype(np.int8)))
        starts, ends = edges[0::2], edges[1::2]  # [start, end) in step indices
        last = self.t.size - 1
        out = np.empty((starts.size, K.NIMP))
        for k, (a, b) in enumerate(zip(starts, ends)):
            peak = a + int(np.argmax(n[a:b]))
            t_peak, n_peak = self.t[peak], n[peak]
            if self.sol is not None:
                t0, t1 = self.t[max(a - 1, 0)], self.t[min(b, last)]
                fine = np.linspace(t0, t1, max(3, int(np.ceil((t1 - t0) / resolution_s)) + 1))
                n_fine = self.radial_force(self.sol(fine), fine)
                if n_fine.max() > n_peak:
                    t_peak, n_peak = fine[int(np.argmax(n_fine))], n_fine.max()
            out[k] = (self.t[a], t_peak, n_peak, self.t[min(b, last)])
        return out

    @property
    def mean_radial_force_N(self) -> float:
        """Time average of N over the run, from the integrated impulse state."""
        return float(self.y[K.INT_N, -1] / (self.t[-1] - self.t[0]))


def solve_reference(params: Params | None = None, control: str = "none", force: float = 40.0,
                    duration: float = 0.03, method: str = "DOP853", rtol: float = 1e-10,
                    atol: float = 1e-14, dense_output: bool = True, events: bool = False,
                    max_step: float = np.inf, then: str | None = None,
                    switch_at: float | None = None) -> Reference:
    """Integrate one drop with ``solve_ivp``.

    Parameters
    ----------
    params, control, force, duration
        As for :func:`rotordrop.simulate` (validated the same way).
    method : {"RK45", "DOP853", "Radau", "LSODA"}
    rtol, atol : float
        solve_ivp's tolerances; atol applies to every state (m, rad, m/s, rad/s, J, N s).
    dense_output : bool
        Keep the interpolant (``Reference.sol``).
    events : bool
        Locate contact onsets and separations (zeros of the gap r - c).
    max_step : float
        Largest step (s).
    then, switch_at
        A sequence, as for :func:`rotordrop.simulate`; ``switch_at`` is a time (s), for an
        automatic switch the one the RK4 run found. The integration restarts at the end of the
        outage and at the switch, where the right-hand side changes its law.
    """
    if method not in METHODS:
        from .params import ParameterError
        raise ParameterError(f"method={method!r} is not allowed: choose one of "
                             + ", ".join(METHODS))
    run = plan(params, control, force, duration, 1e-6, 1, then=then, switch_at=switch_at)
    compile_kernels(reference=True)
    p = run.params
    force = run.force if set(run.laws) & {"velocity", "whirl"} else 0.0
    q = prepare(p, run.control, force, run.then)
    y0 = initial_state(p)
    clearance = p.clearance
    switch_t = float(run.switch_at) if run.then is not None else np.inf

    event_list = None
    if events:
        def onset(t, y, *_):
            return np.hypot(y[K.XS] - y[K.XB], y[K.YS] - y[K.YB]) - clearance
        onset.direction = 1.0

        def separation(t, y, *_):
            return np.hypot(y[K.XS] - y[K.XB], y[K.YS] - y[K.YB]) - clearance
        separation.direction = -1.0
        event_list = [onset, separation]
    # the segments of constant law: the outage, the first law, the second
    edges = sorted({0.0, run.duration} | {e for e in (p.amb_off_s, switch_t)
                                          if 0.0 < e < run.duration})
    start = time.perf_counter()  # compile_kernels compiled rhs_ode: its time is not counted
    ts, ys, sols, onsets, separations = [], [], [], [], []
    nfev, status, message = 0, 0, ""
    for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:])):
        law = int(K.law_at(t0, q, switch_t))
        sol = solve_ivp(K.rhs_ode, (t0, t1), y0, method=method, rtol=rtol, atol=atol,
                        dense_output=dense_output, events=event_list, max_step=max_step,
                        args=(q, law))
        ts.append(sol.t if k == 0 else sol.t[1:])
        ys.append(sol.y if k == 0 else sol.y[:, 1:])
        sols.append(sol.sol)
        if events:
            onsets.append(sol.t_events[0])
            separations.append(sol.t_events[1])
        nfev += int(sol.nfev)
        status, message = int(sol.status), str(sol.message)
        if status != 0:
            break
        y0 = sol.y[:, -1]
    wall = time.perf_counter() - start
    dense = None
    if dense_output:
        dense = sols[0] if len(sols) == 1 else _Segments(edges[1:len(sols)], sols)
    return Reference(method=method, rtol=rtol, atol=atol, t=np.concatenate(ts),
                     y=np.concatenate(ys, axis=1), sol=dense,
                     contact_onsets=np.concatenate(onsets) if events else np.zeros(0),
                     separations=np.concatenate(separations) if events else np.zeros(0),
                     nfev=nfev, status=status, message=message, wall_s=wall, q=q, params=p,
                     control=run.control, force=force, then=run.then, switch_t=switch_t)


class _Segments:
    """Dense output pieced together from the segments' interpolants: ``sol(t)``, shape (NY, n)
    for an array ``t`` (each time from the segment that holds it)."""

    def __init__(self, boundaries, sols, ny: int = K.NY):
        self.boundaries = np.asarray(boundaries)  # len(sols) - 1 interior segment edges (s)
        self.sols = sols
        self.ny = ny

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        which = np.searchsorted(self.boundaries, t, side="right")
        out = np.empty((self.ny, t.size))
        for k, sol in enumerate(self.sols):
            mask = which == k
            if mask.any():
                out[:, mask] = sol(t[mask])
        return out


def record_reference(ref, path, name: str, interval_s: float = DEFAULT_INTERVAL_S) -> Path:
    """Write a run of the scipy reference path (:class:`rotordrop.reference.Reference`) to
    ``path`` with the entities and layout of a ``simulate`` run.

    The traces hold the solver's own steps, at most one per ``interval_s`` of simulated time
    (no interpolation); the impact markers are each contact episode's peak N, found on the
    dense output where the solution has one and at the solver's steps otherwise; the ``run``
    property names the method and tolerances. Returns ``path``.
    """
    n = ref.radial_force()
    impacts = ref.impacts(n)
    records = ref.records(interval_s)
    duration = float(ref.t[-1] - ref.t[0])
    result = Result(name=name, params=ref.params, control=ref.control, force=ref.force,
                    duration=duration, dt=interval_s, record_every=1, records=records,
                    windows=np.zeros((0, K.NWIN)), impacts=impacts, status="ok",
                    then=ref.then, switch_at=ref.switch_t if ref.then else None,
                    metrics={"max_radial_force_N": float(max(n.max(), impacts[:, K.IMP_PEAK]
                                                             .max(initial=0.0))),
                             "mean_radial_force_N": ref.mean_radial_force_N,
                             "switch_time_s": ref.switch_t if ref.then else None,
                             "solver_steps": int(ref.t.size - 1), "nfev": ref.nfev,
                             "wall_s": ref.wall_s, "status": ref.message})
    solver = dict(method=ref.method, rtol=ref.rtol, atol=ref.atol, solver_steps=ref.t.size - 1,
                  solver_status=ref.message)
    recording = RunRecording(path, result, interval_s=interval_s, solver=solver)
    try:
        recording.send_rows(result, 0, records.shape[0])
    finally:
        recording.close(result)
    return Path(path)


@dataclass
class StructureReference:
    """A solve_ivp solution of a rotor structure (:func:`solve_structure_reference`): the
    solver's steps ``t``, ``y`` and its dense output ``sol``, with the prepared model."""

    method: str
    rtol: float
    atol: float
    t: np.ndarray
    y: np.ndarray
    sol: object
    nfev: int
    status: int
    message: str
    wall_s: float
    structure: object
    model: tuple
    switch_t: float = np.inf

    def auxiliaries(self, y: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Each station's auxiliary row at each column of ``y`` at times ``t``, shape
        (n, nt + na, NAUX)."""
        qf, qi, qs = self.model
        out = np.empty((y.shape[1], len(self.structure.tdb) + len(self.structure.amb), K.NAUX))
        K.structure_auxiliary_series(np.ascontiguousarray(t, dtype=float),
                                     np.ascontiguousarray(y), qf, qi, qs, self.switch_t, out)
        return out


def solve_structure_reference(rotor, params=None, control: str = "none", force: float = 40.0,
                              duration: float = 0.03, method: str = "DOP853",
                              rtol: float = 1e-10, atol: float = 1e-14,
                              dense_output: bool = True) -> StructureReference:
    """:func:`solve_reference` for any rotor: ``solve_ivp`` on the structure engine's
    right-hand side (``kernels.structure_rhs_ode``), restarting where the law changes (the end
    of an outage)."""
    from .rotors.structure import initial_state as structure_initial_state
    from .rotors.structure import prepare as prepare_structure
    if method not in METHODS:
        from .params import ParameterError
        raise ParameterError(f"method={method!r} is not allowed: choose one of "
                             + ", ".join(METHODS))
    run = plan(params, control, force, duration, 1e-6, 1, rotor=rotor, engine="structure")
    compile_kernels(reference=True, structure=True)
    s = run.structure
    force = run.force if set(run.laws) & {"velocity", "whirl"} else 0.0
    qf, qi, qs = prepare_structure(s, run.control, force)
    y0 = structure_initial_state(s)
    off = run.params.amb_off_s
    edges = sorted({0.0, run.duration} | ({off} if 0.0 < off < run.duration else set()))
    start = time.perf_counter()
    ts, ys, sols = [], [], []
    nfev, status, message = 0, 0, ""
    for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:])):
        law = int(K.law_at(t0, qs[-1], np.inf))
        sol = solve_ivp(K.structure_rhs_ode, (t0, t1), y0, method=method, rtol=rtol, atol=atol,
                        dense_output=dense_output, args=(qf, qi, qs, law))
        ts.append(sol.t if k == 0 else sol.t[1:])
        ys.append(sol.y if k == 0 else sol.y[:, 1:])
        sols.append(sol.sol)
        nfev += int(sol.nfev)
        status, message = int(sol.status), str(sol.message)
        if status != 0:
            break
        y0 = sol.y[:, -1]
    wall = time.perf_counter() - start
    dense = None
    if dense_output:
        dense = sols[0] if len(sols) == 1 else _Segments(edges[1:len(sols)], sols, len(y0))
    return StructureReference(method, rtol, atol, np.concatenate(ts), np.concatenate(ys, axis=1),
                              dense, nfev, status, message, wall, s, (qf, qi, qs))
