"""Rotor descriptions: the rotor file (TOML), the shipped rotors, their keys and validation.

A rotor is one of three kinds (docs/model.md, "Rotors beyond one plane", "A flexible rotor"):

``paper``
    the paper's single plane (Table 1): disk, shaft and journal with one touch-down bearing and
    one AMB, both called ``A``; its values are the :class:`~rotordrop.params.Params` keys.
``rigid``
    a rigid rotor on two planes: mass ``M``, polar and transverse inertia ``Jp``, ``Jt``, with
    touch-down bearings ``[tdb.NAME]`` and AMBs ``[amb.NAME]`` at their distance ``z`` from the
    centre of mass, and unbalances ``[[unbalance]]``.
``modal``
    a flexible rotor reduced to modes, its matrices in an ``.npz`` beside the file
    (``matrices``, :mod:`rotordrop.rotors.modal`); its stations and unbalances sit at nodes
    (``node``). ``rotordrop rotor from-ross`` makes one from a ROSS rotor.

Rotors beyond the paper's may also have linear stations ``[linear.NAME]``: a bearing or seal of
stiffness ``kxx .. kyy`` and damping ``cxx .. cyy``, numbers or lists over ``speeds``.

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
    [amb.A]             # and [amb.B]: z (m) and any actuator key (amb_capacity, pd_P, ...);
    z = -0.06           # air_gap (m) is amb_gap, the air gap watched at the station's point
    [[gap]]             # repeatable: a clearance watched without contact (a seal, an impeller)
    name = "seal"
    z = 0.12            # (node on a modal rotor)
    clearance = 3e-4    # m

A rotor may stand vertical (``orientation = "vertical"`` in ``[rotor]``, gravity along -z), a
station have faces (``axial = "down"``, ``"up"``, ``"both"``) and the rotor a thrust AMB
(``[thrust]``: ``P_z``, ``D_z``, ``capacity_z``): docs/model.md, "The axial direction and
vertical rotors".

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
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .. import base_motion
from ..errors import ParameterError
from ..io import parse_toml, read_toml
from ..params import FIELDS, Params
from ..stations import bushing
from .modal import is_kept, load_matrices

KINDS = ("paper", "rigid", "modal")
SHIPPED = ("paper", "rigid-symmetric", "flywheel", "vertical-flywheel", "ross-example",
           "ross-example-bearings")

# the keys that every rotor beyond the paper's has: unit, meaning, allowed kind, and the Params
# key it defaults to (or a number)
COMMON_KEYS = {
    "Cd_psi": ("N m s/rad", "spin damping to ground", "nonnegative", "Cd_psi"),
    "Td": ("N m", "load torque, opposing the spin (D4)", "nonnegative", "Td"),
    "w_eps": ("rad/s", "regularisation spin of the load torque's sign (D6)", "positive",
              "w_eps"),
    "omega0": ("rad/s", "spin at the drop", "nonnegative", "omega0"),
    "psi0": ("rad", "spin angle at the drop (the unbalances' phases count from it)", "finite",
             "psi0"),
    "unbalance_scale": ("1", "multiplies every unbalance's me (a sweep's or a map's axis)",
                        "nonnegative", 1.0),
    # the state at the failure: a rigid shift of every lateral point (docs/model.md, "The axial
    # direction and vertical rotors")
    "X0": ("m", "lateral offset of the rotor at the drop, X", "finite", "x0"),
    "Y0": ("m", "lateral offset of the rotor at the drop, Y", "finite", "y0"),
    "VX0": ("m/s", "lateral velocity of the rotor at the drop, X", "finite", "vx0"),
    "VY0": ("m/s", "lateral velocity of the rotor at the drop, Y", "finite", "vy0"),
    # the axial direction (a rotor with faces)
    "axial_load": ("N", "constant external force along +z (a thrust load)", "finite", 0.0),
    "Cd_axial": ("N s/m", "the rotor's axial damping to ground", "nonnegative", 2.0),
}
# the rotor's words: which way it stands (vertical: z up, gravity along -z)
ORIENTATIONS = ("horizontal", "vertical")
# the thrust AMB ([thrust]): its pd gains and its capacity (docs/model.md, "The axial direction")
THRUST_KEYS = {
    "P_z": ("N/m", "the thrust AMB's proportional gain", "nonnegative"),
    "D_z": ("N s/m", "the thrust AMB's derivative gain", "nonnegative"),
    "capacity_z": ("N", "the largest force the thrust AMB gives", "positive"),
}
# the rigid rotor's own keys (None: the file must give it)
RIGID_KEYS = {
    "M": ("kg", "rotor mass", "positive", None),
    "Jp": ("kg m^2", "polar moment of inertia", "positive", None),
    "Jt": ("kg m^2", "transverse moment of inertia about the centre of mass", "positive", None),
    "Cd": ("N s/m", "lateral damping to ground, each axis", "nonnegative", "Cd"),
    **COMMON_KEYS,
}
# the modal (flexible) rotor's own keys; its matrices come from the file's .npz
MODAL_KEYS = {
    **COMMON_KEYS,
    "modal_damping": ("1", "damping ratio added to every flexible mode", "nonnegative", 0.0),
    "stiffness_scale": ("1", "multiplies every flexible mode's stiffness (a stiff-shaft study)",
                        "positive", 1.0),
}
ROTOR_KEYS = {"rigid": RIGID_KEYS, "modal": MODAL_KEYS}
# a linear station's keys (a bearing or seal kept linear): its speed table and coefficients,
# each a number or a list as long as speeds
LINEAR_COEFFICIENTS = {
    "kxx": "N/m", "kxy": "N/m", "kyx": "N/m", "kyy": "N/m",
    "cxx": "N s/m", "cxy": "N s/m", "cyx": "N s/m", "cyy": "N s/m",
}
LINEAR_KEYS = ("speeds", *LINEAR_COEFFICIENTS)
# the paper rotor's own keys (Params keys that describe the rotor rather than a station)
PAPER_ROTOR_KEYS = ("Md", "Ms", "Jd", "Js", "Ks", "Ks_psi", "Cs_psi", "Cd_psi", "Cs", "Cd", "ed",
                    "Td", "psi0", "omega0", "journal_gravity", "unbalance")
# a touch-down bearing's keys (defaults: the run's Params) and its geometry
TDB_KEYS = ("Rs", "Rb", "Rm", "Mb", "Jb", "Kb", "Cb", "Cb_psi", "Mh", "Khx", "Khy", "Chx", "Chy",
            "Kc", "Cc", "mu_d", "mu_s", "mu_psi", "N0", "v_eps", "w_eps", "v_stribeck",
            "Kc_hc", "alpha_hc", "contact_force", "friction_law", "contact_law",
            # heat and life: the bearing's catalogue data, materials and thermal network
            "bearing_C", "bearing_C0", "bearing_width", "E_contact", "nu_contact", "k_thermal",
            "rho_steel", "c_steel", "alpha_thermal", "sleeve_depth", "G_journal", "G_rings",
            "G_housing", "heat_partition", "journal_heat_share",
            # a bushing's wear (docs/model.md, "The touch-down bearing as a bushing")
            *bushing.WEAR_KEYS,
            # the bearing by name and its ball set (docs/model.md, "The touch-down bearing as a
            # ball set")
            "bearing", "bearing_model", "Z", "Dw", "dm", "alpha0", "fi", "fo", "Pd", "theta_c0",
            # its faces (docs/model.md, "The axial direction and vertical rotors")
            "axial", "c_axial", "Kc_axial", "Cc_axial", "R_face", "Kb_axial", "Cb_axial")
AMB_KEYS = ("actuator", "amb_capacity", "amb_gap", "amb_i0", "amb_bandwidth_hz", "pd_P", "pd_D",
            "v_eps")
GEOMETRY_KEYS = {
    "z": ("m", "position along the spin axis, from the centre of mass", "finite"),
    "node": ("1", "the node of the modal rotor it sits at", "node"),
    "offset_x": ("m", "seat offset of the housing, X (misalignment)", "finite"),
    "offset_y": ("m", "seat offset of the housing, Y", "finite"),
}
UNBALANCE_KEYS = {
    "me": ("kg m", "unbalance: mass times eccentricity", "nonnegative"),
    "z": ("m", "position along the spin axis, from the centre of mass", "finite"),
    "phase": ("rad", "angle from the spin angle psi", "finite"),
}
# a clearance watched without contact ([[gap]]: a seal, an impeller's eye)
GAP_KEYS = {
    "name": ("", "the gap's name (JSON gaps, the warnings)", "text"),
    "clearance": ("m", "radial clearance from the levitated rotor's position there", "positive"),
}
# an AMB station's air gap by the name the rotor file may give it: the actuator's s0
AIR_GAP = "air_gap"
TABLES = ("rotor", "unbalance", "tdb", "amb", "linear", "gap", "thrust", "provenance", "base")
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


def _node(where: str, value, nodes: int) -> int:
    """A node index of a modal rotor, 0 .. nodes - 1 (a whole number, or its text)."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < nodes:
        raise ParameterError(f"{where}node={value!r} is not allowed: give a node 0..{nodes - 1} "
                             "of the rotor's model")
    return int(value)


