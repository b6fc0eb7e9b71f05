"""A rotor as the engine sees it: a linear structure (M, C, K, G, gravity) joined to stations,
built from a rotor description, and prepared into the arrays the kernels read.

:class:`Structure` holds the lateral matrices by named element (ROSS's way: each damping element
keeps its matrix, so the energy audit books what each dissipates), the spins, and the stations
with their rows B_s (the point's (X, Y) = B_s q). :func:`build` makes one for any rotor:
:func:`paper_structure` for the paper's (q = (Xd, Yd, Xs, Ys), p = (psi_d, psi_s)),
:func:`rigid_structure` for a rigid rotor on two planes (q = (X, Y, a, b), one spin).
:func:`prepare` turns a structure and the run's law into ``(model, qi)`` for
:mod:`rotordrop.kernels.structure`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import kernels as K
from ..errors import ParameterError
from ..kernels.pattern import PATTERN_KEY
from ..params import Params, prepare as prepare_row
from .description import LINEAR_COEFFICIENTS, MODAL_KEYS, Rotor
from .modal import sagged_shape
from ..stations import bushing
from .sparsity import pattern_key


@dataclass(frozen=True)
class Station:
    """One station: a touch-down bearing (``tdb``) or an AMB (``amb``) at a point of the rotor.

    ``rows`` (shape (2, n)) give the point's (X, Y) from the lateral coordinates, ``spin`` the
    index of the spin its journal turns with, ``params`` the parameters its contact, ring or
    actuator reads, ``z`` its axial position (m), ``offset`` its housing seat (m).
    """

    name: str
    kind: str
    rows: np.ndarray
    spin: int
    params: Params
    z: float = 0.0
    offset: tuple = (0.0, 0.0)


@dataclass(frozen=True)
class LinearStation:
    """A bearing or seal kept linear (``kind = "linear"``): the force ``-(K(W) d + C(W) v)`` at
    the point of ``rows`` (shape (2, n)), with ``K`` and ``C`` (shape (ns, 2, 2), N/m and
    N s/m, on (X, Y)) tabulated at the rising spin speeds ``speeds`` (shape (ns,), rad/s),
    interpolated linearly in between and held beyond the ends."""

    name: str
    rows: np.ndarray
    speeds: np.ndarray
    K: np.ndarray
    C: np.ndarray
    z: float = 0.0

    def at(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """K and C (2 x 2 each) at spin ``speed`` (rad/s), as the kernel interpolates them."""
        if len(self.speeds) == 1:
            return self.K[0], self.C[0]
        w = min(max(speed, self.speeds[0]), self.speeds[-1])
        k = int(np.clip(np.searchsorted(self.speeds, w, side="right") - 1, 0,
                        len(self.speeds) - 2))
        f = (w - self.speeds[k]) / (self.speeds[k + 1] - self.speeds[k])
        return ((1 - f) * self.K[k] + f * self.K[k + 1],
                (1 - f) * self.C[k] + f * self.C[k + 1])


@dataclass(frozen=True)
class Gap:
    """A clearance of the rotor watched without contact (``[[gap]]``: a seal, an impeller's
    eye): the point of ``rows`` (shape (2, n)) at axial position ``z`` (m), ``clearance`` (m)
    radially from ``centre`` (m, X and Y: the levitated rotor's point there)."""

    name: str
    rows: np.ndarray
    clearance: float
    z: float = 0.0
    centre: tuple = (0.0, 0.0)


@dataclass(frozen=True)
class Unbalance:
    """An unbalance ``me`` (kg m) at phase ``phase`` (rad) on spin ``spin``, at the point of
    ``rows`` (shape (2, n)), at axial position ``z`` (m)."""

    rows: np.ndarray
    spin: int
    me: float
    phase: float
    z: float = 0.0


@dataclass(frozen=True)
class Structure:
    """The engine's rotor (docs/model.md, "Rotors beyond one plane").

    Lateral: ``M``, ``K`` and ``G`` (per rad/s of the spin W, skew-symmetric), shape (n, n);
    ``damping`` a tuple of (name, matrix) whose sum is C; ``gravity`` f_g (n,). Spins: ``J``,
    ``Kp`` and ``spin_damping`` (name, matrix) tuples, shape (m, m); ``main_spin`` (W) and
    ``load_spin`` (where T_load acts) index them. ``translation`` (2, n): the coordinates that
    move every point by (1, 0) and (0, 1) m (for initial offsets); ``tilt`` (2, n) or None: the
    rows of the axis's slopes (a, b). ``linear``: the :class:`LinearStation` s (bearings and
    seals kept linear). ``gaps``: the :class:`Gap` s watched without contact (each AMB
    station's air gap is watched at its own point beside them).
    """

    name: str
    kind: str
    coordinates: tuple
    spins: tuple
    M: np.ndarray
    K: np.ndarray
    G: np.ndarray
    damping: tuple
    gravity: np.ndarray
    J: np.ndarray
    Kp: np.ndarray
    spin_damping: tuple
    main_spin: int
    load_spin: int
    Td: float
    w_eps: float
    tdb: tuple
    amb: tuple
    unbalances: tuple
    translation: np.ndarray
    tilt: np.ndarray | None
    params: Params
    omega0: float
    psi0: float
    disk_point: np.ndarray | None = None  # rows of a point shown as the disk (the paper's)
    # "rotation": (2, n), the coordinates that tilt the rotor by 1 rad about its centre of mass
    # (the modes' kinds)
    extras: dict = field(default_factory=dict)
    # the base's motion: one (axis, shape code, peak m/s^2, duration s, start s) a pulse of its
    # acceleration (rotordrop.base_motion), none when the base stands still
    base: tuple = ()
    linear: tuple = ()
    gaps: tuple = ()
    # the axial direction (a rotor with faces; None: none): see :func:`axial_of`
    axial: dict | None = None

    @property
    def n(self) -> int:
        return self.M.shape[0]

    @property
    def m(self) -> int:
        return self.J.shape[0]

    @property
    def C(self) -> np.ndarray:
        total = np.zeros_like(self.M)
        for _, matrix in self.damping:
            total = total + matrix
        return total

    @property
    def Cp(self) -> np.ndarray:
        total = np.zeros_like(self.J)
        for _, matrix in self.spin_damping:
            total = total + matrix
        return total

    def point_mobility(self, rows: np.ndarray) -> np.ndarray:
        """B M^-1 B^T (1/kg), shape (2, 2): the acceleration of the point of ``rows`` per
        newton applied there."""
        return rows @ np.linalg.solve(self.M, rows.T)

    def weight_shares(self) -> np.ndarray:
        """The static force (N, along +X) that each AMB station must carry to hold the rotor
        at rest against gravity: the rigid-body balance of forces and moments, R^T (f_g -
        sum_a B_a^T (W_a, 0)) = 0 with R the null space of K (least squares when not square)."""
        if not self.amb:
            return np.zeros(0)
        null = _null_space(self.K)
        columns = np.column_stack([s.rows[0] for s in self.amb])
        lhs = null.T @ columns
        rhs = null.T @ self.gravity
        shares, *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
        return shares


def _null_space(matrix: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """An orthonormal basis of the null space of ``matrix`` (columns); all of R^n for 0."""
    n = matrix.shape[0]
    scale = np.abs(matrix).max()
    if scale == 0.0:
        return np.eye(n)
    u, s, vt = np.linalg.svd(matrix)
    return vt[s <= tol * scale].T


def paper_structure(params: Params) -> Structure:
    """The paper's rotor as a structure with stations (docs/model.md): q = (Xd, Yd, Xs, Ys),
    p = (psi_d, psi_s); shaft Ks, Cs between disk and journal, disk damping Cd to ground;
    torsion Ks_psi, Cs_psi between the spins, Cd_psi on the disk's; the load and the unbalance
    Md ed on psi_d; a tdb and an AMB station at the journal, turning with psi_s."""
    p = params
    n = 4
    M = np.diag([p.Md, p.Md, p.Ms, p.Ms])
    shaft = np.zeros((n, n))
    for i, j in ((0, 2), (1, 3)):
        shaft[i, i] = shaft[j, j] = 1.0
        shaft[i, j] = shaft[j, i] = -1.0
    disk = np.diag([1.0, 1.0, 0.0, 0.0])
    journal_mass = p.Ms if p.journal_gravity == "Ms" else p.Md
    J = np.diag([p.Jd, p.Js])
    twist = np.array([[1.0, -1.0], [-1.0, 1.0]])
    journal = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    disk_rows = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
    return Structure(
        name="paper", kind="paper", coordinates=("Xd", "Yd", "Xs", "Ys"),
        spins=("psi_d", "psi_s"), M=M, K=p.Ks * shaft, G=np.zeros((n, n)),
        damping=(("shaft", p.Cs * shaft), ("disk", p.Cd * disk)),
        gravity=np.array([p.Md * p.g, 0.0, journal_mass * p.g, 0.0]), J=J,
        Kp=p.Ks_psi * twist,
        spin_damping=(("shaft_torsion", p.Cs_psi * twist),
                      ("disk_torsion", np.diag([p.Cd_psi, 0.0]))),
        main_spin=0, load_spin=0, Td=p.Td, w_eps=p.w_eps,
        tdb=(Station("A", "tdb", journal, 1, p),), amb=(Station("A", "amb", journal, 1, p),),
        unbalances=(Unbalance(disk_rows, 0, p.Md * p.ed, 0.0),),
        translation=np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 1.0]]), tilt=None,
        params=p, omega0=p.omega0, psi0=p.psi0, disk_point=disk_rows)


