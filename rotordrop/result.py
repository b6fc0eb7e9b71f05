"""What one drop returns (:class:`Result`): its records with their names (the 11-DOF aliases
among them), its metrics, its JSON and its files, and how a run whose outputs could not be
written says so (:func:`write_failed`)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._version import __version__
from . import forms as F
from . import kernels as K
from .drivers import AMB_AUX, ARRAY_NAMES, ARRAY_UNITS, AUX_NAMES, STATE_NAMES
from .forms import whirl_rate
from .io import write_with
from .params import Params
from .rotors import Rotor
from .rotors.structure import Layout
from .run_metrics import heat_and_life
from .run_plan import window_steps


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
            heat_and_life(self, run, self.metrics["stations"], window_s, t_end)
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




def write_failed(result: "Result", errors: list[str]) -> None:
    """Book outputs that could not be written into ``result``: ``write_errors`` lists them, and
    a run that was otherwise ok gets the status ``write_failed`` with the first as message."""
    result.metrics["write_errors"] = list(result.metrics.get("write_errors", [])) + list(errors)
    if result.status == "ok":
        result.status = "write_failed"
        result.metrics["status"] = "write_failed"
        result.metrics["status_message"] = errors[0]