def _geometry(table: str, kind: str) -> tuple:
    """The position keys of a station of ``table`` on a rotor of ``kind``."""
    position = "node" if kind == "modal" else "z"
    return (position, "offset_x", "offset_y") if table == "tdb" else (position,)


def _linear_entry(where: str, entry: dict) -> dict:
    """A linear station's keys checked: ``speeds`` (rad/s, rising, >= 0; optional) and each
    coefficient a number, or a list as long as ``speeds``; those not given are 0."""
    out = {k: v for k, v in entry.items() if k not in LINEAR_KEYS}
    speeds = entry.get("speeds")
    if speeds is not None:
        if (not isinstance(speeds, list) or not speeds
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           and math.isfinite(v) and v >= 0 for v in speeds)
                or any(b <= a for a, b in zip(speeds, speeds[1:]))):
            raise ParameterError(f"{where}speeds={speeds!r} is not allowed: give a list of "
                                 "rising spin speeds >= 0 in rad/s")
        out["speeds"] = [float(v) for v in speeds]
    count = len(speeds) if speeds is not None else 1
    for key, unit in LINEAR_COEFFICIENTS.items():
        value = entry.get(key, 0.0)
        if isinstance(value, list):
            if speeds is None or len(value) != count:
                raise ParameterError(f"{where}{key} is a list of {len(value)} values: it must be "
                                     f"as long as speeds ({count if speeds else 'not given'})")
            out[key] = [_number(where, key, v, "finite", unit) for v in value]
        else:
            out[key] = _number(where, key, value, "finite", unit)
    return out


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
    linear: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    matrices: object = None      # a modal rotor's ModalMatrices
    matrices_file: str = ""      # ... and its .npz as the file names it
    gaps: tuple = ()             # one dict a [[gap]]: name, z (or node), clearance
    orientation: str = "horizontal"  # or vertical: z up, gravity along -z
    thrust: dict = field(default_factory=dict)  # the thrust AMB: P_z, D_z, capacity_z
    base: tuple = ()             # the base's motion: base_motion.Pulse each ([[base.pulse]])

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
        return cls.from_dict(read_toml(path, "--rotor"), name=path.stem, source=str(path))

    @classmethod
    def from_ross(cls, rotor, tdb_nodes, amb_nodes=(), **options) -> "Rotor":
        """A flexible rotor (kind ``modal``) from a ROSS rotor: a ``ross.Rotor``, a file that
        ``ross.Rotor.load`` reads, or ``ross:NAME``; needs the extra ``rotordrop[ross]``. See
        :func:`rotordrop.rotors.from_ross.rotor_file_data` for ``options`` (``max_frequency``,
        ``speed``, ``unbalances``, ``name``); save it with :meth:`save`."""
        from .from_ross import rotor_file_data
        data, name = rotor_file_data(rotor, tdb_nodes=tdb_nodes, amb_nodes=amb_nodes, **options)
        return cls.from_dict(data, name=name, source="")

    @classmethod
    def from_toml(cls, text: str, name: str = "rotor", source: str = "") -> "Rotor":
        """Parse and validate the text of a rotor file."""
        return cls.from_dict(parse_toml(text, f"rotor file {source or name!r}"), name=name,
                             source=source)

    @classmethod
    def from_dict(cls, data: dict, name: str = "rotor", source: str = "") -> "Rotor":
        """A rotor from the tables of a rotor file (as :meth:`to_dict` gives them), validated."""
        where = (f"rotor file {source!r}: " if source not in ("", "shipped", "case")
                 else f"rotor {name!r}: ")
        if not isinstance(data, dict):
            raise ParameterError(f"{where}give the tables [rotor], [[unbalance]], [tdb.NAME], "
                                 "[amb.NAME]")
        for key in data:
            if key not in TABLES:
                raise ParameterError(f"{where}table [{key}] is not allowed: the tables are "
                                     f"[rotor], [[unbalance]], [tdb.NAME], [amb.NAME], "
                                     f"[linear.NAME], [[gap]], [provenance], [base]"
                                     f"{_near(key, TABLES)}")
        base = base_motion.from_table(data["base"], where) if "base" in data else ()
        data = {k: v for k, v in data.items() if k != "base"}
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
                       source=source, base=base)
        keys = ROTOR_KEYS[kind]
        matrices, matrices_file = None, ""
        if kind == "modal":
            matrices_file = head.pop("matrices", None)
            sha256 = head.pop("matrices_sha256", None)
            if not isinstance(matrices_file, str) or not (matrices_file
                                                          or is_kept(sha256)):
                raise ParameterError(f"{where}[rotor] matrices={matrices_file!r} is not "
                                     "allowed: give the file name of the rotor's .npz")
            matrices = load_matrices(matrices_file, source, sha256)
        orientation = head.pop("orientation", "horizontal")
        if orientation not in ORIENTATIONS:
            raise ParameterError(f"{where}[rotor] orientation={orientation!r} is not allowed: "
                                 "choose horizontal or vertical")
        values = {}
        for key, value in head.items():
            if key not in keys:
                raise ParameterError(f"{where}[rotor] key {key!r} is not allowed: the keys are "
                                     f"{', '.join(keys)}{_near(key, keys)}")
            unit, _, allowed, _ = keys[key]
            values[key] = _number(f"{where}[rotor] ", key, value, allowed, unit)
        for key, (unit, _, allowed, default) in keys.items():
            if default is None and key not in values:
                raise ParameterError(f"{where}[rotor] {key} is missing: give it in {unit}")
        if kind == "rigid" and values["Jp"] > 2 * values["Jt"] * (1 + 1e-12):
            # the principal moments of a body obey Jp <= Jx + Jy = 2 Jt (a flat disk: equal)
            raise ParameterError(f"{where}[rotor] Jp={values['Jp']:g} is not allowed with "
                                 f"Jt={values['Jt']:g}: a rigid body's polar inertia is at most "
                                 "twice its transverse one (Jp <= 2 Jt, a thin disk)")
        position = "node" if kind == "modal" else "z"
        nodes = matrices.nodes if matrices is not None else 0
        parsed = []
        allowed_keys = ("me", position, "phase")
        for at, entry in _tables(where, data.get("unbalance", []), "unbalance", allowed_keys):
            if "me" not in entry:
                raise ParameterError(f"{at}me is missing: give it in kg m")
            item = {}
            for key in allowed_keys:
                if key == "node":
                    if "node" not in entry:
                        raise ParameterError(f"{at}node is missing: give the node it sits at")
                    item[key] = _node(at, entry["node"], nodes)
                else:
                    item[key] = _number(at, key, entry.get(key, 0.0), UNBALANCE_KEYS[key][2],
                                        UNBALANCE_KEYS[key][0])
            parsed.append(item)
        gaps = _gap_entries(where, data.get("gap", []), position, nodes)
        thrust = _thrust_entry(where, data.get("thrust"))
        stations = {}
        for table, station_keys in (("tdb", TDB_KEYS), ("amb", AMB_KEYS),
                                    ("linear", LINEAR_KEYS)):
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
                    raise ParameterError(f"{at}is not allowed: give {position} and the "
                                         "station's keys")
                geometry = _geometry(table, kind)
                parsed_entry = {}
                if table == "amb" and AIR_GAP in entry:
                    entry = dict(entry)
                    air_gap = entry.pop(AIR_GAP)
                    if "amb_gap" in entry and entry["amb_gap"] != air_gap:
                        raise ParameterError(f"{at}air_gap={air_gap!r} and amb_gap="
                                             f"{entry['amb_gap']!r} are not allowed together: "
                                             "they are one key (the air gap s0); give one")
                    entry["amb_gap"] = air_gap
                for key, value in entry.items():
                    if key == "node" and key in geometry:
                        parsed_entry[key] = _node(at, value, nodes)
                    elif key in geometry:
                        unit, _, allowed = GEOMETRY_KEYS[key]
                        parsed_entry[key] = _number(at, key, value, allowed, unit)
                    elif key in station_keys and table == "linear":
                        parsed_entry[key] = value
                    elif key in station_keys:
                        parsed_entry[key] = _param_value(at, key, value)
                    else:
                        allowed = (list(geometry) + list(station_keys)
                                   + ([AIR_GAP] if table == "amb" else []))
                        raise ParameterError(f"{at}key {key!r} is not allowed: give "
                                             f"{', '.join(allowed)}{_near(key, allowed)}")
                if position not in parsed_entry:
                    what = ("the node it sits at" if position == "node" else
                            "the station's position along the spin axis in m")
                    raise ParameterError(f"{at}{position} is missing: give {what}")
                if table == "linear":
                    parsed_entry = _linear_entry(at, parsed_entry)
                out[station] = parsed_entry
            stations[table] = out
        if not stations["tdb"]:
            raise ParameterError(f"{where}no touch-down bearing: give at least one [tdb.NAME] "
                                 f"with its {position}")
        provenance = data.get("provenance", {})
        if not isinstance(provenance, dict) or not all(
                isinstance(v, (str, int, float)) for v in provenance.values()):
            raise ParameterError(f"{where}[provenance] is not allowed as {provenance!r}: give "
                                 "keys of text or numbers")
        rotor = cls(name=name, kind=kind, values=values, unbalances=tuple(parsed),
                    tdb=stations["tdb"], amb=stations["amb"], description=description,
                    source=source, linear=stations["linear"], provenance=dict(provenance),
                    matrices=matrices, matrices_file=matrices_file, gaps=gaps,
                    orientation=orientation, thrust=thrust, base=base)
        rotor.check(Params())
        return rotor

    # --- views ------------------------------------------------------------------------------
    @property
    def is_paper(self) -> bool:
        return self.kind == "paper"

    def warnings(self) -> list[str]:
        """What the rotor's loading says without refusing it: a rigid rotor on a single
        touch-down bearing has nothing that stops its tilt."""
        if self.kind == "rigid" and len(self.tdb) == 1:
            watched = [f"amb.{name}" for name in self.amb] + [g["name"] for g in self.gaps]
            return [f"rotor {self.name!r} is rigid on one touch-down bearing: no contact stops "
                    "its tilt, and only the gaps watch it ("
                    + (", ".join(watched) if watched else "none: give a [[gap]]")
                    + "; JSON gaps, max_tilt_rad)"]
        return []

    def value(self, key: str, params: Params):
        """A ``[rotor]`` key of a rigid rotor: the file's value, or its default (the run's
        parameter of that name, or a number)."""
        if key in self.values:
            return self.values[key]
        default = ROTOR_KEYS[self.kind][key][3]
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
            p = params.replace(**self.values) if self.values else params
            if p.axial != "none":
                raise ParameterError(f"parameter axial={p.axial!r} is not allowed with "
                                     "rotor 'paper': it has no axial coordinate (give a rotor "
                                     "file, rigid or modal, with tdb.NAME.axial)")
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
        self._check_axial(params)
        for station in self.amb:
            p = self.station_params("amb", station, params)
            if not p.amb_gap > max(clearances) * (1 + 1e-9):
                raise ParameterError(f"amb.{station}: parameter amb_gap={p.amb_gap} is not "
                                     f"allowed: the air gap must exceed every touch-down "
                                     f"clearance (largest {max(clearances):g} m)")

    def faces(self, params: Params) -> dict:
        """Each tdb station's ``axial`` word with the run's parameters, by station."""
        return {name: self.station_params("tdb", name, params).axial for name in self.tdb}

    def _check_axial(self, params: Params) -> None:
        """The axial direction's keys together: R_face > 0 where given, a vertical rotor with
        a face that stops it downward, an axial load with a face in its direction."""
        for name, entry in self.tdb.items():
            if "R_face" in entry and not entry["R_face"] > 0:
                raise ParameterError(f"tdb.{name}: parameter R_face={entry['R_face']} is not "
                                     "allowed: the face's mean radius must be > 0 m (leave it "
                                     "out for (Rb + Rm) / 2)")
        faces = self.faces(params)
        down = [n for n, a in faces.items() if a in ("down", "both")]
        up = [n for n, a in faces.items() if a in ("up", "both")]
        if self.orientation == "vertical" and not down:
            raise ParameterError(f"rotor {self.name!r}: orientation='vertical' is not allowed "
                                 "with no face that stops it downward: set tdb.NAME.axial = "
                                 "down or both at a station")
        load = self.value("axial_load", params)
        if load > 0 and not up:
            raise ParameterError(f"rotor {self.name!r}: rotor.axial_load={load:g} is not "
                                 "allowed: it pushes toward +z and no face stops the rotor "
                                 "upward (set tdb.NAME.axial = up or both)")
        if load < 0 and not down:
            raise ParameterError(f"rotor {self.name!r}: rotor.axial_load={load:g} is not "
                                 "allowed: it pushes toward -z and no face stops the rotor "
                                 "downward (set tdb.NAME.axial = down or both)")

    # --- changes ----------------------------------------------------------------------------
    def replace(self, changes: dict | None = None, **more) -> "Rotor":
        """A copy with dotted keys changed and validated: ``rotor.KEY``, ``tdb.NAME.KEY``,
        ``amb.NAME.KEY``, ``unbalance.I.KEY`` (I from 1), ``gap.NAME.KEY``."""
        changes = {**(changes or {}), **more}
        if not changes:
            return self
        base = {k: v for k, v in changes.items() if base_motion.is_key(k)}
        if base:
            pulses = self.base
            for key, value in base.items():
                try:
                    pulses = base_motion.with_key(pulses, key, value)
                except ParameterError as exc:
                    raise ParameterError(f"--set {key}={value!r}: {exc}") from None
            changed = base_motion.with_pulses(self, pulses)
            rest = {k: v for k, v in changes.items() if k not in base}
            return changed.replace(rest) if rest else changed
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
            if parts[0] in ("rotor", "thrust") and len(parts) == 2:
                data.setdefault(parts[0], {})[parts[1]] = value
            elif parts[0] in ("tdb", "amb", "linear") and len(parts) == 3:
                if parts[1] not in data[parts[0]]:
                    names = ", ".join(data[parts[0]]) or "none"
                    raise ParameterError(f"--set {key} is not allowed: rotor {self.name!r} has "
                                         f"no station [{parts[0]}.{parts[1]}] (its "
                                         f"{parts[0]} stations: {names})")
                field_name = ("amb_gap" if parts[0] == "amb" and parts[2] == AIR_GAP
                              else parts[2])
                data[parts[0]][parts[1]].pop(AIR_GAP, None)
                data[parts[0]][parts[1]][field_name] = value
            elif parts[0] == "gap" and len(parts) == 3:
                next(g for g in data["gap"] if g["name"] == parts[1])[parts[2]] = value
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
                                     "tdb.NAME.KEY, amb.NAME.KEY, unbalance.I.KEY or "
                                     "gap.NAME.KEY")
        return Rotor.from_dict(data, name=self.name, source=self.source)

    def to_dict(self) -> dict:
        """The rotor as the tables of its file (a deep copy)."""
        base = {"base": base_motion.to_table(self.base)} if self.base else {}
        if self.is_paper:
            return {"rotor": {"kind": "paper", **copy.deepcopy(self.values)}, **base}
        head = {"kind": self.kind, "description": self.description}
        if self.kind == "modal":
            head["matrices"] = self.matrices.path or self.matrices_file
            head["matrices_sha256"] = self.matrices.sha256
        if self.orientation != "horizontal":
            head["orientation"] = self.orientation
        data = {"rotor": {**head, **copy.deepcopy(self.values)},
                "unbalance": [dict(u) for u in self.unbalances],
                "tdb": copy.deepcopy(self.tdb), "amb": copy.deepcopy(self.amb)}
        if self.linear:
            data["linear"] = copy.deepcopy(self.linear)
        if self.gaps:
            data["gap"] = [dict(g) for g in self.gaps]
        if self.thrust:
            data["thrust"] = dict(self.thrust)
        data.update(base)
        if self.provenance:
            data["provenance"] = dict(self.provenance)
        return data

    def to_toml(self, matrices_file: str | None = None) -> str:
        """The rotor file's text, with units as comments; a modal rotor's names its ``.npz``
        as ``matrices_file`` (default: as it was read)."""
        data = self.to_dict()
        lines = [f"# rotordrop rotor {self.name!r} (SI units)", "[rotor]"]
        if self.kind == "modal":
            data["rotor"]["matrices"] = matrices_file or Path(self.matrices_file).name
        keys = ROTOR_KEYS.get(self.kind, {})
        for key, value in data["rotor"].items():
            unit = keys.get(key, ("",))[0] if not self.is_paper else (
                FIELDS[key].metadata["unit"] if key in FIELDS else "")
            lines.append(f"{key} = {_toml_value(value)}" + (f"  # {unit}" if unit else ""))
        for u in data.get("unbalance", []):
            lines += ["", "[[unbalance]]"] + [
                f"{k} = {_toml_value(v)}  # {(GEOMETRY_KEYS if k == 'node' else UNBALANCE_KEYS)[k][0]}"
                for k, v in u.items()]
        if data.get("thrust"):
            lines += ["", "[thrust]"] + [f"{k} = {_toml_value(v)}  # {THRUST_KEYS[k][0]}"
                                         for k, v in data["thrust"].items()]
        for g in data.get("gap", []):
            lines += ["", "[[gap]]"] + [
                f"{k} = {_toml_value(v)}" + (f"  # {(GEOMETRY_KEYS.get(k) or GAP_KEYS[k])[0]}"
                                             if k != "name" else "") for k, v in g.items()]
        for table in ("tdb", "amb", "linear"):
            for station, entry in data.get(table, {}).items():
                lines += ["", f"[{table}.{station}]"]
                for key, value in entry.items():
                    unit = (GEOMETRY_KEYS[key][0] if key in GEOMETRY_KEYS
                            else "rad/s" if key == "speeds"
                            else LINEAR_COEFFICIENTS[key] if key in LINEAR_COEFFICIENTS
                            else FIELDS[key].metadata["unit"])
                    lines.append(f"{key} = {_toml_value(value)}" + (f"  # {unit}" if unit
                                                                     else ""))
        if data.get("provenance"):
            lines += ["", "[provenance]"] + [f"{k} = {_toml_value(v)}"
                                             for k, v in data["provenance"].items()]
        return "\n".join(lines) + "\n"

    def save(self, path) -> Path:
        """Write the rotor file (TOML) at ``path``; a modal rotor's matrices go beside it as
        ``STEM.npz``. OutputError if they cannot be written."""
        from ..errors import OutputError
        from ..io import write_text_atomic
        path = Path(path)
        if path.suffix != ".toml":
            path = path.with_suffix(".toml")
        if self.kind == "modal":
            self.matrices.save(path.with_suffix(".npz"))
        try:
            write_text_atomic(path, self.to_toml(path.with_suffix(".npz").name))
        except OSError as exc:
            raise OutputError(f"cannot write the rotor file {str(path)!r}: "
                              f"{exc.strerror}") from None
        return path