def axial_of(rotor: Rotor, params: Params, tdb: tuple, mass: float) -> dict | None:
    """The axial direction of a rotor with faces (None without): gravity along -z (``g_z``,
    m/s^2: g when vertical), ``axial_load`` (N), ``Cd_axial`` (N s/m), the rotor's ``mass``
    (kg), the thrust AMB (``P_z``, ``D_z``, ``capacity_z``; 0 without one) and each face
    station's ``faces`` entry (its index, whether down and up faces stop it, and its keys)."""
    faces = []
    for i, st in enumerate(tdb):
        p = st.params
        if p.axial == "none":
            continue
        faces.append({"station": i, "down": p.axial in ("down", "both"),
                      "up": p.axial in ("up", "both"), "c": p.c_axial, "kc": p.Kc_axial,
                      "cc": p.Cc_axial, "radius": p.R_face or 0.5 * (p.Rb + p.Rm),
                      "kb": p.Kb_axial, "cb": p.Cb_axial, "mb": p.Mb})
    if not faces:
        return None
    thrust = rotor.thrust or {"P_z": 0.0, "D_z": 0.0, "capacity_z": 0.0}
    return {"g_z": params.g if rotor.orientation == "vertical" else 0.0,
            "axial_load": rotor.value("axial_load", params),
            "Cd_axial": rotor.value("Cd_axial", params), "mass": mass, **thrust,
            "faces": faces}


