"""A plain Numba transcription of the paper's eleven equations (docs/model.md) and a plain RK4:
the yardstick that `nox -s bench` times the RK4 kernel against, and an independent
transcription that the tests hold the kernel to.

It is written from docs/model.md the way the equations read, and shares no code with
``rotordrop.kernels``: one function of the state that divides by the masses, takes sin and
cos of the disk angle at every evaluation and the regularised signs with their square roots
(D6), and an RK4 loop over preallocated stage arrays. It covers the default model only (D1-D8
at their defaults, the linear contact, the ideal actuator) under ``none``, ``velocity`` or
``whirl`` control, with the AMB on from the start; it integrates the 22 mechanical states and
records the state and the contact force, not the energy quadratures or the metrics.

State order (shape (22,)): Xd, Yd, psi_d, Xs, Ys, psi_s, Xb, Yb, psi_b, Xh, Yh, then their
rates in the same order; the names of ``rotordrop.simulate``'s records.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
from numba import njit

NAMES = ("Xd", "Yd", "psi_d", "Xs", "Ys", "psi_s", "Xb", "Yb", "psi_b", "Xh", "Yh")
STATE_NAMES = NAMES + tuple(f"{name}_dot" for name in NAMES)
# the order of the constants in the array ``c`` that the equations read
CONSTANTS = ("Md", "Ms", "Mb", "Mh", "Jd", "Js", "Jb", "Ks", "Kb", "Kc", "Khx", "Khy", "Ks_psi",
             "Cs_psi", "Cd_psi", "Cb_psi", "Cs", "Cb", "Cc", "Cd", "Chx", "Chy", "ed", "Rs",
             "Rb", "Rm", "g", "Td", "N0", "mu_d", "mu_s", "mu_psi", "v_eps", "w_eps")
CONTROLS = ("none", "velocity", "whirl")


def constants(params=None) -> np.ndarray:
    """Table 1 (or ``params``, a :class:`rotordrop.Params` at the default switches) as the array
    the equations read, in the order of :data:`CONSTANTS` (SI units)."""
    from rotordrop.params import Params
    p = Params() if params is None else params
    defaults = {"contact_force": "clipped", "load_torque": "opposing", "unbalance": "paper",
                "journal_gravity": "Ms", "ring_gravity": False, "friction_law": "coulomb",
                "contact_law": "linear", "actuator": "ideal"}
    for key, value in defaults.items():
        if getattr(p, key) not in (value, str(value).lower()):
            raise ValueError(f"{key}={getattr(p, key)!r}: the plain transcription covers "
                             f"{key}={value} only")
    if p.amb_off_s != 0.0:
        raise ValueError(f"amb_off_s={p.amb_off_s!r}: the plain transcription has the AMB on "
                         "from the start (0)")
    return np.array([float(getattr(p, key)) for key in CONSTANTS])


def initial_state(params=None) -> np.ndarray:
    """The drop's initial state (docs/model.md, "Equations of motion"), shape (22,)."""
    from rotordrop.params import Params
    p = Params() if params is None else params
    y = np.zeros(22)
    y[0], y[1], y[3], y[4] = p.x0, p.y0, p.x0, p.y0
    y[11 + 3], y[11 + 4] = p.vx0, p.vy0
    y[2] = y[5] = p.psi0
    y[11 + 2] = y[11 + 5] = p.omega0
    return y


