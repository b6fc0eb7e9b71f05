"""Run one drop: validate the inputs, drive the RK4 or the adaptive kernel chunk by chunk, and
collect a Result.

:func:`simulate` is the public entry point (also ``rotordrop simulate``). It checks every input
before any work (:class:`~rotordrop.params.ParameterError` on bad input, including an RK4 step
beyond RK4's stability limit, bad solver options and a recording larger than the memory),
integrates in chunks so that callers can stream and show progress, and returns a
:class:`Result` whose metrics were accumulated at every integration step inside the kernel.
"""

from __future__ import annotations

import json
import math
import mmap
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from . import forms as F
from . import kernels as K
from .compiled import compile_kernels
from .forms import whirl_rate
from .io import write_with
from .params import (CONTROLS, ParameterError, Params, initial_state, prepare, slip_mobility,
                     validate)
from .solvers import SolverOptions, solver_options, tolerances

RK4_STABILITY_RADIUS = K.RK4_STABILITY_RADIUS  # the region reaches -2.785 and 2.828 i
# relevitated: N = 0 and the journal within c/2 of the centre at every step from t_r to the end,
# and at least this much of the run after t_r (s)
RELEVITATION_HOLD_S = 0.2
STATUS_TEXT = {K.STATUS_OK: "ok", K.STATUS_NONFINITE: "diverged",
               K.STATUS_PENETRATION: "diverged", K.STATUS_STEP_UNDERFLOW: "diverged"}

STATE_NAMES = ("Xd", "Yd", "psi_d", "Xs", "Ys", "psi_s", "Xb", "Yb", "psi_b", "Xh", "Yh",
               "Xd_dot", "Yd_dot", "psi_d_dot", "Xs_dot", "Ys_dot", "psi_s_dot", "Xb_dot",
               "Yb_dot", "psi_b_dot", "Xh_dot", "Yh_dot", "i_x", "i_y",
               "E_shaft_damping", "E_disk_damping", "E_shaft_torsion_damping",
               "E_disk_torsion_damping", "E_ring_damping", "E_ring_rotation_damping",
               "E_housing_damping", "E_contact_damping", "E_sliding_friction",
               "E_rolling_friction", "W_unbalance", "W_load_torque", "W_amb", "impulse_N")
STATE_UNITS = (("m", "m", "rad") * 3 + ("m", "m") + ("m/s", "m/s", "rad/s") * 3
               + ("m/s", "m/s") + ("A", "A") + ("J",) * 13 + ("N s",))
AUX_NAMES = ("N", "F_mu", "slip", "delta", "nx", "ny", "fx", "fy", "N_elastic", "delta_dot",
             "fx_cmd", "fy_cmd", "ix_cmd", "iy_cmd", "current_clipped", "law")
AUX_UNITS = ("N", "N", "m/s", "m", "1", "1", "N", "N", "N", "m/s", "N", "N", "A", "A", "1", "1")
ARRAY_NAMES = ("time",) + STATE_NAMES + AUX_NAMES
ARRAY_UNITS = dict(zip(ARRAY_NAMES, ("s",) + STATE_UNITS + AUX_UNITS))
DISSIPATION_NAMES = STATE_NAMES[K.FIRST_DISSIPATION:K.LAST_DISSIPATION + 1]
WORK_NAMES = STATE_NAMES[K.FIRST_WORK:K.LAST_WORK + 1]
ENERGY_NAMES = ("kinetic_disk", "kinetic_journal", "kinetic_ring", "kinetic_housing",
                "spring_shaft", "spring_torsion", "spring_ring", "spring_housing",
                "spring_contact", "gravity")