def _lateral_gravity(rotor: Rotor, gravity: np.ndarray) -> np.ndarray:
    """The lateral gravity vector: none for a vertical rotor (gravity along -z)."""
    return np.zeros_like(gravity) if rotor.orientation == "vertical" else gravity


def _initial_motion(rotor: Rotor, params: Params) -> Params:
    """The run's parameters with the rotor's state at the failure (X0, Y0, VX0, VY0) as the
    initial offset and velocity that :func:`initial_state` reads."""
    return params.replace(x0=rotor.value("X0", params), y0=rotor.value("Y0", params),
                          vx0=rotor.value("VX0", params), vy0=rotor.value("VY0", params))


def _rigid_rows(z: float) -> np.ndarray:
    """The rows of the point at z of a rigid rotor, q = (X, Y, a, b): (X + z a, Y + z b)."""
    return np.array([[1.0, 0.0, z, 0.0], [0.0, 1.0, 0.0, z]])


def rigid_structure(rotor: Rotor, params: Params) -> Structure:
    """A rigid rotor on two planes (docs/model.md): q = (X, Y, a, b), the centre of mass and
    the axis's slopes a = dX/dz, b = dY/dz; one spin, rigid in torsion. M = diag(M, M, Jt, Jt),
    C = diag(Cd, Cd, 0, 0), K = 0, G = Jp [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1],
    [0, 0, -1, 0]], f_g = (M g, 0, 0, 0)."""
    rotor.check(params)
    v = {key: rotor.value(key, params) for key in ("M", "Jp", "Jt", "Cd", "Cd_psi", "Td",
                                                   "w_eps", "omega0", "psi0", "unbalance_scale")}
    G = np.zeros((4, 4))
    G[2, 3] = v["Jp"]
    G[3, 2] = -v["Jp"]
    tdb = tuple(Station(name, "tdb", _rigid_rows(entry["z"]), 0,
                        rotor.station_params("tdb", name, params), entry["z"],
                        (entry.get("offset_x", 0.0), entry.get("offset_y", 0.0)))
                for name, entry in rotor.tdb.items())
    amb = tuple(Station(name, "amb", _rigid_rows(entry["z"]), 0,
                        rotor.station_params("amb", name, params), entry["z"])
                for name, entry in rotor.amb.items())
    unbalances = tuple(Unbalance(_rigid_rows(u["z"]), 0, u["me"] * v["unbalance_scale"],
                                 u["phase"], u["z"]) for u in rotor.unbalances)
    tilt = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    linear = linear_stations(rotor, lambda entry: (_rigid_rows(entry["z"]), entry["z"]))
    gaps = tuple(Gap(g["name"], _rigid_rows(g["z"]), g["clearance"], g["z"])
                 for g in rotor.gaps)
    axial = axial_of(rotor, params, tdb, v["M"])
    return Structure(
        name=rotor.name, kind="rigid", coordinates=("X", "Y", "a", "b"), spins=("psi",),
        M=np.diag([v["M"], v["M"], v["Jt"], v["Jt"]]), K=np.zeros((4, 4)), G=G,
        damping=(("lateral", np.diag([v["Cd"], v["Cd"], 0.0, 0.0])),),
        gravity=_lateral_gravity(rotor, np.array([v["M"] * params.g, 0.0, 0.0, 0.0])),
        J=np.array([[v["Jp"]]]),
        Kp=np.zeros((1, 1)), spin_damping=(("spin", np.array([[v["Cd_psi"]]])),),
        main_spin=0, load_spin=0, Td=v["Td"], w_eps=v["w_eps"], tdb=tdb, amb=amb,
        unbalances=unbalances,
        translation=np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]), tilt=tilt,
        params=_initial_motion(rotor, params), omega0=v["omega0"], psi0=v["psi0"],
        extras={"rotation": tilt}, linear=linear, gaps=gaps, axial=axial)


def linear_stations(rotor: Rotor, placed) -> tuple:
    """The rotor's ``[linear.NAME]`` stations, each at ``placed(entry)`` = (rows, z)."""
    out = []
    for name, entry in rotor.linear.items():
        speeds = np.array(entry.get("speeds", [0.0]), dtype=float)
        table = {key: np.broadcast_to(np.asarray(entry[key], dtype=float), speeds.shape)
                 for key in LINEAR_COEFFICIENTS}
        stiffness = np.stack([np.array([[a, b], [c, d]]) for a, b, c, d in zip(
            table["kxx"], table["kxy"], table["kyx"], table["kyy"])])
        damping = np.stack([np.array([[a, b], [c, d]]) for a, b, c, d in zip(
            table["cxx"], table["cxy"], table["cyx"], table["cyy"])])
        rows, z = placed(entry)
        out.append(LinearStation(name, np.asarray(rows, dtype=float), speeds, stiffness,
                                 damping, float(z)))
    return tuple(out)


