"""Run one drop: validate the inputs, drive the RK4 or the adaptive kernel chunk by chunk, and
collect a Result, for the paper's rotor or any other (:mod:`rotordrop.rotors`).

:func:`simulate` is the public entry point (also ``rotordrop simulate``). It checks every input
before any work (:class:`~rotordrop.params.ParameterError` on bad input, including an RK4 step
beyond RK4's stability limit, bad solver options and a recording larger than the memory),
integrates in chunks so that callers can stream and show progress, and returns a
:class:`Result` whose metrics were accumulated at every integration step inside the kernel.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._version import __version__
from . import forms as F
from . import kernels as K
from .compiled import compile_kernels
from .drivers import (AMB_AUX, ARRAY_NAMES, ARRAY_UNITS, AUX_NAMES, STATE_NAMES,  # noqa: F401
                      StructureDriver, record_array, structure_stability_limit,
                      worst_station)
from .forms import whirl_rate
from .io import write_with
from .params import CONTROLS, ParameterError, Params, validate
from .rotors import Rotor
from .rotors.description import split_keys
from .rotors.structure import Layout
from .rotors.structure import build as build_structure
from .stations import bushing
from .solvers import STATUS_TEXT, SolverOptions, solver_options, structure_tolerances
from .thermal import (HEAT_KEYS, Folded, GrowthLoop, StationSeries, static_equivalent_load,
                      station_heat)
from .thermal import SERIES as THERMAL_SERIES

RK4_STABILITY_RADIUS = K.RK4_STABILITY_RADIUS  # the region reaches -2.785 and 2.828 i
# relevitated: N = 0 and the journal within c/2 of the centre at every step from t_r to the end,
# and at least this much of the run after t_r (s)
RELEVITATION_HOLD_S = 0.2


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
    rotor: Rotor = field(default_factory=Rotor.paper)
    structure: object = None   # the rotor as the engine integrates it (rotors.structure)
    stop_speed: float | None = None   # until_stop: end once |W| < this (rad/s); None: no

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


def resolve(params=None, rotor=None) -> tuple[Params, Rotor]:
    """The run's parameters and rotor, validated together: ``params`` a Params or a dict of
    parameter keys, whose dotted keys (``tdb.B.offset_x``, ``rotor.Jt``, ...) change the rotor;
    ``rotor`` a Rotor, a shipped rotor's name or a rotor file (default ``paper``)."""
    rotor = Rotor.paper() if rotor is None else Rotor.load(rotor)
    params = Params() if params is None else params
    if isinstance(params, dict):
        from .params import from_mapping
        flat, dotted = split_keys(params)
        params = from_mapping(flat)
        rotor = rotor.replace(dotted)
    if not isinstance(params, Params):
        raise ParameterError(f"params={params!r} is not allowed: give a rotordrop.Params or a "
                             "dict of parameter keys")
    validate(params)
    rotor.check(params)
    return params, rotor


def window_steps(window_s: float, dt: float) -> int:
    """The steps of one metrics window (``window_s`` s; the forms', the heat's) at the step
    ``dt`` (s): at least one."""
    return max(1, int(round(window_s / dt)))


# the most steps a run may take (at 1 us, 11.6 days of simulated time; at 400 ns a step, days of
# CPU): beyond it duration / dt is refused before any array is sized from it
MAX_STEPS = 1e12


