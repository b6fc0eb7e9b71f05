"""The right-hand side of the paper's 11-degree-of-freedom model (docs/model.md), its energy terms,
and the call sites of the scipy reference path: the fast path of the ``paper`` rotor.
"""

import math

import numpy as np
from numba import njit

from .actuator import amb_station, law_at
from .contact import (_spin_sign, contact_energy, contact_forces, friction_slope,
                      ring_accelerations, rolling_torque, station_dissipation)
from .layout import (A_CLIPPED, A_DDOT, A_DELTA, A_FCX, A_FCY, A_FMU, A_FX, A_FY, A_ICX, A_ICY,
                     A_LAW, A_N, A_NEL, A_NX, A_NY, A_SLIP, EN_CONTACT, EN_GRAVITY, EN_HOUSING,
                     EN_KIN_DISK, EN_KIN_HOUSING, EN_KIN_JOURNAL, EN_KIN_RING, EN_RING, EN_SHAFT,
                     EN_TORSION, E_CONTACT, E_DISK, E_DISK_TORSION, E_HOUSING, E_RING,
                     E_RING_ROTATION, E_ROLLING, E_SHAFT, E_SHAFT_TORSION, E_SLIDING, INT_MINER,
                     INT_N, IX, IY, KERNEL, NAUX, NDOF, NY, PD, PS, Q_CB, Q_CBPSI, Q_CD, Q_CDPSI,
                     Q_CLEARANCE, Q_COUPLED, Q_CS, Q_CSPSI, Q_ED, Q_G, Q_IJB, Q_IJD, Q_IJS, Q_IMB,
                     Q_IMD, Q_IMS, Q_JB, Q_JD, Q_JS, Q_KB, Q_KHX, Q_KHY, Q_KS, Q_KSPSI,
                     Q_LOADCONST, Q_MB, Q_MD, Q_MGS, Q_MH, Q_MS, Q_MUPSI, Q_MUS, Q_N0, Q_RB,
                     Q_RINGGRAVITY, Q_RM, Q_RS, Q_SLIP_MOBILITY, Q_STICK_TAU, Q_TD, Q_WEPS, REC_Y,
                     VXB, VXD, VXH, VXS, VYB, VYD, VYH, VYS, WB, WD, WS, W_AMB, W_LOAD,
                     W_UNBALANCE, XB, XD, XH, XS, YB, YD, YH, YS)
from .thermal import miner_rate


@njit(**KERNEL, _nrt=False, inline="always")
def stick_correction(y, slip, f_mu, slope, tau, n_force, nx, ny, ddot, r, fx, fy, sign_wb, q):
    """The adaptive solver's semi-implicit treatment of sticking: the change (N) of the
    friction force that a linearly implicit Euler step of ``tau`` (s) gives the slip.

    With slope k = N mu'(u) > 0 (N s/m) and m* the slip's effective mass, the friction law
    relaxes the slip at the rate lambda = k / m*, beyond the explicit step's stability when
    lambda h > 3.3. The force is taken at the slip the implicit step predicts,
    F + k (u_pred - u) with u_pred - u = tau du/dt / (1 + tau lambda): the quasi-steady slip,
    where du/dt = 0, and so the force on the slow motion, are those of the law itself, while
    the fast relaxation slows from lambda to lambda / (1 + tau lambda) < 1/tau.
    du/dt is the slip's acceleration under every force, the friction ``f_mu`` included, and
    the turning of the contact normal; ``fx``, ``fy`` is the AMB force on the journal (N).
    """
    xs, ys, ps = y[XS], y[YS], y[PS]
    xd, yd, pd = y[XD], y[YD], y[PD]
    xb, yb = y[XB], y[YB]
    xh, yh = y[XH], y[YH]
    vxs, vys, ws = y[VXS], y[VYS], y[WS]
    vxb, vyb, wb = y[VXB], y[VYB], y[WB]
    g = q[Q_G]
    # accelerations of journal and ring under the forces other than friction
    axs = (-q[Q_CS] * (vxs - y[VXD]) - q[Q_KS] * (xs - xd) + q[Q_MGS] * g - n_force * nx
           + fx) * q[Q_IMS]
    ays = (-q[Q_CS] * (vys - y[VYD]) - q[Q_KS] * (ys - yd) - n_force * ny + fy) * q[Q_IMS]
    aws = (-q[Q_CSPSI] * (ws - y[WD]) - q[Q_KSPSI] * (ps - pd)) * q[Q_IJS]
    axb = (-q[Q_CB] * (vxb - y[VXH]) - q[Q_KB] * (xb - xh) + n_force * nx
           + q[Q_MB] * q[Q_RINGGRAVITY] * g) * q[Q_IMB]
    ayb = (-q[Q_CB] * (vyb - y[VYH]) - q[Q_KB] * (yb - yh) + n_force * ny) * q[Q_IMB]
    awb = (-q[Q_CBPSI] * wb - q[Q_MUPSI] * (q[Q_N0] + n_force) * q[Q_RM] * sign_wb) * q[Q_IJB]
    dvx = vxs - vxb
    dvy = vys - vyb
    tangential = -dvx * ny + dvy * nx
    udot = (-(axs - axb) * ny + (ays - ayb) * nx + q[Q_RS] * aws - q[Q_RB] * awb
            - ddot * tangential / r - q[Q_SLIP_MOBILITY] * f_mu)
    lam = slope * q[Q_SLIP_MOBILITY]
    return slope * tau * udot / (1.0 + tau * lam)


