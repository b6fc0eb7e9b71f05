"""Model parameters: Table 1 of docs/model.md as a frozen dataclass, with units, validation and TOML.

Every key is spelt as in docs/model.md. ``Params()`` is Table 1; ``Params().replace(Kc=1e9)`` or
:func:`parse_assignment` change single keys; :func:`load_toml` and :meth:`Params.save_toml`
read and write flat TOML files (``key = value``, one a line). :func:`prepare` turns a validated
``Params`` and a control law into the float array that the kernels read.

Every problem is raised as :class:`ParameterError`, whose message is one line that names the
parameter, the value given and what is allowed.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import kernels as K
from .bearings.ballset import BALL_KEYS
from .errors import ParameterError
from .io import read_toml, write_text_atomic
from .materials import STEEL
from .stations import bushing
from .thermal import hertz_constant


def _p(default, unit, meaning, kind="positive", choices=None):
    return field(default=default, metadata={"unit": unit, "meaning": meaning, "kind": kind,
                                            "choices": choices})


FRICTION_LAWS = ("coulomb", "stribeck")
CONTACT_LAWS = ("linear", "hunt_crossley")
CONTACT_FORCES = ("clipped", "literal")
LOAD_TORQUES = ("opposing", "constant")
UNBALANCE_FORMS = ("paper", "coupled")
JOURNAL_GRAVITY = ("Ms", "Md")
CONTROLS = ("none", "velocity", "whirl", "pd")
# the kernel's law codes by name: off during an outage, then one of CONTROLS
LAW_NAMES = {K.LAW_OFF: "off", **{i: c for i, c in enumerate(CONTROLS)}}
ACTUATORS = ("ideal", "magnetic")
THERMAL = ("off", "on")
HEAT_PARTITIONS = ("blok", "fixed")
# which way a touch-down bearing's faces stop the rotor (docs/model.md, "The axial direction")
AXIAL_FACES = ("none", "down", "up", "both")
BEARING_MODELS = ("lumped", "balls", "bushing")


@dataclass(frozen=True)
class Params:
    """Parameters of the rotor-drop model (SI units); the defaults are Table 1 of docs/model.md.

    The metadata of each field gives its ``unit``, ``meaning`` and allowed ``kind``; see
    :func:`describe`.
    """

    Md: float = _p(4.0, "kg", "disk mass")
    Ms: float = _p(1.6, "kg", "journal (shaft) mass lumped at the bearing")
    Mb: float = _p(0.4, "kg", "touch-down bearing inner ring mass")
    Mh: float = _p(1.0, "kg", "outer ring / housing mass")
    Jd: float = _p(0.0023, "kg m^2", "disk polar inertia")
    Js: float = _p(0.0012, "kg m^2", "journal polar inertia")
    Jb: float = _p(0.0001, "kg m^2", "inner ring polar inertia")
    Ks: float = _p(2e6, "N/m", "shaft stiffness, disk to journal")
    Kb: float = _p(3e6, "N/m", "inner-to-outer ring stiffness")
    Kc: float = _p(5e8, "N/m", "contact stiffness (linear contact law)")
    Khx: float = _p(1e9, "N/m", "housing support stiffness, X (vertical)")
    Khy: float = _p(1e9, "N/m", "housing support stiffness, Y (horizontal)")
    Ks_psi: float = _p(17700.0, "N m/rad", "shaft torsional stiffness")
    Cs_psi: float = _p(0.0002, "N m s/rad", "shaft torsional damping", "nonnegative")
    Cd_psi: float = _p(0.0002, "N m s/rad", "disk torsional damping (to ground)", "nonnegative")
    Cb_psi: float = _p(0.002, "N m s/rad", "inner ring rotational damping (D5)", "nonnegative")
    Cs: float = _p(150.0, "N s/m", "shaft damping, disk to journal", "nonnegative")
    Cb: float = _p(90.0, "N s/m", "ring-to-ring damping", "nonnegative")
    Cc: float = _p(2000.0, "N s/m", "contact damping (linear contact law)", "nonnegative")
    Cd: float = _p(1.0, "N s/m", "disk damping (to ground)", "nonnegative")
    Chx: float = _p(2.0, "N s/m", "housing support damping, X", "nonnegative")
    Chy: float = _p(2.0, "N s/m", "housing support damping, Y", "nonnegative")
    ed: float = _p(3e-5, "m", "disk eccentricity (unbalance)", "nonnegative")
    Rs: float = _p(0.0148, "m", "journal radius")
    Rb: float = _p(0.015, "m", "inner ring bore radius")
    Rm: float = _p(0.02175, "m", "inner ring pitch radius (rolling friction arm)")
    g: float = _p(9.81, "m/s^2", "gravity, along +X", "nonnegative")
    Td: float = _p(0.2, "N m", "torque required by the disk (D4)", "nonnegative")
    N0: float = _p(2.0, "N", "bearing preload", "nonnegative")
    mu_d: float = _p(0.3, "1", "dynamic sliding friction coefficient", "nonnegative")
    mu_s: float = _p(0.5, "1", "static sliding friction coefficient (>= mu_d)", "nonnegative")
    mu_psi: float = _p(0.03, "1", "rolling friction coefficient", "nonnegative")
    psi0: float = _p(0.0, "rad", "initial unbalance phase", "finite")
    omega0: float = _p(1000.0, "rad/s", "spin at the drop", "nonnegative")
    v_eps: float = _p(1e-3, "m/s", "regularisation speed of friction and control signs (D3, D6)")
    w_eps: float = _p(1.0, "rad/s", "regularisation spin of rolling and load torque signs (D6)")
    v_stribeck: float = _p(0.05, "m/s", "Stribeck speed (friction_law = stribeck)")
    Kc_hc: float = _p(5e11, "N/m^1.5", "contact stiffness (hunt_crossley contact law)")
    alpha_hc: float = _p(0.2, "s/m", "Hunt-Crossley damping factor", "nonnegative")
    x0: float = _p(0.0, "m", "initial rotor offset, X (disk and journal)", "finite")
    y0: float = _p(0.0, "m", "initial rotor offset, Y (disk and journal)", "finite")
    vx0: float = _p(0.0, "m/s", "initial rotor velocity, X", "finite")
    vy0: float = _p(0.0, "m/s", "initial rotor velocity, Y", "finite")
    contact_force: str = _p("clipped", "", "D2: N clipped at 0, or the paper's literal law",
                            "choice", CONTACT_FORCES)
    load_torque: str = _p("opposing", "", "D4: load torque opposes the spin, or constant +Td",
                          "choice", LOAD_TORQUES)
    unbalance: str = _p("paper", "", "D8: the paper's one-way unbalance terms, or fully coupled",
                        "choice", UNBALANCE_FORMS)
    journal_gravity: str = _p("Ms", "", "D1: mass whose weight acts on the journal",
                              "choice", JOURNAL_GRAVITY)
    ring_gravity: bool = _p(False, "", "D7: gravity on inner ring and housing", "bool")
    friction_law: str = _p("coulomb", "", "D3: regularised Coulomb, or Stribeck", "choice",
                           FRICTION_LAWS)
    contact_law: str = _p("linear", "", "linear Kc, Cc, or Hunt-Crossley with exponent 3/2",
                          "choice", CONTACT_LAWS)
    actuator: str = _p("ideal", "", "the AMB delivers the commanded force (ideal), or what its "
                       "magnets give at that position and current (magnetic, eq. 14)", "choice",
                       ACTUATORS)
    amb_capacity: float = _p(72.0, "N", "F_sat: one magnet's saturated pull (2.25 cm^2 x "
                             "32 N/cm^2)")
    amb_gap: float = _p(4e-4, "m", "s0: nominal air gap of the magnets (D9: twice the TDB "
                        "clearance)")
    amb_i0: float = _p(1.0, "A", "bias current; the control current is limited to |i| <= i0")
    amb_bandwidth_hz: float = _p(1000.0, "Hz", "B: bandwidth of the first-order current loop "
                                 "(D10)")
    pd_P: float = _p(5e5, "N/m", "proportional gain of the pd law (D11)", "nonnegative")
    pd_D: float = _p(1500.0, "N s/m", "derivative gain of the pd law (D11)", "nonnegative")
    amb_off_s: float = _p(0.0, "s", "outage: the AMB gives no force before this time",
                          "nonnegative")
    switch_hold_s: float = _p(0.05, "s", "--switch-at auto: how long the journal must stay in "
                              "the lower half before the second law takes over")
    # heat and life (docs/model.md, "Heat and life"); the bearing's defaults: a 6006 deep-groove
    # ball bearing, the 30 mm bore that Table 1's Rb and Rm describe
    thermal: str = _p("off", "", "heat and life: temperatures without feedback (off), or the "
                      "clearance and preload they give fed back into the contact (on)",
                      "choice", THERMAL)
    bearing: str = _p("", "", "the touch-down bearing by name or bearing file (rotordrop bearing "
                      "show): fills Rb, Rm, Mb, Jb, bearing_C, bearing_C0, bearing_width and the "
                      "ball set's Z, Dw, dm, alpha0, fi, fo, Pd from its geometry, each unless "
                      "given beside it; empty: none", "text")
    bearing_model: str = _p("lumped", "", "the touch-down bearing between inner ring and housing: "
                            "the lumped ring on Kb, its ball set (balls), or a bushing that does "
                            "not turn, on the ring's mount (bushing; Jb, mu_psi, N0, Cb_psi and "
                            "Rm have no meaning there)", "choice", BEARING_MODELS)
    Z: float = _p(0.0, "1", "balls of the ball set (bearing_model = balls; 0: not given)",
                  "nonnegative")
    Dw: float = _p(0.0, "m", "ball diameter (0: not given)", "nonnegative")
    dm: float = _p(0.0, "m", "pitch diameter of the ball set (0: not given)", "nonnegative")
    alpha0: float = _p(0.0, "rad", "nominal contact angle of the ball set", "nonnegative")
    fi: float = _p(0.0, "1", "inner groove radius over Dw, > 0.5 (0: not given)", "nonnegative")
    fo: float = _p(0.0, "1", "outer groove radius over Dw, > 0.5 (0: not given)", "nonnegative")
    Pd: float = _p(0.0, "m", "diametral clearance of the ball set", "nonnegative")
    theta_c0: float = _p(0.0, "rad", "the cage's angle at the drop (a ball at theta_c0 from +X)",
                         "finite")
    # a touch-down bearing's faces (docs/model.md, "The axial direction and vertical rotors";
    # a rotor beyond the paper's, the structure engine; defaults chosen here, not from a source)
    axial: str = _p("none", "", "which way the station's faces stop the rotor: none, down "
                    "(motion toward -z), up (toward +z), both (a duplex pair)", "choice",
                    AXIAL_FACES)
    c_axial: float = _p(2.5e-4, "m", "axial clearance of each face")
    Kc_axial: float = _p(1e9, "N/m", "the face contact's stiffness")
    Cc_axial: float = _p(2000.0, "N s/m", "the face contact's damping", "nonnegative")
    R_face: float = _p(0.0, "m", "the face's mean radius (0: (Rb + Rm) / 2)", "nonnegative")
    Kb_axial: float = _p(5e7, "N/m", "the inner ring's axial support stiffness to the housing")
    Cb_axial: float = _p(200.0, "N s/m", "the inner ring's axial support damping",
                         "nonnegative")
    # a bushing's wear (bearing_model = bushing; docs/model.md; defaults chosen here, not from a
    # source)
    k_wear: float = _p(1e-4, "1", "bushing: Archard's wear coefficient (default chosen here)")
    H_bushing: float = _p(1e9, "Pa", "bushing: the hardness of its bore (default chosen here)")
    L_bushing: float = _p(0.015, "m", "bushing: the length of its bore (default chosen here)")
    wear_limit: float = _p(5e-5, "m", "bushing: the bore's wear depth it may take (default: a "
                           "quarter of Table 1's clearance)")
    bearing_C: float = _p(13800.0, "N", "basic dynamic load rating C of the touch-down bearing "
                          "(ISO 281; 6006)")
    bearing_C0: float = _p(8300.0, "N", "basic static load rating C0 (ISO 76; 6006)")
    bearing_width: float = _p(0.013, "m", "width of the bearing and of the journal's contact")
    E_contact: float = _p(STEEL.E, "Pa", "Young's modulus of journal and ring (steel)")
    nu_contact: float = _p(STEEL.nu, "1", "Poisson's ratio of journal and ring (< 0.5)")
    k_thermal: float = _p(STEEL.k, "W/(m K)", "thermal conductivity of journal and ring (steel)")
    rho_steel: float = _p(STEEL.density, "kg/m^3", "density of journal and ring (the diffusivity)")
    c_steel: float = _p(STEEL.c, "J/(kg K)", "specific heat of journal, rings and housing")
    alpha_thermal: float = _p(STEEL.alpha, "1/K", "thermal expansion coefficient of journal and "
                              "rings", "nonnegative")
    sleeve_depth: float = _p(0.002, "m", "depth of the journal's surface sleeve that heats as "
                             "one body (its capacity: rho c 2 pi Rs w depth)")
    G_journal: float = _p(7.5, "W/K", "conductance from the journal's sleeve into the shaft "
                          "(taken as the ambient)", "nonnegative")
    G_rings: float = _p(0.5, "W/K", "conductance from the inner to the outer ring through the "
                        "balls", "nonnegative")
    G_housing: float = _p(2.0, "W/K", "conductance from the outer ring and housing to the "
                          "ambient (a vacuum housing: far less)", "nonnegative")
    T_ambient: float = _p(293.15, "K", "ambient and starting temperature")
    heat_partition: str = _p("blok", "", "D19: the sliding heat's split: Blok's partition, or "
                             "journal_heat_share", "choice", HEAT_PARTITIONS)
    journal_heat_share: float = _p(0.5, "1", "the journal's share of the sliding heat with "
                                   "heat_partition = fixed (0 .. 1)", "nonnegative")

    def __post_init__(self):
        validate(self)

    # --- convenience ----------------------------------------------------------------------------
    @property
    def clearance(self) -> float:
        """Radial clearance c = Rb - Rs (m)."""
        return self.Rb - self.Rs

    def replace(self, **changes) -> "Params":
        """A copy with ``changes`` applied and validated (a ``bearing`` among them fills the
        keys it gives that are not among them: :func:`with_bearing`)."""
        for key in changes:
            _check_key(key)
        bushing.refuse_ring_keys({"bearing_model": self.bearing_model, **changes})
        return validate(dataclasses.replace(self, **with_bearing(changes, self)))

    def to_dict(self) -> dict:
        """Every key and its value, in Table 1 order."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def save_toml(self, path) -> None:
        """Write every key as flat TOML (atomically: a temporary file, then a rename)."""
        write_text_atomic(path, to_toml(self))


