"""A flexible rotor reduced to modes: the arrays of a ``modal`` rotor file (its ``.npz``) and the
structure the engine integrates from them (docs/model.md, "A flexible rotor").

The rotor's lateral finite-element model (four coordinates a node: X, Y and the slopes a, b) is
reduced onto a basis of free-free modes of one bending plane, copied into the other: the two
rigid-body modes (translation and rotation about the centre of mass), the flexible modes below a
cut-off frequency and, where truncation misplaces the static response at a station's node, its
residual flexibility (a static correction, diagonalised into Ritz modes). The basis is
mass-normalised, so in the reduced coordinates ``q = (u_1 .. u_r, v_1 .. v_r)`` (the X plane's
modal amplitudes, then the Y plane's; kg^0.5 m) M = I and K = diag(w_i^2); the gyroscopic
matrix G and any structural damping C are projected. Each node's (X, Y) and slopes (a, b) are
rows of the basis; the stations sit at nodes.
"""

from __future__ import annotations

import hashlib
import io
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import OutputError, ParameterError

# the arrays of a modal rotor's .npz: name -> (shape in terms of n coordinates, nn nodes, k
# stress nodes, unit, meaning)
ARRAYS = {
    "M": ("(n, n)", "kg", "mass matrix (I for a mass-normalised basis)"),
    "K": ("(n, n)", "N/m", "stiffness matrix of the shaft (diag w_i^2 for the modal basis)"),
    "C": ("(n, n)", "N s/m", "structural damping of the shaft (projected; 0 if none)"),
    "G": ("(n, n)", "kg m^2", "gyroscopic matrix per rad/s of spin (projected, skew)"),
    "gravity": ("(n,)", "kg", "f_g / g: the generalised weight of a unit gravity along +X"),
    "J": ("()", "kg m^2", "polar moment of inertia of the spin (one rigid spin)"),
    "node_z": ("(nn,)", "m", "each node's position along the spin axis"),
    "node_rows": ("(nn, 2, n)", "1", "each node's (X, Y) from q"),
    "node_slope_rows": ("(nn, 2, n)", "1", "each node's slopes (a, b) = (dX/dz, dY/dz) from q"),
    "node_radius": ("(nn,)", "m", "the shaft's outer radius at each node"),
    "translation": ("(2, n)", "1", "the q that moves every node by (1, 0) and (0, 1) m"),
    "rotation": ("(2, n)", "1", "the q that tilts the rotor by 1 rad about its centre of mass"),
    "flexible": ("(n,)", "1", "0 a rigid-body mode's coordinate, 1 a flexible mode's, 2 a "
                 "static correction's (Ritz mode of the modes left out)"),
    "frequency_hz": ("(n,)", "Hz", "each coordinate's free-free natural frequency"),
    "stress_nodes": ("(k,)", "1", "the nodes where the bending stress is given (the disks)"),
    "stress_rows": ("(k, 2, n)", "Pa", "the bending stress from the moments about X and Y"),
}