def modal_structure(rotor: Rotor, params: Params) -> Structure:
    """A flexible rotor reduced to modes (:mod:`rotordrop.rotors.modal`): q = (u_1 .. u_r,
    v_1 .. v_r), the X and Y planes' modal amplitudes; M, K (each flexible mode's stiffness
    times ``stiffness_scale``), the shaft's own damping and ``modal_damping`` on every flexible
    mode, G and f_g = g times the generalised weight; one rigid spin of polar inertia J; every
    station at its node. The rotor starts in its static shape: held by its AMBs (each carrying
    its plane's share of the weight, its point at the centre) or, without AMBs, resting on its
    linear stations at the drop's spin, with its touch-down bearings aligned to it (their seat
    offsets count from the journals' static positions)."""
    rotor.check(params)
    mm = rotor.matrices
    v = {key: rotor.value(key, params) for key in MODAL_KEYS}
    M, stiffness, structural, modal = mm.shaped(v["stiffness_scale"], v["modal_damping"])
    n = mm.n
    r = n // 2
    z_cm = mm.z_cm

    def placed(entry):
        return mm.node_rows[entry["node"]], float(mm.node_z[entry["node"]]) - z_cm

    def station(table, name, entry, kind):
        rows, z = placed(entry)
        offset = (entry.get("offset_x", 0.0), entry.get("offset_y", 0.0))
        return Station(name, kind, np.array(rows), 0, rotor.station_params(table, name, params),
                       z, offset)

    tdb = tuple(station("tdb", name, entry, "tdb") for name, entry in rotor.tdb.items())
    amb = tuple(station("amb", name, entry, "amb") for name, entry in rotor.amb.items())
    unbalances = tuple(Unbalance(np.array(placed(u)[0]), 0, u["me"] * v["unbalance_scale"],
                                 u["phase"], placed(u)[1]) for u in rotor.unbalances)
    linear = linear_stations(rotor, placed)
    gaps = tuple(Gap(g["name"], np.array(placed(g)[0]), g["clearance"], placed(g)[1])
                 for g in rotor.gaps)
    t = np.asarray(mm.translation[0])
    axial = axial_of(rotor, params, tdb, float(t @ np.asarray(M) @ t))
    # the tilt: the rigid-body rotation's amplitude (the mass-weighted best line's slope)
    rotation = mm.rotation
    tilt = np.vstack([(M @ rotation[i]) / (rotation[i] @ M @ rotation[i]) for i in (0, 1)])
    damping = [("structural", structural)] if np.any(structural) else []
    if v["modal_damping"] > 0:
        damping.append(("modal", modal))
    if not damping:
        damping = [("structural", structural)]
    s = Structure(
        name=rotor.name, kind="modal",
        coordinates=tuple(f"u{i + 1}" for i in range(r)) + tuple(f"v{i + 1}" for i in range(r)),
        spins=("psi",), M=np.array(M), K=stiffness, G=np.array(mm.G),
        damping=tuple(damping),
        gravity=_lateral_gravity(rotor, np.array(mm.gravity) * params.g),
        J=np.array([[float(mm.J)]]), Kp=np.zeros((1, 1)),
        spin_damping=(("spin", np.array([[v["Cd_psi"]]])),), main_spin=0, load_spin=0,
        Td=v["Td"], w_eps=v["w_eps"], tdb=tdb, amb=amb, unbalances=unbalances,
        translation=np.array(mm.translation), tilt=tilt,
        params=_initial_motion(rotor, params), omega0=v["omega0"], psi0=v["psi0"],
        linear=linear, gaps=gaps, axial=axial,
        extras={"rotation": np.array(rotation), "z_cm": z_cm,
                "node_rows": np.array(mm.node_rows), "node_z": np.array(mm.node_z) - z_cm,
                # the coordinates are modes (M = I, K diagonal): their energies are the modes'
                "modal": bool(np.allclose(M, np.eye(n), atol=1e-9)
                              and np.allclose(stiffness, np.diag(np.diag(stiffness)),
                                              atol=1e-9 * max(np.abs(stiffness).max(), 1.0))),
                "mode_hz": np.sqrt(np.clip(np.diag(stiffness), 0.0, None)) / (2 * math.pi),
                "stress_nodes": np.array(mm.stress_nodes),
                "stress_rows": np.array(mm.stress_rows),
                "mode_kinds": np.array(mm.flexible),
                "rigid_projector": _rigid_projector(M, mm.translation, rotation)})
    return _with_initial_shape(s)


def _rigid_projector(M, translation, rotation) -> np.ndarray:
    """P (n, n): P q is the rigid-body part of q (its M-orthogonal projection onto the
    translations and rotations)."""
    basis = np.vstack([translation, rotation]).T           # (n, 4)
    return basis @ np.linalg.solve(basis.T @ M @ basis, basis.T @ M)


def _with_initial_shape(s: Structure) -> Structure:
    """``s`` with ``extras["initial_shape"]``: its static shape on its AMBs or its linear
    stations (:func:`modal_structure`)."""
    import dataclasses
    stiffness, _ = with_linear_stations(s, s.omega0)
    stiffness = 0.5 * (stiffness + stiffness.T)   # the cross-coupling does no static work
    if s.amb:
        shape = sagged_shape(s.M, stiffness, s.gravity, [st.rows for st in s.amb],
                             s.weight_shares())
    elif s.linear:
        shape = np.linalg.lstsq(stiffness, s.gravity, rcond=None)[0]
    else:
        shape = np.zeros(s.n)
    # the touch-down bearings are aligned with the journals of the levitated rotor: a seat
    # offset moves a seat from there
    tdb = tuple(dataclasses.replace(st, offset=(st.offset[0] + float(st.rows[0] @ shape),
                                                st.offset[1] + float(st.rows[1] @ shape)))
                for st in s.tdb)
    gaps = tuple(dataclasses.replace(g, centre=(float(g.rows[0] @ shape),
                                                float(g.rows[1] @ shape))) for g in s.gaps)
    return dataclasses.replace(s, tdb=tdb, gaps=gaps, extras={**s.extras, "initial_shape": shape})