@njit(cache=True)
def equations(y, c, law, fm, dy):
    """dy/dt of the eleven equations at state ``y`` (shape (22,)) with constants ``c``
    (:data:`CONSTANTS`) under the control law ``law`` (its index in :data:`CONTROLS`) of force
    ``fm`` (N), into ``dy`` (shape (22,)). Returns the contact force N (N)."""
    Md, Ms, Mb, Mh, Jd, Js, Jb = c[0], c[1], c[2], c[3], c[4], c[5], c[6]
    Ks, Kb, Kc, Khx, Khy, Ks_psi = c[7], c[8], c[9], c[10], c[11], c[12]
    Cs_psi, Cd_psi, Cb_psi, Cs, Cb, Cc, Cd, Chx, Chy = (c[13], c[14], c[15], c[16], c[17], c[18],
                                                        c[19], c[20], c[21])
    ed, Rs, Rb, Rm, g, Td, N0 = c[22], c[23], c[24], c[25], c[26], c[27], c[28]
    mu_d, mu_s, mu_psi, v_eps, w_eps = c[29], c[30], c[31], c[32], c[33]

    Xd, Yd, psi_d, Xs, Ys, psi_s, Xb, Yb, _psi_b, Xh, Yh = (y[0], y[1], y[2], y[3], y[4], y[5],
                                                           y[6], y[7], y[8], y[9], y[10])
    vXd, vYd, wd, vXs, vYs, ws, vXb, vYb, wb, vXh, vYh = (y[11], y[12], y[13], y[14], y[15],
                                                          y[16], y[17], y[18], y[19], y[20],
                                                          y[21])

    # contact between journal and inner ring
    ex = Xs - Xb
    ey = Ys - Yb
    r = math.sqrt(ex * ex + ey * ey)
    delta = r - (Rb - Rs)
    N = 0.0
    F_mu = 0.0
    cos_a = 1.0
    sin_a = 0.0
    if delta > 0.0:
        cos_a = ex / r
        sin_a = ey / r
        delta_dot = (vXs - vXb) * cos_a + (vYs - vYb) * sin_a
        N = max(0.0, Kc * delta + Cc * delta_dot)                                  # D2
        u = -(vXs - vXb) * sin_a + (vYs - vYb) * cos_a + Rs * ws - Rb * wb
        if abs(u) <= v_eps:                                                        # D3
            mu = mu_s * u / v_eps
        else:
            mu = math.copysign(mu_d + (mu_s - mu_d) * v_eps / abs(u), u)
        F_mu = mu * N

    # the magnetic bearing: velocity damping, the unit vector regularised (D6), or whirl
    # damping, tangential against the whirl W = (Xs Ys' - Ys Xs') / rho, its sign and the
    # radius regularised (D6: v_eps, and 1/1000 of the clearance)
    f_x = 0.0
    f_y = 0.0
    if law == 1:
        speed = math.sqrt(vXs * vXs + vYs * vYs + v_eps * v_eps)
        f_x = -fm * vXs / speed
        f_y = -fm * vYs / speed
    elif law == 2:
        rho_eps = 1e-3 * (Rb - Rs)
        rho2 = Xs * Xs + Ys * Ys + rho_eps * rho_eps
        rho = math.sqrt(rho2)
        W_rho = Xs * vYs - Ys * vXs  # W rho
        sign_W = W_rho / math.sqrt(W_rho * W_rho + v_eps * v_eps * rho2)
        f_x = fm * sign_W * Ys / rho
        f_y = -fm * sign_W * Xs / rho

    sign_wd = wd / math.sqrt(wd * wd + w_eps * w_eps)                              # D4, D6
    sign_wb = wb / math.sqrt(wb * wb + w_eps * w_eps)
    T_load = Td * sign_wd

    # disk: its rotation first, whose acceleration enters the translation
    acc_psi_d = -((Cs_psi + Cd_psi) * wd - Cs_psi * ws + Ks_psi * (psi_d - psi_s) + T_load
                  + Md * g * ed * math.sin(psi_d)) / Jd
    dy[11] = -((Cs + Cd) * vXd - Cs * vXs + Ks * (Xd - Xs) - Md * g
               - Md * ed * (wd * wd * math.cos(psi_d) + acc_psi_d * math.sin(psi_d))) / Md
    dy[12] = -((Cs + Cd) * vYd - Cs * vYs + Ks * (Yd - Ys)
               - Md * ed * (wd * wd * math.sin(psi_d) - acc_psi_d * math.cos(psi_d))) / Md
    dy[13] = acc_psi_d
    # journal (D1: its weight Ms g)
    dy[14] = -(Cs * (vXs - vXd) + Ks * (Xs - Xd) - Ms * g + N * cos_a - F_mu * sin_a - f_x) / Ms
    dy[15] = -(Cs * (vYs - vYd) + Ks * (Ys - Yd) + N * sin_a + F_mu * cos_a - f_y) / Ms
    dy[16] = -(Cs_psi * (ws - wd) + Ks_psi * (psi_s - psi_d) + F_mu * Rs) / Js
    # inner ring (D7: no gravity on it)
    dy[17] = -(Cb * (vXb - vXh) + Kb * (Xb - Xh) - N * cos_a + F_mu * sin_a) / Mb
    dy[18] = -(Cb * (vYb - vYh) + Kb * (Yb - Yh) - N * sin_a - F_mu * cos_a) / Mb
    dy[19] = -(Cb_psi * wb - F_mu * Rb + sign_wb * mu_psi * (N0 + N) * Rm) / Jb
    # outer ring and housing
    dy[20] = -((Chx + Cb) * vXh - Cb * vXb + (Kb + Khx) * Xh - Kb * Xb) / Mh
    dy[21] = -((Chy + Cb) * vYh - Cb * vYb + (Kb + Khy) * Yh - Kb * Yb) / Mh
    for i in range(11):
        dy[i] = y[11 + i]
    return N


