"""Reference integration with scipy's adaptive solvers, on the engine's compiled right-hand side.

:func:`solve_reference` integrates the model's equations (docs/model.md) for any rotor with
``scipy.integrate.solve_ivp`` (RK45, DOP853, Radau or LSODA), calling
:func:`rotordrop.kernels.structure_rhs_ode`, the right-hand side that the engine's integrators
use, with dense output and, optionally, events at contact onset and separation. It exists to
check the engine's own solvers, not to replace them: it is 20 or more times slower on a 5 s
drop.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from scipy.integrate import solve_ivp

from . import kernels as K
from .stations import amb
from .compiled import compile_kernels
from .params import Params
from .recording import DEFAULT_INTERVAL_S, RunRecording
from .result import Result
from .run_plan import plan

METHODS = ("RK45", "DOP853", "Radau", "LSODA")


def rhs(t, y, qf, qi, qs, law):
    """:func:`rotordrop.kernels.structure_rhs_ode` on a contiguous ``y``: Radau and LSODA
    difference their Jacobian on strided views of the state, and a strided ``y`` would make
    numba compile a second copy of the right-hand side (45 s in the test suite)."""
    return K.structure_rhs_ode(t, np.ascontiguousarray(y), qf, qi, qs, law)


@dataclass
class Reference:
    """A solve_ivp solution of one drop, in the engine's state layout.

    ``t`` (shape (n,)) and ``y`` (shape (ny, n)) are the solver's own steps, ``names`` the
    states' names (:func:`rotordrop.rotors.structure.state_names`: ``Xs``, ``tdb.A.Xb``,
    ``amb.A.i_x``, ...); ``sol`` the dense output (or None); ``contact_onsets`` and
    ``separations`` the event times (s) of every touch-down bearing, in order. ``structure``
    is the rotor as the engine integrates it and ``model`` its prepared arrays
    ``(qf, qi, qs)``.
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
    structure: object
    model: tuple
    names: tuple
    params: Params
    rotor: object
    control: str
    force: float
    then: str | None = None
    switch_t: float = np.inf

    def state(self, name: str, y: np.ndarray | None = None) -> np.ndarray:
        """The state ``name`` (one of :attr:`names`) at each column of ``y`` (default: the
        solver's steps), shape (n,)."""
        if name not in self.names:
            raise KeyError(f"no state '{name}': the states are {', '.join(self.names)}")
        return (self.y if y is None else y)[self.names.index(name)]

    def station(self, name: str) -> int:
        """The index of station ``name`` (``tdb.A``, ``amb.A``) in :meth:`auxiliaries`' second
        axis: the touch-down bearings first, then the AMB stations."""
        table, station = name.split(".")
        stations = [f"tdb.{st.name}" for st in self.structure.tdb] + \
            [f"amb.{st.name}" for st in self.structure.amb]
        if name not in stations:
            raise KeyError(f"no station '{name}': the stations are {', '.join(stations)}")
        return stations.index(name)

    def auxiliaries(self, y: np.ndarray | None = None, t: np.ndarray | None = None
                    ) -> np.ndarray:
        """Each station's auxiliary values (``kernels.A_*``: N, F_mu, slip, delta, fx, ...) at
        each column of ``y`` (default: the solver's steps) at times ``t`` (s; they decide the
        control law in force; default: the solver's times, or the last law for other states),
        shape (n, stations, NAUX), the stations as :meth:`station` orders them."""
        if y is None:
            y, t = self.y, self.t
        if t is None:
            t = np.full(y.shape[1], self.t[-1])
        qf, qi, qs = self.model
        out = np.empty((y.shape[1], len(self.structure.tdb) + len(self.structure.amb), K.NAUX))
        K.structure_auxiliary_series(np.ascontiguousarray(t, dtype=float),
                                     np.ascontiguousarray(y), qf, qi, qs, self.switch_t, out)
        return out

    def radial_force(self, y: np.ndarray | None = None, t: np.ndarray | None = None,
                     station: int = 0) -> np.ndarray:
        """N (N) of touch-down bearing ``station`` at each column of ``y`` (default: the
        solver's steps), shape (n,)."""
        return self.auxiliaries(y, t)[:, station, K.A_N]

    def records(self, interval_s: float) -> np.ndarray:
        """Rows laid out as a run's ``Result.records`` (time, the states, each station's
        auxiliary values) at the solver's steps, thinned to one step per ``interval_s`` (s) of
        simulated time (the first and the last step always kept), shape (n, width)."""
        keep = np.unique(np.floor(self.t / interval_s), return_index=True)[1]
        keep = np.union1d(keep, [self.t.size - 1])
        aux = self.auxiliaries(self.y[:, keep], self.t[keep])
        return np.column_stack([self.t[keep], self.y[:, keep].T,
                                aux.reshape(keep.size, -1)])

    def impacts(self, radial_force: np.ndarray | None = None, resolution_s: float = 1e-6,
                station: int = 0) -> np.ndarray:
        """Each contact episode of touch-down bearing ``station`` seen at the solver's steps
        (N > 0 on consecutive steps): onset time, time of the largest N, that N (N), end time;
        shape (k, NIMP) as ``Result.impacts``. With dense output the peak is searched on a
        ``resolution_s`` grid between the steps around the episode; without, it is the
        largest N at the steps (a lower bound). ``radial_force`` is N at the steps when the
        caller has it."""
        n = self.radial_force(station=station) if radial_force is None else radial_force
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
                n_fine = self.radial_force(self.sol(fine), fine, station)
                if n_fine.max() > n_peak:
                    t_peak, n_peak = fine[int(np.argmax(n_fine))], n_fine.max()
            out[k] = (self.t[a], t_peak, n_peak, self.t[min(b, last)])
        return out

    @property
    def mean_radial_force_N(self) -> float:
        """Time average of N over the run (N), from the integrated impulse state: the worst
        touch-down bearing's, as a run's metric."""
        return max(float(self.state(f"tdb.{st.name}.impulse_N")[-1])
                   for st in self.structure.tdb) / float(self.t[-1] - self.t[0])


