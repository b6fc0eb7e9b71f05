"""Rotor descriptions: the rotor file (TOML), the shipped rotors, their keys and validation.

A rotor is one of two kinds (docs/model.md, "Rotors beyond one plane"):

``paper``
    the paper's single plane (Table 1): disk, shaft and journal with one touch-down bearing and
    one AMB, both called ``A``; its values are the :class:`~rotordrop.params.Params` keys.
``rigid``
    a rigid rotor on two planes: mass ``M``, polar and transverse inertia ``Jp``, ``Jt``, with
    touch-down bearings ``[tdb.NAME]`` and AMBs ``[amb.NAME]`` at their distance ``z`` from the
    centre of mass, and unbalances ``[[unbalance]]``.

A rotor file::

    [rotor]
    kind = "rigid"
    M = 11.2            # kg; also Jp, Jt (kg m^2), Cd, Cd_psi, Td, w_eps, omega0, psi0
    [[unbalance]]       # repeatable: me (kg m), z (m from the centre of mass), phase (rad)
    me = 1.2e-4
    z = 0.0
    phase = 0.0
    [tdb.A]             # and [tdb.B]: z (m) and any Table 1 ring or contact key, offset_x, offset_y
    z = -0.08
    [amb.A]             # and [amb.B]: z (m) and any actuator key (amb_capacity, pd_P, ...)
    z = -0.06

A station's key that the file does not set takes the run's parameter value (Table 1, or what
``--params`` and ``--set KEY=VALUE`` give); ``--set tdb.B.offset_x=1e-4``, ``--set rotor.Jt=0.05``
and ``--set unbalance.2.me=0`` change one key of the rotor. Every problem is a
:class:`~rotordrop.errors.ParameterError` of one line.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..errors import ParameterError
from ..params import FIELDS, Params

KINDS = ("paper", "rigid")
SHIPPED = ("paper", "rigid-symmetric", "flywheel")

# the rigid rotor's own keys: unit, meaning, allowed kind, and the Params key it defaults to
# (None: the file must give it)
RIGID_KEYS = {
    "M": ("kg", "rotor mass", "positive", None),
    "Jp": ("kg m^2", "polar moment of inertia", "positive", None),
    "Jt": ("kg m^2", "transverse moment of inertia about the centre of mass", "positive", None),
    "Cd": ("N s/m", "lateral damping to ground, each axis", "nonnegative", "Cd"),
    "Cd_psi": ("N m s/rad", "spin damping to ground", "nonnegative", "Cd_psi"),
    "Td": ("N m", "load torque, opposing the spin (D4)", "nonnegative", "Td"),
    "w_eps": ("rad/s", "regularisation spin of the load torque's sign (D6)", "positive",
              "w_eps"),
    "omega0": ("rad/s", "spin at the drop", "nonnegative", "omega0"),
    "psi0": ("rad", "spin angle at the drop (the unbalances' phases count from it)", "finite",
             "psi0"),
    "unbalance_scale": ("1", "multiplies every unbalance's me (a sweep's or a map's axis)",
                        "nonnegative", 1.0),
}
# the paper rotor's own keys (Params keys that describe the rotor rather than a station)
PAPER_ROTOR_KEYS = ("Md", "Ms", "Jd", "Js", "Ks", "Ks_psi", "Cs_psi", "Cd_psi", "Cs", "Cd", "ed",
                    "Td", "psi0", "omega0", "journal_gravity", "unbalance")
# a touch-down bearing's keys (defaults: the run's Params) and its geometry
TDB_KEYS = ("Rs", "Rb", "Rm", "Mb", "Jb", "Kb", "Cb", "Cb_psi", "Mh", "Khx", "Khy", "Chx", "Chy",
            "Kc", "Cc", "mu_d", "mu_s", "mu_psi", "N0", "v_eps", "w_eps", "v_stribeck",
            "Kc_hc", "alpha_hc", "contact_force", "friction_law", "contact_law")
AMB_KEYS = ("actuator", "amb_capacity", "amb_gap", "amb_i0", "amb_bandwidth_hz", "pd_P", "pd_D",
            "v_eps")
GEOMETRY_KEYS = {
    "z": ("m", "position along the spin axis, from the centre of mass", "finite"),
    "offset_x": ("m", "seat offset of the housing, X (misalignment)", "finite"),
    "offset_y": ("m", "seat offset of the housing, Y", "finite"),
}
UNBALANCE_KEYS = {
    "me": ("kg m", "unbalance: mass times eccentricity", "nonnegative"),
    "z": ("m", "position along the spin axis, from the centre of mass", "finite"),
    "phase": ("rad", "angle from the spin angle psi", "finite"),
}
# keys of the run's Params that only the paper's rotor reads: refused with another rotor
NOT_FOR_RIGID = PAPER_ROTOR_KEYS
STATION_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def _near(key: str, allowed) -> str:
    near = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
    return f"; did you mean '{near[0]}'?" if near else ""


def _number(where: str, key: str, value, kind: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        if isinstance(value, str):
            try:
                value = float(value)
            except ValueError:
                raise ParameterError(f"{where}{key}={value!r} is not allowed: give a number "
                                     f"in {unit or 'SI units'}") from None
        else:
            raise ParameterError(f"{where}{key}={value!r} is not allowed: give a number in "
                                 f"{unit or 'SI units'}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"{where}{key}={value} is not allowed: give a finite number "
                             f"({unit})")
    if kind == "positive" and not value > 0:
        raise ParameterError(f"{where}{key}={value} is not allowed: it must be > 0 ({unit})")
    if kind == "nonnegative" and not value >= 0:
        raise ParameterError(f"{where}{key}={value} is not allowed: it must be >= 0 ({unit})")
    return value


def _param_value(where: str, key: str, value):
    """A station's Params key, converted and checked as Params checks it."""
    from ..params import _coerce
    try:
        value = _coerce(key, value)
    except ParameterError as exc:
        raise ParameterError(f"{where}{exc}") from None
    meta = FIELDS[key].metadata
    if meta["kind"] in ("positive", "nonnegative", "finite"):
        value = _number(where, key, value, meta["kind"], meta["unit"])
    return value