def content_digest(arrays: dict) -> str:
    """The SHA-256 of the arrays themselves: each one's name, dtype, shape and little-endian
    C-ordered bytes, by name. The same on every Python and NumPy release, which the bytes of an
    ``.npz`` written in memory are not."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        a = a.astype(a.dtype.newbyteorder("<"), copy=False)
        digest.update(f"{name}\0{a.dtype.str}\0{a.shape!r}\0".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


@dataclass(frozen=True, eq=False)
class ModalMatrices:
    """The arrays of a modal rotor (:data:`ARRAYS`), read-only, with their SHA-256."""

    arrays: dict
    sha256: str = ""
    path: str = ""
    extras: dict = field(default_factory=dict)

    def __getattr__(self, name):
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def n(self) -> int:
        return self.arrays["M"].shape[0]

    @property
    def nodes(self) -> int:
        return self.arrays["node_z"].shape[0]

    @property
    def z_cm(self) -> float:
        """The centre of mass along the axis (m): where the rotation mode leaves X at zero."""
        rows = self.arrays["node_rows"][:, 0, :] @ self.arrays["rotation"][0]
        # X = z - z_cm along the rotation mode
        return float(np.mean(self.arrays["node_z"] - rows))

    @classmethod
    def from_arrays(cls, arrays: dict, path: str = "") -> "ModalMatrices":
        out = {k: np.array(v, dtype=np.float64) for k, v in arrays.items() if k in ARRAYS}
        out["stress_nodes"] = np.asarray(arrays.get("stress_nodes", np.zeros(0)), dtype=np.int64)
        if "stress_rows" not in arrays:
            out["stress_rows"] = np.zeros((0, 2, out["M"].shape[0]))
        matrices = cls(out, content_digest(out), path)
        matrices.check(path or "the modal arrays")
        for value in out.values():
            value.setflags(write=False)
        return matrices

    def archive_digest(self) -> str:
        """The SHA-256 that rotor files made before 2026-12-20 record: of the arrays saved
        into an ``.npz`` in memory. A zip archive's bytes depend on the Python release that
        writes it (3.11.2 and 3.11.7 differ), so this is accepted beside
        :func:`content_digest`, never written."""
        buffer = io.BytesIO()
        np.savez(buffer, **{k: self.arrays[k] for k in sorted(self.arrays)})
        return hashlib.sha256(buffer.getvalue()).hexdigest()

    @classmethod
    def load(cls, path) -> "ModalMatrices":
        """The arrays of a modal rotor's ``.npz``, validated."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except FileNotFoundError:
            raise ParameterError(f"matrices={str(path)!r} is not allowed: no such file (a modal "
                                 "rotor's .npz lies beside its TOML)") from None
        except (OSError, ValueError) as exc:
            raise ParameterError(f"matrices={str(path)!r} cannot be read as an .npz: "
                                 f"{exc}") from None
        missing = [k for k in ARRAYS if k not in arrays and k not in ("stress_nodes",
                                                                      "stress_rows")]
        if missing:
            raise ParameterError(f"matrices={str(path)!r} is not allowed: it lacks the arrays "
                                 + ", ".join(missing))
        return cls.from_arrays(arrays, str(path))

    def save(self, path) -> None:
        """Write the arrays as an ``.npz`` (OutputError if it cannot be written)."""
        path = Path(path)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "wb") as handle:
                np.savez_compressed(handle, **self.arrays)
        except OSError as exc:
            raise OutputError(f"cannot write the rotor's matrices {str(path)!r}: "
                              f"{exc.strerror}") from None

    def check(self, where: str) -> None:
        a = self.arrays
        n = a["M"].shape[0] if a["M"].ndim == 2 else -1
        nn = a["node_z"].shape[0] if a["node_z"].ndim == 1 else -1
        k = a["stress_nodes"].shape[0]
        shapes = {"M": (n, n), "K": (n, n), "C": (n, n), "G": (n, n), "gravity": (n,),
                  "J": (), "node_z": (nn,), "node_rows": (nn, 2, n),
                  "node_slope_rows": (nn, 2, n), "node_radius": (nn,), "translation": (2, n),
                  "rotation": (2, n), "flexible": (n,), "frequency_hz": (n,),
                  "stress_nodes": (k,), "stress_rows": (k, 2, n)}
        for name, shape in shapes.items():
            if n < 1 or nn < 2 or a[name].shape != shape:
                raise ParameterError(f"{where}: array {name} has shape {a[name].shape}, not "
                                     f"{ARRAYS[name][0]} (n = {n}, nn = {nn})")
            if not np.all(np.isfinite(a[name])):
                raise ParameterError(f"{where}: array {name} is not finite")
        if not np.allclose(a["M"], a["M"].T, rtol=0, atol=1e-12 * np.abs(a["M"]).max()):
            raise ParameterError(f"{where}: M is not symmetric")
        if np.linalg.eigvalsh(a["M"]).min() <= 0:
            raise ParameterError(f"{where}: M is not positive definite")
        if not np.allclose(a["G"], -a["G"].T, rtol=0, atol=1e-12 * max(np.abs(a["G"]).max(),
                                                                         1e-300)):
            raise ParameterError(f"{where}: G is not skew-symmetric")
        if not float(a["J"]) > 0:
            raise ParameterError(f"{where}: J={float(a['J'])} is not allowed: the spin's polar "
                                 "inertia must be > 0")
        if np.any(np.diff(a["node_z"]) <= 0):
            raise ParameterError(f"{where}: node_z must rise along the axis")
        if np.any((a["stress_nodes"] < 0) | (a["stress_nodes"] >= nn)):
            raise ParameterError(f"{where}: stress_nodes must be nodes 0..{nn - 1}")

    # --- derived ------------------------------------------------------------------------------
    def shaped(self, stiffness_scale: float = 1.0, modal_damping: float = 0.0):
        """M, K, the shaft's own damping C and the modal damping: every flexible mode's
        stiffness scaled by ``stiffness_scale``, and a damping ratio ``modal_damping`` on each
        (C_modal = M Phi diag(2 zeta w) Phi^T M over the modes Phi of (K, M))."""
        a = self.arrays
        flexible = a["flexible"] > 0.5
        scale = np.where(flexible, math.sqrt(stiffness_scale), 1.0)
        K = a["K"] * np.outer(scale, scale)
        modal = np.zeros_like(K)
        if modal_damping > 0:
            w2, vectors = _modes(a["M"], K)
            w = np.sqrt(np.clip(w2, 0.0, None)) * flexible_of(vectors, flexible)
            modal = a["M"] @ vectors @ np.diag(2 * modal_damping * w) @ vectors.T @ a["M"]
            modal = 0.5 * (modal + modal.T)
        return a["M"], K, a["C"].copy(), modal

    def node_of(self, z: float) -> int:
        return int(np.argmin(np.abs(self.arrays["node_z"] - z)))


