"""Convert a ROSS rotor (``ross-rotordynamics``) into a rotordrop rotor file: a flexible rotor
reduced to modes, with touch-down bearings and AMBs at the nodes given, and every other ROSS
bearing or seal kept as a linear station (docs/model.md, "A flexible rotor").

ROSS is the optional extra ``rotordrop[ross]``, imported only here and only when converting: the
rotor file this writes (a TOML beside an ``.npz``) runs with no ROSS installed.

Coordinates: ROSS has six a node, ``[x, y, z, alpha, beta, theta]``, with gravity along -y and
the spin about +z. rotordrop's lateral four are (X, Y, a, b) with X down: X = -y, Y = x, and the
slopes a = dX/dz = alpha, b = dY/dz = beta (a rotation alpha about x tilts the axis by dy/dz =
-alpha, beta about y by dx/dz = beta). (X, Y, z) stays right-handed with the spin about +z, so a
forward whirl stays forward; the axial and torsional coordinates are dropped (ROSS's shaft
elements do not couple them to the lateral ones: checked) and the spin is one rigid body.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg

from ..bearings.catalogue import for_journal
from ..errors import ParameterError
from ..params import Params
from .modal import ModalMatrices, remember_matrices

ROSS_DOF = 6                       # x, y, z, alpha, beta, theta a node
DEFAULT_MAX_FREQUENCY_HZ = 3000.0
STATIC_CORRECTION_TOL = 1e-6       # a station's residual static response, relative, kept above
SPEEDS_PER_INTERVAL = 4            # samples of ROSS's interpolant between its tabulated speeds
# ROSS (x, y) from rotordrop (X, Y): x = Y, y = -X
P_XY = np.array([[0.0, 1.0], [-1.0, 0.0]])


def import_ross():
    """The ``ross`` module, imported quietly (it prints a banner and warnings), or a
    ParameterError of one line saying how to install it."""
    try:
        with _silent_descriptors(), warnings.catch_warnings(), \
                contextlib.redirect_stdout(io.StringIO()), \
                contextlib.redirect_stderr(io.StringIO()):
            warnings.simplefilter("ignore")
            import ross
    except ImportError as exc:
        raise ParameterError("converting a ROSS rotor needs ROSS, which is not installed "
                             f"({exc}): pip install 'rotordrop[ross]'") from None
    if not hasattr(ross, "Rotor"):  # a folder named ross on the path, not the package
        raise ParameterError(f"converting a ROSS rotor needs ROSS: 'ross' here is "
                             f"{getattr(ross, '__path__', ross)!s}, not ross-rotordynamics: "
                             "pip install 'rotordrop[ross]'")
    return ross


def load_model(model):
    """A ``ross.Rotor`` from ``model``: a ROSS rotor object, a file ``ross.Rotor.load`` reads,
    or ``ross:NAME`` for one of ROSS's examples (``ross:rotor_example``)."""
    if not isinstance(model, (str, Path)):
        if not all(hasattr(model, a) for a in ("shaft_elements", "bearing_elements", "M", "K")):
            raise ParameterError(f"model={type(model).__name__} is not allowed: give a "
                                 "ross.Rotor, a file ross.Rotor.load reads, or ross:NAME")
        return model
    ross = import_ross()
    text = str(model)
    if text.startswith("ross:"):
        factory = getattr(ross, text[5:], None)
        if not callable(factory):
            raise ParameterError(f"MODEL {text!r} is not allowed: ross has no example "
                                 f"{text[5:]!r} (try ross:rotor_example, "
                                 "ross:compressor_example)")
        with _quiet():
            return factory()
    path = Path(text)
    if not path.exists():
        raise ParameterError(f"MODEL {text!r} is not allowed: no such file (give a file that "
                             "ross.Rotor.load reads, or ross:NAME)")
    try:
        with _quiet():
            return ross.Rotor.load(path)
    except Exception as exc:  # ROSS raises many kinds on a file it cannot read
        raise ParameterError(f"MODEL {text!r} cannot be read by ross.Rotor.load: "
                             f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
                             ) from None