def plan(params=None, control="velocity", force=40.0, duration=5.0, dt=1e-6, record_every=10,
         criteria: F.FormCriteria | None = None, then=None, switch_at=None,
         solver: SolverOptions | None = None, rotor=None, until_stop: bool = False,
         stop_speed: float = 1.0) -> RunPlan:
    """Validate every input of a run before any work; raise ParameterError on the first problem.

    With the adaptive ``solver``, ``dt`` is the nominal step: the recording's grid is
    ``record_every * dt`` and the per-step counts are in units of ``dt``; RK4's stability limit
    does not apply."""
    solver = SolverOptions() if solver is None else solver
    params, rotor = resolve(params, rotor)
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
    if not duration / dt <= MAX_STEPS:
        raise ParameterError(f"dt={dt} is not allowed with duration={duration}: that is "
                             f"{duration / dt:.3g} steps, and a run takes at most "
                             f"{MAX_STEPS:.0e}")
    steps = int(round(duration / dt))
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * duration + 1e-15:
        raise ParameterError(f"duration={duration} is not allowed with dt={dt}: the duration "
                             "must be a whole number of steps")
    laws = (control,) + ((then,) if then else ())
    structure = build_structure(rotor, params)
    if not structure.amb and any(law != "none" for law in laws):
        raise ParameterError(f"control={control!r} is not allowed with rotor "
                             f"{rotor.name!r}: it has no [amb] station, so only none")
    limit, element = structure_stability_limit(structure, force if control != "none"
                                               else 0.0, laws,
                                               stick_treated=solver.adaptive
                                               and solver.stick_tau > 0)
    width = 1 + Layout.of(structure).ny + (len(structure.tdb) + len(structure.amb)) * K.NAUX
    if dt > limit and not solver.adaptive:
        raise ParameterError(f"dt={dt:g} s is not allowed: RK4 is stable only for dt <= "
                             f"{limit:.3g} s, set by the {element}")
    # the adaptive solver's steps are bound by the same element (Dormand-Prince's stability
    # reaches a little further on the negative real axis than RK4's): where that bound is below
    # its floor the run could not go on past the element's first grip
    explicit = limit * K.DP_STABILITY_RADIUS / K.RK4_STABILITY_RADIUS
    if solver.adaptive and explicit < K.DP_MIN_STEP:
        raise ParameterError(f"solver='adaptive' is not allowed for this run: its steps would "
                             f"fall below its floor of {K.DP_MIN_STEP:g} s, since an explicit "
                             f"step is stable only below {explicit:.3g} s, set by the {element}")
    records = steps // record_every + 1
    need = records * width * 8
    have = available_memory()
    if need > 0.8 * have:
        raise ParameterError(f"record_every={record_every} is not allowed for {steps} steps: "
                             f"the recording needs {need / 2**30:.2f} GiB and "
                             f"{have / 2**30:.2f} GiB are available; raise record_every to "
                             f"at least {math.ceil(steps * width * 8 / (0.8 * have))}")
    criteria = F.FormCriteria() if criteria is None else criteria
    steps_per_window = window_steps(criteria.window_s, dt)
    if not isinstance(until_stop, bool):
        raise ParameterError(f"until_stop={until_stop!r} is not allowed: give True or False")
    if until_stop:
        stop_speed = _number("stop_speed", stop_speed, "give a spin speed > 0 in rad/s")
        if not stop_speed > 0:
            raise ParameterError(f"--stop-speed {stop_speed} is not allowed: give a spin speed "
                                 "> 0 in rad/s")
    return RunPlan(params, control, force, duration, dt, record_every, steps, records, criteria,
                   steps_per_window, then, switch_at, solver, rotor, structure,
                   float(stop_speed) if until_stop else None)


