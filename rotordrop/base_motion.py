"""The base's motion as a run's input: pulses of the machine base's acceleration, which every
body feels, relative to the base, as the inertial force -m a_B (docs/model.md, "Base motion,
shocks and sudden loads").

A rotor file's ``[base]`` table (or a file of its own, ``--base FILE``, with the same table)
holds any number of ``[[base.pulse]]``: ``axis`` X, Y or Z (the base's axes, the rotor's), a
``shape`` (:data:`SHAPES`), ``peak`` in m/s^2 or ``peak_g`` in g (:data:`G_STANDARD`),
``duration`` (s; a sine's period) and ``start`` (s, default 0). Each key is reachable as
``base.pulse.I.KEY`` (I from 1) by ``--set``, sweeps and sensitivity studies. The kernels read
the pulses as BP_* records (:mod:`rotordrop.kernels.base`); this module validates them, one line
a problem, and reports them in the run's JSON (``base``).

Not yet taken: the base's rotation (``[[base.rotation]]``, ``angles``) and a recorded history
(``accel``): each is refused in one line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import kernels as K
from .errors import ParameterError
from .io import read_toml

# the standard acceleration of gravity (m/s^2), the unit of ``peak_g``
G_STANDARD = 9.80665
SHAPES = {"half-sine": K.PULSE_HALF_SINE, "haversine": K.PULSE_HAVERSINE,
          "sawtooth": K.PULSE_SAWTOOTH, "sine": K.PULSE_SINE}
AXES = ("X", "Y", "Z")
PULSE_KEYS = ("axis", "shape", "peak", "peak_g", "duration", "start")
# the [base] keys of docs/model.md that this version refuses, and why
NOT_YET = {"rotation": "the base's rotation", "angles": "a history of the base's angles",
           "accel": "a recorded history of the base's acceleration"}


@dataclass(frozen=True)
class Pulse:
    """One pulse of the base's acceleration: along ``axis`` (X, Y or Z), of ``shape``, peak
    ``peak`` (m/s^2), ``duration`` (s; a sine's period), from ``start`` (s). ``peak_g``: the
    peak as given in g, when it was (and as it is written back), else None."""

    axis: str
    shape: str
    peak: float
    duration: float
    start: float = 0.0
    peak_g: float | None = None

    def record(self) -> tuple:
        """Its BP_* record for the kernels."""
        record = [0.0] * K.NBP
        record[K.BP_AXIS] = float(AXES.index(self.axis))
        record[K.BP_SHAPE] = float(SHAPES[self.shape])
        record[K.BP_PEAK] = self.peak
        record[K.BP_DURATION] = self.duration
        record[K.BP_START] = self.start
        record[K.BP_RATE] = {"half-sine": math.pi, "haversine": math.pi, "sine": 2 * math.pi,
                             "sawtooth": 1.0}[self.shape] / self.duration
        return tuple(record)

    def value(self, t) -> np.ndarray:
        """Its acceleration (m/s^2) at the times ``t`` (s), in NumPy (docs/model.md's shapes)."""
        s = np.asarray(t, dtype=float) - self.start
        phase = s / self.duration
        if self.shape == "sine":
            out = self.peak * np.sin(2.0 * math.pi * phase)
        else:
            out = self.peak * {"half-sine": lambda x: np.sin(math.pi * x),
                               "haversine": lambda x: np.sin(math.pi * x) ** 2,
                               "sawtooth": lambda x: x}[self.shape](phase)
            out = np.where(s > self.duration, 0.0, out)
        return np.where(s < 0.0, 0.0, out)

    def to_table(self) -> dict:
        """The pulse as its ``[[base.pulse]]`` table gives it."""
        peak = {"peak_g": self.peak_g} if self.peak_g is not None else {"peak": self.peak}
        return {"axis": self.axis, "shape": self.shape, **peak, "duration": self.duration,
                "start": self.start}


def _number(where: str, key: str, value, allowed: str, test) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ParameterError(f"{where}{key}={value!r} is not allowed: {allowed}")
    try:
        number = float(value)
    except ValueError:
        raise ParameterError(f"{where}{key}={value!r} is not allowed: {allowed}") from None
    if not math.isfinite(number) or not test(number):
        raise ParameterError(f"{where}{key}={value!r} is not allowed: {allowed}")
    return number


def pulse_from_table(table, where: str) -> Pulse:
    """A pulse from its ``[[base.pulse]]`` table, validated; ``where`` opens each message
    (e.g. ``"base.pulse.1."``)."""
    if not isinstance(table, dict):
        raise ParameterError(f"{where[:-1]}={table!r} is not allowed: give a table of "
                             + ", ".join(PULSE_KEYS))
    for key in table:
        if key not in PULSE_KEYS:
            raise ParameterError(f"{where}{key} is not allowed: a pulse's keys are "
                                 + ", ".join(PULSE_KEYS))
    axis = table.get("axis")
    if axis not in AXES:
        raise ParameterError(f"{where}axis={axis!r} is not allowed: choose one of "
                             + ", ".join(AXES))
    shape = table.get("shape")
    if shape not in SHAPES:
        raise ParameterError(f"{where}shape={shape!r} is not allowed: choose one of "
                             + ", ".join(SHAPES))
    if ("peak" in table) == ("peak_g" in table):
        raise ParameterError(f"{where}peak is not allowed "
                             + ("twice: give peak (m/s^2) or peak_g (g), not both"
                                if "peak" in table else
                                "to be missing: give peak (m/s^2) or peak_g (g)"))
    in_g = "peak_g" in table
    key = "peak_g" if in_g else "peak"
    peak = _number(where, key, table[key], "give a finite number (" +
                   ("g" if in_g else "m/s^2") + ")", lambda v: True)
    if "duration" not in table:
        raise ParameterError(f"{where}duration is missing: give a time > 0 in s (a sine's "
                             "period)")
    duration = _number(where, "duration", table["duration"], "give a time > 0 in s",
                       lambda v: v > 0.0)
    start = _number(where, "start", table.get("start", 0.0), "give a time >= 0 in s",
                    lambda v: v >= 0.0)
    return Pulse(axis, shape, peak * G_STANDARD if in_g else peak, duration, start,
                 peak if in_g else None)


def from_table(table, where: str = "") -> tuple:
    """The pulses of a ``[base]`` table, validated (``where`` opens each message)."""
    if not isinstance(table, dict):
        raise ParameterError(f"{where}[base]={table!r} is not allowed: give a table with "
                             "[[base.pulse]] entries")
    for key in table:
        if key in NOT_YET:
            raise ParameterError(f"{where}base.{key} is not allowed: {NOT_YET[key]} is not yet "
                                 "modelled; this version takes [[base.pulse]] (translation)")
        if key != "pulse":
            raise ParameterError(f"{where}base.{key} is not allowed: the [base] table holds "
                                 "[[base.pulse]] entries")
    pulses = table.get("pulse", [])
    if isinstance(pulses, dict):
        pulses = [pulses]
    if not isinstance(pulses, list):
        raise ParameterError(f"{where}base.pulse={pulses!r} is not allowed: give "
                             "[[base.pulse]] tables")
    return tuple(pulse_from_table(p, f"{where}base.pulse.{i}.") for i, p in
                 enumerate(pulses, start=1))


def load(path) -> tuple:
    """The pulses of a base file (``--base FILE``: a TOML file whose ``[base]`` table, or
    whose top level, holds ``[[base.pulse]]`` / ``[[pulse]]`` entries)."""
    data = read_toml(path, what="base file")
    table = data.get("base", data) if isinstance(data, dict) else data
    return from_table(table, f"base file {str(path)!r}: ")


def resolve(base) -> tuple:
    """The pulses that the API's ``base`` gives: a base file's path, a ``[base]`` table (a
    dict), or a sequence of pulse tables or :class:`Pulse`; validated."""
    if isinstance(base, (str, bytes)) or hasattr(base, "__fspath__"):
        return load(base)
    if isinstance(base, dict):
        return from_table(base)
    if isinstance(base, (list, tuple)):
        return tuple(p if isinstance(p, Pulse) else pulse_from_table(p, f"base.pulse.{i}.")
                     for i, p in enumerate(base, start=1))
    raise ParameterError(f"base={base!r} is not allowed: give a base file, a [base] table or "
                         "a list of pulse tables")


def to_table(pulses: tuple) -> dict:
    """The ``[base]`` table of ``pulses``."""
    return {"pulse": [p.to_table() for p in pulses]}


def is_key(key: str) -> bool:
    """Whether ``key`` is a base key (``base.pulse.I.KEY``)."""
    return key.split(".", 1)[0] == "base"


# the kind of value each pulse key takes (as rotors.description.key_kind names kinds)
KEY_KINDS = {"axis": "choice", "shape": "choice", "peak": "finite", "peak_g": "finite",
             "duration": "positive", "start": "nonnegative"}


def key_kind(key: str, pulses: tuple) -> str:
    """The kind of value ``base.pulse.I.KEY`` takes, or ParameterError naming the key where
    ``pulses`` have no such pulse or a pulse no such key."""
    parts = key.split(".")
    if len(parts) != 4 or parts[1] != "pulse":
        raise ParameterError(f"key {key!r} is not allowed: a base key is base.pulse.I.KEY (I "
                             "from 1)")
    if not parts[2].isdigit() or not 1 <= int(parts[2]) <= len(pulses):
        raise ParameterError(f"key {key!r} is not allowed: the base has {len(pulses)} pulses, "
                             "numbered from 1 (give them in [[base.pulse]] or --base FILE)")
    if parts[3] not in PULSE_KEYS:
        raise ParameterError(f"key {key!r} is not allowed: a pulse's keys are "
                             + ", ".join(PULSE_KEYS))
    return KEY_KINDS[parts[3]]


def with_key(pulses: tuple, key: str, value) -> tuple:
    """``pulses`` with ``base.pulse.I.KEY`` (I from 1) set to ``value``, validated."""
    key_kind(key, pulses)
    parts = key.split(".")
    i = int(parts[2]) - 1
    table = pulses[i].to_table()
    if parts[3] in ("peak", "peak_g"):
        table.pop("peak", None)
        table.pop("peak_g", None)
    if isinstance(value, str) and parts[3] not in ("axis", "shape"):
        try:
            value = float(value)
        except ValueError:
            pass
    table[parts[3]] = value
    changed = pulse_from_table(table, f"base.pulse.{parts[2]}.")
    return pulses[:i] + (changed,) + pulses[i + 1:]


def acceleration(pulses: tuple, t) -> np.ndarray:
    """a_B (m/s^2) at the times ``t`` (s), shape (len(t), 3): the sum of the pulses."""
    t = np.asarray(t, dtype=float)
    out = np.zeros((t.size, 3))
    for p in pulses:
        out[:, AXES.index(p.axis)] += p.value(t)
    return out


def max_acceleration(pulses: tuple, duration: float) -> float:
    """The peak |a_B| (m/s^2) over a run of ``duration`` (s): sampled at 100 points a pulse's
    duration (and at least 10^4 over the run), each pulse's own peak time among them."""
    if not pulses:
        return 0.0
    step = min([duration / 1e4] + [p.duration / 100.0 for p in pulses])
    count = int(min(duration / step, 2e6)) + 1
    t = np.concatenate([np.linspace(0.0, duration, count),
                        [min(p.start + p.duration * (1.0 if p.shape == "sawtooth" else
                                                     0.25 if p.shape == "sine" else 0.5),
                             duration) for p in pulses]])
    return float(np.sqrt((acceleration(pulses, t) ** 2).sum(axis=1)).max())


def summary(pulses: tuple, duration: float) -> dict:
    """The run's JSON ``base``: ``max_accel_m_s2`` (the peak |a_B|), ``max_angle_rad`` (0:
    the base does not turn) and the pulses as given."""
    return {"max_accel_m_s2": max_acceleration(pulses, duration), "max_angle_rad": 0.0,
            "pulses": [p.to_table() for p in pulses]}


def with_pulses(rotor, pulses: tuple):
    """``rotor`` (a :class:`~rotordrop.rotors.description.Rotor`) with its base's pulses."""
    return replace(rotor, base=tuple(pulses))