def build(rotor: Rotor, params: Params) -> Structure:
    """The structure of ``rotor`` with the run's ``params``."""
    if rotor.is_paper:
        return paper_structure(params.replace(**rotor.values) if rotor.values else params)
    if rotor.kind == "modal":
        return modal_structure(rotor, params)
    return rigid_structure(rotor, params)


def check_coupled(s: Structure) -> None:
    """Refuse the fully coupled unbalance (D8) where the engine's form of it
    (``kernels.structure._couple_unbalance``) is not the rotor's exact equations: it takes one
    unbalance, no gyroscopic coupling, and a point whose mobility B M^-1 B^T is the same in
    every direction (so that the eccentric mass's kinetic energy does not depend on its angle).
    The paper's rotor, the only one whose keys include ``unbalance``, has all three."""
    why = None
    if len(s.unbalances) != 1:
        why = f"it has {len(s.unbalances)} unbalances, the coupled form takes one"
    elif np.any(s.G != 0.0):
        why = "it has gyroscopic coupling"
    else:
        mobility = s.point_mobility(s.unbalances[0].rows)
        if not np.allclose(mobility, mobility[0, 0] * np.eye(2), rtol=1e-9, atol=0.0):
            why = "its unbalance's point moves differently in X and Y"
    if why is not None:
        raise ParameterError(f"parameter unbalance='coupled' is not allowed with this rotor: "
                             f"{why}; unbalance='paper' is (D8)")


def state_names(s: Structure) -> tuple[list, list]:
    """Names and units of the engine's state for ``s``: coordinates, spins, each tdb station's
    ring (``tdb.A.Xb`` ...), their rates (``..._dot``), the AMB currents (``amb.A.i_x``) and the
    quadratures (``E_...``, ``W_...``, ``tdb.A.impulse_N``, ...: the slots that
    :mod:`rotordrop.kernels.layout` declares, RUN_WORKS, STATION_QUADRATURES,
    FACE_QUADRATURES and AXIAL_QUADRATURES, in their order)."""
    coordinate_units = ["m" if c in ("X", "Y", "Xd", "Yd", "Xs", "Ys") else
                        ("rad" if c in ("a", "b") else "1") for c in s.coordinates]
    names = list(s.coordinates) + list(s.spins)
    units = coordinate_units + ["rad"] * s.m
    for st in s.tdb:
        names += [f"tdb.{st.name}.{k}" for k in ("Xb", "Yb", "psi_b", "Xh", "Yh")]
        units += ["m", "m", "rad", "m", "m"]
    if s.axial:
        names += ["Zc"] + [f"tdb.{s.tdb[f['station']].name}.Zb" for f in s.axial["faces"]]
        units += ["m"] * (1 + len(s.axial["faces"]))
    names += [f"{n}_dot" for n in names[:len(names)]]
    units += [u + "/s" for u in units]
    for st in s.amb:
        names += [f"amb.{st.name}.i_x", f"amb.{st.name}.i_y"]
        units += ["A", "A"]
    for name, _ in s.damping:
        names.append(f"E_{name}_damping")
        units.append("J")
    for name, _ in s.spin_damping:
        names.append(f"E_{name}_damping")
        units.append("J")
    for station, _, slots in quadrature_blocks(s):
        names += [(f"tdb.{station}." if station else "") + slot.name for slot in slots]
        units += [slot.unit for slot in slots]
    return names, units


def quadrature_blocks(s: Structure) -> list[tuple[str, int, tuple]]:
    """The state's declared quadratures (:mod:`rotordrop.kernels.layout`), block by block in
    the state's order, after the damping elements' own: the tdb station a block belongs to
    (its name; "" for the run's), where it starts in the state, its slots."""
    lay = Layout.of(s)
    blocks = [("", lay.works(), K.RUN_WORKS)]
    blocks += [(st.name, lay.station_quad(i), K.STATION_QUADRATURES)
               for i, st in enumerate(s.tdb)]
    if lay.nf:
        blocks += [(s.tdb[face["station"]].name, lay.axial_quad() + K.NFQ * k,
                    K.FACE_QUADRATURES) for k, face in enumerate(s.axial["faces"])]
        blocks.append(("", lay.axial_quad() + K.NFQ * lay.nf, K.AXIAL_QUADRATURES))
    return blocks