@dataclass
class Result:
    """One drop: its inputs, its recorded arrays, its every-step metrics and its status.

    ``records`` has shape (n_records, width): time, the state and each station's auxiliary
    values every ``record_every`` steps; read them by name with ``result["Xs"]`` (the paper's
    rotor) or ``result["tdb.A.N"]`` (any rotor; ``result.names`` lists them, units in
    ``result.units``; a rotor whose one tdb and one AMB station are both named A, the paper's
    on the engine, also answers to the 11-DOF layout's bare names, ``result["N"]``).
    ``metrics`` holds the JSON keys of ``rotordrop simulate``; ``rotor`` the rotor's
    description (``Rotor.to_dict``), ``impacts`` every contact episode (all stations) and
    ``station_impacts`` each station's.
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
    names: tuple = ARRAY_NAMES
    rotor: dict = field(default_factory=lambda: Rotor.paper().to_dict())
    engine: str = "paper"
    station_impacts: dict = field(default_factory=dict)
    # each touch-down bearing's temperatures, flash temperature, clearance and preload at the
    # recorded rows (rotordrop.thermal.station_heat; not saved with the result)
    heat_series: dict = field(default_factory=dict, repr=False)
    stopped_at: float | None = None   # until_stop: when the spin fell below stop_speed (s)

    def __post_init__(self):
        # the units answer to the bare names that the records do (the paper's rotor on the
        # engine: result.units["N"] is result.units["tdb.A.N"])
        self.units = dict(self.units)
        for name in AUX_NAMES + STATE_NAMES:
            alias = self._station_alias(name)
            if alias is not None and alias in self.units:
                self.units.setdefault(name, self.units[alias])

    @property
    def is_paper(self) -> bool:
        """Whether the records are of the 11-DOF layout (a result saved before the one
        engine)."""
        return self.engine == "paper"

    @property
    def rotor_is_paper(self) -> bool:
        """Whether the rotor is the paper's, on either layout."""
        return self.is_paper or self.rotor.get("rotor", {}).get("kind") == "paper"

    def column(self, name: str) -> int:
        """The records' column of the array ``name`` (:attr:`names`, or a bare name of the
        paper's stations, ``N``, ``Xb``, ...)."""
        if name in self.names:
            return self.names.index(name)
        alias = self._station_alias(name)
        if alias is None or alias not in self.names:
            raise KeyError(f"no array '{name}' among the records' columns")
        return self.names.index(alias)

    def __getitem__(self, key: str) -> np.ndarray:
        if key in self.names:
            return self.records[:, self.names.index(key)]
        if self.is_paper:
            if key == "contact_angle":
                return np.arctan2(self["ny"], self["nx"])
            if key == "whirl_rate":
                return whirl_rate(self["Xs"], self["Ys"], self["Xs_dot"], self["Ys_dot"])
            if key == "amb_force":
                return np.hypot(self["fx"], self["fy"])
        else:
            alias = self._station_alias(key)
            if alias is not None:
                return self[alias]
            parts = key.split(".")
            if len(parts) == 3 and parts[0] in ("tdb", "amb"):
                table, station, what = parts
                if what in ("X", "Y", "X_dot", "Y_dot"):
                    return self.point(f"{table}.{station}", what)
                if table == "tdb" and what == "contact_angle":
                    return np.arctan2(self[f"tdb.{station}.ny"], self[f"tdb.{station}.nx"])
                if table == "tdb" and what == "whirl_rate":
                    return whirl_rate(self[f"{key[:-10]}X"], self[f"{key[:-10]}Y"],
                                      self[f"{key[:-10]}X_dot"], self[f"{key[:-10]}Y_dot"])
                if table == "amb" and what == "amb_force":
                    return np.hypot(self[f"amb.{station}.fx"], self[f"amb.{station}.fy"])
            if key == "tilt":
                if "a" in self.names:
                    return np.hypot(self["a"], self["b"])
                structure = self.structure()
                if structure.tilt is None:
                    return np.zeros(len(self.records))
                q = self.records[:, 1:1 + structure.n]
                return np.hypot(q @ structure.tilt[0], q @ structure.tilt[1])
        raise KeyError(f"no array '{key}': the arrays are {', '.join(self.names)}" + (
            ", contact_angle, whirl_rate, amb_force" if self.is_paper else
            ", tdb.NAME.X, .Y, .X_dot, .Y_dot, .contact_angle, .whirl_rate, amb.NAME.amb_force,"
            " tilt"))

    def _station_alias(self, key: str) -> str | None:
        """The engine's name of a station's array that ``key`` names bare, as the 11-DOF
        layout does (``Xb``, ``N``, ``fx``, ``i_x``, ``contact_angle``, ``amb_force``), where
        the rotor has one touch-down bearing and one AMB station and both are named A (the
        paper's rotor on the engine); else None."""
        if key in self.names or not (key in AUX_NAMES or key in STATE_NAMES
                                     or key in ("contact_angle", "whirl_rate", "amb_force")):
            return None
        if {n.split(".")[1] for n in self.names if n.startswith(("tdb.", "amb."))} != {"A"}:
            return None
        amb = key in AMB_AUX or key in ("i_x", "i_y", "amb_force")
        name = f"{'amb' if amb else 'tdb'}.A.{key}"
        return name if name in self.names or key in ("contact_angle", "whirl_rate",
                                                     "amb_force") else None

    def heat(self) -> dict:
        """Each touch-down bearing's heat series at the recorded rows, by station:
        ``temperatures_K`` (rows, 3: the journal's sleeve, the inner ring, the outer ring),
        ``flash_K``, ``clearance_m``, ``preload_N``; found again from the records for a loaded
        result (the same rows and arithmetic as the run's)."""
        if not self.heat_series and len(self.records):
            from types import SimpleNamespace
            run = SimpleNamespace(structure=None if self.is_paper else self.structure(),
                                  params=self.params)
            window_s = window_steps(F.FormCriteria().window_s, self.dt) * self.dt
            t_end = self.metrics.get("stopped_at_s") or self.duration
            _heat_and_life(self, run, self.metrics["stations"], window_s, t_end)
        return self.heat_series

    def point(self, station: str, what: str = "X") -> np.ndarray:
        """A station's point (``tdb.A``, ``amb.B``): its X or Y (m) or their rates (m/s), from
        the recorded coordinates and the station's rows."""
        structure = self.structure()
        table, name = station.split(".")
        stations = {st.name: st for st in (structure.tdb if table == "tdb" else structure.amb)}
        rows = stations[name].rows
        column = 0 if what.startswith("X") else 1
        start = 1 + (Layout.of(structure).npos if what.endswith("_dot") else 0)
        q = self.records[:, start:start + structure.n]
        return q @ rows[column]

    def structure(self):
        """The rotor as the engine integrated it (:func:`rotordrop.rotors.structure.build`)."""
        from .rotors.structure import build, paper_structure
        if self.is_paper:
            return paper_structure(self.params)
        return build(Rotor.from_dict(self.rotor, name=self.metrics.get("rotor", "rotor")),
                     self.params)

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
                "switch_at": self.switch_at, "rotor": self.rotor, "engine": self.engine,
                "names": list(self.names), "units": self.units}
        text = json.dumps(meta, allow_nan=True)
        stations = {f"impacts_{k}": v for k, v in self.station_impacts.items()}

        def write(handle):
            np.savez(handle, records=self.records, windows=self.windows, impacts=self.impacts,
                     meta=np.array(text), **stations)
        write_with(Path(path), write)

    @classmethod
    def load(cls, path) -> "Result":
        """Read a file written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            names = tuple(meta.get("names", ARRAY_NAMES))
            return cls(name=meta["name"], params=Params(**meta["params"]),
                       control=meta["control"], force=meta["force"], duration=meta["duration"],
                       dt=meta["dt"], record_every=meta["record_every"],
                       records=data["records"], windows=data["windows"],
                       impacts=data["impacts"], metrics=meta["metrics"], status=meta["status"],
                       version=meta["version"], then=meta.get("then"),
                       switch_at=meta.get("switch_at"),
                       units=meta.get("units", dict(ARRAY_UNITS)), names=names,
                       rotor=meta.get("rotor", Rotor.paper().to_dict()),
                       engine=meta.get("engine", "paper"),
                       station_impacts={k[len("impacts_"):]: data[k] for k in data.files
                                        if k.startswith("impacts_")})


def simulate(params=None, control="velocity", force=40.0, duration=5.0, dt=1e-6,
             record_every=10, *, name=None, rrd=True, rrd_interval_s=1e-4,
             chunk_steps=100_000, progress=False, on_chunk=None, criteria=None,
             impact_capacity=200_000, then=None, switch_at=None, solver="rk4", rtol=None,
             atol=None, max_step=None, stick_tau=None, landing_tol=None, rotor=None,
             until_stop=False, stop_speed=1.0, max_evaluations=None) -> Result:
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
               options, rotor, until_stop, stop_speed)
    if run.stop_speed is not None:  # the stop is checked once a chunk: at most 10 ms late
        chunk_steps = min(int(chunk_steps), max(1, int(round(0.01 / run.dt))))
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
    growth = _Growth(run) if run.params.thermal == "on" else None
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
    result.metrics = _metrics(result, run, driver, y, counts, status_code, status, wall)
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
    growth = _Growth(run) if run.params.thermal == "on" else None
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
    result.metrics = _metrics(result, run, driver, y, counts, status_code, status, wall)
    if growth is not None:
        growth.report(result.metrics)


# a rotor with faces: each station's axial keys (docs/model.md, "The axial direction")
AXIAL_KEYS = ("max_axial_force_N", "mean_axial_force_N", "first_axial_contact_s",
              "axial_contact_fraction")
# the keys of each station in the JSON's ``stations`` (the top-level keys are the worst's)
STATION_KEYS = ("max_radial_force_N", "max_radial_force_time_s", "mean_radial_force_N",
                "max_penetration_m", "first_contact_s", "contact_fraction", "contact_onsets",
                "backward_whirl_revolutions", "forward_whirl_revolutions", "response_form",
                "backward_whirl_s", "sustained_backward_whirl", "bouncing_stops_s", "impacts",
                "forms", *HEAT_KEYS, *bushing.OUTPUT_KEYS)


# thermal.SERIES as the records name them; None where the shaft's spin rate W goes (its
# column is the rotor's spin, not the station's)
HEAT_SERIES = tuple(None if key == "W" else key for key in THERMAL_SERIES)


def _heat_stations(run: RunPlan) -> dict:
    """The touch-down bearings whose heat is counted: their parameters by name."""
    if run.structure is None:
        return {"A": run.params}
    return {st.name: st.params for st in run.structure.tdb}


def _station_series(result: Result, run: RunPlan, name: str, rows: slice) -> StationSeries:
    """Where :func:`rotordrop.thermal.station_heat` reads one station over ``rows`` of the
    records (during the run too: the arrays are read in place, the structure not rebuilt)."""
    records = result.records[rows]
    names = result.names
    if run.structure is None:
        columns = tuple(names.index(key or "psi_s_dot") for key in HEAT_SERIES)
        motion = tuple(names.index(k) for k in ("Xs", "Ys", "Xs_dot", "Ys_dot"))
        return StationSeries(records, columns, records, motion)
    s = run.structure
    st = next(st for st in s.tdb if st.name == name)
    columns = tuple(names.index(f"tdb.{name}.{key}" if key else f"{s.spins[st.spin]}_dot")
                    for key in HEAT_SERIES)
    npos = Layout.of(s).npos
    q, v = records[:, 1:1 + s.n], records[:, 1 + npos:1 + npos + s.n]
    motion = np.column_stack([q @ st.rows[0], q @ st.rows[1], v @ st.rows[0], v @ st.rows[1]])
    return StationSeries(records, columns, motion, (0, 1, 2, 3))


def _heat_and_life(result: Result, run, stations: dict, window_s: float | None = None,
                   t_end: float | None = None, totals: dict | None = None,
                   axial: dict | None = None) -> dict:
    """Each touch-down bearing's heat and life over the run
    (:func:`rotordrop.thermal.station_heat`): from what every step folded into the result's
    windows (``window_s`` s long, up to ``t_end``; ``totals`` each station's Miner's sum and
    friction heat at the end, :meth:`StructureDriver.heat_totals`), or from the recorded rows where
    the result keeps no windows (the scipy reference path); ``axial``: each face station's
    axial metrics (its largest face force loads the static safety). The temperatures, flash
    temperature, clearance and preload series at the rows go to ``result.heat_series`` (for
    the recording and the report)."""
    out, series = {}, {}
    t = result.time
    if len(t) == 0:
        return {name: {key: None for key in HEAT_KEYS} for name in stations}
    windows = np.asarray(result.windows)
    for i, (name, p) in enumerate(_heat_stations(run).items()):
        arrays = _station_series(result, run, name, slice(None))
        folded = None
        if window_s is not None and windows.size:
            rows = windows if windows.ndim == 2 else windows[i]
            folded = Folded(rows, window_s, t_end, None if totals is None else totals[name])
        face = (axial or {}).get(name)
        load = static_equivalent_load(stations[name]["max_radial_force_N"],
                                      face["max_axial_force_N"] if face else 0.0)
        heat = station_heat(p, t, arrays, load, folded)
        series[name] = heat.pop("series")
        out[name] = heat
    result.heat_series = series
    return out


class _Growth:
    """thermal = on: after each block of the mechanics, the block's recorded rows go into the
    thermal network (:class:`rotordrop.thermal.GrowthLoop`) and the clearance and preload it
    gives go back into the driver's contact."""

    BLOCK_S = 1e-3       # the mechanics' longest block: the geometry is held over at most this
    MIN_BLOCK_S = 2e-5   # and its shortest
    # a block's change of clearance beyond this fraction of it halves the next block (a step
    # of penetration every block is an impulse of the model's making); below a quarter of it
    # the block doubles again (D20)
    STEP_LIMIT = 1e-3

    def __init__(self, run: RunPlan):
        self.run = run
        self.loop = GrowthLoop(_heat_stations(run))
        self.clearance = {name: p.clearance for name, p in self.loop.params.items()}
        self.block_s = self.BLOCK_S
        self.shortest_block_s = self.BLOCK_S
        self.excess = 0.0   # the largest step (fraction of the clearance) in a shortest block

    def block_steps(self, dt: float) -> int:
        """The next block in steps of ``dt``."""
        return max(1, int(round(self.block_s / dt)))

    def report(self, metrics: dict) -> None:
        """Add the blocks' warning, if any, and the shortest block to a run's ``metrics``."""
        blocks = self.warnings()
        metrics["warnings"] += blocks
        metrics["integration_warned"] = metrics["integration_warned"] or bool(blocks)
        metrics["shortest_growth_block_s"] = self.shortest_block_s

    def warnings(self) -> list[str]:
        if self.excess <= self.STEP_LIMIT:
            return []
        return [f"thermal = on: the clearance changed by up to {self.excess:.2g} of itself in "
                f"one block of {self.MIN_BLOCK_S * 1e6:g} us, the shortest (more than "
                f"{self.STEP_LIMIT:g}): the growth outpaces the blocks, and each block's step of "
                "penetration is an impulse of the model's making"]

    def feed(self, result: Result, driver, y, rows: int) -> bool:
        """Fold in the rows up to ``rows`` and set the geometry they give; whether any were."""
        first = self.loop.row
        if rows - 1 <= first:
            return False
        span = slice(first, rows)
        step = 0.0
        series = {name: _station_series(result, self.run, name, span)
                  for name in self.loop.params}
        for name, (clearance, preload) in self.loop.advance(result.records[span, K.REC_T],
                                                            series).items():
            p = self.loop.params[name]
            step = max(step, abs(clearance - self.clearance[name]) / p.clearance)
            self.clearance[name] = clearance
            driver.set_geometry(name, clearance, preload, y)
        if step > self.STEP_LIMIT and self.block_s <= self.MIN_BLOCK_S:
            self.excess = max(self.excess, step)
        if step > self.STEP_LIMIT:
            self.block_s = max(self.MIN_BLOCK_S, 0.5 * self.block_s)
        elif step < 0.25 * self.STEP_LIMIT:
            self.block_s = min(self.BLOCK_S, 2.0 * self.block_s)
        self.shortest_block_s = min(self.shortest_block_s, self.block_s)
        return True