def _gap_events(s):
    """solve_ivp's events for the touch-down bearings of structure ``s``: for each, the gap
    r - c between its journal point and its ring (m), rising (an onset) and falling (a
    separation); returns (onsets, separations), one function a station each."""
    from .rotors.structure import Layout
    lay = Layout.of(s)
    onsets, separations = [], []
    for i, st in enumerate(s.tdb):
        ring = lay.ring + K.NRING * i   # the station's Xb, Yb

        def gap(t, y, *_, rows=st.rows, ring=ring, c=st.params.clearance):
            q = y[:rows.shape[1]]
            return np.hypot(rows[0] @ q - y[ring], rows[1] @ q - y[ring + 1]) - c

        def onset(t, y, *args, gap=gap):
            return gap(t, y)
        onset.direction = 1.0

        def separation(t, y, *args, gap=gap):
            return gap(t, y)
        separation.direction = -1.0
        onsets.append(onset)
        separations.append(separation)
    return onsets, separations


def solve_reference(params: Params | None = None, control: str = "none", force: float = 40.0,
                    duration: float = 0.03, method: str = "DOP853", rtol: float = 1e-10,
                    atol: float = 1e-14, dense_output: bool = True, events: bool = False,
                    max_step: float = np.inf, then: str | None = None,
                    switch_at: float | None = None, rotor=None) -> Reference:
    """Integrate one drop of any rotor with ``solve_ivp`` on the engine's right-hand side.

    Parameters
    ----------
    params, control, force, duration, rotor
        As for :func:`rotordrop.simulate` (validated the same way; ``rotor`` None is the
        paper's).
    method : {"RK45", "DOP853", "Radau", "LSODA"}
    rtol, atol : float
        solve_ivp's tolerances; atol applies to every state (m, rad, m/s, rad/s, A, J, N s).
    dense_output : bool
        Keep the interpolant (``Reference.sol``).
    events : bool
        Locate contact onsets and separations (zeros of each touch-down bearing's gap r - c).
    max_step : float
        Largest step (s).
    then, switch_at
        A sequence, as for :func:`rotordrop.simulate`; ``switch_at`` is a time (s), for an
        automatic switch the one the engine's run found. The integration restarts at the end
        of the outage and at the switch, where the right-hand side changes its law.
    """
    from .rotors.structure import initial_state, prepare, state_names
    if method not in METHODS:
        from .params import ParameterError
        raise ParameterError(f"method={method!r} is not allowed: choose one of "
                             + ", ".join(METHODS))
    run = plan(params, control, force, duration, 1e-6, 1, then=then, switch_at=switch_at,
               rotor=rotor)
    p, s = run.params, run.structure
    force = run.force if set(run.laws) & {"velocity", "whirl"} else 0.0
    qf, qi, qs = prepare(s, run.control, force, run.then)
    # the right-hand side and the small kernels of the path this rotor's drops take (the
    # paper's: its pattern entries), not the other integrator
    compile_kernels(reference=True, pattern=bool(qi[K.SI_PATTERN]))
    y0 = initial_state(s)
    names = tuple(state_names(s)[0])
    switch_t = float(run.switch_at) if run.then is not None else np.inf
    header = qs[len(s.tdb) + len(s.amb)]   # the run's row: the laws and the outage
    event_list = None
    if events:
        onset_events, separation_events = _gap_events(s)
        event_list = onset_events + separation_events
    # the segments of constant law: the outage, the first law, the second
    edges = sorted({0.0, run.duration} | {e for e in (p.amb_off_s, switch_t)
                                          if 0.0 < e < run.duration})
    start = time.perf_counter()  # compile_kernels compiled the right-hand side: not counted
    ts, ys, sols, onsets, separations = [], [], [], [], []
    nfev, status, message = 0, 0, ""
    for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:])):
        law = int(amb.law_at(t0, header, switch_t))
        sol = solve_ivp(rhs, (t0, t1), y0, method=method, rtol=rtol,
                        atol=atol, dense_output=dense_output, events=event_list,
                        max_step=max_step, args=(qf, qi, qs, law))
        ts.append(sol.t if k == 0 else sol.t[1:])
        ys.append(sol.y if k == 0 else sol.y[:, 1:])
        sols.append(sol.sol)
        if events:
            half = len(event_list) // 2
            onsets += list(sol.t_events[:half])
            separations += list(sol.t_events[half:])
        nfev += int(sol.nfev)
        status, message = int(sol.status), str(sol.message)
        if status != 0:
            break
        y0 = sol.y[:, -1]
    wall = time.perf_counter() - start
    dense = None
    if dense_output:
        dense = sols[0] if len(sols) == 1 else _Segments(edges[1:len(sols)], sols, len(y0))
    return Reference(method=method, rtol=rtol, atol=atol, t=np.concatenate(ts),
                     y=np.concatenate(ys, axis=1), sol=dense,
                     contact_onsets=np.sort(np.concatenate(onsets)) if onsets else np.zeros(0),
                     separations=(np.sort(np.concatenate(separations)) if separations
                                  else np.zeros(0)),
                     nfev=nfev, status=status, message=message, wall_s=wall, structure=s,
                     model=(qf, qi, qs), names=names, params=p, rotor=run.rotor,
                     control=run.control, force=force, then=run.then, switch_t=switch_t)