@dataclass(frozen=True)
class Layout:
    """Where things are in the engine's state for one structure."""

    n: int
    m: int
    nt: int
    na: int
    nu: int
    nl: int
    npos: int
    ring: int
    current: int
    nmotion: int
    quad: int
    ny: int
    ne: int
    nes: int
    nscratch: int

    nf: int = 0      # tdb stations with faces (the axial direction)

    @classmethod
    def of(cls, s: Structure) -> "Layout":
        n, m, nt, na, nu = s.n, s.m, len(s.tdb), len(s.amb), len(s.unbalances)
        nl = len(s.linear)
        nf = len(s.axial["faces"]) if s.axial else 0
        # positions: the lateral coordinates, the spins, the rings, then (with faces) Zc and
        # each face station's ring Zb
        npos = n + m + K.NRING * nt + (1 + nf if nf else 0)
        current = 2 * npos
        nmotion = current + 2 * na
        ne, nes = len(s.damping), len(s.spin_damping)
        ny = nmotion + ne + nes + K.NSQ + K.NSTQ * nt + (K.NFQ * nf + K.NAQ if nf else 0)
        gyro = bool(np.any(s.G != 0.0))
        nz = 2 * n + 2 * (nt + na + nu + nl) + (2 * n if gyro else 0)
        nscratch = ((nt + na + nu + nl + 1) * K.NPT + nz + 2 * m + nt
                    + (K.NFS * nt if nf else 0) + nt * (nt + 2) + (3 if s.base else 0))
        return cls(n, m, nt, na, nu, nl, npos, n + m, current, nmotion, nmotion, ny, ne, nes,
                   nscratch, nf)

    @property
    def axial(self) -> int:
        """Index of Zc among the positions (each face station's Zb follows)."""
        return self.n + self.m + K.NRING * self.nt

    def axial_quad(self) -> int:
        """Index of the first axial quadrature (the first face station's FQ_*)."""
        return self.station_quad(self.nt)

    def works(self) -> int:
        """Index of the first work quadrature (W_unbalance)."""
        return self.quad + self.ne + self.nes

    def station_quad(self, s: int) -> int:
        """Index of tdb station ``s``'s first quadrature."""
        return self.works() + K.NSQ + K.NSTQ * s


def face_forces(s: Structure, y: np.ndarray) -> np.ndarray:
    """Each face station's face force N_a (N) at each state row of ``y`` (shape (rows, ny)),
    shape (rows, nf), from the state as docs/model.md writes it (in numpy: the recording's and
    the checks' reading, independent of the kernel's :func:`face_state`)."""
    lay = Layout.of(s)
    ax = lay.axial
    out = np.zeros((len(y), lay.nf))
    for k, f in enumerate(s.axial["faces"] if s.axial else []):
        dz = y[:, ax] - y[:, ax + 1 + k]
        dvz = y[:, lay.npos + ax] - y[:, lay.npos + ax + 1 + k]
        down = f["down"] & ((not f["up"]) | (dz < 0.0))
        delta = np.where(down, -dz, dz) - f["c"]
        rate = np.where(down, -dvz, dvz)
        out[:, k] = np.where(delta > 0.0, np.maximum(0.0, f["kc"] * delta + f["cc"] * rate),
                             0.0)
    return out


def initial_state(s: Structure) -> np.ndarray:
    """The engine's initial state: the rotor translated to (x0, y0) with velocity (vx0, vy0),
    every spin at omega0 with angle psi0, rings and housings at rest on their seats, currents
    and quadratures zero."""
    lay = Layout.of(s)
    p = s.params
    y = np.zeros(lay.ny)
    y[:lay.n] = (s.translation[0] * p.x0 + s.translation[1] * p.y0
                 + s.extras.get("initial_shape", 0.0))
    y[lay.npos:lay.npos + lay.n] = s.translation[0] * p.vx0 + s.translation[1] * p.vy0
    y[lay.n:lay.n + lay.m] = s.psi0
    y[lay.npos + lay.n:lay.npos + lay.n + lay.m] = s.omega0
    for i, st in enumerate(s.tdb):
        b = lay.ring + K.NRING * i
        y[b + K.RG_XB] = y[b + K.RG_XH] = st.offset[0]
        y[b + K.RG_YB] = y[b + K.RG_YH] = st.offset[1]
    return y  # Zc, Zc' and every ring's Zb start at 0


def slip_mobility(s: Structure, station: Station) -> float:
    """1 / effective mass (1/kg) of the slip at a tdb station, at its largest over the contact
    angle: the point's mobility (largest eigenvalue of B M^-1 B^T), the spin's at Rs, the
    ring's translation and rotation."""
    p = station.params
    point = float(np.linalg.eigvalsh(s.point_mobility(station.rows)).max())
    spin = float(np.linalg.inv(s.J)[station.spin, station.spin])
    return point + p.Rs ** 2 * spin + 1.0 / p.Mb + p.Rb ** 2 * bushing.ring_inverse_inertia(p)


def slip_pairs(s: Structure, jinv: np.ndarray) -> np.ndarray:
    """The tdb stations' slip couplings, shape (nt * nt, NSLIP), one SL_* record a pair (i, j),
    row-major: the cross mobility B_i M^-1 B_j^T of their points (1/kg) and (J^-1) between
    their spins (1/(kg m^2)). Friction at station j accelerates station i's slip by
    -(t_i . B_i M^-1 B_j^T t_j + Rs_i Rs_j (J^-1)_ij) F_j, with t the contact's tangent."""
    out = np.zeros((len(s.tdb) ** 2, K.NSLIP))
    pushed = [np.linalg.solve(s.M, b.rows.T) for b in s.tdb]   # M^-1 B_j^T, once a station
    for i, a in enumerate(s.tdb):
        for j, b in enumerate(s.tdb):
            p = a.rows @ pushed[j]
            out[len(s.tdb) * i + j] = (p[0, 0], p[0, 1], p[1, 0], p[1, 1],
                                       jinv[a.spin, b.spin])
    return out