def rub_warnings(gaps: dict) -> list[str]:
    """The warnings of the watched clearances (JSON ``gaps``) that a run passed."""
    return [f"{name}: the rotor passed this clearance at t = {gap['first_rub_s']:.6g} s (by "
            f"{-gap['min_clearance_m']:.3g} m at most); the model has no contact there, so what "
            "follows is not what the machine would do"
            for name, gap in gaps.items() if gap["first_rub_s"] is not None]


def _metrics(result: Result, run: RunPlan, driver, y, counts, status_code, status,
             wall) -> dict:
    p = run.params
    t_end = counts["t_end"]
    done = counts["steps"]
    stations = driver.station_metrics(y, t_end)
    worst = worst_station(stations) if stations else None
    top = stations[worst] if worst else {}
    # the stations' warnings concern the integration (friction chatter); the rotor's loading
    # and the clearances passed do not (they say nothing of the audit)
    integration = [w if len(stations) == 1 else f"tdb.{name}: {w}"
                   for name, m in stations.items() for w in m["warnings"]]
    warnings = run.rotor.warnings() + integration
    gaps = driver.gap_metrics()
    warnings += rub_warnings(gaps)
    ambs = driver.amb_station_metrics()
    if ambs:  # the AMB keys of the run: the largest over the planes
        amb = {key: max(a[key] for a in ambs.values()) for key in next(iter(ambs.values()))}
    else:
        amb = {"max_amb_force_N": 0.0, "max_control_current_A": 0.0,
               "amb_saturated_fraction": 0.0}
    reason = ""
    if status_code == K.STATUS_NONFINITE:
        reason = f"diverged: non-finite state at t = {t_end:.9g} s"
    elif status_code == K.STATUS_STEP_UNDERFLOW:
        floor = counts["step_floor_s"]
        fixed = counts["min_step_floor_s"]
        which = (f"its floor of {fixed:g} s" if floor <= fixed else
                 f"its floor of {floor:.3g} s, {K.DP_MIN_STEP_ULPS:g} spacings of the "
                 "floating-point time there")
        reason = (f"step_too_small: the adaptive solver's step fell below {which} at "
                  f"t = {t_end:.9g} s (a contact or friction law stiffer than an explicit step "
                  "can follow; the results stop there)")
    elif status_code == K.STATUS_EVALUATIONS:
        reason = (f"evaluations_exhausted: the adaptive solver spent its budget of "
                  f"{counts['max_evaluations']} right-hand-side evaluations at t = "
                  f"{t_end:.9g} s of {run.duration:g} s (--max-evaluations; the results stop "
                  "there)")
    elif status_code == K.STATUS_PENETRATION:
        clearance = (p.clearance if run.structure is None
                     else ", ".join(f"{st.params.clearance:g}" for st in run.structure.tdb))
        reason = (f"diverged: penetration beyond the clearance ({clearance} m) at "
                  f"t = {t_end:.9g} s")
    elif status == "interrupted":
        reason = f"interrupted at t = {t_end:.9g} s"
    axial, axial_run = driver.axial_metrics(y, t_end)
    totals = driver.heat_totals(y)
    heat = _heat_and_life(result, run, stations, run.steps_per_window * run.dt, t_end,
                          totals, axial)
    kinds = _heat_stations(run)
    for name, m in stations.items():
        m.update({key: heat[name][key] for key in HEAT_KEYS})
        face_slip = None
        if name in axial:  # a rotor with faces: the face's heat beside the radial contact's
            face = dict(axial[name])
            m["friction_heat_J"] = {**m["friction_heat_J"], "face": face.pop("face_heat_J")}
            face_slip = face.pop("face_slip_work", None)
            m.update(face)
        # a bushing's wear in place of its fatigue life (null on a ring or a ball set)
        m.update(bushing.wear(kinds[name], totals[name]["slip_work"], face_slip))
        if bushing.is_bushing(kinds[name]):
            m.update({key: None for key in bushing.LIFE_KEYS})
    # the heat figures are folded at every step; what still depends on the recording
    recording_dependent = ([] if p.thermal != "on" else [
        "thermal = on: the growth is fed back block by block from the recorded rows, so the "
        "trajectory and every heat figure depend on --record-every"])
    t_lev = driver.levitated_since()
    # to half a step: a run's end, steps times dt, is rounded (200000 x 1e-6 < 0.2)
    relevitated = bool(t_lev >= 0.0 and t_end - t_lev >= RELEVITATION_HOLD_S - 0.5 * run.dt)
    switch_t = driver.switch_time()
    return {
        "name": result.name,
        "status": status,
        "status_message": reason or "ok",
        "write_errors": [],
        "warnings": warnings,
        "friction_chatter_steps": sum(m["friction_chatter_steps"] for m in stations.values()),
        "integration_warned": bool(integration),
        **{key: top[key] for key in (
            "max_radial_force_N", "max_radial_force_time_s", "mean_radial_force_N",
            "max_penetration_m", "max_penetration_time_s", "first_contact_s",
            "contact_fraction", "contact_onsets", "backward_whirl_revolutions",
            "forward_whirl_revolutions", "net_contact_angle_rad", "response_form",
            "dominant_form", "forms", "form_time_s", "longest_stretch_s", "backward_whirl_s",
            "sustained_backward_whirl", "bouncing_stops_s", *HEAT_KEYS,
            *bushing.OUTPUT_KEYS)},
        **driver.spins(y, worst),
        "energy": driver.energy(y),
        "invariants": top["invariants"],
        "heat_recording_dependent": recording_dependent,
        "impacts": top["impacts"],
        "rotor": run.rotor.name,
        "engine": result.engine,
        "worst_station": worst,
        "stations": {name: {key: m[key] for key in STATION_KEYS + tuple(AXIAL_KEYS if axial
                                                                       else ())} | (
            {"amb": ambs[name]} if name in ambs and len(stations) > 1 else {})
            for name, m in stations.items()},
        "amb_stations": ambs,
        "max_tilt_rad": driver.max_tilt(),
        **axial_run,
        "gaps": gaps,
        "relevitated": relevitated,
        "relevitation_time_s": float(t_lev) if relevitated else None,
        **amb,
        "switch_time_s": (float(switch_t) if math.isfinite(switch_t) and switch_t <= t_end
                          else None),
        "steps": int(done),
        "rhs_evaluations": counts["rhs_evaluations"],
        "rejected_steps": counts["rejected_steps"],
        "min_step_s": counts["min_step_s"],
        "max_step_s": counts["max_step_s"],
        **{key: counts[key] for key in ("contact_events", "event_retakes", "unlanded_events",
                                        "max_landing_delta_m", "max_evaluations")
           if key in counts},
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
        "until_stop": run.stop_speed is not None,
        "stop_speed_rad_s": run.stop_speed,
        "stopped_at_s": result.stopped_at,
        "dt_s": run.dt,
        "record_every": run.record_every,
        "rrd": result.rrd_path,
        "version": __version__,
    }