FIELDS = {f.name: f for f in dataclasses.fields(Params)}
# the keys of the paper's Table 1 (the fields from Md to omega0)
TABLE1_KEYS = tuple(list(FIELDS)[:list(FIELDS).index("omega0") + 1])


def describe() -> list[dict]:
    """One dict a key: name, default, unit, meaning, allowed kind and choices."""
    return [{"key": f.name, "default": f.default, "unit": f.metadata["unit"],
             "meaning": f.metadata["meaning"], "kind": f.metadata["kind"],
             "choices": f.metadata["choices"]} for f in FIELDS.values()]


def _check_key(key: str) -> None:
    if key not in FIELDS:
        near = difflib.get_close_matches(key, list(FIELDS), n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else "; see `rotordrop params` for the keys"
        raise ParameterError(f"unknown parameter '{key}'{hint}")


# what a named bearing fills (rotordrop.bearings): the lumped ring's radii, mass and inertia
# and the bearing's ratings and width, from its geometry
BEARING_KEYS = ("Rb", "Rm", "Mb", "Jb", "bearing_C", "bearing_C0", "bearing_width", *BALL_KEYS)


def bearing_values(name: str, rs: float) -> dict:
    """The keys of :data:`BEARING_KEYS` of the bearing ``name`` (a shipped one or a bearing
    file), checked against the journal of radius ``rs`` (m) that its bore must take."""
    from .bearings.catalogue import bearing_keys, journal_misfit, load_bearing
    try:
        ballset, _ = load_bearing(name)
    except ParameterError as exc:
        raise ParameterError(f"parameter bearing={name!r} is not allowed: {exc}") from None
    if not (ballset.d > 0.0 and ballset.B > 0.0):
        raise ParameterError(f"parameter bearing={name!r} is not allowed: it gives no bore d "
                             "and width B, which the ring's radii, mass and inertia need")
    reason = journal_misfit(ballset, rs)
    if reason:
        raise ParameterError(f"parameter bearing={name!r} is not allowed: {reason} (give the "
                             "journal's Rs, or a bearing whose bore takes it)")
    return bearing_keys(ballset)


def ball_set(p: "Params"):
    """The ball set of ``p`` (rotordrop.bearings.ballset.BallSet; bearing_model = balls), its
    geometry checked: one line naming the key otherwise."""
    from .bearings.ballset import BallSet
    if not (p.Z > 0 and p.Dw > 0 and p.dm > 0 and p.fi > 0 and p.fo > 0):
        missing = next(k for k in ("Z", "Dw", "dm", "fi", "fo") if not getattr(p, k) > 0)
        raise ParameterError(f"parameter {missing}={getattr(p, missing)!r} is not allowed with "
                             "bearing_model = balls: the ball set has no default geometry; give "
                             "a bearing (a shipped name or file) or Z, Dw, dm, fi, fo")
    if p.Z != int(p.Z):
        raise ParameterError(f"parameter Z={p.Z!r} is not allowed: a whole number of balls >= 3")
    return BallSet(Z=int(p.Z), Dw=p.Dw, dm=p.dm, alpha0=p.alpha0, fi=p.fi, fo=p.fo, Pd=p.Pd,
                   E_contact=p.E_contact, nu_contact=p.nu_contact)


def with_bearing(changes: dict, base: "Params") -> dict:
    """``changes`` with the keys that a non-empty ``bearing`` among them fills, each unless
    ``changes`` gives it (the journal: ``changes``' Rs, else ``base``'s)."""
    name = changes.get("bearing")
    if not name:
        return changes
    filled = bearing_values(name, changes.get("Rs", base.Rs))
    return {**{k: v for k, v in filled.items() if k not in changes}, **changes}


def _coerce(key: str, value):
    """Convert ``value`` (a TOML value or a command-line string) to the type of ``key``."""
    meta = FIELDS[key].metadata
    kind = meta["kind"]
    if kind == "text":
        if isinstance(value, str):
            return value.strip()
        raise ParameterError(f"parameter {key}={value!r} is not allowed: give a name (text)")
    if kind == "choice":
        if isinstance(value, str) and value in meta["choices"]:
            return value
        raise ParameterError(f"parameter {key}={value!r} is not allowed: choose one of "
                             + ", ".join(meta["choices"]))
    if kind == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0"):
            return value.strip().lower() in ("true", "1")
        raise ParameterError(f"parameter {key}={value!r} is not allowed: give true or false")
    if isinstance(value, bool):
        raise ParameterError(f"parameter {key}={value!r} is not allowed: give a number "
                             f"in {meta['unit'] or 'SI units'}")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    raise ParameterError(f"parameter {key}={value!r} is not allowed: give a number "
                         f"in {meta['unit'] or 'SI units'}")


def validate(p: Params) -> Params:
    """Check every value of ``p``; return it unchanged or raise ParameterError."""
    for key, f in FIELDS.items():
        value = getattr(p, key)
        kind = f.metadata["kind"]
        if kind == "choice":
            if value not in f.metadata["choices"]:
                raise ParameterError(f"parameter {key}={value!r} is not allowed: choose one of "
                                     + ", ".join(f.metadata["choices"]))
            continue
        if kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(f"parameter {key}={value!r} is not allowed: give true "
                                     "or false")
            continue
        if kind == "text":
            if not isinstance(value, str):
                raise ParameterError(f"parameter {key}={value!r} is not allowed: give a name "
                                     "(text)")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating,
                                                             np.integer)):
            raise ParameterError(f"parameter {key}={value!r} is not allowed: give a number")
        unit = f.metadata["unit"]
        if not math.isfinite(value):
            raise ParameterError(f"parameter {key}={value} is not allowed: give a finite number"
                                 f" ({unit})")
        if kind == "positive" and not value > 0:
            raise ParameterError(f"parameter {key}={value} is not allowed: it must be > 0"
                                 f" ({unit})")
        if kind == "nonnegative" and not value >= 0:
            raise ParameterError(f"parameter {key}={value} is not allowed: it must be >= 0"
                                 f" ({unit})")
    if not p.Rs < p.Rb:
        raise ParameterError(f"parameter Rs={p.Rs} is not allowed: the journal radius must be "
                             f"smaller than the ring bore radius Rb={p.Rb}")
    if p.mu_s < p.mu_d:
        raise ParameterError(f"parameter mu_s={p.mu_s} is not allowed: static friction must be "
                             f">= dynamic friction mu_d={p.mu_d}")
    if not p.amb_gap > p.clearance * (1 + 1e-9):  # Rb - Rs is rounded: equal is not allowed
        raise ParameterError(f"parameter amb_gap={p.amb_gap} is not allowed: the air gap must "
                             f"exceed the touch-down clearance {p.clearance:g} m, or the "
                             "journal reaches the poles first")
    if not p.nu_contact < 0.5:
        raise ParameterError(f"parameter nu_contact={p.nu_contact} is not allowed: Poisson's "
                             "ratio must be < 0.5")
    if not p.journal_heat_share <= 1.0:
        raise ParameterError(f"parameter journal_heat_share={p.journal_heat_share} is not "
                             "allowed: a share lies in 0 .. 1")
    if p.bearing_model == "balls":
        ball_set(p)
    if bushing.is_bushing(p) and p.axial != "none" and p.R_face == 0.0:
        raise ParameterError(f"parameter R_face={p.R_face} is not allowed with bearing_model="
                             "'bushing' and faces: give the thrust collar's mean radius in m "
                             "(a bushing has no Rm to take it from)")
    if math.hypot(p.x0, p.y0) >= p.clearance:
        raise ParameterError(f"parameter x0, y0=({p.x0}, {p.y0}) is not allowed: the initial "
                             f"offset must lie inside the clearance {p.clearance:g} m")
    return p