@njit(**KERNEL, _nrt=False, inline="always")
def journal_forces(y, q, law):
    """What the magnetic bearing and the contact exert on the journal at state ``y`` under
    law ``law``: the AMB's delivered force (fx, fy, N), its commanded force (fcx, fcy, N), its
    current commands (icx, icy, A), whether one was clipped, the currents' rates (A/s); the
    contact's penetration delta (m), normal force N and its elastic part (N), friction F_mu
    (N, with the adaptive solver's stick treatment), slip (m/s), penetration rate (m/s) and
    normal (nx, ny)."""
    xs, ys, ws = y[XS], y[YS], y[WS]
    vxs, vys, wb = y[VXS], y[VYS], y[WB]
    ex = xs - y[XB]
    ey = ys - y[YB]
    r = math.sqrt(ex * ex + ey * ey)
    inv_r = 1.0 / r

    # magnetic bearing force on the journal: what the law commands, then what the AMB delivers
    fx, fy, fcx, fcy, icx, icy, clipped, dix, diy = amb_station(law, xs, ys, vxs, vys, y[IX],
                                                                y[IY], q)

    # contact between journal and inner ring
    delta, n_force, n_elastic, f_mu, slip, ddot, nx, ny = contact_forces(
        ex, ey, r, inv_r, vxs - y[VXB], vys - y[VYB], ws, wb, q)
    if delta > 0.0:
        tau = q[Q_STICK_TAU]
        if tau > 0.0:
            slope = friction_slope(slip, q) * n_force
            if slope > 0.0:
                f_mu += stick_correction(y, slip, f_mu, slope, tau, n_force, nx, ny, ddot, r,
                                         fx, fy, _spin_sign(wb, q[Q_WEPS]), q)
                # a predicted slip beyond the ramp slides: no more than the law's largest force
                limit = q[Q_MUS] * n_force
                f_mu = min(limit, max(-limit, f_mu))
    return (fx, fy, fcx, fcy, icx, icy, clipped, dix, diy, delta, n_force, n_elastic, f_mu,
            slip, ddot, nx, ny)