@contextlib.contextmanager
def _silent_descriptors():
    """Standard output and error closed at the descriptor level (ROSS's dependencies print a
    banner and library warnings from C when imported)."""
    import os
    import sys
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = []
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        yield
        return
    try:
        for fd in (1, 2):
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
            except OSError:
                pass
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


@contextlib.contextmanager
def _quiet():
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        yield


@dataclass
class LateralModel:
    """A ROSS rotor's lateral model in rotordrop's coordinates, per node (X, Y, a, b).

    ``M``, ``K``, ``C``, ``G`` (4 nn x 4 nn): the shaft and disks without bearings (K and C at
    speed 0; ROSS's shaft elements do not depend on speed), G per rad/s. ``T`` (6 nn x 4 nn):
    ROSS's coordinates from these. ``bearings``: one dict a ROSS bearing or seal (tag, node,
    kind, speeds, K and C tables in (X, Y)). ``elements``: each shaft element's nodes, its
    lateral stiffness in ROSS's coordinates and its sections, for the bending stress.
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    T: np.ndarray
    node_z: np.ndarray
    node_radius: np.ndarray
    J: float
    bearings: list
    disks: list
    elements: list

    @property
    def nodes(self) -> int:
        return len(self.node_z)


def _ross_to_ours(nodes: int) -> np.ndarray:
    """T (6 nodes x 4 nodes): ROSS's [x, y, z, alpha, beta, theta] from (X, Y, a, b)."""
    T = np.zeros((ROSS_DOF * nodes, 4 * nodes))
    for k in range(nodes):
        T[6 * k + 0, 4 * k + 1] = 1.0    # x = Y
        T[6 * k + 1, 4 * k + 0] = -1.0   # y = -X
        T[6 * k + 3, 4 * k + 2] = 1.0    # alpha = a
        T[6 * k + 4, 4 * k + 3] = 1.0    # beta = b
    return T


def _assembled(rotor, matrix_of, size: int) -> np.ndarray:
    """The bearings' matrices assembled at their ROSS coordinates."""
    total = np.zeros((size, size))
    for b in rotor.bearing_elements:
        index = list(b.dof_global_index.values())
        total[np.ix_(index, index)] += matrix_of(b)
    return total


