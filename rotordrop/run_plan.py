"""The plan of one drop: every input of :func:`rotordrop.simulate` checked before any work
(:class:`~rotordrop.params.ParameterError` on bad input, including an RK4 step beyond RK4's
stability limit, an adaptive run whose steps would fall below its floor, bad solver options and
a recording larger than the memory), and what the run then needs (:class:`RunPlan`)."""

from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import base_motion
from . import forms as F
from . import kernels as K
from .drivers import structure_stability_limit
from .params import CONTROLS, ParameterError, Params, validate
from .rotors import Rotor
from .rotors.description import split_keys
from .rotors.structure import Layout
from .rotors.structure import build as build_structure
from .solvers import SolverOptions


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


def checked_number(name: str, value, allowed: str) -> float:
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
    switch_at = checked_number("switch_at", switch_at, "give a time >= 0 in s, or auto")
    if switch_at < 0:
        raise ParameterError(f"switch_at={switch_at} is not allowed: give a time >= 0 in s, "
                             "or auto")
    return then, switch_at


def resolve(params=None, rotor=None, base=None) -> tuple[Params, Rotor]:
    """The run's parameters and rotor, validated together: ``params`` a Params or a dict of
    parameter keys, whose dotted keys (``tdb.B.offset_x``, ``rotor.Jt``,
    ``base.pulse.1.peak_g``, ...) change the rotor; ``rotor`` a Rotor, a shipped rotor's name
    or a rotor file (default ``paper``); ``base`` the base's motion, which replaces the rotor's
    (:func:`rotordrop.base_motion.resolve`)."""
    rotor = Rotor.paper() if rotor is None else Rotor.load(rotor)
    if base is not None:
        rotor = base_motion.with_pulses(rotor, base_motion.resolve(base))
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
         stop_speed: float = 1.0, base=None) -> RunPlan:
    """Validate every input of a run before any work; raise ParameterError on the first problem.

    With the adaptive ``solver``, ``dt`` is the nominal step: the recording's grid is
    ``record_every * dt`` and the per-step counts are in units of ``dt``; RK4's stability limit
    does not apply."""
    solver = SolverOptions() if solver is None else solver
    params, rotor = resolve(params, rotor, base)
    if control not in CONTROLS:
        raise ParameterError(f"control={control!r} is not allowed: choose one of "
                             + ", ".join(CONTROLS))
    then, switch_at = _switch(then, switch_at)
    force = checked_number("force", force, "give a finite force >= 0 in N")
    if force < 0:
        raise ParameterError(f"force={force} is not allowed: give a finite force >= 0 in N")
    duration = checked_number("duration", duration, "give a finite duration > 0 in s")
    if duration <= 0:
        raise ParameterError(f"duration={duration} is not allowed: give a finite duration > 0 "
                             "in s")
    dt = checked_number("dt", dt, "give a finite step > 0 in s")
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
    if rotor.base:  # the base's motion (rotordrop.base_motion), as the kernels' records
        structure = dataclasses.replace(structure,
                                        base=tuple(p.record() for p in rotor.base))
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
        stop_speed = checked_number("stop_speed", stop_speed, "give a spin speed > 0 in rad/s")
        if not stop_speed > 0:
            raise ParameterError(f"--stop-speed {stop_speed} is not allowed: give a spin speed "
                                 "> 0 in rad/s")
    return RunPlan(params, control, force, duration, dt, record_every, steps, records, criteria,
                   steps_per_window, then, switch_at, solver, rotor, structure,
                   float(stop_speed) if until_stop else None)