@njit(**KERNEL, _nrt=False, inline="always")
def _store_auxiliary(aux, n_force, f_mu, slip, delta, nx, ny, fx, fy, n_elastic, ddot, fcx, fcy,
                     icx, icy, clipped, law):
    aux[A_N] = n_force
    aux[A_FMU] = f_mu
    aux[A_SLIP] = slip
    aux[A_DELTA] = delta
    aux[A_NX] = nx
    aux[A_NY] = ny
    aux[A_FX] = fx
    aux[A_FY] = fy
    aux[A_NEL] = n_elastic
    aux[A_DDOT] = ddot
    aux[A_FCX] = fcx
    aux[A_FCY] = fcy
    aux[A_ICX] = icx
    aux[A_ICY] = icy
    aux[A_CLIPPED] = clipped
    aux[A_LAW] = law


@njit(**KERNEL, _nrt=False, inline="always")
def rhs(y, sin_pd, cos_pd, q, law, dy, aux):
    """Right-hand side of the 11 equations of docs/model.md plus the energy quadratures.

    Parameters
    ----------
    y : ndarray, shape (NY,)
        State (m, rad, m/s, rad/s, J, N s).
    sin_pd, cos_pd : float
        sin and cos of the disk angle y[PD] (passed in so that RK4 can avoid recomputing them).
    q : ndarray, shape (NQP,)
        Prepared parameters.
    law : int
        The control law in force (``LAW_OFF``, ``CONTROL_*``; see :func:`law_at`).
    dy : ndarray, shape (NY,)
        Output: time derivative of ``y``.
    aux : ndarray, shape (NAUX,)
        Output: contact and control quantities at this state.
    """
    xd, yd, pd = y[XD], y[YD], y[PD]
    xs, ys, ps = y[XS], y[YS], y[PS]
    xb, yb = y[XB], y[YB]
    xh, yh = y[XH], y[YH]
    vxd, vyd, wd = y[VXD], y[VYD], y[WD]
    vxs, vys, ws = y[VXS], y[VYS], y[WS]
    vxb, vyb, wb = y[VXB], y[VYB], y[WB]
    vxh, vyh = y[VXH], y[VYH]

    g = q[Q_G]
    md = q[Q_MD]
    ed = q[Q_ED]
    sign_wd = _spin_sign(wd, q[Q_WEPS])
    sign_wb = _spin_sign(wb, q[Q_WEPS])

    (fx, fy, fcx, fcy, icx, icy, clipped, dy[IX], dy[IY], delta, n_force, n_elastic, f_mu, slip,
     ddot, nx, ny) = journal_forces(y, q, law)
    # contact force on the journal: -N n - F_mu t, with t = (-ny, nx)
    fjx = -n_force * nx + f_mu * ny
    fjy = -n_force * ny - f_mu * nx

    # disk: rotation first, its acceleration enters the translation
    if q[Q_LOADCONST] != 0.0:
        t_load = q[Q_TD]
    else:
        t_load = q[Q_TD] * sign_wd
    cs = q[Q_CS]
    cd_ = q[Q_CD]
    ks = q[Q_KS]
    cspsi = q[Q_CSPSI]
    kspsi = q[Q_KSPSI]
    torque_d = (-(cspsi + q[Q_CDPSI]) * wd + cspsi * ws - kspsi * (pd - ps) - t_load
                - md * g * ed * sin_pd)
    wd2 = wd * wd
    fxd = -(cs + cd_) * vxd + cs * vxs - ks * (xd - xs) + md * g + md * ed * wd2 * cos_pd
    fyd = -(cs + cd_) * vyd + cs * vys - ks * (yd - ys) + md * ed * wd2 * sin_pd
    if q[Q_COUPLED] != 0.0:
        ad = (torque_d + ed * (sin_pd * fxd - cos_pd * fyd)) * q[Q_IJD]
    else:
        ad = torque_d * q[Q_IJD]
    dy[WD] = ad
    dy[VXD] = (fxd + md * ed * ad * sin_pd) * q[Q_IMD]
    dy[VYD] = (fyd - md * ed * ad * cos_pd) * q[Q_IMD]

    # journal
    dy[VXS] = (-cs * (vxs - vxd) - ks * (xs - xd) + q[Q_MGS] * g + fjx + fx) * q[Q_IMS]
    dy[VYS] = (-cs * (vys - vyd) - ks * (ys - yd) + fjy + fy) * q[Q_IMS]
    dy[WS] = (-cspsi * (ws - wd) - kspsi * (ps - pd) - f_mu * q[Q_RS]) * q[Q_IJS]

    # inner ring, outer ring and housing
    ring_g = q[Q_RINGGRAVITY] * g
    t_roll = rolling_torque(n_force, sign_wb, q)
    dy[VXB], dy[VYB], dy[WB], dy[VXH], dy[VYH] = ring_accelerations(
        xb, yb, vxb, vyb, wb, xh, yh, vxh, vyh, fjx, fjy, f_mu, t_roll, ring_g, 0.0, 0.0, q)

    # kinematics
    for i in range(NDOF):
        dy[i] = y[NDOF + i]

    # energy quadratures
    dvsx = vxs - vxd
    dvsy = vys - vyd
    dws = ws - wd
    dy[E_SHAFT] = cs * (dvsx * dvsx + dvsy * dvsy)
    dy[E_DISK] = cd_ * (vxd * vxd + vyd * vyd)
    dy[E_SHAFT_TORSION] = cspsi * dws * dws
    dy[E_DISK_TORSION] = q[Q_CDPSI] * wd2
    (dy[E_RING], dy[E_RING_ROTATION], dy[E_HOUSING], dy[E_CONTACT], dy[E_SLIDING],
     dy[E_ROLLING]) = station_dissipation(vxb, vyb, wb, vxh, vyh, n_force, n_elastic, ddot, f_mu,
                                          slip, t_roll, q)
    if q[Q_COUPLED] != 0.0:
        dy[W_UNBALANCE] = 0.0
    else:
        dy[W_UNBALANCE] = md * ed * ((wd2 * cos_pd + ad * sin_pd) * vxd
                                     + (wd2 * sin_pd - ad * cos_pd) * vyd)
    dy[W_LOAD] = -t_load * wd
    dy[W_AMB] = fx * vxs + fy * vys
    dy[INT_N] = n_force
    dy[INT_MINER] = miner_rate(n_force, wb, q)

    _store_auxiliary(aux, n_force, f_mu, slip, delta, nx, ny, fx, fy, n_elastic, ddot, fcx, fcy,
                     icx, icy, clipped, law)