@dataclass(frozen=True)
class Rotor:
    """A rotor: its kind, its own values, its unbalances and its stations (module docstring).

    ``values`` holds the ``[rotor]`` keys (for ``rigid``: ``M``, ``Jp``, ``Jt`` and those that
    default to the run's parameters), ``unbalances`` one dict a ``[[unbalance]]`` (``me``,
    ``z``, ``phase``), ``tdb`` and ``amb`` one dict a station by name (``z`` and the keys the
    file sets). Build one with :meth:`load` (a file or a shipped name) or :meth:`from_dict`.
    """

    name: str
    kind: str = "paper"
    values: dict = field(default_factory=dict)
    unbalances: tuple = ()
    tdb: dict = field(default_factory=lambda: {"A": {}})
    amb: dict = field(default_factory=lambda: {"A": {}})
    description: str = ""
    source: str = "shipped"

    # --- construction -----------------------------------------------------------------------
    @classmethod
    def paper(cls) -> "Rotor":
        """The paper's rotor (Table 1): one touch-down bearing and one AMB, both ``A``."""
        return cls(name="paper", kind="paper", description="the paper's single plane (Table 1): "
                   "disk, shaft and journal, one touch-down bearing, one AMB")

    @classmethod
    def load(cls, name_or_path) -> "Rotor":
        """A shipped rotor by name (``paper``, ``rigid-symmetric``, ``flywheel``) or a rotor
        file (TOML), validated."""
        if isinstance(name_or_path, Rotor):
            return name_or_path
        text = str(name_or_path)
        if text == "paper":
            return cls.paper()
        if text in SHIPPED:
            body = resources.files("rotordrop.rotors").joinpath(
                f"shipped/{text}.toml").read_text(encoding="utf-8")
            return cls.from_toml(body, name=text, source="shipped")
        path = Path(text)
        if not path.exists():
            raise ParameterError(f"--rotor {text!r} is not allowed: no such file, and not a "
                                 f"shipped rotor ({', '.join(SHIPPED)})")
        try:
            body = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ParameterError(f"--rotor {text!r} cannot be read: {exc.strerror}") from None
        except UnicodeDecodeError:
            raise ParameterError(f"--rotor {text!r} is not UTF-8 text") from None
        return cls.from_toml(body, name=path.stem, source=str(path))

    @classmethod
    def from_toml(cls, text: str, name: str = "rotor", source: str = "") -> "Rotor":
        """Parse and validate the text of a rotor file."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"rotor file {source or name!r} is not valid TOML: "
                                 f"{exc}") from None
        return cls.from_dict(data, name=name, source=source)

    @classmethod
    def from_dict(cls, data: dict, name: str = "rotor", source: str = "") -> "Rotor":
        """A rotor from the tables of a rotor file (as :meth:`to_dict` gives them), validated."""
        where = (f"rotor file {source!r}: " if source not in ("", "shipped", "case")
                 else f"rotor {name!r}: ")
        if not isinstance(data, dict):
            raise ParameterError(f"{where}give the tables [rotor], [[unbalance]], [tdb.NAME], "
                                 "[amb.NAME]")
        for key in data:
            if key not in ("rotor", "unbalance", "tdb", "amb"):
                raise ParameterError(f"{where}table [{key}] is not allowed: the tables are "
                                     f"[rotor], [[unbalance]], [tdb.NAME], [amb.NAME]"
                                     f"{_near(key, ('rotor', 'unbalance', 'tdb', 'amb'))}")
        head = data.get("rotor")
        if not isinstance(head, dict):
            raise ParameterError(f"{where}the table [rotor] with kind = \"rigid\" is missing")
        head = dict(head)
        kind = head.pop("kind", None)
        if kind not in KINDS:
            raise ParameterError(f"{where}[rotor] kind={kind!r} is not allowed: choose one of "
                                 + ", ".join(KINDS))
        description = head.pop("description", "")
        if not isinstance(description, str):
            raise ParameterError(f"{where}[rotor] description={description!r} is not allowed: "
                                 "give text")
        name = head.pop("name", name)
        if not isinstance(name, str) or not name:
            raise ParameterError(f"{where}[rotor] name={name!r} is not allowed: give text")
        if kind == "paper":
            extra = [k for k in data if k != "rotor"]
            if extra:
                raise ParameterError(f"{where}table [{extra[0]}] is not allowed with kind = "
                                     "\"paper\": its station A is Table 1's (give its keys "
                                     "in [rotor])")
            for key, value in head.items():
                if key not in FIELDS:
                    raise ParameterError(f"{where}[rotor] key {key!r} is not allowed: give "
                                         f"parameter keys{_near(key, FIELDS)}")
                _param_value(f"{where}[rotor] ", key, value)
            return cls(name=name, kind="paper", values=dict(head), description=description,
                       source=source)
        values = {}
        for key, value in head.items():
            if key not in RIGID_KEYS:
                raise ParameterError(f"{where}[rotor] key {key!r} is not allowed: the keys are "
                                     f"{', '.join(RIGID_KEYS)}{_near(key, RIGID_KEYS)}")
            unit, _, allowed, _ = RIGID_KEYS[key]
            values[key] = _number(f"{where}[rotor] ", key, value, allowed, unit)
        for key, (unit, _, allowed, default) in RIGID_KEYS.items():
            if default is None and key not in values:
                raise ParameterError(f"{where}[rotor] {key} is missing: give it in {unit}")
        unbalances = data.get("unbalance", [])
        if isinstance(unbalances, dict):
            unbalances = [unbalances]
        if not isinstance(unbalances, list):
            raise ParameterError(f"{where}[[unbalance]] is not allowed as {unbalances!r}: give "
                                 "tables of me, z, phase")
        parsed = []
        for i, entry in enumerate(unbalances, 1):
            at = f"{where}[[unbalance]] {i}: "
            if not isinstance(entry, dict):
                raise ParameterError(f"{at}give a table of me, z, phase")
            for key in entry:
                if key not in UNBALANCE_KEYS:
                    raise ParameterError(f"{at}key {key!r} is not allowed: the keys are me, z, "
                                         f"phase{_near(key, UNBALANCE_KEYS)}")
            if "me" not in entry:
                raise ParameterError(f"{at}me is missing: give it in kg m")
            parsed.append({key: _number(at, key, entry.get(key, 0.0), UNBALANCE_KEYS[key][2],
                                        UNBALANCE_KEYS[key][0]) for key in UNBALANCE_KEYS})
        stations = {}
        for table, keys in (("tdb", TDB_KEYS), ("amb", AMB_KEYS)):
            entries = data.get(table, {})
            if not isinstance(entries, dict):
                raise ParameterError(f"{where}[{table}] is not allowed as {entries!r}: give "
                                     f"tables [{table}.NAME]")
            out = {}
            for station, entry in entries.items():
                at = f"{where}[{table}.{station}] "
                if not STATION_NAME.match(station):
                    raise ParameterError(f"{where}[{table}.{station}] is not allowed: a station's "
                                         "name is a letter, then letters, digits or _")
                if not isinstance(entry, dict):
                    raise ParameterError(f"{at}is not allowed: give z and the station's keys")
                geometry = ("z", "offset_x", "offset_y") if table == "tdb" else ("z",)
                parsed_entry = {}
                for key, value in entry.items():
                    if key in geometry:
                        unit, _, allowed = GEOMETRY_KEYS[key]
                        parsed_entry[key] = _number(at, key, value, allowed, unit)
                    elif key in keys:
                        parsed_entry[key] = _param_value(at, key, value)
                    else:
                        allowed = list(geometry) + list(keys)
                        raise ParameterError(f"{at}key {key!r} is not allowed: give "
                                             f"{', '.join(allowed)}{_near(key, allowed)}")
                if "z" not in parsed_entry:
                    raise ParameterError(f"{at}z is missing: give the station's position along "
                                         "the spin axis in m")
                out[station] = parsed_entry
            stations[table] = out
        if not stations["tdb"]:
            raise ParameterError(f"{where}no touch-down bearing: give at least one [tdb.NAME] "
                                 "with its z")
        rotor = cls(name=name, kind="rigid", values=values, unbalances=tuple(parsed),
                    tdb=stations["tdb"], amb=stations["amb"], description=description,
                    source=source)
        rotor.check(Params())
        return rotor

    # --- views ------------------------------------------------------------------------------
    @property
    def is_paper(self) -> bool:
        return self.kind == "paper"

    def value(self, key: str, params: Params):
        """A ``[rotor]`` key of a rigid rotor: the file's value, or its default (the run's
        parameter of that name, or a number)."""
        if key in self.values:
            return self.values[key]
        default = RIGID_KEYS[key][3]
        return getattr(params, default) if isinstance(default, str) else default

    def station_params(self, table: str, station: str, params: Params) -> Params:
        """The run's parameters with one station's own keys, validated: what that station's
        contact, ring or actuator reads."""
        keys = {k: v for k, v in (self.tdb if table == "tdb" else self.amb)[station].items()
                if k in FIELDS}
        try:
            return params.replace(**keys) if keys else params
        except ParameterError as exc:
            raise ParameterError(f"{table}.{station}: {exc}") from None

    def check(self, params: Params) -> None:
        """Check the rotor with the run's parameters: every station's keys together (the
        clearance Rb - Rs > 0, mu_s >= mu_d, the air gap beyond every clearance), and that no
        parameter that only the paper's rotor reads is set."""
        if self.is_paper:
            return
        defaults = Params()
        for key in NOT_FOR_RIGID:
            if getattr(params, key) != getattr(defaults, key):
                hint = (f"; set rotor.{key} instead" if key in RIGID_KEYS else
                        "; give the rotor's own keys (rotordrop rotor show "
                        f"{self.name})")
                raise ParameterError(f"parameter {key}={getattr(params, key)!r} is not allowed "
                                     f"with rotor {self.name!r} (kind {self.kind}): it "
                                     f"describes the paper's rotor{hint}")
        clearances = []
        for station in self.tdb:
            p = self.station_params("tdb", station, params)
            clearances.append(p.clearance)
            offset = math.hypot(self.tdb[station].get("offset_x", 0.0),
                                self.tdb[station].get("offset_y", 0.0))
            if offset >= p.clearance:
                raise ParameterError(f"tdb.{station}: offset_x, offset_y="
                                     f"({self.tdb[station].get('offset_x', 0.0)}, "
                                     f"{self.tdb[station].get('offset_y', 0.0)}) is not allowed: "
                                     f"the seat offset must lie inside the clearance "
                                     f"{p.clearance:g} m, or the rotor starts in contact")
        for station in self.amb:
            p = self.station_params("amb", station, params)
            if not p.amb_gap > max(clearances) * (1 + 1e-9):
                raise ParameterError(f"amb.{station}: parameter amb_gap={p.amb_gap} is not "
                                     f"allowed: the air gap must exceed every touch-down "
                                     f"clearance (largest {max(clearances):g} m)")

    # --- changes ----------------------------------------------------------------------------
    def replace(self, changes: dict | None = None, **more) -> "Rotor":
        """A copy with dotted keys changed and validated: ``rotor.KEY``, ``tdb.NAME.KEY``,
        ``amb.NAME.KEY``, ``unbalance.I.KEY`` (I from 1)."""
        changes = {**(changes or {}), **more}
        if not changes:
            return self
        if self.is_paper:
            raise ParameterError(f"--set {next(iter(changes))} is not allowed with rotor "
                                 "'paper': its keys are the parameter keys (--set KEY=VALUE)")
        data = self.to_dict()
        for key, value in changes.items():
            try:
                key_kind(key, self)
            except ParameterError as exc:
                raise ParameterError(f"--set {key}={value!r}: {exc}") from None
            parts = key.split(".")
            if parts[0] == "rotor" and len(parts) == 2:
                data["rotor"][parts[1]] = value
            elif parts[0] in ("tdb", "amb") and len(parts) == 3:
                if parts[1] not in data[parts[0]]:
                    names = ", ".join(data[parts[0]]) or "none"
                    raise ParameterError(f"--set {key} is not allowed: rotor {self.name!r} has "
                                         f"no station [{parts[0]}.{parts[1]}] (its "
                                         f"{parts[0]} stations: {names})")
                data[parts[0]][parts[1]][parts[2]] = value
            elif parts[0] == "unbalance" and len(parts) == 3:
                try:
                    index = int(parts[1])
                except ValueError:
                    index = 0
                if not 1 <= index <= len(data["unbalance"]):
                    raise ParameterError(f"--set {key} is not allowed: rotor {self.name!r} has "
                                         f"{len(data['unbalance'])} unbalances, numbered from 1")
                data["unbalance"][index - 1][parts[2]] = value
            else:
                raise ParameterError(f"--set {key} is not allowed: a rotor key is rotor.KEY, "
                                     "tdb.NAME.KEY, amb.NAME.KEY or unbalance.I.KEY")
        return Rotor.from_dict(data, name=self.name, source=self.source)

    def to_dict(self) -> dict:
        """The rotor as the tables of its file (a deep copy)."""
        if self.is_paper:
            return {"rotor": {"kind": "paper", **copy.deepcopy(self.values)}}
        return {"rotor": {"kind": self.kind, "description": self.description,
                          **copy.deepcopy(self.values)},
                "unbalance": [dict(u) for u in self.unbalances],
                "tdb": copy.deepcopy(self.tdb), "amb": copy.deepcopy(self.amb)}

    def to_toml(self) -> str:
        """The rotor file's text, with units as comments."""
        data = self.to_dict()
        lines = [f"# rotordrop rotor {self.name!r} (SI units)", "[rotor]"]
        for key, value in data["rotor"].items():
            unit = RIGID_KEYS.get(key, ("",))[0] if not self.is_paper else (
                FIELDS[key].metadata["unit"] if key in FIELDS else "")
            lines.append(f"{key} = {_toml_value(value)}" + (f"  # {unit}" if unit else ""))
        for u in data.get("unbalance", []):
            lines += ["", "[[unbalance]]"] + [f"{k} = {_toml_value(v)}  # {UNBALANCE_KEYS[k][0]}"
                                              for k, v in u.items()]
        for table in ("tdb", "amb"):
            for station, entry in data.get(table, {}).items():
                lines += ["", f"[{table}.{station}]"]
                for key, value in entry.items():
                    unit = (GEOMETRY_KEYS[key][0] if key in GEOMETRY_KEYS
                            else FIELDS[key].metadata["unit"])
                    lines.append(f"{key} = {_toml_value(value)}" + (f"  # {unit}" if unit
                                                                     else ""))
        return "\n".join(lines) + "\n"


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(float(value))