def _modes(M, K):
    import scipy.linalg
    return scipy.linalg.eigh(K, M)


def flexible_of(vectors: np.ndarray, flexible: np.ndarray) -> np.ndarray:
    """1 for a mode (column of ``vectors``) that lies mostly in the flexible coordinates."""
    share = (vectors[flexible] ** 2).sum(axis=0) / (vectors ** 2).sum(axis=0)
    return (share > 0.5).astype(float)


def sagged_shape(M: np.ndarray, K: np.ndarray, gravity: np.ndarray, support_rows: list,
                 shares: np.ndarray) -> np.ndarray:
    """The static shape q (n,) of the rotor held at the points of ``support_rows`` (each (2, n))
    by the forces ``shares`` along -X (N, each plane's share of the weight): K q = f_g -
    sum_a B_a^T (W_a, 0), with the supports' points at zero. Zero with no support."""
    n = M.shape[0]
    if not support_rows:
        return np.zeros(n)
    force = gravity.copy()
    for rows, share in zip(support_rows, shares):
        force = force - rows[0] * share
    constraints = np.vstack(support_rows)
    # the KKT system [K B^T; B 0] [q; l] = [f; 0], least squares (K is singular in the rigid
    # modes, which the supports fix)
    size = n + constraints.shape[0]
    system = np.zeros((size, size))
    system[:n, :n] = K
    system[:n, n:] = constraints.T
    system[n:, :n] = constraints
    rhs = np.concatenate([force, np.zeros(constraints.shape[0])])
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    return solution[:n]


# --- what a run of a modal rotor shows ------------------------------------------------------------
MODE_KINDS = {0: "rigid", 1: "flexible", 2: "correction"}