def bearing_table(b) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A ROSS bearing's speeds (rad/s) and its K and C on (X, Y) there (shape (ns, 2, 2)):
    its own tabulated speeds and SPEEDS_PER_INTERVAL samples of ROSS's interpolant between
    each pair; one speed for constant coefficients."""
    frequency = getattr(b, "frequency", None)
    if frequency is None or len(np.atleast_1d(frequency)) < 2:
        speeds = np.zeros(1)
    else:
        table = np.sort(np.asarray(frequency, dtype=float))
        speeds = np.unique(np.concatenate([np.linspace(lo, hi, SPEEDS_PER_INTERVAL + 2)
                                           for lo, hi in zip(table[:-1], table[1:])]))
    stiffness = np.stack([P_XY.T @ np.asarray(b.K(w))[:2, :2] @ P_XY for w in speeds])
    damping = np.stack([P_XY.T @ np.asarray(b.C(w))[:2, :2] @ P_XY for w in speeds])
    return speeds, stiffness, damping


def lateral_model(rotor) -> LateralModel:
    """The lateral model of a ``ross.Rotor`` (:class:`LateralModel`); ParameterError for what
    rotordrop cannot take: point masses, bearings linked to support nodes, bearing mass
    coefficients, lateral-axial-torsional coupling, a shaft that is not the same in both
    planes."""
    nodes = len(rotor.nodes_pos)
    size = ROSS_DOF * nodes
    if getattr(rotor, "number_dof", ROSS_DOF) != ROSS_DOF or rotor.ndof != size:
        raise ParameterError(f"MODEL has {rotor.ndof} coordinates on {nodes} nodes: rotordrop "
                             "converts ROSS rotors of 6 a node without point masses or support "
                             "nodes")
    if getattr(rotor, "point_mass_elements", None):
        raise ParameterError("MODEL has point masses (support structures): not converted; give "
                             "the rotor on bearings to ground")
    for b in rotor.bearing_elements:
        if getattr(b, "n_link", None) is not None:
            raise ParameterError(f"MODEL bearing {b.tag!r} links node {b.n} to node {b.n_link} "
                                 "(a support): not converted; give bearings to ground")
        mass = np.abs(np.asarray(b.M(0))).max() if hasattr(b, "M") else 0.0
        if mass > 0:
            raise ParameterError(f"MODEL bearing {b.tag!r} has mass coefficients: not converted")
    with _quiet():
        M = np.asarray(rotor.M(0)) - _assembled(rotor, lambda b: np.asarray(b.M(0)), size)
        K = np.asarray(rotor.K(0)) - _assembled(rotor, lambda b: np.asarray(b.K(0)), size)
        C = np.asarray(rotor.C(0)) - _assembled(rotor, lambda b: np.asarray(b.C(0)), size)
        G = np.asarray(rotor.G())
    lateral = [i for i in range(size) if i % ROSS_DOF in (0, 1, 3, 4)]
    other = [i for i in range(size) if i % ROSS_DOF in (2, 5)]
    for name, matrix in (("M", M), ("K", K), ("C", C), ("G", G)):
        coupling = np.abs(matrix[np.ix_(lateral, other)]).max()
        if coupling > 1e-9 * max(np.abs(matrix).max(), 1e-300):
            raise ParameterError(f"MODEL couples lateral to axial or torsional motion in {name} "
                                 f"({coupling:.3g}): not converted")
    T = _ross_to_ours(nodes)
    theta = [6 * k + 5 for k in range(nodes)]
    J = float(M[np.ix_(theta, theta)].sum())
    radius = np.zeros(nodes)
    elements = []
    for sh in rotor.shaft_elements:
        radius[sh.n_l] = max(radius[sh.n_l], sh.odl / 2)
        radius[sh.n_r] = max(radius[sh.n_r], sh.odr / 2)
        elements.append({"n_l": int(sh.n_l), "n_r": int(sh.n_r),
                         "index": list(sh.dof_global_index.values()),
                         "K": np.asarray(sh.K()), "od": (sh.odl, sh.odr),
                         "id": (sh.idl, sh.idr)})
    bearings = []
    for b in rotor.bearing_elements:
        speeds, stiffness, damping = bearing_table(b)
        bearings.append({"tag": str(b.tag), "node": int(b.n), "kind": type(b).__name__,
                         "speeds": speeds, "K": stiffness, "C": damping})
    disks = [{"node": int(d.n), "m": float(d.m), "Ip": float(d.Ip), "Id": float(d.Id),
              "tag": str(d.tag)} for d in rotor.disk_elements]
    return LateralModel(T.T @ M @ T, T.T @ K @ T, T.T @ C @ T, T.T @ G @ T, T,
                        np.asarray(rotor.nodes_pos, dtype=float), radius, J, bearings, disks,
                        elements)


# --- the reduction ------------------------------------------------------------------------------
def _plane(nodes: int, plane: int) -> list:
    """The coordinates (per node X, a or Y, b) of bending plane 0 (X-z) or 1 (Y-z)."""
    return [4 * k + j for k in range(nodes) for j in (plane, plane + 2)]


@dataclass
class Reduction:
    """The plane basis (2 nn x r, mass-normalised, columns: the two rigid-body modes, the kept
    flexible modes, the static corrections) with each column's frequency (Hz) and kind."""

    basis: np.ndarray
    frequency_hz: np.ndarray
    flexible: np.ndarray
    kept: int
    corrections: int
    all_flexible_hz: np.ndarray
    mass: float
    Jt: float
    z_cm: float