def split_keys(mapping: dict) -> tuple[dict, dict]:
    """Split overrides into the run's parameter keys and the rotor's dotted keys."""
    flat = {k: v for k, v in mapping.items() if "." not in k}
    dotted = {k: v for k, v in mapping.items() if "." in k}
    return flat, dotted


def describe_rotor(rotor: Rotor, params: Params | None = None) -> list[str]:
    """``rotordrop rotor show``: every value of the rotor with its unit and meaning, the
    stations' keys with the run's defaults filled in."""
    params = Params() if params is None else params
    lines = [f"rotor {rotor.name}: {rotor.kind}" + (f", {rotor.description}"
                                                    if rotor.description else ""),
             f"  source: {rotor.source}"]
    if rotor.is_paper:
        p = params.replace(**rotor.values) if rotor.values else params
        lines.append("  [rotor]")
        for key in PAPER_ROTOR_KEYS:
            lines.append(_key_line(key, getattr(p, key), FIELDS[key].metadata["unit"],
                                   FIELDS[key].metadata["meaning"]))
        for table, keys in (("tdb", TDB_KEYS), ("amb", AMB_KEYS)):
            lines.append(f"  [{table}.A]  at the journal")
            for key in keys:
                lines.append(_key_line(key, getattr(p, key), FIELDS[key].metadata["unit"],
                                       FIELDS[key].metadata["meaning"]))
        return lines
    lines.append("  [rotor]")
    for key, (unit, meaning, _, default) in RIGID_KEYS.items():
        source = ("" if key in rotor.values else "  (the run's value)" if isinstance(default, str)
                  else "  (default)")
        lines.append(_key_line(key, rotor.value(key, params), unit, meaning + source))
    for i, u in enumerate(rotor.unbalances, 1):
        lines.append(f"  [[unbalance]] {i}")
        for key, value in u.items():
            lines.append(_key_line(key, value, UNBALANCE_KEYS[key][0], UNBALANCE_KEYS[key][1]))
    for table, keys in (("tdb", TDB_KEYS), ("amb", AMB_KEYS)):
        for station, entry in (rotor.tdb if table == "tdb" else rotor.amb).items():
            lines.append(f"  [{table}.{station}]")
            p = rotor.station_params(table, station, params)
            geometry = ("z", "offset_x", "offset_y") if table == "tdb" else ("z",)
            for key in geometry:
                unit, meaning, _ = GEOMETRY_KEYS[key]
                lines.append(_key_line(key, entry.get(key, 0.0), unit, meaning))
            for key in keys:
                source = "" if key in entry else "  (the run's value)"
                lines.append(_key_line(key, getattr(p, key), FIELDS[key].metadata["unit"],
                                       FIELDS[key].metadata["meaning"] + source))
    return lines