def mode_pairs(structure) -> list[dict]:
    """The modal rotor's mode pairs (the X plane's coordinate k and the Y plane's k + r): each
    one's free-free frequency (Hz, with the run's stiffness_scale) and kind (``rigid``,
    ``flexible``, ``correction``)."""
    r = structure.n // 2
    hz = structure.extras["mode_hz"]
    kinds = structure.extras.get("mode_kinds")
    return [{"pair": k, "x": k, "y": k + r, "frequency_hz": float(hz[k]),
             "kind": MODE_KINDS[int(round(kinds[k]))] if kinds is not None else "flexible"}
            for k in range(r)]


def modal_energies(structure, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """Each mode pair's energy (J), shape (rows, r): 1/2 (u'^2 + v'^2) + 1/2 w^2 (u^2 + v^2) on
    the mass-normalised coordinates (``q``, ``qdot`` shape (rows, n)); the gyroscopic coupling
    moves energy between the pairs and does no work."""
    r = structure.n // 2
    w2 = np.diag(structure.K)
    e = 0.5 * qdot ** 2 + 0.5 * w2[None, :] * q ** 2
    return e[:, :r] + e[:, r:]


def bending_stress(structure, q: np.ndarray) -> np.ndarray:
    """The bending stress (Pa) at each stress node's outer fibre, shape (rows, k): the
    resultant of the moments about X and Y (rows of the modal file)."""
    rows = structure.extras["stress_rows"]
    if len(rows) == 0:
        return np.zeros((len(q), 0))
    sx = q @ rows[:, 0, :].T
    sy = q @ rows[:, 1, :].T
    return np.hypot(sx, sy)


def deflection(structure, q: np.ndarray) -> np.ndarray:
    """Each node's bending deflection (m), shape (rows, nn): its (X, Y) less the rigid-body
    motion (the mass-weighted best line: translation and rotation modes), as a magnitude."""
    rows = structure.extras["node_rows"]                  # (nn, 2, n)
    rigid = structure.extras["rigid_projector"]           # (n, n)
    bent = q - q @ rigid.T
    return np.hypot(bent @ rows[:, 0, :].T, bent @ rows[:, 1, :].T)


# the modal matrices already read or made in this process, by SHA-256 and by (file, mtime,
# size)
_MATRICES: dict = {}


def load_matrices(name: str, source: str, sha256: str | None):
    """A modal rotor's matrices: those of ``sha256`` if already read or made here, else the
    ``.npz`` ``name`` (beside the rotor file ``source``, or a shipped rotor's)."""
    if not name:                       # made in this process and not saved
        return _MATRICES[sha256]
    path = Path(name)
    if not path.is_absolute():
        if source == "shipped":
            path = Path(str(resources.files("rotordrop.rotors").joinpath(f"shipped/{name}")))
        elif source and source != "case":
            path = Path(source).parent / name
    try:
        stamp = path.stat()
        key = (str(path.resolve()), stamp.st_mtime_ns, stamp.st_size)
    except OSError:
        key = None
    if key is not None and key in _MATRICES and (not sha256 or
                                                 _MATRICES[key].sha256 == sha256):
        return _MATRICES[key]
    matrices = ModalMatrices.load(path)
    if sha256 and sha256 not in (matrices.sha256, matrices.archive_digest()):
        raise ParameterError(f"matrices={str(path)!r} is not allowed: its arrays are not the "
                             f"ones the rotor was made with (SHA-256 {matrices.sha256[:12]}..., "
                             f"expected {sha256[:12]}...); convert the rotor again")
    if key is not None:
        _MATRICES[key] = matrices
    return remember_matrices(matrices)


def remember_matrices(matrices):
    """Keep ``matrices`` for the rotors of this process that name their SHA-256."""
    return _MATRICES.setdefault(matrices.sha256, matrices)


def is_kept(sha256: str | None) -> bool:
    """Whether matrices of this SHA-256 were read or made in this process."""
    return sha256 in _MATRICES