def from_mapping(mapping: dict, base: Params | None = None) -> Params:
    """``base`` (default Table 1) with the keys of ``mapping`` replaced, validated."""
    base = Params() if base is None else base
    bushing.refuse_ring_keys({"bearing_model": base.bearing_model, **mapping})
    changes = {}
    for key, value in mapping.items():
        _check_key(key)
        changes[key] = _coerce(key, value)
    return validate(dataclasses.replace(base, **with_bearing(changes, base)))


def parse_assignment(text: str) -> tuple[str, object]:
    """Split ``KEY=VALUE`` (from ``--set``) into the key and its converted value."""
    if "=" not in text:
        raise ParameterError(f"--set {text!r} is not allowed: write KEY=VALUE, e.g. --set Kc=1e9")
    key, value = text.split("=", 1)
    key = key.strip()
    _check_key(key)
    return key, _coerce(key, value.strip())


def load_toml(path, base: Params | None = None) -> Params:
    """Read a flat TOML file of parameter keys (a ``[params]`` table is also accepted)."""
    path = Path(path)
    data = read_toml(path, "--params")
    if set(data) == {"params"} and isinstance(data["params"], dict):
        data = data["params"]
    for key, value in data.items():
        if isinstance(value, dict):
            raise ParameterError(f"--params {str(path)!r}: table [{key}] is not allowed: "
                                 "give flat KEY = VALUE lines")
    return from_mapping(data, base)


