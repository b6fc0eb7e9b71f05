"""The levitated rotor's linearised closed loop against spin speed: its modes and Campbell diagram.

:func:`closed_loop` builds, independently of the kernels, the state matrix of any rotor
structure (:mod:`rotordrop.rotors.structure`) floating without contact under the pd law at each
AMB plane, at a constant spin W (so W' = 0), with the ideal actuator (f = -P x - D v) or the
magnetic one (f = k_i i + k_s' x with the current loop i' = 2 pi B (i_cmd - i) and
i_cmd = (-P x - D v - k_s x) / k_i; eq. 15 at each plane's operating current, which carries its
share of the weight on X). States: q, q' and, magnetic, (ix, iy) per plane.

:func:`modes` (``rotordrop modes``) sweeps the speed and classifies each oscillating mode:
``frequency_hz`` = Im(lambda) / 2 pi (the damped natural frequency), ``damping_ratio`` =
-Re(lambda) / |lambda|, ``whirl`` forward (the orbit turns with the spin, about +z) or
backward (``none`` for the axial mode of a rotor with faces and a thrust AMB, whose ``kind`` is
``axial``), and ``kind`` by where the mode's kinetic energy lies: ``cylindrical`` (80 % or more
in the rotor's translation), ``conical`` (80 % or more in its tilt about the centre of mass),
``bending`` (half or more in deformation), ``mixed`` otherwise. Writes ``campbell.csv`` and
``campbell.svg``.

Signs (Friswell et al., "Dynamics of Rotating Machines"): X, Y, z right-handed, the spin
positive about +z; a forward whirl's orbit turns from +X towards +Y. For an eigenvalue
lambda = sigma + i omega with omega > 0 and eigenvector components (X, Y) at a point, the orbit
is Re((X, Y) e^(lambda t)); it is forward when |X + i Y| > |X - i Y|.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg

from .errors import ParameterError
from .rotors.structure import Structure, with_linear_stations

KIND_SHARE = 0.8       # a cylindrical or conical mode: this share of its kinetic energy
BENDING_SHARE = 0.5    # a bending mode: this share in deformation
CSV_COLUMNS = ("speed_rad_s", "mode", "frequency_hz", "damping_ratio", "whirl", "kind",
               "natural_frequency_hz", "eigenvalue_real", "eigenvalue_imag")


@dataclass(frozen=True)
class RotorMode:
    """One oscillating closed-loop mode at one speed."""

    speed_rad_s: float
    eigenvalue: complex
    whirl: str
    kind: str

    @property
    def frequency_hz(self) -> float:
        """The damped natural frequency Im(lambda) / 2 pi (Hz)."""
        return self.eigenvalue.imag / (2 * math.pi)

    @property
    def natural_frequency_hz(self) -> float:
        return abs(self.eigenvalue) / (2 * math.pi)

    @property
    def damping_ratio(self) -> float:
        return -self.eigenvalue.real / abs(self.eigenvalue)


def closed_loop(s: Structure, speed: float, actuator: str | None = None) -> np.ndarray:
    """The state matrix of ``s`` levitated by pd at every AMB plane at spin ``speed`` (rad/s);
    ``actuator`` (``ideal`` or ``magnetic``) overrides the stations' own. Linear stations
    (bearings and seals kept linear) add B^T K(W) B and B^T C(W) B at their points."""
    if not s.amb and not s.linear:
        raise ParameterError(f"rotor {s.name!r} has no [amb] or linear station: nothing holds "
                             "it up, so it has no closed-loop modes")
    n = s.n
    minv = np.linalg.inv(s.M)
    shares = s.weight_shares()
    magnetic = [(actuator or st.params.actuator) == "magnetic" for st in s.amb]
    n_i = 2 * sum(magnetic)
    size = 2 * n + n_i
    stiffness, damping = with_linear_stations(s, speed)
    a = np.zeros((size, size))
    a[:n, n:2 * n] = np.eye(n)
    a[n:2 * n, :n] = -minv @ stiffness
    a[n:2 * n, n:2 * n] = -minv @ damping
    col = 2 * n
    for st, share, is_magnetic in zip(s.amb, shares, magnetic):
        p = st.params
        b = st.rows
        force_q = -p.pd_P * b           # ideal: f = -P B q - D B v
        force_v = -p.pd_D * b
        if not is_magnetic:
            a[n:2 * n, :n] += minv @ b.T @ force_q
            a[n:2 * n, n:2 * n] += minv @ b.T @ force_v
            continue
        k_i = p.amb_capacity / p.amb_i0
        k_s = p.amb_capacity / p.amb_gap
        i_op = np.array([-share / k_i, 0.0])  # X carries the plane's weight
        k_s_true = k_s * (1 + (i_op / p.amb_i0) ** 2)
        rate = 2 * math.pi * p.amb_bandwidth_hz
        # f = k_i i + k_s' B q on the rotor; i' = rate ((-(P + k_s) B q - D B v) / k_i - i)
        a[n:2 * n, :n] += minv @ b.T @ (k_s_true[:, None] * b)
        a[n:2 * n, col:col + 2] = minv @ b.T * k_i
        a[col:col + 2, :n] = rate * (-(p.pd_P + k_s) / k_i) * b
        a[col:col + 2, n:2 * n] = rate * (-p.pd_D / k_i) * b
        a[col:col + 2, col:col + 2] = -rate * np.eye(2)
        col += 2
    return a


def _mass_share(s: Structure, basis: np.ndarray | None, phi: np.ndarray) -> float:
    """The share of the kinetic energy phi^H M phi that lies in the span of ``basis``'s rows
    (M-orthogonal projection)."""
    if basis is None:
        return 0.0
    t = basis.T
    gram = t.T @ s.M @ t
    coef = np.linalg.solve(gram, t.T @ s.M @ phi)
    part = t @ coef
    total = np.real(np.conj(phi) @ s.M @ phi)
    return float(np.real(np.conj(part) @ s.M @ part) / total) if total > 0 else 0.0


def _reference_rows(s: Structure) -> list:
    return ([st.rows for st in s.tdb] + [st.rows for st in s.amb]
            + [st.rows for st in s.linear])


def _circular(s: Structure, vectors: np.ndarray) -> list[tuple[np.ndarray, str]]:
    """A repeated pair's eigenvectors (columns of ``vectors``, lateral part) as its forward and
    backward circular combinations."""
    rows = max(_reference_rows(s), key=lambda r: np.abs(r @ vectors).sum())
    xy = rows @ vectors              # (2, 2): X and Y of each vector
    u = xy[0] + 1j * xy[1]           # X + i Y: zero for a backward orbit
    w = xy[0] - 1j * xy[1]           # X - i Y: zero for a forward orbit
    forward = vectors @ np.array([w[1], -w[0]])
    backward = vectors @ np.array([u[1], -u[0]])
    return [(forward, "forward"), (backward, "backward")]


def _whirl(s: Structure, phi: np.ndarray) -> str:
    rows = max(_reference_rows(s), key=lambda r: np.abs(r @ phi).sum())
    x, y = rows @ phi
    return "forward" if abs(x + 1j * y) >= abs(x - 1j * y) else "backward"


def _kind(s: Structure, phi: np.ndarray) -> str:
    translation = _mass_share(s, s.translation, phi)
    tilt = _mass_share(s, s.extras.get("rotation"), phi)
    if translation >= KIND_SHARE:
        return "cylindrical"
    if tilt >= KIND_SHARE:
        return "conical"
    if 1.0 - translation - tilt >= BENDING_SHARE:
        return "bending"
    return "mixed"


def modes_at(s: Structure, speed: float, actuator: str | None = None) -> list[RotorMode]:
    """The oscillating modes (Im lambda > 0) of the closed loop at ``speed`` (rad/s), slowest
    first, each with its whirl and kind."""
    a = closed_loop(s, speed, actuator)
    values, vectors = scipy.linalg.eig(a)
    n = s.n
    # oscillating: Im > 1e-3 |lambda| (an overdamped root that gyroscopics tilt off the real
    # axis by rounding is not a mode)
    keep = [k for k in range(len(values)) if values[k].imag > 1e-3 * abs(values[k])]
    keep.sort(key=lambda k: values[k].imag)
    out = []
    used = set()
    for i, k in enumerate(keep):
        if k in used:
            continue
        group = [j for j in keep if j not in used and abs(values[j] - values[k])
                 <= 1e-7 * abs(values[k])]
        used.update(group)
        if len(group) == 2:
            for (phi, whirl), j in zip(_circular(s, vectors[:n, group]), group):
                out.append(RotorMode(speed, complex(values[j]), whirl, _kind(s, phi)))
        else:
            for j in group:
                phi = vectors[:n, j]
                out.append(RotorMode(speed, complex(values[j]), _whirl(s, phi), _kind(s, phi)))
    out += _axial_modes(s, speed)
    return sorted(out, key=lambda mode: mode.frequency_hz)


def _axial_modes(s: Structure, speed: float) -> list[RotorMode]:
    """A rotor with faces and a thrust AMB: its axial mode, M Zc'' + (Cd_axial + D_z) Zc' +
    P_z Zc = 0 (the thrust AMB's pd on the rigid rotor's mass; the spin does not enter), when
    it oscillates; ``whirl`` none, ``kind`` axial."""
    ax = s.axial
    if not ax or not ax["P_z"] > 0:
        return []
    mass, damping, stiffness = ax["mass"], ax["Cd_axial"] + ax["D_z"], ax["P_z"]
    root = complex(damping * damping - 4.0 * mass * stiffness) ** 0.5
    value = (-damping + root) / (2.0 * mass)
    if not value.imag > 1e-3 * abs(value):
        value = (-damping - root) / (2.0 * mass)
    if not value.imag > 1e-3 * abs(value):
        return []
    return [RotorMode(speed, complex(value), "none", "axial")]


def parse_speeds(text: str) -> list[float]:
    """``START:STOP:N`` (N speeds from START to STOP, inclusive) or ``W1,W2,...`` (rad/s)."""
    try:
        if ":" in text:
            start, stop, count = text.split(":")
            count = int(count)
            start, stop = float(start), float(stop)
            if count < 1 or not (math.isfinite(start) and math.isfinite(stop)) or stop < start:
                raise ValueError
            return [float(v) for v in np.linspace(start, stop, count)]
        values = [float(v) for v in text.split(",") if v.strip()]
        if not values or not all(math.isfinite(v) for v in values):
            raise ValueError
        return values
    except ValueError:
        raise ParameterError(f"--speeds {text!r} is not allowed: write START:STOP:N (N speeds, "
                             "inclusive) or W1,W2,... in rad/s, finite, STOP >= START") from None


def campbell(s: Structure, speeds, actuator: str | None = None) -> list[dict]:
    """One row a mode and a speed (the columns of ``campbell.csv``)."""
    rows = []
    for speed in speeds:
        for k, mode in enumerate(modes_at(s, float(speed), actuator)):
            rows.append({"speed_rad_s": float(speed), "mode": k,
                         "frequency_hz": mode.frequency_hz, "damping_ratio": mode.damping_ratio,
                         "whirl": mode.whirl, "kind": mode.kind,
                         "natural_frequency_hz": mode.natural_frequency_hz,
                         "eigenvalue_real": mode.eigenvalue.real,
                         "eigenvalue_imag": mode.eigenvalue.imag})
    return rows


def campbell_figure(rows: list[dict], title: str, max_hz: float | None = None):
    """The Campbell diagram: each mode's damped frequency against speed as a point (sorted by
    frequency, modes cross, so no line joins them), forward filled and backward open, coloured
    by kind, with the synchronous line 1x."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    colours = {"cylindrical": "#1f77b4", "conical": "#d62728", "bending": "#2ca02c",
               "mixed": "#9467bd"}
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    for kind, colour in colours.items():
        for whirl, face in (("forward", colour), ("backward", "none")):
            pts = [(r["speed_rad_s"], r["frequency_hz"]) for r in rows
                   if r["whirl"] == whirl and r["kind"] == kind]
            if pts:
                x, y = zip(*pts)
                ax.plot(x, y, "o", ms=3.2, mec=colour, mfc=face, mew=0.8, ls="none")
    speeds = sorted({r["speed_rad_s"] for r in rows})
    if speeds:
        w = np.array([speeds[0], speeds[-1]])
        ax.plot(w, w / (2 * math.pi), "k:", lw=0.8)
    handles = [Line2D([], [], color=c, marker="o", ls="none", label=k)
               for k, c in colours.items() if any(r["kind"] == k for r in rows)]
    handles += [Line2D([], [], color="k", marker="o", ls="none", label="forward"),
                Line2D([], [], color="k", marker="o", mfc="none", ls="none", label="backward"),
                Line2D([], [], color="k", ls=":", label="1x (synchronous)")]
    ax.legend(handles=handles, fontsize=6, loc="upper left")
    ax.set_xlabel("spin speed W (rad/s)")
    ax.set_ylabel("damped natural frequency (Hz)")
    if max_hz is not None:
        ax.set_ylim(0, max_hz)
    ax.set_title(title, fontsize=8)
    fig.tight_layout()
    return fig