def reduce_plane(model: LateralModel, max_frequency_hz: float, station_nodes) -> Reduction:
    """Free-free modes of one bending plane: the rigid-body translation and rotation about the
    centre of mass, every flexible mode at or below ``max_frequency_hz`` (inf: all), and, at
    each of ``station_nodes`` whose static response to a force there the truncated modes
    misplace (by more than STATIC_CORRECTION_TOL of it), the residual flexibility of the
    modes left out, diagonalised into Ritz modes. The planes must be alike (an axisymmetric
    shaft)."""
    nodes = model.nodes
    px, py = _plane(nodes, 0), _plane(nodes, 1)
    for name, matrix in (("M", model.M), ("K", model.K), ("C", model.C)):
        scale = max(np.abs(matrix).max(), 1e-300)
        if (np.abs(matrix[np.ix_(px, px)] - matrix[np.ix_(py, py)]).max() > 1e-9 * scale
                or np.abs(matrix[np.ix_(px, py)]).max() > 1e-9 * scale):
            raise ParameterError(f"MODEL's shaft is not the same in both bending planes ({name}):"
                                 " not converted (rotordrop reduces an axisymmetric shaft)")
    Mp = model.M[np.ix_(px, px)]
    Kp = model.K[np.ix_(px, px)]
    z = model.node_z
    t = np.zeros(2 * nodes)
    t[0::2] = 1.0
    r0 = np.zeros(2 * nodes)
    r0[0::2] = z
    r0[1::2] = 1.0
    mass = float(t @ Mp @ t)
    z_cm = float(t @ Mp @ r0) / mass
    r = r0 - z_cm * t
    Jt = float(r @ Mp @ r)
    scale = np.abs(Kp).max()
    for name, vector in (("translation", t), ("rotation", r)):
        if np.abs(Kp @ vector).max() > 1e-8 * scale * np.abs(vector).max() * max(1.0, abs(z).max()):
            raise ParameterError(f"MODEL's shaft without bearings resists a rigid-body {name}: "
                                 "not converted (is a bearing part of the shaft?)")
    rigid = np.column_stack([t / math.sqrt(mass), r / math.sqrt(Jt)])
    w2, vectors = scipy.linalg.eigh(Kp, Mp)
    # the two lowest are the rigid-body pair (zero up to rounding); the rest are flexible,
    # made exactly M-orthogonal to the rigid modes
    flexible = vectors[:, 2:]
    flexible = flexible - rigid @ (rigid.T @ Mp @ flexible)
    flexible = flexible / np.sqrt(np.einsum("ij,ij->j", flexible, Mp @ flexible))
    w2 = w2[2:]
    if not np.all(w2 > 0):
        raise ParameterError("MODEL's shaft has more than two rigid-body modes a plane: not "
                             "converted (is it in one piece?)")
    hz = np.sqrt(w2) / (2 * math.pi)
    keep = hz <= max_frequency_hz
    left = ~keep
    corrections = []
    for node in sorted(set(station_nodes)):
        force = np.zeros(2 * nodes)
        force[2 * node] = 1.0
        modal_force = flexible.T @ force
        full = flexible @ (modal_force / w2)
        residual = flexible[:, left] @ (modal_force[left] / w2[left])
        if np.sqrt(residual @ Kp @ residual) > STATIC_CORRECTION_TOL * np.sqrt(full @ Kp @ full):
            corrections.append(residual)
    columns = [rigid, flexible[:, keep]]
    freqs = [np.zeros(2), hz[keep]]
    if corrections:
        psi = np.column_stack(corrections)
        # orthonormal in M, then diagonal in K: Ritz modes of the residual space
        gram = psi.T @ Mp @ psi
        values, vectors_g = np.linalg.eigh(gram)
        good = values > 1e-12 * values.max()
        psi = psi @ (vectors_g[:, good] / np.sqrt(values[good]))
        w2r, q = np.linalg.eigh(psi.T @ Kp @ psi)
        psi = psi @ q
        columns.append(psi)
        freqs.append(np.sqrt(np.clip(w2r, 0.0, None)) / (2 * math.pi))
    basis = np.column_stack(columns)
    frequency = np.concatenate(freqs)
    # 0 a rigid-body mode, 1 a flexible mode, 2 a static correction's Ritz mode
    kinds = np.concatenate([np.zeros(2), np.ones(int(keep.sum())),
                            np.full(basis.shape[1] - 2 - int(keep.sum()), 2.0)])
    return Reduction(basis, frequency, kinds, int(keep.sum()),
                     basis.shape[1] - 2 - int(keep.sum()), hz, mass, Jt, z_cm)