def _key_line(key, value, unit, meaning) -> str:
    text = f"{value:.6g}" if isinstance(value, float) else str(value)
    return f"    {key:<16} {text:>12}  {unit:<10} {meaning}"


def key_kind(key: str, rotor: Rotor) -> str:
    """The kind of value a key takes with ``rotor`` (``positive``, ``nonnegative``,
    ``finite``, ``choice`` or ``bool``), or ParameterError naming the key when the rotor has no
    such key: a parameter key (not one that only the paper's rotor reads, with another
    rotor), ``rotor.KEY``, ``tdb.NAME.KEY``, ``amb.NAME.KEY`` or ``unbalance.I.KEY``."""
    parts = key.split(".")
    if len(parts) == 1:
        if key not in FIELDS:
            raise ParameterError(f"unknown parameter '{key}'{_near(key, FIELDS)}")
        if not rotor.is_paper and key in NOT_FOR_RIGID:
            hint = f": set rotor.{key}" if key in RIGID_KEYS else ""
            raise ParameterError(f"parameter {key!r} is not allowed with rotor {rotor.name!r} "
                                 f"(kind {rotor.kind}): it describes the paper's rotor{hint}")
        return FIELDS[key].metadata["kind"]
    if rotor.is_paper:
        raise ParameterError(f"key {key!r} is not allowed with rotor 'paper': its keys are the "
                             "parameter keys")
    if parts[0] == "rotor" and len(parts) == 2:
        if parts[1] not in RIGID_KEYS:
            raise ParameterError(f"key {key!r} is not allowed: the rotor keys are "
                                 f"{', '.join(RIGID_KEYS)}{_near(parts[1], RIGID_KEYS)}")
        return RIGID_KEYS[parts[1]][2]
    if parts[0] in ("tdb", "amb") and len(parts) == 3:
        stations = rotor.tdb if parts[0] == "tdb" else rotor.amb
        if parts[1] not in stations:
            raise ParameterError(f"key {key!r} is not allowed: rotor {rotor.name!r} has no "
                                 f"station [{parts[0]}.{parts[1]}] (its {parts[0]} stations: "
                                 f"{', '.join(stations) or 'none'})")
        geometry = ("z", "offset_x", "offset_y") if parts[0] == "tdb" else ("z",)
        keys = TDB_KEYS if parts[0] == "tdb" else AMB_KEYS
        if parts[2] in geometry:
            return GEOMETRY_KEYS[parts[2]][2]
        if parts[2] in keys:
            return FIELDS[parts[2]].metadata["kind"]
        allowed = list(geometry) + list(keys)
        raise ParameterError(f"key {key!r} is not allowed: a [{parts[0]}] station's keys are "
                             f"{', '.join(allowed)}{_near(parts[2], allowed)}")
    if parts[0] == "unbalance" and len(parts) == 3:
        if parts[2] not in UNBALANCE_KEYS:
            raise ParameterError(f"key {key!r} is not allowed: an unbalance's keys are me, z, "
                                 "phase")
        if not parts[1].isdigit() or not 1 <= int(parts[1]) <= len(rotor.unbalances):
            raise ParameterError(f"key {key!r} is not allowed: rotor {rotor.name!r} has "
                                 f"{len(rotor.unbalances)} unbalances, numbered from 1")
        return UNBALANCE_KEYS[parts[2]][2]
    raise ParameterError(f"key {key!r} is not allowed: give a parameter key, rotor.KEY, "
                         "tdb.NAME.KEY, amb.NAME.KEY or unbalance.I.KEY")
