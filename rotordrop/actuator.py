"""The magnetic bearing's linear model: what the closed loop of a levitated rotor should do.

This module derives, independently of the kernels, what :mod:`rotordrop.kernels` must
reproduce when the rotor floats without contact: the force-current and force-displacement
coefficients of eq. 15 at an operating current, the state matrix of one axis of the levitated
rotor under the ``pd`` law with the magnetic actuator, and its modes. :func:`pencil_modes`
identifies modes from a simulated free response (the matrix-pencil method), so that a run can
be compared with the eigenvalues. Used by the verification check ``closed_loop_modes`` and the
tests.

Per axis the linear model has five states, ``[x_disk, x_journal, v_disk, v_journal, i]``
(m, m, m/s, m/s, A): the disk (Md) on the shaft (Ks, Cs) with its damping to ground (Cd), the
journal (Ms) pulled by the magnet pair f = k_i i + k_s' x, and the current following its
command i_cmd = (f_cmd - k_s x) / k_i through the first-order loop 2 pi B. The controller
compensates the nominal k_s = F_sat / s0 (the one it knows); the magnet's true stiffness at the
operating current i_op is k_s' = k_s (1 + (i_op / i0)^2), so an axis that carries the weight
(X, with i_op = -W / k_i) keeps a residual negative stiffness k_s (i_op / i0)^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .params import Params


@dataclass(frozen=True)
class Mode:
    """One closed-loop mode: eigenvalue s (1/s), undamped natural frequency |s| / 2 pi (Hz),
    damped frequency |Im s| / 2 pi (Hz), damping ratio -Re s / |s| (1)."""

    eigenvalue: complex
    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float

    @classmethod
    def of(cls, s: complex) -> "Mode":
        return cls(complex(s), abs(s) / (2 * math.pi), abs(s.imag) / (2 * math.pi),
                   -s.real / abs(s) if s else 0.0)


def coefficients(p: Params, i_op: float = 0.0) -> tuple[float, float]:
    """(k_i in N/A, k_s in N/m) of one magnet pair at x = 0 and current ``i_op`` (A), from
    eq. 14 differentiated by hand: k_i = 4 k i0 / s0^2 = F_sat / i0 at any current that
    saturates neither magnet, k_s = (F_sat / s0) (1 + (i_op / i0)^2)."""
    return p.amb_capacity / p.amb_i0, p.amb_capacity / p.amb_gap * (1 + (i_op / p.amb_i0) ** 2)


def operating_current(p: Params, axis: str) -> float:
    """The current (A) that holds the levitated rotor at the centre: -W / k_i on X (the weight
    W = (Md + Ms) g, pulled up), 0 on Y."""
    return -(p.Md + p.Ms) * p.g / (p.amb_capacity / p.amb_i0) if axis == "X" else 0.0


def closed_loop_matrix(p: Params, axis: str = "X") -> np.ndarray:
    """State matrix A (shape (5, 5), SI) of one axis of the levitated rotor under ``pd`` with
    the magnetic actuator, linearised at the centre; states as in the module docstring."""
    k_i, k_s_true = coefficients(p, operating_current(p, axis))
    k_s_known = p.amb_capacity / p.amb_gap
    rate = 2 * math.pi * p.amb_bandwidth_hz
    a = np.zeros((5, 5))
    a[0, 2] = a[1, 3] = 1.0
    a[2] = np.array([-p.Ks, p.Ks, -(p.Cs + p.Cd), p.Cs, 0.0]) / p.Md
    a[3] = np.array([p.Ks, -p.Ks + k_s_true, p.Cs, -p.Cs, k_i]) / p.Ms
    # i' = rate (i_cmd - i), i_cmd = (-P x - D v - k_s x) / k_i
    a[4] = rate * np.array([0.0, -(p.pd_P + k_s_known) / k_i, 0.0, -p.pd_D / k_i, -1.0])
    return a


def closed_loop_modes(p: Params, axis: str = "X") -> list[Mode]:
    """The oscillating modes of :func:`closed_loop_matrix` (one per conjugate pair), slowest
    first, and the real ones after them."""
    eig = scipy.linalg.eigvals(closed_loop_matrix(p, axis))
    pairs = sorted((s for s in eig if s.imag > 0), key=lambda s: abs(s))
    real = sorted((s for s in eig if s.imag == 0), key=lambda s: abs(s))
    return [Mode.of(s) for s in pairs + real]


def pencil_modes(t: np.ndarray, signals: np.ndarray, order: int) -> list[Mode]:
    """Modes of a sampled free response by the matrix-pencil method (Hua and Sarkar 1990).

    Parameters
    ----------
    t : ndarray, shape (n,)
        Equally spaced sample times (s).
    signals : ndarray, shape (n,) or (m, n)
        One or more outputs of the same linear system (their means are not removed).
    order : int
        Number of poles to keep (the state count of the system that produced the response).

    Returns
    -------
    list of Mode
        Oscillating modes (one per conjugate pair) slowest first, then the real ones.
    """
    signals = np.atleast_2d(np.asarray(signals, dtype=float))
    ts = float(t[1] - t[0])
    n = signals.shape[1]
    rows = n // 3
    blocks = [scipy.linalg.hankel(s[:n - rows], s[n - rows - 1:]) for s in signals]
    hankel = np.vstack(blocks)
    _, _, vh = np.linalg.svd(hankel, full_matrices=False)
    v = vh[:order].T
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    s = np.log(z.astype(complex)) / ts
    pairs = sorted((x for x in s if x.imag > 1e-9 * abs(x)), key=lambda x: abs(x))
    real = sorted((x for x in s if abs(x.imag) <= 1e-9 * abs(x)), key=lambda x: abs(x))
    return [Mode.of(x) for x in pairs + [complex(x.real, 0.0) for x in real]]