@njit(**KERNEL, _nrt=False)
def recorded_auxiliary(y, q, law, aux):
    """The auxiliary values of :func:`rhs` at state ``y`` under law ``law``, into ``aux``
    (shape (NAUX,)), without the accelerations: what a recorded row of the adaptive solver
    holds beside its interpolated state. The same arithmetic as :func:`rhs`'s (one
    :func:`journal_forces`), at about a third of its cost."""
    (fx, fy, fcx, fcy, icx, icy, clipped, _dix, _diy, delta, n_force, n_elastic, f_mu, slip,
     ddot, nx, ny) = journal_forces(y, q, law)
    _store_auxiliary(aux, n_force, f_mu, slip, delta, nx, ny, fx, fy, n_elastic, ddot, fcx, fcy,
                     icx, icy, clipped, law)


@njit(**KERNEL, _nrt=False)
def rhs_called(y, sin_pd, cos_pd, q, law, dy, aux):
    """:func:`rhs` as a called function (``q`` the array), for call sites that run seldom:
    each inlined copy of the right-hand side costs seconds of compilation."""
    rhs(y, sin_pd, cos_pd, q, law, dy, aux)


@njit(**KERNEL)
def rhs_ode(t, y, q, law):
    """``fun(t, y)`` for scipy's ``solve_ivp`` under control law ``law``: the same right-hand
    side, shape (NY,) -> (NY,)."""
    dy = np.empty(NY)
    aux = np.empty(NAUX)
    rhs(y, math.sin(y[PD]), math.cos(y[PD]), q, law, dy, aux)
    return dy