def stability_limit(p: Params, force: float = 0.0, load: float | None = None,
                    laws: tuple = ()) -> tuple[float, str]:
    """Largest RK4 step (s) that the stiffest element allows, and that element's description.

    Each element's fastest rate (rad/s or 1/s) is estimated from its stiffness or damping and the
    masses it couples; friction counts as a damper of slope mu_s N / v_eps on the slip's
    effective mass (D3), at the contact load N (default: the static load (Md + Ms) g + fm).
    With ``pd`` among ``laws`` its gains count as a spring and a damper on the journal, and with
    the magnetic actuator its current loop 2 pi B and negative stiffness k_s count too.
    The limit is 2.78 / fastest rate. A sustained whirl presses far harder than the static
    load, so :func:`simulate` checks the step again at the largest sustained contact force it
    met and warns when the friction may have chattered.
    """
    pair = 1.0 / p.Ms + 1.0 / p.Mb
    if load is None:
        load = (p.Md + p.Ms) * p.g + force
    if p.contact_law == "hunt_crossley":
        deflection = (max(load, p.N0) / p.Kc_hc) ** (2.0 / 3.0)
        k_contact = 1.5 * p.Kc_hc * math.sqrt(deflection)
        c_contact = 1.5 * p.alpha_hc * max(load, p.N0)
    else:
        k_contact = p.Kc
        c_contact = p.Cc
    mobility = slip_mobility(p)
    rates = {
        f"contact stiffness (Kc={k_contact:g} N/m between journal and ring)":
            math.sqrt(k_contact * pair),
        f"contact damping (Cc={c_contact:g} N s/m)": c_contact * pair,
        f"housing support stiffness (Khx={p.Khx:g}, Khy={p.Khy:g} N/m)":
            math.sqrt((p.Kb + max(p.Khx, p.Khy)) / p.Mh),
        f"ring stiffness (Kb={p.Kb:g} N/m)": math.sqrt(p.Kb * (1.0 / p.Mb + 1.0 / p.Mh)),
        f"shaft stiffness (Ks={p.Ks:g} N/m)": math.sqrt(p.Ks * (1.0 / p.Md + 1.0 / p.Ms)),
        f"shaft torsion (Ks_psi={p.Ks_psi:g} N m/rad)":
            math.sqrt(p.Ks_psi * (1.0 / p.Jd + 1.0 / p.Js)),
        f"ring damping (Cb={p.Cb:g} N s/m)": p.Cb * (1.0 / p.Mb + 1.0 / p.Mh),
        f"housing damping (Chx={p.Chx:g}, Chy={p.Chy:g} N s/m)":
            (max(p.Chx, p.Chy) + p.Cb) / p.Mh,
        f"shaft damping (Cs={p.Cs:g} N s/m)": p.Cs * (1.0 / p.Md + 1.0 / p.Ms),
        f"ring rotational damping (Cb_psi={p.Cb_psi:g} N m s/rad)": p.Cb_psi / p.Jb,
        f"friction regularisation (mu_s*N/v_eps at N={load:.4g} N, v_eps={p.v_eps:g} m/s)":
            p.mu_s * load / p.v_eps * mobility,
        f"rolling-torque regularisation (w_eps={p.w_eps:g} rad/s)":
            p.mu_psi * (p.N0 + load) * p.Rm / p.w_eps / p.Jb,
    }
    if "pd" in laws:
        rates[f"pd gains (pd_P={p.pd_P:g} N/m, pd_D={p.pd_D:g} N s/m on the journal)"] = max(
            math.sqrt(p.pd_P / p.Ms), p.pd_D / p.Ms)
    if p.actuator == "magnetic" and any(law != "none" for law in laws):
        rates[f"current loop (amb_bandwidth_hz={p.amb_bandwidth_hz:g} Hz)"] = (
            2 * math.pi * p.amb_bandwidth_hz)
        rates[f"magnet negative stiffness (k_s = amb_capacity/amb_gap = "
              f"{p.amb_capacity / p.amb_gap:g} N/m)"] = math.sqrt(
                  2 * p.amb_capacity / p.amb_gap / p.Ms)
    element = max(rates, key=rates.get)
    rate = rates[element]
    return (RK4_STABILITY_RADIUS / rate if rate > 0 else math.inf), element