def to_toml(p: Params) -> str:
    """Flat TOML text of every key of ``p`` with its unit and meaning as a comment."""
    lines = ["# rotordrop parameters (SI units); keys as in docs/model.md"]
    for key, f in FIELDS.items():
        value = getattr(p, key)
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, str):
            text = f'"{value}"'
        else:
            text = repr(float(value))
        unit = f.metadata["unit"]
        lines.append(f"{key} = {text}  # {f.metadata['meaning']}" + (f" [{unit}]" if unit else ""))
    return "\n".join(lines) + "\n"


def prepare(p: Params, control: str = "none", force: float = 0.0, then: str | None = None,
            switch_auto: bool = False) -> np.ndarray:
    """The prepared parameter array ``q`` (shape (NQP,)) that the kernels read: ``control``
    is the first law, ``then`` the second (default: the first), switched at a time the caller
    keeps (``kernels.M_SWITCH_T``) or, with ``switch_auto``, by the kernel's criterion."""
    q = np.zeros(K.NQP)
    amb_k = p.amb_capacity * p.amb_gap ** 2 / (4.0 * p.amb_i0 ** 2)
    values = {
        K.Q_MB: p.Mb, K.Q_MH: p.Mh, K.Q_JB: p.Jb, K.Q_KB: p.Kb, K.Q_KC: p.Kc, K.Q_KHX: p.Khx,
        K.Q_KHY: p.Khy, K.Q_CBPSI: p.Cb_psi, K.Q_CB: p.Cb, K.Q_CC: p.Cc, K.Q_CHX: p.Chx,
        K.Q_CHY: p.Chy, K.Q_RS: p.Rs, K.Q_RB: p.Rb, K.Q_RM: p.Rm,
        K.Q_G: p.g, K.Q_TD: p.Td, K.Q_N0: p.N0, K.Q_MUD: p.mu_d, K.Q_MUS: p.mu_s,
        K.Q_MUPSI: p.mu_psi, K.Q_VEPS: p.v_eps, K.Q_WEPS: p.w_eps,
        K.Q_VSTRIBECK: p.v_stribeck, K.Q_KCHC: p.Kc_hc, K.Q_ALPHAHC: p.alpha_hc,
        K.Q_CLEARANCE: p.clearance,
        # the whirl law's unit vector (-Ys, Xs)/rho is regularised at 1/1000 of the clearance
        K.Q_RHOEPS: 1e-3 * p.clearance,
        K.Q_IMB: 1.0 / p.Mb, K.Q_IMH: 1.0 / p.Mh, K.Q_IJB: 1.0 / p.Jb,
        K.Q_CLIP: 1.0 if p.contact_force == "clipped" else 0.0,
        K.Q_LOADCONST: 1.0 if p.load_torque == "constant" else 0.0,
        K.Q_COUPLED: 1.0 if p.unbalance == "coupled" else 0.0,
        K.Q_FRICTION: float(FRICTION_LAWS.index(p.friction_law)),
        K.Q_CONTACTLAW: float(CONTACT_LAWS.index(p.contact_law)),
        K.Q_RINGGRAVITY: 1.0 if p.ring_gravity else 0.0,
        K.Q_CONTROL: float(CONTROLS.index(control)),
        K.Q_FM: float(force),
        K.Q_ACTUATOR: float(ACTUATORS.index(p.actuator)),
        K.Q_AMB_FSAT: p.amb_capacity, K.Q_AMB_GAP: p.amb_gap, K.Q_AMB_I0: p.amb_i0,
        K.Q_AMB_K: amb_k,
        # eq. 15 at x = 0, i = 0: k_i = 4 k i0 / s0^2 = F_sat / i0, k_s = 4 k i0^2 / s0^3
        K.Q_AMB_KI: p.amb_capacity / p.amb_i0, K.Q_AMB_KS: p.amb_capacity / p.amb_gap,
        K.Q_AMB_RATE: 2.0 * math.pi * p.amb_bandwidth_hz,
        K.Q_PD_P: p.pd_P, K.Q_PD_D: p.pd_D, K.Q_WEIGHT: (p.Md + p.Ms) * p.g,
        K.Q_AMB_OFF: p.amb_off_s,
        K.Q_THEN: float(CONTROLS.index(control if then is None else then)),
        K.Q_SWITCH_AUTO: 1.0 if switch_auto else 0.0, K.Q_SWITCH_HOLD: p.switch_hold_s,
        # the heat and life that every step folds in (kernels.thermal.fold_heat; the
        # constants of rotordrop.thermal.heat_constants in the row's own layout)
        K.Q_HEAT_HERTZ: hertz_constant(p.Rs, p.Rb, p.bearing_width, p.E_contact, p.nu_contact),
        K.Q_HEAT_WIDTH: p.bearing_width, K.Q_HEAT_K: p.k_thermal,
        K.Q_HEAT_KAPPA: p.k_thermal / (p.rho_steel * p.c_steel),
        K.Q_HEAT_SHARE: p.journal_heat_share if p.heat_partition == "fixed" else -1.0,
        K.Q_HEAT_INV_C: 1.0 / p.bearing_C,
    }
    if p.bearing_model == "balls":  # the ball set takes the place of Kb (stations.ballset)
        balls = ball_set(p)
        values.update({K.Q_KB: 0.0, K.Q_BALLS: float(balls.Z), K.Q_BALL_KN: balls.K_ball,
                       K.Q_BALL_HALF_PD: 0.5 * balls.Pd, K.Q_BALL_CAGE: 0.5 * (1.0 - balls.gamma),
                       K.Q_BALL_THETA0: p.theta_c0,
                       K.Q_BALL_COS: math.cos(2.0 * math.pi / balls.Z),
                       K.Q_BALL_SIN: math.sin(2.0 * math.pi / balls.Z)})
    values.update({getattr(K, name): value for name, value in bushing.kernel_row(p).items()})
    for index, value in values.items():
        q[index] = value
    return q