def with_linear_stations(s: Structure, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The structure's stiffness and damping with its linear stations at spin ``speed``
    (rad/s): K + sum B^T K_l(W) B and C + W G + sum B^T C_l(W) B, shape (n, n) each."""
    stiffness = s.K.copy()
    damping = s.C + speed * s.G
    for st in s.linear:
        k, c = st.at(speed)
        stiffness = stiffness + st.rows.T @ k @ st.rows
        damping = damping + st.rows.T @ c @ st.rows
    return stiffness, damping


def linear_speeds(stations) -> np.ndarray:
    """The one speed table (rad/s, rising) that the kernel interpolates every linear station
    on: the union of their own tables, so each station's interpolation is its own exactly."""
    if not stations:
        return np.zeros(1)
    return np.unique(np.concatenate([st.speeds for st in stations]))


def _rank_one(matrix: np.ndarray, tol: float = 1e-12) -> list:
    """A symmetric damping matrix as its rank-one terms (c, b), C = sum c b b^T (its
    eigendecomposition without the null part): the power v^T C v = sum c (b . v)^2 in as many
    dot products as C has rank."""
    values, vectors = np.linalg.eigh(0.5 * (matrix + matrix.T))
    scale = np.abs(values).max(initial=0.0)
    return [(float(c), vectors[:, k]) for k, c in enumerate(values) if abs(c) > tol * scale]


def _difference_terms(matrix: np.ndarray, tol: float = 1e-12) -> list:
    """A symmetric matrix A on the spins as terms (c, b), A = sum c b b^T, with b = e_i - e_j
    for each pair (c = -A_ij) and b = e_i for each spin (c = its row sum): a spring or damper
    between two spins, or from one to the ground. The terms act on angle (or rate) differences,
    which stay small while the angles grow without bound; a quadratic form of the angles would
    cancel terms of the size A psi^2. Terms below ``tol`` times the largest entry are left out."""
    m = matrix.shape[0]
    a = 0.5 * (matrix + matrix.T)
    scale = np.abs(a).max(initial=0.0)
    terms = []
    for i in range(m):
        for j in range(i + 1, m):
            if abs(a[i, j]) > tol * scale:
                b = np.zeros(m)
                b[i], b[j] = 1.0, -1.0
                terms.append((float(-a[i, j]), b))
    for i in range(m):
        c = float(a[i].sum())
        if abs(c) > tol * scale:
            terms.append((c, np.eye(m)[i]))
    return terms


def check_base_translation(s: Structure, tol: float = 1e-6) -> None:
    """Refuse base motion on a rotor whose coordinates cannot move it as a rigid body: the
    translation T must move every station's point by one unit along X and along Y (B_s T = I
    to ``tol``), or the inertial force -M T a_B is not the base's."""
    for st in (*s.tdb, *s.amb):
        moved = np.asarray(st.rows) @ np.asarray(s.translation).T
        error = float(np.abs(moved - np.eye(2)).max())
        if error > tol:
            raise ParameterError(f"base motion is not allowed on rotor {s.name!r}: a unit "
                                 f"rigid translation of its coordinates moves station "
                                 f"{st.name} with an error of {error:.3g} (allowed: {tol:g}; "
                                 "keep the rigid-body modes in its reduction)")


class _Packer:
    """Builds the flat ``qf`` (floats) and ``qi`` (ints) of a prepared structure."""

    def __init__(self):
        self.floats: list[float] = []
        self.ints: list[int] = [0] * K.SI_HEAD

    def dense(self, where: int, values) -> None:
        """A block of floats, row-major, its start in qi[where]."""
        self.ints[where] = len(self.floats)
        self.floats.extend(float(v) for v in np.ravel(values))


def prepare(s: Structure, control: str = "none", force: float = 0.0, then: str | None = None,
            switch_auto: bool = False, stick_tau: float = 0.0):
    """The arrays of :mod:`rotordrop.kernels.structure` for the law ``control`` (then ``then``)
    with force ``force`` per AMB plane and each plane's share of the weight for pd: ``qf``
    (float64) the coefficients, ``qi`` (int64) the layout and the sparse matrices' indices,
    ``qs`` (float64, shape (nt + na + 1, NQP)) one row a station and the run's row last."""
    if s.params.unbalance == "coupled":
        check_coupled(s)
    lay = Layout.of(s)
    ax = s.axial
    n, m = lay.n, lay.m
    minv = np.linalg.inv(s.M)
    jinv = np.linalg.inv(s.J)
    points = ([st.rows for st in s.tdb] + [st.rows for st in s.amb]
              + [u.rows for u in s.unbalances] + [st.rows for st in s.linear])
    forcing = np.vstack(points) if points else np.zeros((0, n))
    points.append(s.tilt if s.tilt is not None else np.zeros((2, n)))
    points += [g.rows for g in s.gaps]
    rows = np.vstack(points)
    shares = s.weight_shares()
    stations = []
    extra = np.zeros((lay.nt + lay.na, K.NEXTRA))
    for i, st in enumerate(s.tdb):
        row = prepare_row(st.params, control, force, then, switch_auto)
        row[K.Q_SLIP_MOBILITY] = slip_mobility(s, st)
        row[K.Q_STICK_TAU] = stick_tau
        stations.append(row)
        extra[i] = (st.offset[0], st.offset[1], st.z)
    for a, st in enumerate(s.amb):
        row = prepare_row(st.params, control, force, then, switch_auto)
        row[K.Q_WEIGHT] = shares[a]
        stations.append(row)
        extra[lay.nt + a, K.EX_Z] = st.z
    run = prepare_row(s.params, control, force, then, switch_auto)
    if ax and ax["g_z"] > 0.0:  # vertical: gravity along -z, none on the unbalances' spins
        run[K.Q_G] = 0.0
    run[K.Q_TD] = s.Td
    run[K.Q_WEPS] = s.w_eps
    run[K.Q_STICK_TAU] = stick_tau
    stations.append(run)
    qs = np.ascontiguousarray(np.array(stations, dtype=np.float64))
    pack = _Packer()
    pack.dense(K.SI_F_AGRAV, minv @ s.gravity)
    pack.dense(K.SI_F_JINV, jinv)
    torsion = _difference_terms(s.Kp)
    pack.dense(K.SI_F_TRS, [[c, *b] for c, b in torsion])
    pack.ints[K.SI_NTRS] = len(torsion)
    pack.dense(K.SI_F_UNB, [(u.me, math.cos(u.phase), math.sin(u.phase)) for u in s.unbalances])
    pack.dense(K.SI_F_EXTRA, extra)
    pack.dense(K.SI_F_SLIP, slip_pairs(s, jinv))
    pack.dense(K.SI_F_MASS, s.M)
    pack.dense(K.SI_F_STIFF, s.K)
    pack.dense(K.SI_F_FG, s.gravity)
    pack.dense(K.SI_F_SPIN_J, s.J)
    # the lateral accelerations, one row a coordinate, on z = [q, q', f, W q', W' q]
    gyro = bool(np.any(s.G != 0.0))
    blocks = [-(minv @ s.K), -(minv @ s.C), minv @ forcing.T]
    if gyro:
        blocks += [-(minv @ s.G), -(minv @ s.G)]
    lat = np.hstack(blocks)
    pack.dense(K.SI_F_LAT, lat)
    pack.dense(K.SI_F_PTS, rows)
    for where, count, elements, damping, split in (
            (K.SI_F_DMP, K.SI_NDMP, K.SI_DMP_ELEM, s.damping, _rank_one),
            (K.SI_F_SDM, K.SI_NSDM, K.SI_SDM_ELEM, s.spin_damping, _difference_terms)):
        terms = [(e, c, b) for e, (_, matrix) in enumerate(damping) for c, b in split(matrix)]
        pack.dense(where, [[c, *b] for _, c, b in terms])
        pack.ints[count] = len(terms)
        pack.ints[elements] = len(pack.ints)
        pack.ints.extend(e for e, _, _ in terms)
    pack.dense(K.SI_F_GYE, s.G)
    pack.dense(K.SI_F_GAPS, [(g.centre[0], g.centre[1], g.clearance) for g in s.gaps])
    if ax:
        pack.dense(K.SI_F_AXIAL, [(ax["g_z"], ax["axial_load"], ax["Cd_axial"], ax["mass"],
                                   1.0 / ax["mass"], ax["P_z"], ax["D_z"], ax["capacity_z"])])
        pack.dense(K.SI_F_FACES, [(f["station"], float(f["down"]), float(f["up"]), f["c"],
                                   f["kc"], f["cc"], f["radius"], f["kb"], f["cb"],
                                   1.0 / f["mb"]) for f in ax["faces"]])
    speeds = linear_speeds(s.linear)
    pack.dense(K.SI_F_LSPD, speeds)
    pack.dense(K.SI_F_LIN, [np.concatenate([np.ravel(k), np.ravel(c)])
                            for st in s.linear for k, c in (st.at(w) for w in speeds)])
    head = {K.SI_N: n, K.SI_M: m, K.SI_NT: lay.nt, K.SI_NA: lay.na, K.SI_NU: lay.nu,
            K.SI_MAIN: s.main_spin, K.SI_LOAD: s.load_spin, K.SI_GYRO: int(gyro),
            K.SI_NE: lay.ne, K.SI_NES: lay.nes, K.SI_NPOS: lay.npos, K.SI_RING: lay.ring,
            K.SI_CUR: lay.current, K.SI_NMOTION: lay.nmotion, K.SI_QUAD: lay.quad,
            K.SI_NY: lay.ny, K.SI_TILT: int(s.tilt is not None), K.SI_NSCRATCH: lay.nscratch,
            K.SI_NZ: lat.shape[1], K.SI_NL: lay.nl, K.SI_NLS: len(speeds), K.SI_NG: len(s.gaps),
            K.SI_SPINS: len(pack.ints)}
    z = (lay.nt + lay.na + lay.nu + lay.nl + 1) * K.NPT
    torque = z + lat.shape[1]
    head.update({K.SI_S_Z: z, K.SI_S_FORCES: z + 2 * n, K.SI_S_TORQUE: torque,
                 K.SI_S_PDD: torque + m, K.SI_S_R: torque + 2 * m})
    pack.ints.extend([st.spin for st in s.tdb] + [u.spin for u in s.unbalances])
    faces = torque + 2 * m + lay.nt
    if ax:
        head.update({K.SI_NF: lay.nf, K.SI_AXIAL: lay.axial, K.SI_AXQ: lay.axial_quad(),
                     K.SI_S_FACE: faces})
    head[K.SI_S_STICK] = faces + (K.NFS * lay.nt if lay.nf else 0)
    if s.base:  # the pulses, T and M T; a_B at the scratch's end
        check_base_translation(s)
        pack.dense(K.SI_F_BASE, s.base)
        pack.dense(K.SI_F_BASE_T, np.vstack([s.translation, (s.M @ s.translation.T).T]))
        head.update({K.SI_NBASE: len(s.base), K.SI_S_BASE: lay.nscratch - 3})
    for index, value in head.items():
        pack.ints[index] = value
    qf = np.array(pack.floats + [0.0], dtype=np.float64)  # never empty
    qi = np.array(pack.ints, dtype=np.int64)
    if not s.base and pattern_key(qf, qi) == PATTERN_KEY:  # its straight-line code
        qi[K.SI_PATTERN] = K.PATTERN_PAPER
    return qf, qi, qs