@njit(cache=True)
def integrate(y0, c, law, fm, dt, steps, record_every, out):
    """``steps`` RK4 steps of ``dt`` (s) from ``y0`` (shape (22,)) under law ``law`` of force
    ``fm`` (as for :func:`equations`); every ``record_every``-th
    state, from the first, goes to a row of ``out`` (shape (steps // record_every + 1, 24)):
    time, the 22 states, the contact force N at that state. Returns the rows written and the
    mean contact force, the impulse (the integral of N over time, by RK4's own weights on the
    N of its four stages) over the duration."""
    y = y0.copy()
    k1 = np.empty(22)
    k2 = np.empty(22)
    k3 = np.empty(22)
    k4 = np.empty(22)
    tmp = np.empty(22)
    row = 0
    total = 0.0
    for n in range(steps + 1):
        N = equations(y, c, law, fm, k1)
        if n % record_every == 0:
            out[row, 0] = n * dt
            for i in range(22):
                out[row, 1 + i] = y[i]
            out[row, 23] = N
            row += 1
        if n == steps:
            break
        for i in range(22):
            tmp[i] = y[i] + 0.5 * dt * k1[i]
        N2 = equations(tmp, c, law, fm, k2)
        for i in range(22):
            tmp[i] = y[i] + 0.5 * dt * k2[i]
        N3 = equations(tmp, c, law, fm, k3)
        for i in range(22):
            tmp[i] = y[i] + dt * k3[i]
        N4 = equations(tmp, c, law, fm, k4)
        total += dt / 6.0 * (N + 2.0 * N2 + 2.0 * N3 + N4)
        for i in range(22):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return row, total / (steps * dt) if steps > 0 else N


class Drop(NamedTuple):
    """A drop of :func:`run`: ``rows`` (shape (rows, 24): time, the 22 states of
    :data:`STATE_NAMES`, N), ``wall_s`` the seconds the loop took (compiled beforehand) and
    ``mean_N`` the mean contact force (N: the impulse over the duration)."""

    rows: np.ndarray
    wall_s: float
    mean_N: float


def run(control: str = "velocity", force: float = 40.0, duration: float = 5.0,
        dt: float = 1e-6, record_every: int = 10, params=None) -> Drop:
    """One drop with the plain transcription (:class:`Drop`)."""
    if control not in CONTROLS:
        raise ValueError(f"control={control!r}: the plain transcription covers "
                         f"{', '.join(CONTROLS)}")
    c = constants(params)
    y0 = initial_state(params)
    law = CONTROLS.index(control)
    fm = force if control != "none" else 0.0
    steps = int(round(duration / dt))
    out = np.empty((steps // record_every + 1, 24))
    integrate(y0, c, law, fm, dt, 1, 1, np.empty((2, 24)))     # compile outside the clock
    start = time.perf_counter()
    rows, mean_N = integrate(y0, c, law, fm, dt, steps, record_every, out)
    return Drop(out[:rows], time.perf_counter() - start, mean_N)