def _tables(where: str, entries, table: str, allowed: tuple):
    """Each table of a rotor file's ``[[table]]`` array as (where it is, its keys), each
    table's keys among ``allowed``."""
    if isinstance(entries, dict):
        entries = [entries]
    if not isinstance(entries, list):
        raise ParameterError(f"{where}[[{table}]] is not allowed as {entries!r}: give tables of "
                             + ", ".join(allowed))
    for i, entry in enumerate(entries, 1):
        at = f"{where}[[{table}]] {i}: "
        if not isinstance(entry, dict):
            raise ParameterError(f"{at}give a table of {', '.join(allowed)}")
        for key in entry:
            if key not in allowed:
                raise ParameterError(f"{at}key {key!r} is not allowed: the keys are "
                                     f"{', '.join(allowed)}{_near(key, allowed)}")
        yield at, entry


def _thrust_entry(where: str, entry) -> dict:
    """The ``[thrust]`` table checked: P_z, D_z and capacity_z, all given ({} without it)."""
    if entry is None:
        return {}
    if not isinstance(entry, dict):
        raise ParameterError(f"{where}[thrust] is not allowed as {entry!r}: give a table of "
                             + ", ".join(THRUST_KEYS))
    for key in entry:
        if key not in THRUST_KEYS:
            raise ParameterError(f"{where}[thrust] key {key!r} is not allowed: the keys are "
                                 f"{', '.join(THRUST_KEYS)}{_near(key, THRUST_KEYS)}")
    out = {}
    for key, (unit, meaning, allowed) in THRUST_KEYS.items():
        if key not in entry:
            raise ParameterError(f"{where}[thrust] {key} is missing: give {meaning} in {unit}")
        out[key] = _number(f"{where}[thrust] ", key, entry[key], allowed, unit)
    return out