def _physical(model: LateralModel) -> Reduction:
    """No reduction: the plane's own coordinates as the basis (for the checks; their
    "frequencies" are 0: they are not modes)."""
    nodes = model.nodes
    return Reduction(np.eye(2 * nodes), np.zeros(2 * nodes), np.ones(2 * nodes), 0, 0,
                     np.zeros(0), math.nan, math.nan, math.nan)


def modal_arrays(model: LateralModel, plane: Reduction, stress_nodes=()) -> dict:
    """The arrays of the modal rotor (:data:`rotordrop.rotors.modal.ARRAYS`) for the plane
    basis ``plane``, copied into both planes: q = (u (X plane), v (Y plane))."""
    nodes = model.nodes
    rp = plane.basis.shape[1]
    phi = np.zeros((4 * nodes, 2 * rp))
    phi[np.ix_(_plane(nodes, 0), range(rp))] = plane.basis
    phi[np.ix_(_plane(nodes, 1), range(rp, 2 * rp))] = plane.basis

    def project(matrix):
        return phi.T @ matrix @ phi

    M = project(model.M)
    M = 0.5 * (M + M.T)
    K = project(model.K)
    K = 0.5 * (K + K.T)
    C = project(model.C)
    C = 0.5 * (C + C.T)
    G = project(model.G)
    G = 0.5 * (G - G.T)
    minv_phi = np.linalg.solve(M, phi.T @ model.M)   # q from a physical shape (least squares)
    e_x = np.zeros(4 * nodes)
    e_x[0::4] = 1.0
    e_y = np.zeros(4 * nodes)
    e_y[1::4] = 1.0
    z_x = np.zeros(4 * nodes)
    z_x[0::4] = model.node_z
    z_cm = float(e_x @ model.M @ z_x) / float(e_x @ model.M @ e_x)
    rot_x = np.zeros(4 * nodes)
    rot_x[0::4] = model.node_z - z_cm
    rot_x[2::4] = 1.0
    rot_y = np.zeros(4 * nodes)
    rot_y[1::4] = model.node_z - z_cm
    rot_y[3::4] = 1.0
    node_rows = np.stack([phi[[4 * k, 4 * k + 1]] for k in range(nodes)])
    slope_rows = np.stack([phi[[4 * k + 2, 4 * k + 3]] for k in range(nodes)])
    stress_nodes = [int(k) for k in stress_nodes]
    stress = np.stack([_stress_rows(model, phi, k) for k in stress_nodes]) if stress_nodes \
        else np.zeros((0, 2, 2 * rp))
    frequency = np.concatenate([plane.frequency_hz, plane.frequency_hz])
    flexible = np.concatenate([plane.flexible, plane.flexible])
    return {"M": M, "K": K, "C": C, "G": G, "gravity": phi.T @ model.M @ e_x,
            "J": np.array(model.J), "node_z": model.node_z, "node_rows": node_rows,
            "node_slope_rows": slope_rows, "node_radius": model.node_radius,
            "translation": np.vstack([minv_phi @ e_x, minv_phi @ e_y]),
            "rotation": np.vstack([minv_phi @ rot_x, minv_phi @ rot_y]),
            "flexible": flexible, "frequency_hz": frequency,
            "stress_nodes": np.array(stress_nodes, dtype=np.int64), "stress_rows": stress}


def _stress_rows(model: LateralModel, phi: np.ndarray, node: int) -> np.ndarray:
    """The bending stress (Pa) at ``node``'s outer fibre from the moments about the two
    transverse axes, rows (2, n) of q: each adjacent shaft element's end moment (its
    stiffness times its nodal displacements, K_e u_e) times r_o / I of its section there,
    averaged over the elements on either side (their end moments are opposite)."""
    ross_shape = model.T @ phi                  # ROSS's coordinates from q
    rows = []
    for e in model.elements:
        for end, (n_e, local) in enumerate(((e["n_l"], (3, 4)), (e["n_r"], (9, 10)))):
            if n_e != node:
                continue
            od, idd = e["od"][end], e["id"][end]
            inertia = math.pi * (od ** 4 - idd ** 4) / 64
            moments = e["K"][list(local)] @ ross_shape[e["index"]]   # about x and y
            sign = 1.0 if end == 1 else -1.0                         # left element's right end
            rows.append(sign * moments * (od / 2) / inertia)
    if not rows:
        raise ParameterError(f"node {node} has no shaft element: no bending stress there")
    return np.mean(rows, axis=0)