@njit(**KERNEL)
def auxiliary(y, q, law, aux):
    """Fill ``aux`` (shape (NAUX,)) for state ``y`` under law ``law``; returns nothing."""
    dy = np.empty(NY)
    rhs(y, math.sin(y[PD]), math.cos(y[PD]), q, law, dy, aux)


@njit(**KERNEL)
def auxiliary_series(ts, ys, q, switch_t, out):
    """The auxiliary values of :func:`rhs` at each column of ``ys`` (shape (NY, n)), at times
    ``ts`` (shape (n,), s; the law in force from :func:`law_at` with ``switch_t``), into ``out``
    (shape (n, NAUX)): the reference path's forces at the solver's steps."""
    y = np.empty(NY)
    aux = np.empty(NAUX)
    for j in range(ys.shape[1]):
        for i in range(NY):
            y[i] = ys[i, j]
        auxiliary(y, q, law_at(ts[j], q, switch_t), aux)
        for i in range(NAUX):
            out[j, i] = aux[i]


@njit(**KERNEL, _nrt=False)
def energy_terms(y, q, out):
    """Mechanical energy of state ``y`` by term (J), written to ``out`` (shape (NEN,)).

    Kinetic energy of disk (its mass centre in the coupled unbalance form, its geometric centre
    in the paper's form), journal, inner ring, housing; spring energy of shaft, torsion,
    ring-to-housing, housing support and contact; gravity (reference: the bearing centre).
    """
    ed = q[Q_ED]
    md = q[Q_MD]
    g = q[Q_G]
    pd = y[PD]
    vxd = y[VXD]
    vyd = y[VYD]
    wd = y[WD]
    if q[Q_COUPLED] != 0.0:
        vcx = vxd - ed * wd * math.sin(pd)
        vcy = vyd + ed * wd * math.cos(pd)
    else:
        vcx = vxd
        vcy = vyd
    out[EN_KIN_DISK] = 0.5 * md * (vcx * vcx + vcy * vcy) + 0.5 * q[Q_JD] * wd * wd
    out[EN_KIN_JOURNAL] = (0.5 * q[Q_MS] * (y[VXS] ** 2 + y[VYS] ** 2)
                           + 0.5 * q[Q_JS] * y[WS] ** 2)
    out[EN_KIN_RING] = (0.5 * q[Q_MB] * (y[VXB] ** 2 + y[VYB] ** 2)
                        + 0.5 * q[Q_JB] * y[WB] ** 2)
    out[EN_KIN_HOUSING] = 0.5 * q[Q_MH] * (y[VXH] ** 2 + y[VYH] ** 2)
    out[EN_SHAFT] = 0.5 * q[Q_KS] * ((y[XD] - y[XS]) ** 2 + (y[YD] - y[YS]) ** 2)
    out[EN_TORSION] = 0.5 * q[Q_KSPSI] * (y[PD] - y[PS]) ** 2
    out[EN_RING] = 0.5 * q[Q_KB] * ((y[XB] - y[XH]) ** 2 + (y[YB] - y[YH]) ** 2)
    out[EN_HOUSING] = 0.5 * (q[Q_KHX] * y[XH] ** 2 + q[Q_KHY] * y[YH] ** 2)
    out[EN_CONTACT] = contact_energy(
        math.sqrt((y[XS] - y[XB]) ** 2 + (y[YS] - y[YB]) ** 2) - q[Q_CLEARANCE], q)
    ring_g = q[Q_RINGGRAVITY] * g
    out[EN_GRAVITY] = (-md * g * (y[XD] + ed * math.cos(pd)) - q[Q_MGS] * g * y[XS]
                       - ring_g * (q[Q_MB] * y[XB] + q[Q_MH] * y[XH]))


@njit(**KERNEL)
def energy_series(rec, q, out):
    """``energy_terms`` of every row of ``rec`` (shape (n, NREC)) into ``out`` (shape (n, NEN))."""
    y = np.empty(NY)
    for row in range(rec.shape[0]):
        for i in range(NY):
            y[i] = rec[row, REC_Y + i]
        energy_terms(y, q, out[row])