def _gap_entries(where: str, entries, position: str, nodes: int) -> tuple:
    """The ``[[gap]]`` tables checked: each a name (unique, a station name's form), its
    ``position`` (``z`` in m, or a modal rotor's ``node``) and a clearance > 0 (m)."""
    out = []
    allowed = ("name", position, "clearance")
    for at, entry in _tables(where, entries, "gap", allowed):
        for key in allowed:
            if key not in entry:
                what = {"name": "give the gap's name (a seal, an impeller)",
                        "node": "give the node it sits at",
                        "z": "give its position along the spin axis in m",
                        "clearance": "give its radial clearance in m"}[key]
                raise ParameterError(f"{at}{key} is missing: {what}")
        name = entry["name"]
        if not isinstance(name, str) or not STATION_NAME.match(name):
            raise ParameterError(f"{at}name={name!r} is not allowed: a gap's name is a letter, "
                                 "then letters, digits or _")
        if any(g["name"] == name for g in out):
            raise ParameterError(f"{at}name={name!r} is not allowed: another gap has it")
        item = {"name": name}
        if position == "node":
            item["node"] = _node(at, entry["node"], nodes)
        else:
            item["z"] = _number(at, "z", entry["z"], "finite", "m")
        item["clearance"] = _number(at, "clearance", entry["clearance"], "positive", "m")
        out.append(item)
    return tuple(out)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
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
    if rotor.kind == "modal":
        mm = rotor.matrices
        flexible = mm.frequency_hz[mm.flexible > 0.5]
        lines.append(f"    matrices         {mm.path or rotor.matrices_file}  ({mm.n} coordinates "
                     f"on {mm.nodes} nodes, z {mm.node_z[0]:g} .. {mm.node_z[-1]:g} m; SHA-256 "
                     f"{mm.sha256[:12]}...)")
        lines.append(f"    modes            2 rigid-body pairs, {len(flexible) // 2} flexible "
                     "pairs at " + ", ".join(f"{f:.4g}" for f in sorted(set(
                         np.round(flexible, 6)))) + " Hz (free-free)")
        lines.append(_key_line("J", float(mm.J), "kg m^2", "polar inertia of the spin"))
    lines.append(f"    {'orientation':<16} {rotor.orientation:>12}  {'':<10} which way it "
                 "stands (vertical: z up, gravity along -z)")
    for key, (unit, meaning, _, default) in ROTOR_KEYS[rotor.kind].items():
        source = ("" if key in rotor.values else "  (the run's value)" if isinstance(default, str)
                  else "  (default)")
        lines.append(_key_line(key, rotor.value(key, params), unit, meaning + source))
    for i, u in enumerate(rotor.unbalances, 1):
        lines.append(f"  [[unbalance]] {i}")
        for key, value in u.items():
            unit, meaning = (GEOMETRY_KEYS if key == "node" else UNBALANCE_KEYS)[key][:2]
            lines.append(_key_line(key, value, unit, meaning))
    for station, entry in rotor.linear.items():
        lines.append(f"  [linear.{station}]")
        for key, value in entry.items():
            if key in GEOMETRY_KEYS:
                lines.append(_key_line(key, value, *GEOMETRY_KEYS[key][:2]))
            elif isinstance(value, list):
                lines.append(f"    {key:<16} {len(value)} values, {min(value):.4g} .. "
                             f"{max(value):.4g} {'rad/s' if key == 'speeds' else LINEAR_COEFFICIENTS[key]}")
            else:
                lines.append(_key_line(key, value, LINEAR_COEFFICIENTS[key], "linear station"))
    if rotor.thrust:
        lines.append("  [thrust]")
        for key, value in rotor.thrust.items():
            lines.append(_key_line(key, value, *THRUST_KEYS[key][:2]))
    for g in rotor.gaps:
        lines.append(f"  [[gap]] {g['name']}  (watched without contact)")
        for key, value in g.items():
            if key != "name":
                unit, meaning = (GEOMETRY_KEYS.get(key) or GAP_KEYS[key])[:2]
                lines.append(_key_line(key, value, unit, meaning))
    for table, keys in (("tdb", TDB_KEYS), ("amb", AMB_KEYS)):
        for station, entry in (rotor.tdb if table == "tdb" else rotor.amb).items():
            lines.append(f"  [{table}.{station}]")
            p = rotor.station_params(table, station, params)
            geometry = _geometry(table, rotor.kind)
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
    rotor), ``rotor.KEY``, ``tdb.NAME.KEY``, ``amb.NAME.KEY``, ``unbalance.I.KEY`` or
    ``gap.NAME.KEY``."""
    parts = key.split(".")
    if base_motion.is_key(key):
        return base_motion.key_kind(key, rotor.base)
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
    if parts[0] == "rotor" and len(parts) == 2 and parts[1] == "orientation":
        return "choice"
    if parts[0] == "thrust" and len(parts) == 2:
        if parts[1] not in THRUST_KEYS:
            raise ParameterError(f"key {key!r} is not allowed: the thrust AMB's keys are "
                                 f"{', '.join(THRUST_KEYS)}{_near(parts[1], THRUST_KEYS)}")
        return THRUST_KEYS[parts[1]][2]
    if parts[0] == "rotor" and len(parts) == 2:
        keys = ROTOR_KEYS[rotor.kind]
        if parts[1] not in keys:
            raise ParameterError(f"key {key!r} is not allowed: the rotor keys are "
                                 f"{', '.join(keys)}{_near(parts[1], keys)}")
        return keys[parts[1]][2]
    if parts[0] in ("tdb", "amb", "linear") and len(parts) == 3:
        stations = {"tdb": rotor.tdb, "amb": rotor.amb, "linear": rotor.linear}[parts[0]]
        if parts[1] not in stations:
            raise ParameterError(f"key {key!r} is not allowed: rotor {rotor.name!r} has no "
                                 f"station [{parts[0]}.{parts[1]}] (its {parts[0]} stations: "
                                 f"{', '.join(stations) or 'none'})")
        geometry = _geometry(parts[0], rotor.kind)
        keys = {"tdb": TDB_KEYS, "amb": AMB_KEYS, "linear": LINEAR_COEFFICIENTS}[parts[0]]
        if parts[2] in geometry:
            return GEOMETRY_KEYS[parts[2]][2]
        if parts[0] == "linear" and parts[2] in keys:
            return "finite"
        if parts[0] == "amb" and parts[2] == AIR_GAP:
            return FIELDS["amb_gap"].metadata["kind"]
        if parts[2] in keys:
            return FIELDS[parts[2]].metadata["kind"]
        allowed = list(geometry) + list(keys)
        raise ParameterError(f"key {key!r} is not allowed: a [{parts[0]}] station's keys are "
                             f"{', '.join(allowed)}{_near(parts[2], allowed)}")
    if parts[0] == "unbalance" and len(parts) == 3:
        position = "node" if rotor.kind == "modal" else "z"
        if parts[2] not in ("me", position, "phase"):
            raise ParameterError(f"key {key!r} is not allowed: an unbalance's keys are me, "
                                 f"{position}, phase")
        if parts[2] == "node":
            return "node"
        if not parts[1].isdigit() or not 1 <= int(parts[1]) <= len(rotor.unbalances):
            raise ParameterError(f"key {key!r} is not allowed: rotor {rotor.name!r} has "
                                 f"{len(rotor.unbalances)} unbalances, numbered from 1")
        return UNBALANCE_KEYS[parts[2]][2]
    if parts[0] == "gap" and len(parts) == 3:
        names = [g["name"] for g in rotor.gaps]
        if parts[1] not in names:
            raise ParameterError(f"key {key!r} is not allowed: rotor {rotor.name!r} has no gap "
                                 f"{parts[1]!r} (its gaps: {', '.join(names) or 'none'})")
        position = "node" if rotor.kind == "modal" else "z"
        if parts[2] not in (position, "clearance"):
            raise ParameterError(f"key {key!r} is not allowed: a gap's keys are {position}, "
                                 "clearance")
        return "node" if parts[2] == "node" else GEOMETRY_KEYS["z"][2] if parts[2] == "z" \
            else GAP_KEYS["clearance"][2]
    raise ParameterError(f"key {key!r} is not allowed: give a parameter key, rotor.KEY, "
                         "tdb.NAME.KEY, amb.NAME.KEY, linear.NAME.KEY, unbalance.I.KEY or "
                         "gap.NAME.KEY")