# --- the rotor ----------------------------------------------------------------------------------
def _station_name(tag: str, taken: set) -> str:
    name = re.sub(r"\W+", "_", tag).strip("_") or "bearing"
    if not name[0].isalpha():
        name = "b_" + name
    base, k = name, 2
    while name in taken:
        name, k = f"{base}_{k}", k + 1
    taken.add(name)
    return name


def _nodes(what: str, nodes, count: int) -> list:
    out = []
    for node in nodes:
        if isinstance(node, bool) or not isinstance(node, (int, np.integer)) \
                or not 0 <= node < count:
            raise ParameterError(f"{what}={node!r} is not allowed: give nodes 0..{count - 1} of "
                                 "the ROSS rotor")
        out.append(int(node))
    if len(set(out)) != len(out):
        raise ParameterError(f"{what}={','.join(map(str, out))} is not allowed: a node once")
    return out


def rotor_file_data(model, tdb_nodes, amb_nodes=(),
                    max_frequency: float = DEFAULT_MAX_FREQUENCY_HZ, speed: float | None = None,
                    unbalances=(), name: str | None = None, reduce: bool = True
                    ) -> tuple[dict, str]:
    """A rotor file's data (kind ``modal``) from a ROSS rotor, and the rotor's name:
    :meth:`rotordrop.Rotor.from_ross` reads it into a rotor.

    Parameters
    ----------
    model : ross.Rotor, str or path-like
        The ROSS rotor, a file ``ross.Rotor.load`` reads, or ``ross:NAME`` (a ROSS example).
    tdb_nodes : sequence of int
        The nodes of the touch-down bearings (stations ``A``, ``B``, ... in order): journal
        radius Rs from the shaft's outer diameter there, and the bearing chosen from it
        (:func:`rotordrop.bearings.catalogue.for_journal`: a shipped bearing whose bore leaves
        a clearance up to twice Table 1's, else the 6205 made geometrically similar at the bore
        2 (Rs + Table 1's clearance)): its ring's radii, mass and inertia from its dimensions,
        its load ratings and its ball set (``bearing_model = balls`` drops the rotor on it;
        the lumped ring stays the default). The file's provenance says which.
    amb_nodes : sequence of int
        The nodes of the AMBs (``A``, ``B``, ...): the ROSS bearings there are the failed AMBs,
        removed for the drop. Every other ROSS bearing or seal stays as a linear station. With
        none, every ROSS bearing stays: the levitated rotor as ROSS sees it.
    max_frequency : float
        The cut-off (Hz): the flexible free-free modes at or below it are kept (inf: all).
    speed : float, optional
        The drop's spin omega0 (rad/s); default ROSS's ``rated_w`` if set, else the run's.
    unbalances : sequence of (node, me, phase)
        Unbalances (kg m, rad) to add (ROSS rotors carry none).
    name : str, optional
        The rotor's name.
    reduce : bool
        False keeps the finite-element coordinates (4 a node) unreduced (for the checks).

    Returns
    -------
    data : dict
        The rotor file's tables, its modal matrices kept in this process by their SHA-256
        (:func:`rotordrop.rotors.modal.remember_matrices`).
    name : str
        ``name``, or ``ross-rotor``.
    """
    rotor = load_model(model)
    lateral = lateral_model(rotor)
    count = lateral.nodes
    tdb_nodes = _nodes("--tdb", tdb_nodes, count)
    amb_nodes = _nodes("--amb", amb_nodes, count)
    if not tdb_nodes:
        raise ParameterError("--tdb is missing: give the touch-down bearings' nodes")
    if not (isinstance(max_frequency, (int, float)) and max_frequency > 0):
        raise ParameterError(f"--max-frequency={max_frequency!r} is not allowed: give a "
                             "frequency > 0 in Hz (inf keeps every mode)")
    kept_bearings = [b for b in lateral.bearings if b["node"] not in amb_nodes]
    # the static correction where forces concentrate: the stations (the unbalances' forces
    # turn at the running speed, far below the modes left out)
    station_nodes = tdb_nodes + amb_nodes + [b["node"] for b in kept_bearings]
    plane = (reduce_plane(lateral, float(max_frequency), station_nodes) if reduce
             else _physical(lateral))
    disks = sorted({d["node"] for d in lateral.disks})
    arrays = modal_arrays(lateral, plane, disks)
    matrices = remember_matrices(ModalMatrices.from_arrays(arrays))
    p = Params()
    clearance = p.Rb - p.Rs
    tdb, chosen = {}, []
    for letter, node in zip("ABCDEFGHIJKLMNOPQRSTUVWXYZ", tdb_nodes):
        rs = float(lateral.node_radius[node])
        if not rs > 0:
            raise ParameterError(f"--tdb node {node} has no shaft: no journal radius there")
        keys, how = for_journal(rs, clearance)
        tdb[letter] = {"node": node, "Rs": rs, **keys}
        chosen.append(f"{letter}: {how}")
    amb = {letter: {"node": node} for letter, node in zip("ABCDEFGHIJKLMNOPQRSTUVWXYZ",
                                                           amb_nodes)}
    taken: set = set()
    linear = {}
    for b in kept_bearings:
        entry = {"node": b["node"]}
        if len(b["speeds"]) > 1:
            entry["speeds"] = [float(w) for w in b["speeds"]]
        for i, axis in enumerate("xy"):
            for j, other in enumerate("xy"):
                for key, table in (("k", b["K"]), ("c", b["C"])):
                    values = [float(v) for v in table[:, i, j]]
                    entry[f"{key}{axis}{other}"] = values if len(values) > 1 else values[0]
        linear[_station_name(b["tag"], taken)] = entry
    values = {}
    rated = getattr(rotor, "rated_w", None)
    if speed is not None:
        values["omega0"] = float(speed)
    elif rated is not None and np.ndim(rated) == 0:
        values["omega0"] = float(rated)
    removed = [b["tag"] for b in lateral.bearings if b["node"] in amb_nodes]
    ross = import_ross()
    provenance = {
        "converted_from": _describe_model(model),
        "ross_version": str(getattr(ross, "__version__", "unknown")),
        "nodes": count, "mass_kg": float(plane.mass) if reduce else float(
            arrays["gravity"] @ arrays["translation"][0]),
        "Jp_kg_m2": lateral.J,
        "Jt_kg_m2": float(plane.Jt) if reduce else math.nan,
        "z_cm_m": float(matrices.z_cm),
        "max_frequency_hz": float(max_frequency) if reduce else math.inf,
        "flexible_modes_kept": plane.kept if reduce else -1,
        "flexible_modes_of_the_model": int(len(plane.all_flexible_hz)) if reduce else -1,
        "static_corrections": plane.corrections,
        "bearings_removed_as_failed_ambs": ", ".join(removed) or "none",
        "bearings_kept_linear": ", ".join(b["tag"] for b in kept_bearings) or "none",
        "journal_radius": "Rs from the shaft's outer diameter at each tdb node",
        "touch_down_bearings": "chosen from the journal's diameter for a radial clearance "
                               f"near Table 1's {clearance:g} m; " + "; ".join(chosen),
        "coordinates": "X = -y, Y = x, a = alpha, b = beta of ROSS; spin about +z",
    }
    data = {"rotor": {"kind": "modal", "description": f"flexible rotor from ROSS "
                      f"({count} nodes, {matrices.n} modal coordinates)",
                      "matrices": "", "matrices_sha256": matrices.sha256, **values},
            "unbalance": [{"node": int(u[0]), "me": float(u[1]), "phase": float(u[2])}
                          for u in unbalances],
            "tdb": tdb, "amb": amb, "linear": linear, "provenance": provenance}
    return data, name or "ross-rotor"


def _describe_model(model) -> str:
    if isinstance(model, (str, Path)):
        text = str(model)
        if text.startswith("ross:"):
            return f"{text[5:]}() of ross"
        digest = hashlib.sha256(Path(text).read_bytes()).hexdigest()
        return f"{Path(text).name} (SHA-256 {digest[:16]}...)"
    return f"a ross.Rotor object ({getattr(model, 'tag', '')})"