class _Segments:
    """Dense output pieced together from the segments' interpolants: ``sol(t)``, shape (ny, n)
    for an array ``t`` (each time from the segment that holds it)."""

    def __init__(self, boundaries, sols, ny: int):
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
    """Write a run of the scipy reference path (:class:`Reference`, the paper's rotor) to
    ``path`` with the entities and layout of a ``simulate`` run.

    The traces hold the solver's own steps, at most one per ``interval_s`` of simulated time
    (no interpolation); the impact markers are each contact episode's peak N, found on the
    dense output where the solution has one and at the solver's steps otherwise; the ``run``
    property names the method and tolerances. Returns ``path``.
    """
    from .drivers import record_names
    s = ref.structure
    forces = ref.auxiliaries()
    station_impacts = {st.name: ref.impacts(forces[:, i, K.A_N], station=i)
                       for i, st in enumerate(s.tdb)}
    impacts = np.concatenate(list(station_impacts.values()))
    impacts = impacts[np.argsort(impacts[:, K.IMP_T_ONSET], kind="stable")]
    records = ref.records(interval_s)
    names, units = record_names(s)
    duration = float(ref.t[-1] - ref.t[0])
    peak = max(forces[:, :len(s.tdb), K.A_N].max(), impacts[:, K.IMP_PEAK].max(initial=0.0))
    result = Result(name=name, params=ref.params, control=ref.control, force=ref.force,
                    duration=duration, dt=interval_s, record_every=1, records=records,
                    windows=np.zeros((0, K.NWIN)), impacts=impacts, status="ok",
                    then=ref.then, switch_at=ref.switch_t if ref.then else None,
                    units=units, names=names, rotor=ref.rotor.to_dict(), engine="structure",
                    station_impacts=station_impacts,
                    metrics={"max_radial_force_N": float(peak),
                             "mean_radial_force_N": ref.mean_radial_force_N,
                             "switch_time_s": ref.switch_t if ref.then else None,
                             "solver_steps": int(ref.t.size - 1), "nfev": ref.nfev,
                             "wall_s": ref.wall_s, "status": ref.message})
    solver = dict(method=ref.method, rtol=ref.rtol, atol=ref.atol, solver_steps=ref.t.size - 1,
                  solver_status=ref.message)
    qf, qi, qs = ref.model
    model = SimpleNamespace(s=s, qf=qf, qi=qi, qs=qs, qs0=qs, y0=ref.y[:, 0],
                            n_stations=len(s.tdb) + len(s.amb))   # what the recording reads
    recording = RunRecording(path, result, interval_s=interval_s, solver=solver, driver=model)
    try:
        recording.send_rows(result, 0, records.shape[0])
    finally:
        recording.close(result)
    return Path(path)
