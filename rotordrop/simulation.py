"""Run one drop: validate the inputs, drive the RK4 or the adaptive kernel chunk by chunk, and
collect a Result, for the paper's rotor or any other (:mod:`rotordrop.rotors`).

:func:`simulate` is the public entry point (also ``rotordrop simulate``). It checks every input
before any work (:func:`rotordrop.run_plan.plan`: :class:`~rotordrop.params.ParameterError` on
bad input, including an RK4 step beyond RK4's stability limit, bad solver options and a
recording larger than the memory), integrates in chunks (this module's two loops, one a solver)
so that callers can stream and show progress, and returns a :class:`~rotordrop.result.Result`
whose metrics were accumulated at every integration step inside the kernel and are read out by
:func:`rotordrop.run_metrics.run_metrics`.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from . import kernels as K
from .compiled import compile_kernels
from .drivers import StructureDriver
from .params import ParameterError
from .result import Result, write_failed
from .run_metrics import Growth, run_metrics
from .run_plan import checked_number, plan
from .solvers import STATUS_TEXT, solver_options, structure_tolerances


def simulate(params=None, control="velocity", force=40.0, duration=5.0, dt=1e-6,
             record_every=10, *, name=None, rrd=True, rrd_interval_s=1e-4,
             chunk_steps=100_000, progress=False, on_chunk=None, criteria=None,
             impact_capacity=200_000, then=None, switch_at=None, solver="rk4", rtol=None,
             atol=None, max_step=None, stick_tau=None, landing_tol=None, rotor=None,
             until_stop=False, stop_speed=1.0, max_evaluations=None, base=None) -> Result:
    """Simulate one drop of the rotor onto its touch-down bearing (docs/model.md).

    Parameters
    ----------
    params : Params or dict, optional
        Model parameters (a dict changes those keys of Table 1, and its dotted keys such as
        ``tdb.B.offset_x`` or ``rotor.Jt`` those of the rotor); Table 1 when omitted. For a
        rotor other than the paper's, they are its stations' defaults.
    control : {"none", "velocity", "whirl", "pd"}
        AMB control law (paper sections 4.1-4.2; ``pd`` carries the weight). Realised by the
        actuator that the parameter ``actuator`` names (``ideal`` or ``magnetic``), from the end
        of the outage ``amb_off_s`` on.
    force : float
        Magnitude fm of the AMB force (N) of the velocity and whirl laws.
    duration, dt : float
        Simulated time and RK4 step (s); duration must be a whole number of steps. With the
        adaptive solver ``dt`` is the nominal step of the recording grid and the counts.
    record_every : int
        Record every this many steps of ``dt`` (the metrics always use every step).
    name : str, optional
        Name of the run (recordings, files); by default ``"{control}-{force}N"``.
    rrd : bool or path-like
        Stream the run to a Rerun recording: True writes ``NAME.rrd`` in the current folder,
        a path writes there, False writes none. A layout ``rotordrop.rbl`` is written beside.
    rrd_interval_s : float
        Simulated time between the rows streamed to the recording (s).
    chunk_steps : int
        Steps per kernel call; results are identical for any value.
    progress : bool
        Show a progress line on stderr.
    on_chunk : callable, optional
        ``on_chunk(result_so_far, first_row, end_row)`` after each chunk, for streaming.
    criteria : FormCriteria, optional
        Thresholds of the response-form classification.
    impact_capacity : int
        Largest number of contact episodes stored individually (all are counted).
    then : {"none", "velocity", "whirl", "pd"}, optional
        A second law, in force from ``switch_at`` on; needs ``switch_at``.
    switch_at : float or "auto", optional
        Time of the switch to ``then`` (s), or "auto": once the journal has stayed in the lower
        half of the bearing (Xs > 0) for ``switch_hold_s`` with the AMB on. Needs ``then``.
    solver : {"rk4", "adaptive"}
        RK4 at the fixed step ``dt`` (the default and the reference), or the error-controlled
        Dormand-Prince 5(4) pair with contact events located (:mod:`rotordrop.solvers`).
    rtol, atol, max_step, stick_tau, landing_tol : float, optional
        The adaptive solver's relative tolerance, absolute tolerance (m; the other units
        follow), largest step (s), stick relaxation time (s; 0: off) and the tolerance (m) to
        which contact entries and exits land on delta = 0; defaults in
        :mod:`rotordrop.solvers`. Refused with ``rk4``.
    max_evaluations : int, optional
        The adaptive solver's budget of right-hand-side evaluations (default
        :func:`rotordrop.solvers.default_max_evaluations` of ``duration``: 7e7 a simulated
        second plus 1e6); a run that spends it ends with status ``evaluations_exhausted``.
        Refused with ``rk4``.
    rotor : Rotor, str or path-like, optional
        The rotor: ``paper`` (the default), ``rigid-symmetric``, ``flywheel`` or a rotor file
        (:mod:`rotordrop.rotors.description`).
    until_stop : bool
        Run until the rotor's spin (the paper's disk's) falls below ``stop_speed`` (rad/s),
        checked every 10 ms of simulated time; ``duration`` is then the time limit. The
        metrics are over the time run (``stopped_at_s``).
    base : path-like, dict or list, optional
        The base's motion (docs/model.md, "Base motion, shocks and sudden loads"): a base
        file, a ``[base]`` table or a list of pulse tables (``axis``, ``shape``, ``peak`` or
        ``peak_g``, ``duration``, ``start``); it replaces the rotor's own ``[base]``.

    Returns
    -------
    Result
        ``status`` is "ok", "diverged" (non-finite state or penetration beyond the clearance;
        the arrays stop there), "step_too_small" (the adaptive solver's step fell below its
        floor, :func:`rotordrop.kernels.dopri.step_floor`: the arrays stop at the last step
        taken), "evaluations_exhausted" (the adaptive solver spent ``max_evaluations``; the
        same), "interrupted" (KeyboardInterrupt; the arrays stop at the last
        finished chunk) or "write_failed" (the run is whole, but its recording could not be
        written: ``metrics["write_errors"]`` says which file and why).

    Raises
    ------
    ParameterError
        On bad input, and when the recording's path cannot be written, before any work.
    """
    options = solver_options(solver, rtol, atol, max_step, stick_tau, landing_tol,
                             max_evaluations)
    run = plan(params, control, force, duration, dt, record_every, criteria, then, switch_at,
               options, rotor, until_stop, stop_speed, base)
    if run.stop_speed is not None:  # the stop is checked once a chunk: at most 10 ms late
        chunk_steps = min(int(chunk_steps), max(1, int(round(0.01 / run.dt))))
    force = run.force if set(run.laws) & {"velocity", "whirl"} else 0.0
    name = name or default_name(run.laws, force)
    rrd_path = None
    if rrd is not False and rrd is not None:
        interval = checked_number("rrd_interval_s", rrd_interval_s, "give a finite interval > 0 in s")
        if interval <= 0:
            raise ParameterError(f"rrd_interval_s={interval} is not allowed: give a finite "
                                 "interval > 0 in s")
        from .io import check_file
        rrd_path = check_file(Path(f"{_file_name(name)}.rrd") if rrd is True else Path(rrd),
                              "--rrd")
    driver = StructureDriver(run, force, impact_capacity)
    try:
        # before any file is opened: a Ctrl-C while LLVM runs is held
        compile_kernels(adaptive=run.solver.adaptive, pattern=driver.pattern)
        interrupted = False
    except KeyboardInterrupt:  # delivered once compiled: a run of no step, "interrupted"
        interrupted = True
    y = driver.y0.copy()
    result = Result(name=name, params=run.params, control=run.control,
                    force=force, duration=run.duration, dt=run.dt, record_every=run.record_every,
                    records=driver.records, windows=driver.windows,
                    impacts=np.zeros((0, K.NIMP)), metrics={}, then=run.then,
                    switch_at=run.switch_at, units=driver.units, names=driver.names,
                    rotor=run.rotor.to_dict(), engine="structure")
    recording = None
    write_errors = []
    if rrd_path is not None:
        from .recording import (layout_name, open_recording, save_blueprint,
                                save_structure_blueprint)
        recording = open_recording(rrd_path, result, rrd_interval_s, driver)
        if rrd_path.is_file() or not rrd_path.exists():  # no layout beside /dev/null
            layout = rrd_path.parent / layout_name(result.rotor_is_paper, run.rotor.name)
            try:
                if result.rotor_is_paper:
                    save_blueprint(layout)
                else:
                    save_structure_blueprint(layout, run.structure)
            except OSError as exc:
                write_errors.append(f"the layout {layout} cannot be written: "
                                    f"{exc.strerror or exc}")
        result.rrd_path = str(rrd_path)
        user_on_chunk = on_chunk

        def on_chunk(res, first, end):
            recording.send_rows(res, first, end)
            if user_on_chunk is not None:
                user_on_chunk(res, first, end)
    integrate = _integrate_adaptive if run.solver.adaptive else _integrate
    try:
        integrate(result, run, driver, y, progress, chunk_steps, on_chunk, interrupted)
    finally:
        if recording is not None:
            recording.close(result)
            if recording.failure:
                write_errors.insert(0, recording.failure)
        if write_errors and result.metrics:
            write_failed(result, write_errors)
    return result


def default_name(laws, force: float) -> str:
    """``velocity-40N``, ``pd``, ``velocity-40N-then-pd``: the laws, with fm where one uses it."""
    return "-then-".join(f"{law}-{force:g}N" if law in ("velocity", "whirl") else law
                         for law in laws)


def _file_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_.+" else "_" for c in name) or "run"


def _integrate(result, run, driver, y, progress, chunk_steps, on_chunk, interrupted=False):
    from tqdm import tqdm
    # steps on stderr with the simulated time; tqdm gives the rate and the time left
    show = tqdm(total=run.steps, disable=not progress, unit="step", unit_scale=True,
                file=sys.stderr, leave=True, dynamic_ncols=True)
    chunk_steps = max(1, int(chunk_steps))
    wall = time.perf_counter()
    done = 0
    status_code = K.STATUS_OK
    rows_sent = 0
    growth = Growth(run) if run.params.thermal == "on" else None
    try:
        while not interrupted and done < run.steps:
            n = min(chunk_steps, run.steps - done)
            if growth is not None:
                n = min(n, growth.block_steps(run.dt))
            status_code, advanced = driver.rk4(y, done, n)
            done += advanced
            if status_code != K.STATUS_OK:
                break
            if growth is not None:
                growth.feed(result, driver, y, (done - 1) // run.record_every + 1)
            if run.stop_speed is not None and abs(driver.main_spin(y)) < run.stop_speed:
                result.stopped_at = done * run.dt
                break
            show.update(advanced)
            show.set_postfix_str(f"t = {done * run.dt:.3f} s", refresh=False)
            if on_chunk is not None:
                rows = (done - 1) // run.record_every + 1  # samples 0 .. done-1 are in
                on_chunk(result, rows_sent, rows)
                rows_sent = rows
    except KeyboardInterrupt:
        interrupted = True
    if status_code == K.STATUS_OK:
        status_code = driver.rk4_finish(y, done)
    show.close()
    wall = time.perf_counter() - wall
    status = _close(result, driver, done // run.record_every + 1, interrupted, status_code,
                    on_chunk, rows_sent)
    counts = {"steps": int(done), "t_end": done * run.dt,
              "rhs_evaluations": 4 * int(done) + (1 if status_code == K.STATUS_OK else 0),
              "rejected_steps": 0, "min_step_s": run.dt if done else None,
              "max_step_s": run.dt if done else None}
    result.metrics = run_metrics(result, run, driver, y, counts, status_code, status, wall)
    if growth is not None:
        growth.report(result.metrics)


def _close(result, driver, rows, interrupted, status_code, on_chunk, rows_sent) -> str:
    """Trim the arrays to what was computed, set the status, send the last rows; the status."""
    result.records = driver.records[:rows]
    result.impacts = driver.trimmed_impacts()
    if hasattr(driver, "station_impacts"):
        result.station_impacts = driver.station_impacts()
    status = "interrupted" if interrupted else STATUS_TEXT[status_code]
    result.status = status
    if on_chunk is not None and rows > rows_sent:
        on_chunk(result, rows_sent, rows)
    return status


def _integrate_adaptive(result, run, driver, y, progress, chunk_steps, on_chunk,
                        interrupted=False):
    """:func:`_integrate` for the adaptive solver: chunks of ``chunk_steps * dt`` simulated
    seconds (a chunk ends after the first step that reaches its end, so chunking does not
    change the run)."""
    from tqdm import tqdm
    options = run.solver
    show = tqdm(total=run.steps, disable=not progress, unit="step", unit_scale=True,
                file=sys.stderr, leave=True, dynamic_ncols=True)
    t_end = run.steps * run.dt
    chunk_s = max(1, int(chunk_steps)) * run.dt
    tol = structure_tolerances(run.structure, options)
    st = K.initial_solver_state(min(run.dt, options.max_step), options.landing_tol,
                                options.evaluations(run.duration))
    wall = time.perf_counter()
    status_code = K.STATUS_OK
    rows_sent = 0
    shown = 0
    growth = Growth(run) if run.params.thermal == "on" else None
    try:
        while not interrupted and st[K.S_T] < t_end:
            t_stop = min(t_end, st[K.S_T] + (chunk_s if growth is None
                                              else min(chunk_s, growth.block_s)))
            status_code = driver.adaptive(y, t_stop, t_end, tol, st)
            if status_code != K.STATUS_OK:
                break
            if growth is not None and growth.feed(result, driver, y, int(st[K.S_NEXT_ROW])):
                st[K.S_HAVE_K1] = 0.0   # f(y) is found again with the new geometry
            if run.stop_speed is not None and abs(driver.main_spin(y)) < run.stop_speed:
                result.stopped_at = float(st[K.S_T])
                break
            nominal = min(run.steps, int(round(st[K.S_T] / run.dt)))
            show.update(nominal - shown)
            shown = nominal
            show.set_postfix_str(f"t = {st[K.S_T]:.3f} s", refresh=False)
            if on_chunk is not None:
                rows = int(st[K.S_NEXT_ROW])
                on_chunk(result, rows_sent, rows)
                rows_sent = rows
    except KeyboardInterrupt:
        interrupted = True
    t = float(st[K.S_T])
    if status_code == K.STATUS_OK:
        status_code = driver.adaptive_finish(y, t, st)
    show.close()
    wall = time.perf_counter() - wall
    status = _close(result, driver, int(st[K.S_NEXT_ROW]), interrupted, status_code, on_chunk,
                    rows_sent)
    steps = int(st[K.S_STEPS])
    counts = {"steps": steps, "t_end": t,
              "rhs_evaluations": int(st[K.S_RHS]), "rejected_steps": int(st[K.S_REJECTED]),
              "min_step_s": float(st[K.S_MIN_H]) if math.isfinite(st[K.S_MIN_H]) else None,
              "max_step_s": float(st[K.S_MAX_H]) if steps else None,
              "contact_events": int(st[K.S_EVENTS]),
              "event_retakes": int(st[K.S_EVENT_TRIES]),
              "unlanded_events": int(st[K.S_EVENT_MISSES]),
              "max_landing_delta_m": float(st[K.S_MAX_EVENT_DELTA]),
              "max_evaluations": options.evaluations(run.duration),
              "step_floor_s": float(st[K.S_FLOOR]),
              "min_step_floor_s": float(st[K.S_MIN_STEP])}
    result.metrics = run_metrics(result, run, driver, y, counts, status_code, status, wall)
    if growth is not None:
        growth.report(result.metrics)