def modes(rotor="paper", speeds=(0.0, 1000.0, 2000.0), params=None, out=None,
          actuator: str | None = None) -> dict:
    """The levitated rotor's closed-loop modes against speed (``rotordrop modes``).

    Parameters
    ----------
    rotor : Rotor, str or path-like
        The rotor (a shipped name or a rotor file).
    speeds : sequence of float
        Spin speeds (rad/s).
    params : Params or dict, optional
        The run's parameters (the stations' defaults; dotted keys change the rotor).
    out : path-like, optional
        Folder for ``campbell.csv`` and ``campbell.svg``.
    actuator : {"ideal", "magnetic"}, optional
        Override the AMB stations' actuator.

    Returns
    -------
    dict
        ``rows`` (the CSV's), ``rotor``, ``speeds``, ``out``.
    """
    from .io import check_folder, write_csv_atomic, write_svg_atomic
    from .rotors.structure import build
    from .run_plan import resolve
    if actuator not in (None, "ideal", "magnetic"):
        raise ParameterError(f"actuator={actuator!r} is not allowed: choose ideal or magnetic")
    p, r = resolve(params, rotor)
    s = build(r, p)
    speeds = [float(v) for v in speeds]
    if not speeds or not all(math.isfinite(v) for v in speeds):
        raise ParameterError(f"speeds={speeds!r} is not allowed: give finite speeds in rad/s")
    if out is not None:
        out = check_folder(out, "--out")
    rows = campbell(s, speeds, actuator)
    if out is not None:
        write_csv_atomic(Path(out) / "campbell.csv", rows, CSV_COLUMNS)
        write_svg_atomic(Path(out) / "campbell.svg", campbell_figure(
            rows, f"Campbell diagram, rotor {r.name} (pd at every AMB plane)"))
    return {"rows": rows, "rotor": r.name, "speeds": speeds, "out": str(out) if out else None}