def available_memory() -> int:
    """Bytes of memory available to a new allocation (MemAvailable), or a large number."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return 1 << 62


def _number(name: str, value, allowed: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f"{name}={value!r} is not allowed: {allowed}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{name}={value} is not allowed: {allowed}")
    return value


@dataclass(frozen=True)
class RunPlan:
    """Validated inputs of one run and the sizes derived from them."""

    params: Params
    control: str
    force: float
    duration: float
    dt: float
    record_every: int
    steps: int
    records: int
    criteria: F.FormCriteria
    steps_per_window: int
    then: str | None = None
    switch_at: float | str | None = None   # s, "auto", or None
    solver: SolverOptions = SolverOptions()

    @property
    def switch_auto(self) -> bool:
        return self.switch_at == "auto"

    @property
    def laws(self) -> tuple:
        return (self.control,) + ((self.then,) if self.then else ())


def _switch(then, switch_at):
    """Validate a sequence: ``then`` (a law) and ``switch_at`` (s >= 0, or "auto") go together."""
    if (then is None) != (switch_at is None):
        given, missing = (("then", "switch_at") if switch_at is None
                          else ("switch_at", "then"))
        value = then if switch_at is None else switch_at
        raise ParameterError(f"{given}={value!r} is not allowed without {missing}: a sequence "
                             "needs --then LAW and --switch-at SECONDS|auto")
    if then is None:
        return None, None
    if then not in CONTROLS:
        raise ParameterError(f"then={then!r} is not allowed: choose one of " + ", ".join(CONTROLS))
    if isinstance(switch_at, str):
        if switch_at.strip().lower() == "auto":
            return then, "auto"
        try:
            switch_at = float(switch_at)
        except ValueError:
            raise ParameterError(f"switch_at={switch_at!r} is not allowed: give a time >= 0 in "
                                 "s, or auto") from None
    switch_at = _number("switch_at", switch_at, "give a time >= 0 in s, or auto")
    if switch_at < 0:
        raise ParameterError(f"switch_at={switch_at} is not allowed: give a time >= 0 in s, "
                             "or auto")
    return then, switch_at


def plan(params=None, control="velocity", force=40.0, duration=5.0, dt=1e-6, record_every=10,
         criteria: F.FormCriteria | None = None, then=None, switch_at=None,
         solver: SolverOptions | None = None) -> RunPlan:
    """Validate every input of a run before any work; raise ParameterError on the first problem.

    With the adaptive ``solver``, ``dt`` is the nominal step: the recording's grid is
    ``record_every * dt`` and the per-step counts are in units of ``dt``; RK4's stability limit
    does not apply."""
    solver = SolverOptions() if solver is None else solver
    params = Params() if params is None else params
    if isinstance(params, dict):
        from .params import from_mapping
        params = from_mapping(params)
    if not isinstance(params, Params):
        raise ParameterError(f"params={params!r} is not allowed: give a rotordrop.Params or a "
                             "dict of parameter keys")
    validate(params)
    if control not in CONTROLS:
        raise ParameterError(f"control={control!r} is not allowed: choose one of "
                             + ", ".join(CONTROLS))
    then, switch_at = _switch(then, switch_at)
    force = _number("force", force, "give a finite force >= 0 in N")
    if force < 0:
        raise ParameterError(f"force={force} is not allowed: give a finite force >= 0 in N")
    duration = _number("duration", duration, "give a finite duration > 0 in s")
    if duration <= 0:
        raise ParameterError(f"duration={duration} is not allowed: give a finite duration > 0 "
                             "in s")
    dt = _number("dt", dt, "give a finite step > 0 in s")
    if dt <= 0:
        raise ParameterError(f"dt={dt} is not allowed: give a finite step > 0 in s")
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) \
            or record_every < 1:
        raise ParameterError(f"record_every={record_every!r} is not allowed: give a whole "
                             "number >= 1")
    record_every = int(record_every)
    steps = int(round(duration / dt))
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * duration + 1e-15:
        raise ParameterError(f"duration={duration} is not allowed with dt={dt}: the duration "
                             "must be a whole number of steps")
    laws = (control,) + ((then,) if then else ())
    limit, element = stability_limit(params, force if control != "none" else 0.0, laws=laws)
    if dt > limit and not solver.adaptive:
        raise ParameterError(f"dt={dt:g} s is not allowed: RK4 is stable only for dt <= "
                             f"{limit:.3g} s, set by the {element}")
    records = steps // record_every + 1
    need = records * K.NREC * 8
    have = available_memory()
    if need > 0.8 * have:
        raise ParameterError(f"record_every={record_every} is not allowed for {steps} steps: "
                             f"the recording needs {need / 2**30:.2f} GiB and "
                             f"{have / 2**30:.2f} GiB are available; raise record_every to "
                             f"at least {math.ceil(steps * K.NREC * 8 / (0.8 * have))}")
    criteria = F.FormCriteria() if criteria is None else criteria
    steps_per_window = max(1, int(round(criteria.window_s / dt)))
    return RunPlan(params, control, force, duration, dt, record_every, steps, records, criteria,
                   steps_per_window, then, switch_at, solver)


@dataclass
class Result:
    """One drop: its inputs, its recorded arrays, its every-step metrics and its status.

    ``records`` has shape (n_records, NREC): time, the NY states and the NAUX auxiliary values
    every ``record_every`` steps; read them by name with ``result["Xs"]`` (units in
    ``result.units``). ``metrics`` holds the JSON keys of ``rotordrop simulate``.
    """

    name: str
    params: Params
    control: str
    force: float
    duration: float
    dt: float
    record_every: int
    records: np.ndarray
    windows: np.ndarray
    impacts: np.ndarray
    metrics: dict
    status: str = "ok"
    version: str = __version__
    rrd_path: str | None = None
    then: str | None = None
    switch_at: float | str | None = None
    units: dict = field(default_factory=lambda: dict(ARRAY_UNITS))

    def __getitem__(self, key: str) -> np.ndarray:
        if key in ARRAY_NAMES:
            return self.records[:, ARRAY_NAMES.index(key)]
        if key == "contact_angle":
            return np.arctan2(self["ny"], self["nx"])
        if key == "whirl_rate":
            return whirl_rate(self["Xs"], self["Ys"], self["Xs_dot"], self["Ys_dot"])
        if key == "amb_force":
            return np.hypot(self["fx"], self["fy"])
        raise KeyError(f"no array '{key}': the arrays are {', '.join(ARRAY_NAMES)}, "
                       "contact_angle, whirl_rate, amb_force")

    @property
    def time(self) -> np.ndarray:
        """Recorded times (s), shape (n_records,)."""
        return self.records[:, K.REC_T]

    def to_json(self) -> dict:
        """The JSON object of ``rotordrop simulate --json``."""
        return dict(self.metrics)

    def save(self, path) -> None:
        """Write the whole result to one ``.npz`` file (atomically); :meth:`load` reads it back
        exactly."""
        meta = {"name": self.name, "params": self.params.to_dict(), "control": self.control,
                "force": self.force, "duration": self.duration, "dt": self.dt,
                "record_every": self.record_every, "metrics": self.metrics,
                "status": self.status, "version": self.version, "then": self.then,
                "switch_at": self.switch_at}
        text = json.dumps(meta, allow_nan=True)

        def write(handle):
            np.savez(handle, records=self.records, windows=self.windows, impacts=self.impacts,
                     meta=np.array(text))
        write_with(Path(path), write)

    @classmethod
    def load(cls, path) -> "Result":
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            return cls(name=meta["name"], params=Params(**meta["params"]),
                       control=meta["control"], force=meta["force"], duration=meta["duration"],
                       dt=meta["dt"], record_every=meta["record_every"],
                       records=data["records"], windows=data["windows"],
                       impacts=data["impacts"], metrics=meta["metrics"], status=meta["status"],
                       version=meta["version"], then=meta.get("then"),
                       switch_at=meta.get("switch_at"))


def simulate(params=None, control="velocity", force=40.0, duration=5.0, dt=1e-6,
             record_every=10, *, name=None, rrd=True, rrd_interval_s=1e-4,
             chunk_steps=100_000, progress=False, on_chunk=None, criteria=None,
             impact_capacity=200_000, then=None, switch_at=None, solver="rk4", rtol=None,
             atol=None, max_step=None, stick_tau=None, landing_tol=None) -> Result:
    """Simulate one drop of the rotor onto its touch-down bearing (docs/model.md).

    Parameters
    ----------
    params : Params or dict, optional
        Model parameters (a dict changes those keys of Table 1); Table 1 when omitted.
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

    Returns
    -------
    Result
        ``status`` is "ok", "diverged" (non-finite state or penetration beyond the clearance;
        the arrays stop there), "interrupted" (KeyboardInterrupt; the arrays stop at the last
        finished chunk) or "write_failed" (the run is whole, but its recording could not be
        written: ``metrics["write_errors"]`` says which file and why).

    Raises
    ------
    ParameterError
        On bad input, and when the recording's path cannot be written, before any work.
    """
    options = solver_options(solver, rtol, atol, max_step, stick_tau, landing_tol)
    run = plan(params, control, force, duration, dt, record_every, criteria, then, switch_at,
               options)
    force = run.force if set(run.laws) & {"velocity", "whirl"} else 0.0
    name = name or default_name(run.laws, force)
    rrd_path = None
    if rrd is not False and rrd is not None:
        interval = _number("rrd_interval_s", rrd_interval_s, "give a finite interval > 0 in s")
        if interval <= 0:
            raise ParameterError(f"rrd_interval_s={interval} is not allowed: give a finite "
                                 "interval > 0 in s")
        from .io import check_file
        rrd_path = check_file(Path(f"{_file_name(name)}.rrd") if rrd is True else Path(rrd),
                              "--rrd")
    try:
        # before any file is opened: a Ctrl-C while LLVM runs is held
        compile_kernels(adaptive=run.solver.adaptive)
        interrupted = False
    except KeyboardInterrupt:  # delivered once compiled: a run of no step, "interrupted"
        interrupted = True
    p = run.params
    q = prepare(p, run.control, force, run.then, run.switch_auto)
    if run.solver.adaptive:
        q[K.Q_STICK_TAU] = run.solver.stick_tau
    y = initial_state(p)
    rec = record_array(run.records)
    m = K.initial_metrics()
    if run.then is not None and not run.switch_auto:
        m[K.M_SWITCH_T] = run.switch_at
    n_windows = -(-run.steps // run.steps_per_window)
    windows = np.zeros((n_windows, K.NWIN))
    impacts = np.zeros((impact_capacity, K.NIMP))
    result = Result(name=name, params=p, control=run.control,
                    force=force, duration=run.duration, dt=run.dt, record_every=run.record_every,
                    records=rec, windows=windows, impacts=impacts, metrics={}, then=run.then,
                    switch_at=run.switch_at)
    recording = None
    write_errors = []
    if rrd_path is not None:
        from .recording import RunRecording, save_blueprint
        recording = RunRecording(rrd_path, result, interval_s=rrd_interval_s)
        if rrd_path.is_file() or not rrd_path.exists():  # no layout beside /dev/null
            try:
                save_blueprint(rrd_path.parent / "rotordrop.rbl")
            except OSError as exc:
                write_errors.append(f"the layout {rrd_path.parent / 'rotordrop.rbl'} cannot be "
                                    f"written: {exc.strerror or exc}")
        result.rrd_path = str(rrd_path)
        user_on_chunk = on_chunk

        def on_chunk(res, first, end):
            recording.send_rows(res, first, end)
            if user_on_chunk is not None:
                user_on_chunk(res, first, end)
    integrate = _integrate_adaptive if run.solver.adaptive else _integrate
    try:
        integrate(result, run, q, y, rec, m, windows, impacts, progress, chunk_steps, on_chunk,
                  interrupted)
    finally:
        if recording is not None:
            recording.close(result)
            if recording.failure:
                write_errors.insert(0, recording.failure)
        if write_errors and result.metrics:
            write_failed(result, write_errors)
    return result


def write_failed(result: "Result", errors: list[str]) -> None:
    """Book outputs that could not be written into ``result``: ``write_errors`` lists them, and
    a run that was otherwise ok gets the status ``write_failed`` with the first as message."""
    result.metrics["write_errors"] = list(result.metrics.get("write_errors", [])) + list(errors)
    if result.status == "ok":
        result.status = "write_failed"
        result.metrics["status"] = "write_failed"
        result.metrics["status_message"] = errors[0]


def default_name(laws, force: float) -> str:
    """``velocity-40N``, ``pd``, ``velocity-40N-then-pd``: the laws, with fm where one uses it."""
    return "-then-".join(f"{law}-{force:g}N" if law in ("velocity", "whirl") else law
                         for law in laws)


POPULATE_MIN_BYTES = 4 << 20


def record_array(rows: int) -> np.ndarray:
    """A zeroed float64 array of shape (rows, NREC) for the kernel to record into.

    Large ones are mapped with their pages populated at once, in 4 KiB pages (Linux's
    MAP_POPULATE, no transparent huge pages): numpy's zeros ask for huge pages, and a
    fragmented machine then compacts memory inside the kernel's first writes, which cost
    0.03-0.4 s for a 5 s run's 188 MB, varying from run to run; populating costs 0.045 s.
    Elsewhere, and for small arrays, ``np.zeros``.
    """
    nbytes = rows * K.NREC * 8
    populate = getattr(mmap, "MAP_POPULATE", None)
    if populate is None or nbytes < POPULATE_MIN_BYTES:
        return np.zeros((rows, K.NREC))
    buffer = mmap.mmap(-1, nbytes, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS | populate)
    return np.frombuffer(buffer, dtype=np.float64).reshape(rows, K.NREC)


def _file_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_.+" else "_" for c in name) or "run"


def _integrate(result, run, q, y, rec, m, windows, impacts, progress, chunk_steps, on_chunk,
               interrupted=False):
    from tqdm import tqdm
    # steps on stderr with the simulated time; tqdm gives the rate and the time left
    show = tqdm(total=run.steps, disable=not progress, unit="step", unit_scale=True,
                file=sys.stderr, leave=True, dynamic_ncols=True)
    chunk_steps = max(1, int(chunk_steps))
    wall = time.perf_counter()
    done = 0
    status_code = K.STATUS_OK
    rows_sent = 0
    work = np.zeros((K.NWORK, K.NY))
    try:
        while not interrupted and done < run.steps:
            n = min(chunk_steps, run.steps - done)
            status_code, advanced = K.integrate_chunk(y, q, run.dt, done, n, run.record_every,
                                                      rec, m, windows, run.steps_per_window,
                                                      impacts, work)
            done += advanced
            if status_code != K.STATUS_OK:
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
        status_code = K.finish(y, q, run.dt, done, run.record_every, rec, m, windows, impacts)
    show.close()
    wall = time.perf_counter() - wall
    status = _close(result, rec, done // run.record_every + 1, impacts, m, interrupted,
                    status_code, on_chunk, rows_sent)
    counts = {"steps": int(done), "t_end": done * run.dt,
              "rhs_evaluations": 4 * int(done) + (1 if status_code == K.STATUS_OK else 0),
              "rejected_steps": 0, "min_step_s": run.dt if done else None,
              "max_step_s": run.dt if done else None}
    result.metrics = _metrics(result, run, q, y, m, windows, counts, status_code, status, wall)


def _close(result, rec, rows, impacts, m, interrupted, status_code, on_chunk, rows_sent) -> str:
    """Trim the arrays to what was computed, set the status, send the last rows; the status."""
    result.records = rec[:rows]
    result.impacts = impacts[:min(int(m[K.M_IMPACTS]), impacts.shape[0])]
    status = "interrupted" if interrupted else STATUS_TEXT[status_code]
    result.status = status
    if on_chunk is not None and rows > rows_sent:
        on_chunk(result, rows_sent, rows)
    return status


def _integrate_adaptive(result, run, q, y, rec, m, windows, impacts, progress, chunk_steps,
                        on_chunk, interrupted=False):
    """:func:`_integrate` for the adaptive solver: chunks of ``chunk_steps * dt`` simulated
    seconds (a chunk ends after the first step that reaches its end, so chunking does not
    change the run)."""
    from tqdm import tqdm
    options = run.solver
    show = tqdm(total=run.steps, disable=not progress, unit="step", unit_scale=True,
                file=sys.stderr, leave=True, dynamic_ncols=True)
    t_end = run.steps * run.dt
    chunk_s = max(1, int(chunk_steps)) * run.dt
    record_dt = run.record_every * run.dt
    window_s = run.steps_per_window * run.dt
    tol = tolerances(run.params, options)
    st = K.initial_solver_state(min(run.dt, options.max_step), options.landing_tol)
    work = np.zeros((K.NWORK_DP, K.NY))
    wall = time.perf_counter()
    status_code = K.STATUS_OK
    rows_sent = 0
    shown = 0
    try:
        while not interrupted and st[K.S_T] < t_end:
            t_stop = min(t_end, st[K.S_T] + chunk_s)
            status_code = K.integrate_adaptive(y, q, t_stop, t_end, tol, options.max_step,
                                               run.dt, record_dt, rec, m, windows, window_s,
                                               impacts, work, st)
            if status_code != K.STATUS_OK:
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
        status_code = K.finish_adaptive(y, q, t, run.dt, record_dt, rec, m, windows, impacts, st)
    show.close()
    wall = time.perf_counter() - wall
    status = _close(result, rec, int(st[K.S_NEXT_ROW]), impacts, m, interrupted, status_code,
                    on_chunk, rows_sent)
    steps = int(st[K.S_STEPS])
    counts = {"steps": steps, "t_end": t,
              "rhs_evaluations": int(st[K.S_RHS]), "rejected_steps": int(st[K.S_REJECTED]),
              "min_step_s": float(st[K.S_MIN_H]) if math.isfinite(st[K.S_MIN_H]) else None,
              "max_step_s": float(st[K.S_MAX_H]) if steps else None,
              "contact_events": int(st[K.S_EVENTS]),
              "event_retakes": int(st[K.S_EVENT_TRIES]),
              "unlanded_events": int(st[K.S_EVENT_MISSES]),
              "max_landing_delta_m": float(st[K.S_MAX_EVENT_DELTA])}
    result.metrics = _metrics(result, run, q, y, m, windows, counts, status_code, status, wall)


def _energy(q, y0, y) -> dict:
    start = np.zeros(K.NEN)
    end = np.zeros(K.NEN)
    K.energy_terms(y0, q, start)
    K.energy_terms(y, q, end)
    dissipated = {n[2:] + "_J": float(y[K.FIRST_DISSIPATION + i])
                  for i, n in enumerate(DISSIPATION_NAMES)}
    work = {n[2:] + "_J": float(y[K.FIRST_WORK + i]) for i, n in enumerate(WORK_NAMES)}
    total_dissipated = sum(dissipated.values())
    total_work = sum(work.values())
    residual = float(end.sum() + total_dissipated - total_work - start.sum())
    flow = total_dissipated + sum(abs(v) for v in work.values())
    return {
        "initial_J": {n + "_J": float(v) for n, v in zip(ENERGY_NAMES, start)},
        "final_J": {n + "_J": float(v) for n, v in zip(ENERGY_NAMES, end)},
        "initial_mechanical_J": float(start.sum()),
        "final_mechanical_J": float(end.sum()),
        "dissipated_J": dissipated,
        "external_work_J": work,
        "total_dissipated_J": total_dissipated,
        "total_external_work_J": total_work,
        "residual_J": residual,
        "flow_J": flow,
        "relative_residual": residual / flow if flow > 0 else 0.0,
    }


def _metrics(result: Result, run: RunPlan, q, y, m, windows, counts, status_code, status,
             wall) -> dict:
    p = run.params
    t_end = counts["t_end"]
    done = counts["steps"]
    labels = F.classify_windows(windows, run.criteria, p.clearance)
    window_s = run.steps_per_window * run.dt
    timeline = F.stretches(labels, window_s, t_end)
    summary = F.summarise(timeline, run.criteria)
    samples = m[K.M_SAMPLES]
    y0 = initial_state(p)
    warnings = []
    # the adaptive solver's error control keeps its steps within their stability: no chatter
    chatter = 0 if run.solver.adaptive else int(m[K.M_CHATTER_STEPS])
    if chatter:
        n_crit = RK4_STABILITY_RADIUS * p.v_eps / (p.mu_s * slip_mobility(p) * run.dt)
        warnings.append(
            f"dt={run.dt:g} s is beyond RK4's stability limit of the friction law in {chatter} "
            f"steps ({100 * chatter / max(1, m[K.M_CONTACT_STEPS]):.2g} % of the contact): "
            f"sticking (|slip| < v_eps={p.v_eps:g} m/s) under N > {n_crit:.4g} N, where the "
            "friction chatters; compare with a smaller dt or a larger v_eps")
    reason = ""
    if status_code == K.STATUS_NONFINITE:
        reason = f"diverged: non-finite state at t = {t_end:.9g} s"
    elif status_code == K.STATUS_STEP_UNDERFLOW:
        reason = (f"diverged: the adaptive solver's step fell below {K.DP_MIN_STEP:g} s at "
                  f"t = {t_end:.9g} s")
    elif status_code == K.STATUS_PENETRATION:
        reason = (f"diverged: penetration beyond the clearance ({p.clearance:g} m) at "
                  f"t = {t_end:.9g} s")
    elif status == "interrupted":
        reason = f"interrupted at t = {t_end:.9g} s"
    t_lev = m[K.M_LEVITATED_SINCE]
    # to half a step: a run's end, steps times dt, is rounded (200000 x 1e-6 < 0.2)
    relevitated = bool(t_lev >= 0.0 and t_end - t_lev >= RELEVITATION_HOLD_S - 0.5 * run.dt)
    switch_t = m[K.M_SWITCH_T]
    return {
        "name": result.name,
        "status": status,
        "status_message": reason or "ok",
        "write_errors": [],
        "warnings": warnings,
        "friction_chatter_steps": chatter,
        "max_radial_force_N": float(m[K.M_MAXN]),
        "max_radial_force_time_s": float(m[K.M_TMAXN]),
        "mean_radial_force_N": float(y[K.INT_N] / t_end) if t_end > 0 else 0.0,
        "max_penetration_m": float(max(m[K.M_MAXDELTA], 0.0)),
        "max_penetration_time_s": float(m[K.M_TMAXDELTA]),
        "first_contact_s": float(m[K.M_TFIRST]) if m[K.M_TFIRST] >= 0 else None,
        "contact_fraction": float(m[K.M_CONTACT_STEPS] / samples) if samples else 0.0,
        "contact_onsets": int(m[K.M_ONSETS]),
        "backward_whirl_revolutions": float(m[K.M_BACK_REVS]),
        "forward_whirl_revolutions": float(m[K.M_FWD_REVS]),
        "net_contact_angle_rad": float(m[K.M_THETA]),
        "response_form": summary["response_form"],
        "dominant_form": summary["dominant_form"],
        "forms": timeline,
        "form_time_s": summary["form_time_s"],
        "longest_stretch_s": summary["longest_stretch_s"],
        "backward_whirl_s": summary["backward_whirl_s"],
        "sustained_backward_whirl": summary["sustained_backward_whirl"],
        "bouncing_stops_s": summary["bouncing_stops_s"],
        "final_spin_rad_s": float(y[K.WD]),
        "final_journal_spin_rad_s": float(y[K.WS]),
        "final_ring_spin_rad_s": float(y[K.WB]),
        "energy": _energy(q, y0, y),
        "invariants": {
            "min_N_in_contact_N": float(m[K.M_MINN]) if math.isfinite(m[K.M_MINN]) else None,
            "max_N_out_of_contact_N": float(m[K.M_MAXN_FREE]),
            "max_friction_excess_N": (float(m[K.M_FRICTION_EXCESS])
                                      if math.isfinite(m[K.M_FRICTION_EXCESS]) else None),
            "min_friction_power_W": (float(m[K.M_MIN_FRICTION_POWER])
                                     if math.isfinite(m[K.M_MIN_FRICTION_POWER]) else None),
        },
        "impacts": int(m[K.M_IMPACTS]),
        "relevitated": relevitated,
        "relevitation_time_s": float(t_lev) if relevitated else None,
        "max_amb_force_N": float(math.sqrt(max(m[K.M_MAX_AMB_F], 0.0))),
        "max_control_current_A": float(max(m[K.M_MAX_I], 0.0)),
        "amb_saturated_fraction": float(m[K.M_CLIPPED_STEPS] / samples) if samples else 0.0,
        "switch_time_s": (float(switch_t) if math.isfinite(switch_t) and switch_t <= t_end
                          else None),
        "steps": int(done),
        "rhs_evaluations": counts["rhs_evaluations"],
        "rejected_steps": counts["rejected_steps"],
        "min_step_s": counts["min_step_s"],
        "max_step_s": counts["max_step_s"],
        **{key: counts[key] for key in ("contact_events", "event_retakes", "unlanded_events",
                                        "max_landing_delta_m") if key in counts},
        **run.solver.to_dict(),
        "wall_s": wall,
        "ns_per_step": 1e9 * wall / done if done else None,
        "params": p.to_dict(),
        "control": result.control,
        "then": result.then,
        "switch_at": result.switch_at,
        "actuator": p.actuator,
        "force_N": result.force,
        "duration_s": run.duration,
        "dt_s": run.dt,
        "record_every": run.record_every,
        "rrd": result.rrd_path,
        "version": __version__,
    }
