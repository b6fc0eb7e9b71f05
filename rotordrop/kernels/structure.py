"""The right-hand side of any rotor: a linear structure joined to stations (docs/model.md, "Rotors
beyond one plane"), its energy terms, and what every step folds in beside each station's own
metrics.

::

    lateral   M q'' + (C + W G) q' + (K + W' G) q = f_g + sum_s B_s^T f_s
    spin      J p'' + Cp p' + Kp p = sum_s e_s tau_s - e_L T_load(W) - sum_u e_u me g sin(p_u + th)

W = p'_main. Stations: a touch-down bearing (the paper's contact, inner ring and housing, with
the station's own parameter row and seat), an AMB (its law and actuator at its point), an
unbalance (me and phase on its spin). The spins are solved first: p'' enters the unbalance
forces and W' the lateral equations.

The model arrives prepared (:func:`rotordrop.rotors.structure.prepare`) as three arrays: ``qf``
the coefficients, ``qi`` the layout and the sparse matrices' indices (``SI_*``), ``qs`` one
paper-layout row a station and the run's row last.

The linear part (the stations' points, the spins' solve, the lateral rows, the damping powers,
the unbalances' work) is dense loops over ``qf``; a rotor whose ``qi[SI_PATTERN]`` is set (the
paper's) takes instead the straight-line code of :mod:`rotordrop.kernels.pattern`, the same sums
over its non-zero coefficients in the same order: the same bits, the step in about two thirds
of the time.
"""

import math

import numpy as np
from numba import njit

from ..stations.amb import amb_forces, fold_amb, law_at, thrust_force
from ..stations.face import (add_face_energy, face_base_inertia, face_forces, face_rates,
                             face_state, fold_faces)
from ..stations.gap import fold_gap, fold_gaps
from ..stations.linear import linear_station_force, speed_interval
from ..stations.ring import (add_ring_slip_mobility, ring_base_inertia, ring_contact, ring_energy,
                             ring_rates)
from .base import add_base_inertia, base_acceleration
from .friction import _spin_sign, friction_slope
from .layout import (ACTUATOR_MAGNETIC, AQ_E_DAMPING, AQ_W_LOAD, AQ_W_THRUST, AX_CAPZ, AX_CD, AX_DZ,
                     AX_GZ, AX_IMASS, AX_LOAD, AX_MASS, AX_PZ, A_CLIPPED, A_DDOT, A_DELTA, A_FMU,
                     A_FX, A_FY, A_LAW, A_N, A_NX, A_NY, A_SLIP, EX_OFFX, EX_OFFY, FC_STATION,
                     FQ_E_SLIDING, FS_NA, INDEX_MASK, M_MAX_TILT2, NEXTRA, NFC, NFQ, NFS, NLIN, NPT,
                     NRING, NSLIP, NSQ, NSTQ, NUNB, PT_VX, PT_VY, PT_X, PT_Y, Q_ACTUATOR, Q_AMB_GAP,
                     Q_CLEARANCE, Q_COUPLED, Q_G, Q_LOADCONST, Q_MUS, Q_RB, Q_RINGGRAVITY, Q_RS,
                     Q_STICK_TAU, Q_TD, Q_WEPS, RG_PB, RG_XB, RG_YB, SE_GRAVITY, SE_KIN_ROTOR,
                     SE_KIN_SPIN, SE_STRAIN, SE_TORSION, SI_AXIAL, SI_AXQ, SI_CUR, SI_DMP_ELEM,
                     SI_F_AGRAV, SI_F_AXIAL, SI_F_DMP, SI_F_EXTRA, SI_F_FACES, SI_F_FG, SI_F_GYE,
                     SI_F_JINV, SI_F_LAT, SI_F_LIN, SI_F_LSPD, SI_F_MASS, SI_F_PTS, SI_F_SDM,
                     SI_F_SLIP, SI_F_SPIN_J, SI_F_STIFF, SI_F_TRS, SI_F_UNB, SI_GYRO, SI_LOAD, SI_M,
                     SI_MAIN, SI_N, SI_NA, SI_NDMP, SI_NE, SI_NES, SI_NF, SI_NG, SI_NL, SI_NLS,
                     SI_NMOTION, SI_NPOS, SI_NSCRATCH, SI_NBASE, SI_NSDM, SI_NT, SI_NTRS, SI_NU,
                     SI_NY, SI_NZ, SI_PATTERN, SI_QUAD, SI_RING, SI_SDM_ELEM, SI_SPINS, SI_S_FACE,
                     SI_S_FORCES, SI_S_PDD, SI_S_R, SI_S_STICK, SI_S_BASE, SI_S_TORQUE, SI_S_Z,
                     SI_TILT, SL_PXX, SL_PXY, SL_PYX, SL_PYY, SL_SPIN, SQ_W_AMB, SQ_W_BASE,
                     SQ_W_LINEAR, SQ_W_LOAD, SQ_W_SPIN_RATE, SQ_W_UNBALANCE, STATUS_NONFINITE,
                     STATUS_OK, STATUS_PENETRATION, STRUCTURE_KERNEL, ST_E_RING_ROTATION,
                     ST_E_ROLLING, ST_E_SLIDING, UN_COS, UN_ME, UN_SIN)
from .metrics import _auto_switch, _levitation
from .pattern import (pattern_damping, pattern_kinematics, pattern_lateral, pattern_points,
                      pattern_spins, pattern_unbalance_work)
from .points import row_dot as _row, station_point as _point
from .thermal import fold_face_heat, fold_heat


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def header(qi):
    """The first SI_HEAD entries of ``qi`` as a tuple of ints known to be non-negative
    (masked with INDEX_MASK): held in registers, and every array access indexed from them
    needs no wraparound for negative indices. The integrators take it once a chunk."""
    return (qi[0] & INDEX_MASK, qi[1] & INDEX_MASK, qi[2] & INDEX_MASK, qi[3] & INDEX_MASK,
            qi[4] & INDEX_MASK, qi[5] & INDEX_MASK, qi[6] & INDEX_MASK, qi[7] & INDEX_MASK,
            qi[8] & INDEX_MASK, qi[9] & INDEX_MASK, qi[10] & INDEX_MASK, qi[11] & INDEX_MASK,
            qi[12] & INDEX_MASK, qi[13] & INDEX_MASK, qi[14] & INDEX_MASK, qi[15] & INDEX_MASK,
            qi[16] & INDEX_MASK, qi[17] & INDEX_MASK, qi[18] & INDEX_MASK, qi[19] & INDEX_MASK,
            qi[20] & INDEX_MASK, qi[21] & INDEX_MASK, qi[22] & INDEX_MASK, qi[23] & INDEX_MASK,
            qi[24] & INDEX_MASK, qi[25] & INDEX_MASK, qi[26] & INDEX_MASK, qi[27] & INDEX_MASK,
            qi[28] & INDEX_MASK, qi[29] & INDEX_MASK, qi[30] & INDEX_MASK, qi[31] & INDEX_MASK,
            qi[32] & INDEX_MASK, qi[33] & INDEX_MASK, qi[34] & INDEX_MASK, qi[35] & INDEX_MASK,
            qi[36] & INDEX_MASK, qi[37] & INDEX_MASK, qi[38] & INDEX_MASK, qi[39] & INDEX_MASK,
            qi[40] & INDEX_MASK, qi[41] & INDEX_MASK, qi[42] & INDEX_MASK, qi[43] & INDEX_MASK,
            qi[44] & INDEX_MASK, qi[45] & INDEX_MASK, qi[46] & INDEX_MASK, qi[47] & INDEX_MASK,
            qi[48] & INDEX_MASK, qi[49] & INDEX_MASK, qi[50] & INDEX_MASK, qi[51] & INDEX_MASK,
            qi[52] & INDEX_MASK, qi[53] & INDEX_MASK, qi[54] & INDEX_MASK, qi[55] & INDEX_MASK,
            qi[56] & INDEX_MASK, qi[57] & INDEX_MASK, qi[58] & INDEX_MASK, qi[59] & INDEX_MASK,
            qi[60] & INDEX_MASK, qi[61] & INDEX_MASK, qi[62] & INDEX_MASK)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _rotate(s0, c0, d):
    """sin and cos of (psi + d) from s0 = sin psi, c0 = cos psi, by series for small d."""
    if abs(d) > 0.3:
        sd = math.sin(d)
        cd = math.cos(d)
    else:
        d2 = d * d
        sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))))
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)))
    return s0 * cd + c0 * sd, c0 * cd - s0 * sd




@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _spin_terms(qf, at, count, m, y, offset, scr, torque):
    """Each term's torques -c b (b . x) on the spins into scr[torque:torque + m], x =
    y[offset:offset + m] (the angles for a torsion spring, the rates for a spin damper): the
    terms' records (c, b) from qf[at], each m + 1 floats, b with entries 1, -1 and 0, so that
    b . x is an angle difference and its rounding is that of the difference, not of the
    angles."""
    for k in range(count):
        v = _row(qf, at + 1, m, y, offset)
        for j in range(m):
            scr[torque + j] -= qf[at] * qf[at + 1 + j] * v
        at += m + 1


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def unbalance_spin(qi, h, u):
    """The index of the spin that unbalance ``u`` sits on: the integrators carry the sin and
    cos of these spins' angles alone, the only ones the right-hand side reads."""
    return qi[h[SI_SPINS] + h[SI_NT] + u] & INDEX_MASK


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def first_on_its_spin(qi, h, u):
    """Whether unbalance ``u`` is the first on its spin: the loops that carry each unbalanced
    spin's sin and cos visit each such spin once (an update in place, twice, would rotate
    twice)."""
    j = unbalance_spin(qi, h, u)
    for v in range(u):
        if unbalance_spin(qi, h, v) == j:
            return False
    return True


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def unbalance_angle(trig, j, qf, at):
    """sin and cos of spin ``j``'s angle plus an unbalance's phase, from the spin's carried
    ``trig[j]`` = (sin, cos) and the phase's cos and sin at ``qf[at + UN_COS]``, ``UN_SIN``."""
    s = trig[j, 0]
    c = trig[j, 1]
    cp = qf[at + UN_COS]
    sp = qf[at + UN_SIN]
    return s * cp + c * sp, c * cp - s * sp


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _points(y, qf, qi, h, scr, first, count):
    """Positions and velocities of points [first, first + count) into the scratch array."""
    npos = h[SI_NPOS]
    for p in range(first, first + count):
        scr[p * NPT + PT_X], scr[p * NPT + PT_Y] = _point(qf, h, p, y, 0)
        scr[p * NPT + PT_VX], scr[p * NPT + PT_VY] = _point(qf, h, p, y, npos)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _axial_dynamics(y, qf, qi, h, qs, dy, aux, scr):
    """The axial accelerations (each face station's ring Zb'' and the face quadratures:
    :func:`rotordrop.stations.face.face_rates`; the rotor's Zc'' under the faces, the thrust
    AMB, the axial load and the axial damping) and the rotor's axial quadratures (AQ_*)."""
    npos = h[SI_NPOS]
    ax = h[SI_AXIAL]
    axq = h[SI_AXQ]
    nf = h[SI_NF]
    r = h[SI_F_AXIAL]
    zc = y[ax]
    vzc = y[npos + ax]
    total = face_rates(y, qf, h, qs, dy, scr)
    law = int(aux[0, A_LAW])
    thrust = thrust_force(law, zc, vzc, qf[r + AX_MASS] * qf[r + AX_GZ], qf[r + AX_LOAD],
                          qf[r + AX_PZ], qf[r + AX_DZ], qf[r + AX_CAPZ])
    damping = qf[r + AX_CD] * vzc
    dy[npos + ax] = (total + thrust + qf[r + AX_LOAD] - damping) * qf[r + AX_IMASS] \
        - qf[r + AX_GZ]
    e = axq + NFQ * nf
    dy[e + AQ_E_DAMPING] = damping * vzc
    dy[e + AQ_W_THRUST] = thrust * vzc
    dy[e + AQ_W_LOAD] = qf[r + AX_LOAD] * vzc


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _couple_unbalance(trig, qf, qi, h, scr, dy):
    """The fully coupled unbalance (D8, ``unbalance = coupled``; one unbalance, on a rotor
    without gyroscopic coupling whose point mobility there is the same in X and Y, which
    :func:`rotordrop.rotors.structure.prepare` checks). On entry ``dy`` holds the lateral
    accelerations q''_F under every force but the unbalance's p'' terms, and the spins' p''
    = J^-1 tau. The eccentric mass's inertia adds to its spin's torque me (sin a_X - cos a_Y),
    (a_X, a_Y) = R q''_F its point's acceleration (the Schur complement of the coupled
    equations, which for the paper's disk is the 11-DOF form's ed (sin fxd - cos fyd)); then
    the p'' terms me p'' (sin, -cos) act at the point, through the lateral rows' columns of
    its force."""
    n = h[SI_N]
    m = h[SI_M]
    nt = h[SI_NT]
    p = nt + h[SI_NA]
    ov = h[SI_NPOS]
    ow = ov + n
    pdd = h[SI_S_PDD]
    unb = h[SI_F_UNB]
    j = unbalance_spin(qi, h, 0)
    s_u, c_u = unbalance_angle(trig, j, qf, unb)
    me = qf[unb + UN_ME]
    ax, ay = _point(qf, h, p, dy, ov)
    torque = me * (s_u * ax - c_u * ay)
    jinv = h[SI_F_JINV]
    for i in range(m):
        extra = qf[jinv + m * i + j] * torque
        scr[pdd + i] += extra
        dy[ow + i] += extra
    a = scr[pdd + j]
    fx = me * a * s_u
    fy = -me * a * c_u
    f = h[SI_S_FORCES] + 2 * p
    scr[f] += fx
    scr[f + 1] += fy
    lat = h[SI_F_LAT]
    nz = h[SI_NZ]
    col = 2 * n + 2 * p
    for i in range(n):
        dy[ov + i] += qf[lat + nz * i + col] * fx + qf[lat + nz * i + col + 1] * fy


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _dynamics(y, trig, qf, qi, h, qs, dy, aux, scr):
    """The accelerations and power quadratures of the structure, the spins and the rings, given
    each station's forces: the tdb rows of ``aux`` (N, F_mu and the normal) and the AMB forces
    in ``scr``. Writes every derivative in ``dy`` but the AMB currents'."""
    n = h[SI_N]
    m = h[SI_M]
    nt = h[SI_NT]
    na = h[SI_NA]
    nu = h[SI_NU]
    npos = h[SI_NPOS]
    ring = h[SI_RING]
    spins = h[SI_SPINS]
    ov = npos  # velocities
    ow = npos + n  # spin rates
    run = qs[nt + na]
    g = run[Q_G]
    z = h[SI_S_Z]
    forces = h[SI_S_FORCES]
    torque = h[SI_S_TORQUE]
    pdd = h[SI_S_PDD]
    # the tdb stations' forces on the rotor, -N n - F_mu t, and their friction torques
    for j in range(m):
        scr[torque + j] = 0.0
    for s in range(nt):
        f_mu = aux[s, A_FMU]
        n_force = aux[s, A_N]
        nx = aux[s, A_NX]
        ny = aux[s, A_NY]
        scr[forces + 2 * s] = -n_force * nx + f_mu * ny
        scr[forces + 2 * s + 1] = -n_force * ny - f_mu * nx
        scr[torque + (qi[spins + s] & INDEX_MASK)] -= f_mu * qs[s, Q_RS]
    nf = h[SI_NF]
    if nf > 0:  # the faces' forces and friction, their torques on the spins
        face_forces(y, qf, qi, h, qs, scr)
    w_main = y[ow + h[SI_MAIN]]
    if run[Q_LOADCONST] != 0.0:
        t_load = run[Q_TD]
    else:
        t_load = run[Q_TD] * _spin_sign(w_main, run[Q_WEPS])
    scr[torque + h[SI_LOAD]] -= t_load
    unb = h[SI_F_UNB]
    for u in range(nu):
        j = unbalance_spin(qi, h, u)
        s_u, c_u = unbalance_angle(trig, j, qf, unb + NUNB * u)
        scr[torque + j] -= qf[unb + NUNB * u + UN_ME] * g * s_u
    # the spins, solved first: p'' = J^-1 tau, tau with the torsion springs' and the spin
    # dampers' torques, each term's -c b (b . p) taken on an angle (or rate) difference
    # (the paper's rotor: the same sums over its non-zero coefficients, kernels/pattern.py)
    pattern = h[SI_PATTERN] != 0  # one flag for every branch below
    if pattern:
        pattern_spins(y, qf, scr, dy)
    else:
        _spin_terms(qf, h[SI_F_TRS], h[SI_NTRS], m, y, n, scr, torque)
        _spin_terms(qf, h[SI_F_SDM], h[SI_NSDM], m, y, ow, scr, torque)
        jinv = h[SI_F_JINV]
        for i in range(m):
            acc = 0.0
            for j in range(m):
                acc += qf[jinv + m * i + j] * scr[torque + j]
            scr[pdd + i] = acc
            dy[ow + i] = acc
    w_dot = scr[pdd + h[SI_MAIN]]
    # the unbalance forces: me (p'^2 cos + p'' sin, p'^2 sin - p'' cos) at their points (the
    # coupled form, D8: the p'' terms once p'' is known, _couple_unbalance)
    coupled = run[Q_COUPLED] != 0.0
    for u in range(nu):
        j = unbalance_spin(qi, h, u)
        s_u, c_u = unbalance_angle(trig, j, qf, unb + NUNB * u)
        w2 = y[ow + j] * y[ow + j]
        a = 0.0 if coupled else scr[pdd + j]
        me = qf[unb + NUNB * u + UN_ME]
        f = forces + 2 * (nt + na + u)
        scr[f] = me * (w2 * c_u + a * s_u)
        scr[f + 1] = me * (w2 * s_u - a * c_u)
    # the linear stations' forces at the main spin's speed, and their power
    nl = h[SI_NL]
    w_linear = 0.0
    if nl > 0:
        k_w, f_w = speed_interval(qf, h[SI_F_LSPD], h[SI_NLS], w_main)
        table = h[SI_F_LIN]
        for l in range(nl):
            p = nt + na + nu + l
            x, yy = _point(qf, h, p, y, 0)
            vx, vy = _point(qf, h, p, y, ov)
            fx, fy = linear_station_force(x, yy, vx, vy, qf, table + NLIN * h[SI_NLS] * l,
                                          k_w, f_w)
            scr[forces + 2 * p] = fx
            scr[forces + 2 * p + 1] = fy
            w_linear += fx * vx + fy * vy
    # the lateral structure: M^-1 (f_g - K q - C q' - W G q' - W' G q + sum B^T f), one dense
    # row a coordinate on z = [q, q', f, W q', W' q]
    gyro = h[SI_GYRO] != 0
    if not pattern:
        for j in range(n):
            scr[z + j] = y[j]
            scr[z + n + j] = y[ov + j]
    if gyro:
        wq = forces + 2 * (nt + na + nu + nl)
        for j in range(n):
            scr[wq + j] = w_main * y[ov + j]
            scr[wq + n + j] = w_dot * y[j]
    agrav = h[SI_F_AGRAV]
    lat = h[SI_F_LAT]
    nz = h[SI_NZ]
    if pattern:
        pattern_lateral(y, qf, scr, dy)
    else:
        for i in range(n):
            dy[ov + i] = qf[agrav + i] + _row(qf, lat + nz * i, nz, scr, z)
    if coupled:
        _couple_unbalance(trig, qf, qi, h, scr, dy)
    # the rings and housings
    extra = h[SI_F_EXTRA]
    ring_g = run[Q_RINGGRAVITY] * g
    st_q = h[SI_QUAD] + h[SI_NE] + h[SI_NES] + NSQ
    for s in range(nt):
        ring_rates(y, dy, ring + NRING * s, ov, st_q + NSTQ * s, aux[s], scr[forces + 2 * s],
                   scr[forces + 2 * s + 1], nf > 0,
                   scr[h[SI_S_FACE] + NFS * s + FS_NA] if nf > 0 else 0.0, ring_g,
                   qf[extra + NEXTRA * s + EX_OFFX], qf[extra + NEXTRA * s + EX_OFFY], qs[s])
    if nf > 0:
        _axial_dynamics(y, qf, qi, h, qs, dy, aux, scr)
    # the base's motion: every body's inertial force -m a_B, relative to the base
    w_base = 0.0
    if h[SI_NBASE] > 0:
        at = h[SI_S_BASE]
        a_x, a_y = scr[at], scr[at + 1]
        w_base = add_base_inertia(y, qf, h, dy, a_x, a_y)
        for s in range(nt):
            w_base += ring_base_inertia(y, dy, ring + NRING * s, ov, a_x, a_y, qs[s])
        if nf > 0:
            w_base += face_base_inertia(y, qf, h, dy, scr[at + 2])
    # kinematics, the power of each damping element and the works of the sources
    quad = h[SI_QUAD]
    ne = h[SI_NE]
    nes = h[SI_NES]
    works = quad + ne + nes
    if pattern:
        pattern_kinematics(y, dy)
        pattern_damping(y, qf, dy)
        dy[works + SQ_W_UNBALANCE] = 0.0 if coupled else pattern_unbalance_work(y, qf, scr)
    else:
        for i in range(npos):
            dy[i] = y[ov + i]
        for k in range(ne + nes):
            dy[quad + k] = 0.0
        at = h[SI_F_DMP]
        for k in range(h[SI_NDMP]):
            v = _row(qf, at + 1, n, y, ov)
            dy[quad + (qi[h[SI_DMP_ELEM] + k] & INDEX_MASK)] += qf[at] * v * v
            at += n + 1
        at = h[SI_F_SDM]
        for k in range(h[SI_NSDM]):
            v = _row(qf, at + 1, m, y, ow)
            dy[quad + ne + (qi[h[SI_SDM_ELEM] + k] & INDEX_MASK)] += qf[at] * v * v
            at += m + 1
        total = 0.0
        for u in range(nu):
            p = nt + na + u
            f = forces + 2 * p
            vx, vy = _point(qf, h, p, y, ov)
            total += scr[f] * vx + scr[f + 1] * vy
        dy[works + SQ_W_UNBALANCE] = 0.0 if coupled else total
    dy[works + SQ_W_LOAD] = -t_load * y[ow + h[SI_LOAD]]
    total = 0.0
    for a in range(na):
        p = nt + a
        total += (scr[forces + 2 * p] * scr[p * NPT + PT_VX]
                  + scr[forces + 2 * p + 1] * scr[p * NPT + PT_VY])
    dy[works + SQ_W_AMB] = total
    total = 0.0
    if gyro:
        gye = h[SI_F_GYE]
        for i in range(n):
            total += y[ov + i] * _row(qf, gye + n * i, n, y, 0)
    dy[works + SQ_W_SPIN_RATE] = -w_dot * total
    dy[works + SQ_W_LINEAR] = w_linear
    dy[works + SQ_W_BASE] = w_base


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _stick_corrections(y, qf, qi, h, qs, dy, aux, scr, tau):
    """The adaptive solver's semi-implicit treatment of sticking at the tdb stations: where the
    friction's slope k = N mu'(u) > 0, the friction forces become F + dF, each clamped at
    mu_s N, with (I + tau K W) dF = tau K du/dt: K = diag(k), du/dt the slips' accelerations
    under every force (``dy``, friction included) and the turning of the normal, W the slips'
    mobility matrix (W_ij = t_i . B_i M^-1 B_j^T t_j + Rs_i Rs_j (J^-1)_ij, plus the ring's
    1 / Mb + Rb^2 / Jb where i = j). Stations on one rigid body or one spin share W's
    off-diagonal terms: each corrected alone, two that stick together overshoot. One station
    alone: dF = tau k du/dt / (1 + tau k W_ss). W leaves out the gyroscopic moment W' G q
    that a friction torque shifts through the spin's acceleration (a state-dependent term, 1-2.5 %
    of the flywheel's W). Returns True when a friction force changed (the accelerations must
    then be computed again)."""
    n = h[SI_N]
    nt = h[SI_NT]
    npos = h[SI_NPOS]
    ring = h[SI_RING]
    spins = h[SI_SPINS]
    slip = h[SI_F_SLIP]
    r_at = h[SI_S_R]
    st = h[SI_S_STICK]  # per sticking station: its index, tau k du/dt, its row of (I + tau K W)
    rows = st + 2 * nt
    count = 0
    for s in range(nt):
        if aux[s, A_DELTA] <= 0.0:
            continue
        q = qs[s]
        slope = friction_slope(aux[s, A_SLIP], q) * aux[s, A_N]
        if not slope > 0.0:
            continue
        nx = aux[s, A_NX]
        ny = aux[s, A_NY]
        b = ring + NRING * s
        ax, ay = _point(qf, h, s, dy, npos)
        dvx = scr[s * NPT + PT_VX] - y[npos + b + RG_XB]
        dvy = scr[s * NPT + PT_VY] - y[npos + b + RG_YB]
        tangential = -dvx * ny + dvy * nx
        spin = qi[spins + s] & INDEX_MASK
        udot = (-(ax - dy[npos + b + RG_XB]) * ny + (ay - dy[npos + b + RG_YB]) * nx
                + q[Q_RS] * dy[npos + n + spin] - q[Q_RB] * dy[npos + b + RG_PB]
                - aux[s, A_DDOT] * tangential / scr[r_at + s])
        scr[st + count] = s
        scr[st + nt + count] = slope * tau * udot
        scr[rows + nt * count] = tau * slope  # for now: the row's factor
        count += 1
    if count == 0:
        return False
    # the rows of I + tau K W over the sticking stations, along t = (-ny, nx) at each
    for a in range(count):
        i = int(scr[st + a])
        factor = scr[rows + nt * a]
        nxi = aux[i, A_NX]
        nyi = aux[i, A_NY]
        rsi = qs[i, Q_RS]
        for c in range(count):
            j = int(scr[st + c])
            p = slip + NSLIP * (nt * i + j)
            if i == j:
                mobility = add_ring_slip_mobility(
                    nyi * nyi * qf[p + SL_PXX] - 2.0 * nxi * nyi * qf[p + SL_PXY]
                    + nxi * nxi * qf[p + SL_PYY] + rsi * rsi * qf[p + SL_SPIN], qs[i])
            else:
                nxj = aux[j, A_NX]
                nyj = aux[j, A_NY]
                mobility = (nyi * nyj * qf[p + SL_PXX] - nyi * nxj * qf[p + SL_PXY]
                            - nxi * nyj * qf[p + SL_PYX] + nxi * nxj * qf[p + SL_PYY]
                            + rsi * qs[j, Q_RS] * qf[p + SL_SPIN])
            scr[rows + nt * a + c] = factor * mobility
        scr[rows + nt * a + a] += 1.0
    # Gaussian elimination without pivoting: I + tau K W is K^(1/2) (I + tau K^(1/2) W K^(1/2))
    # K^(-1/2), whose leading minors are those of a symmetric positive definite matrix
    for a in range(count):
        pivot = scr[rows + nt * a + a]
        for c in range(a + 1, count):
            ratio = scr[rows + nt * c + a] / pivot
            for d in range(a, count):
                scr[rows + nt * c + d] -= ratio * scr[rows + nt * a + d]
            scr[st + nt + c] -= ratio * scr[st + nt + a]
    for a in range(count - 1, -1, -1):
        total = scr[st + nt + a]
        for d in range(a + 1, count):
            total -= scr[rows + nt * a + d] * scr[st + nt + d]
        scr[st + nt + a] = total / scr[rows + nt * a + a]
    for a in range(count):
        i = int(scr[st + a])
        limit = qs[i, Q_MUS] * aux[i, A_N]
        aux[i, A_FMU] = min(limit, max(-limit, aux[i, A_FMU] + scr[st + nt + a]))
    return True


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _dynamics_again(y, trig, qf, qi, h, qs, dy, aux, scr):
    """:func:`_dynamics` as a called function, for the stick treatment's second evaluation of
    the accelerations where it changed a friction force: not inlined, since each inlined copy
    of the dynamics costs compilation. The call itself costs about 60 ns (its arguments, the
    header among them, are passed one by one), so the test of whether anything sticks is not
    behind it."""
    _dynamics(y, trig, qf, qi, h, qs, dy, aux, scr)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def structure_rhs(t, y, trig, qf, qi, h, qs, law, dy, aux, scr):
    """Right-hand side of a rotor structure with its stations, plus the energy quadratures.

    Parameters
    ----------
    t : float
        Time (s): what the base's motion reads (:mod:`rotordrop.kernels.base`).
    y : ndarray, shape (NY,)
        State: lateral coordinates, spins, each tdb station's ring and housing, their rates,
        the AMB currents (A), the quadratures (J, N s).
    trig : ndarray, shape (m, 2)
        sin and cos of each spin angle (carried by the integrators, as for the paper's disk).
    qf, qi, qs : ndarray
        The prepared model (module docstring).
    law : int
        The control law in force (every AMB station runs it with its own row).
    dy : ndarray, shape (NY,)
        Output: time derivative of ``y``.
    aux : ndarray, shape (nt + na, NAUX)
        Output: each station's contact or AMB quantities, as the paper's ``aux``.
    scr : ndarray, shape (SI_NSCRATCH,)
        Scratch space.
    """
    if h[SI_NBASE] > 0:
        base_acceleration(t, qf, h, scr)
    _station_forces(y, qf, qi, h, qs, law, dy, aux, scr)
    _dynamics(y, trig, qf, qi, h, qs, dy, aux, scr)
    tau = qs[h[SI_NT] + h[SI_NA], Q_STICK_TAU]  # the adaptive solver's stick treatment (RK4: 0)
    if tau > 0.0 and _stick_corrections(y, qf, qi, h, qs, dy, aux, scr, tau):
        _dynamics_again(y, trig, qf, qi, h, qs, dy, aux, scr)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _station_forces(y, qf, qi, h, qs, law, dy, aux, scr):
    """The stations' part of :func:`structure_rhs`: the stations' points into ``scr``, each
    tdb station's contact and each AMB station's force (its forces into ``scr``, its currents'
    rates into ``dy``) and every station's auxiliary row into ``aux``; no accelerations."""
    n = h[SI_N]
    nt = h[SI_NT]
    na = h[SI_NA]
    npos = h[SI_NPOS]
    ring = h[SI_RING]
    cur = h[SI_CUR]
    spins = h[SI_SPINS]
    forces = h[SI_S_FORCES]
    r_at = h[SI_S_R]
    if h[SI_PATTERN] != 0:
        pattern_points(y, qf, scr)
    else:
        _points(y, qf, qi, h, scr, 0, nt + na)
    for s in range(nt):
        b = ring + NRING * s
        scr[r_at + s] = ring_contact(
            scr[s * NPT + PT_X] - y[b + RG_XB], scr[s * NPT + PT_Y] - y[b + RG_YB],
            scr[s * NPT + PT_VX] - y[npos + b + RG_XB], scr[s * NPT + PT_VY] - y[npos + b + RG_YB],
            y[npos + n + (qi[spins + s] & INDEX_MASK)], y[npos + b + RG_PB], law, qs[s], aux[s])
    for a in range(na):
        p = nt + a
        fx, fy, dix, diy = amb_forces(law, scr[p * NPT + PT_X], scr[p * NPT + PT_Y],
                                      scr[p * NPT + PT_VX], scr[p * NPT + PT_VY], y[cur + 2 * a],
                                      y[cur + 2 * a + 1], qs[p], aux[p])
        scr[forces + 2 * p] = fx
        scr[forces + 2 * p + 1] = fy
        dy[cur + 2 * a] = dix
        dy[cur + 2 * a + 1] = diy


@njit(**STRUCTURE_KERNEL, _nrt=False)
def structure_rhs_called(t, y, trig, qf, qi, h, qs, law, dy, aux, scr):
    """:func:`structure_rhs` as a called function, for call sites that run seldom."""
    structure_rhs(t, y, trig, qf, qi, h, qs, law, dy, aux, scr)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def structure_recorded_auxiliary(y, qf, qi, qs, law, dy, aux, scr):
    """The stations' auxiliary rows of :func:`structure_rhs` at state ``y`` under law ``law``,
    into ``aux`` (shape (nt + na, NAUX)), without the accelerations (and so without the
    adaptive solver's stick treatment, which needs them): what a recorded row of the adaptive
    solver holds beside its interpolated state.
    The same arithmetic as :func:`structure_rhs`'s stations; ``dy`` (shape (NY,)) receives
    the AMB currents' rates, ``scr`` the points. Called, not inlined (one compiled copy), with
    the header read from ``qi`` here rather than passed (its SI_HEAD ints would be passed one by
    one)."""
    _station_forces(y, qf, qi, header(qi), qs, law, dy, aux, scr)


@njit(**STRUCTURE_KERNEL)
def spin_trig(y, qi, trig):
    """sin and cos of the angle of each spin of ``y`` that carries an unbalance (the only ones
    the right-hand side reads) into ``trig`` (shape (m, 2))."""
    h = header(qi)
    for u in range(h[SI_NU]):
        if not first_on_its_spin(qi, h, u):
            continue
        j = unbalance_spin(qi, h, u)
        trig[j, 0] = math.sin(y[h[SI_N] + j])
        trig[j, 1] = math.cos(y[h[SI_N] + j])


@njit(**STRUCTURE_KERNEL)
def structure_rhs_ode(t, y, qf, qi, qs, law):
    """``fun(t, y)`` for scipy's ``solve_ivp`` under control law ``law``: the engine's
    right-hand side, shape (NY,) -> (NY,)."""
    h = header(qi)
    dy = np.empty(h[SI_NY])
    aux = np.empty((h[SI_NT] + h[SI_NA], A_LAW + 1))
    scr = np.empty(h[SI_NSCRATCH])
    trig = np.empty((h[SI_M], 2))
    spin_trig(y, qi, trig)
    structure_rhs_called(t, y, trig, qf, qi, h, qs, law, dy, aux, scr)
    return dy


@njit(**STRUCTURE_KERNEL)
def structure_auxiliary_series(ts, ys, qf, qi, qs, switch_t, out):
    """The stations' auxiliary rows at each column of ``ys`` (shape (NY, n)) at times ``ts``
    (the law from :func:`law_at` with ``switch_t``), into ``out`` (shape (n, nt + na, NAUX)):
    the scipy reference path's forces."""
    h = header(qi)
    run = qs[h[SI_NT] + h[SI_NA]]
    y = np.empty(h[SI_NY])
    dy = np.empty(h[SI_NY])
    scr = np.empty(h[SI_NSCRATCH])
    trig = np.empty((h[SI_M], 2))
    for k in range(ys.shape[1]):
        for i in range(y.shape[0]):
            y[i] = ys[i, k]
        spin_trig(y, qi, trig)
        structure_rhs_called(ts[k], y, trig, qf, qi, h, qs, law_at(ts[k], run, switch_t), dy,
                             out[k], scr)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def fold_tilt(y, qf, h, mg):
    """Fold the tilt |(a, b)|^2 (rad^2) of state ``y`` into ``mg[M_MAX_TILT2]`` (a rotor with
    tilt rows only)."""
    if h[SI_TILT] != 0:
        ta, tb = _point(qf, h, h[SI_NT] + h[SI_NA] + h[SI_NU] + h[SI_NL], y, 0)
        tilt2 = ta * ta + tb * tb
        if tilt2 > mg[M_MAX_TILT2]:
            mg[M_MAX_TILT2] = tilt2


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def structure_sample(t, dt, y, aux, qf, qi, h, qs, mg, ma, counted, wt):
    """Fold what is not one tdb station's own into the accumulators: each AMB station's maxima
    and its air gap (``ma[a]``, one NM row each), each watched gap (``ma[na + g]``:
    :func:`rotordrop.stations.gap.fold_gaps`), each face station's faces (``ma[na + ng + k]``:
    :func:`rotordrop.stations.face.fold_faces`, with Zc's extremes in ``mg``), and into ``mg``
    (NM layout) the largest tilt |(a, b)|^2 (rad^2, M_MAX_TILT2), the levitation (every tdb
    station out of contact, with its point within half its clearance of its seat's centre) and
    the automatic switch (every tdb station's point in the lower half of its bearing)."""
    nt = h[SI_NT]
    na = h[SI_NA]
    cur = h[SI_CUR]
    for a in range(na):
        p = nt + a
        fold_amb(aux[p, A_FX], aux[p, A_FY], y[cur + 2 * a], y[cur + 2 * a + 1],
                 qs[p, Q_ACTUATOR] == ACTUATOR_MAGNETIC, aux[p, A_CLIPPED], ma[a], counted, wt)
        x, yy = _point(qf, h, p, y, 0)
        fold_gap(t, x, yy, qs[p, Q_AMB_GAP], ma[a])
    fold_gaps(t, y, qf, h, ma[na:])
    fold_tilt(y, qf, h, mg)
    if h[SI_NF] > 0:
        fold_faces(t, y, qf, h, ma[na + h[SI_NG]:], mg, counted, wt)
    levitated = True
    lower = True
    extra = h[SI_F_EXTRA]
    for s in range(nt):
        x, yy = _point(qf, h, s, y, 0)
        # from the centre of the station's seat
        x -= qf[extra + NEXTRA * s + EX_OFFX]
        yy -= qf[extra + NEXTRA * s + EX_OFFY]
        c = qs[s, Q_CLEARANCE]
        if not (aux[s, A_N] == 0.0 and x * x + yy * yy <= 0.25 * c * c):
            levitated = False
        if not x > 0.0:
            lower = False
    _levitation(t, levitated, mg)
    if counted:
        _auto_switch(t, dt, lower, qs[nt + na], mg)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def structure_sample_heat(t, w, counted, y, aux, qf, qi, h, qs, mt, windows, scr):
    """Each tdb station's sample at time ``t`` of window ``w`` into its heat accumulators
    (``mt[s]``, ``windows[s]``; :func:`rotordrop.kernels.thermal.fold_heat`), a face
    station's face heat with it (:func:`rotordrop.kernels.thermal.fold_face_heat`). The
    stations' points are read from ``scr``, where the right-hand side at ``y`` (or
    :func:`_points`) put them."""
    for k in range(h[SI_NF]):
        s = int(qf[h[SI_F_FACES] + NFC * k + FC_STATION])
        fold_face_heat(counted, y[h[SI_AXQ] + NFQ * k + FQ_E_SLIDING], mt[s], windows[s])
    n = h[SI_N]
    npos = h[SI_NPOS]
    ring = h[SI_RING]
    spins = h[SI_SPINS]
    st_q = h[SI_QUAD] + h[SI_NE] + h[SI_NES] + NSQ
    for s in range(h[SI_NT]):
        b = ring + NRING * s
        e = st_q + NSTQ * s
        fold_heat(t, w, counted, aux[s, A_N], aux[s, A_FMU], aux[s, A_SLIP],
                  y[npos + n + (qi[spins + s] & INDEX_MASK)], y[npos + b + RG_PB],
                  scr[s * NPT + PT_X], scr[s * NPT + PT_Y], scr[s * NPT + PT_VX],
                  scr[s * NPT + PT_VY], y[e + ST_E_SLIDING], y[e + ST_E_ROLLING],
                  y[e + ST_E_RING_ROTATION], qs[s], mt[s], windows[s])


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def structure_check(y, k, aux, qi, h, qs):
    """STATUS_OK, or STATUS_NONFINITE (a state or a derivative that is not finite) or
    STATUS_PENETRATION (a tdb station penetrated beyond its clearance)."""
    total = 0.0
    for i in range(h[SI_NMOTION]):
        total += y[i] + k[i]
    if not math.isfinite(total):
        return STATUS_NONFINITE
    for s in range(h[SI_NT]):
        if aux[s, A_DELTA] > qs[s, Q_CLEARANCE]:
            return STATUS_PENETRATION
    return STATUS_OK


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def structure_record(rec, row, t, y, aux, qi, h):
    """Write time, state and every station's auxiliary row into ``rec[row]``."""
    ny = h[SI_NY]
    rec[row, 0] = t
    for i in range(ny):
        rec[row, 1 + i] = y[i]
    k = 1 + ny
    for s in range(aux.shape[0]):
        for i in range(aux.shape[1]):
            rec[row, k] = aux[s, i]
            k += 1


@njit(**STRUCTURE_KERNEL, _nrt=False)
def structure_energy_terms(y, qf, qi, qs, out):
    """Mechanical energy of state ``y`` by term (J, ``SE_*``) into ``out`` (shape (NSE,)):
    kinetic energy of the lateral motion, of the spins, of the rings and of the housings;
    strain energy of the structure and of its torsion; the ring-to-housing, housing-support and
    contact springs; gravity (the structure's f_g, the unbalances' eccentric masses, and the
    rings and housings under D7; reference: the bearing centre)."""
    h = header(qi)
    n = h[SI_N]
    m = h[SI_M]
    nt = h[SI_NT]
    na = h[SI_NA]
    npos = h[SI_NPOS]
    ring = h[SI_RING]
    ov = npos
    for i in range(out.shape[0]):
        out[i] = 0.0
    mass = h[SI_F_MASS]
    stiff = h[SI_F_STIFF]
    fg = h[SI_F_FG]
    for i in range(n):
        for j in range(n):
            out[SE_KIN_ROTOR] += 0.5 * y[ov + i] * qf[mass + n * i + j] * y[ov + j]
            out[SE_STRAIN] += 0.5 * y[i] * qf[stiff + n * i + j] * y[j]
        out[SE_GRAVITY] -= qf[fg + i] * y[i]
    spin_j = h[SI_F_SPIN_J]
    for i in range(m):
        for j in range(m):
            out[SE_KIN_SPIN] += 0.5 * y[ov + n + i] * qf[spin_j + m * i + j] * y[ov + n + j]
    at = h[SI_F_TRS]
    for k in range(h[SI_NTRS]):  # 1/2 c (b . p)^2 a term, on the angle differences
        v = _row(qf, at + 1, m, y, n)
        out[SE_TORSION] += 0.5 * qf[at] * v * v
        at += m + 1
    unb = h[SI_F_UNB]
    g = qs[nt + na, Q_G]
    coupled = qs[nt + na, Q_COUPLED] != 0.0
    for u in range(h[SI_NU]):
        j = unbalance_spin(qi, h, u)
        angle = y[n + j]
        at = unb + NUNB * u
        phase = math.atan2(qf[at + UN_SIN], qf[at + UN_COS])
        me = qf[at + UN_ME]
        out[SE_GRAVITY] -= me * g * math.cos(angle + phase)
        if coupled:  # D8: the eccentric mass's motion, me w t . v + me^2 w^2 / (2 m_point)
            p = nt + na + u
            vx, vy = _point(qf, h, p, y, ov)
            w = y[ov + n + j]
            mobility = 0.0  # (R M^-1 R^T)_XX at the point, from the lateral rows' column
            rows = h[SI_F_PTS] + 2 * n * p
            col = h[SI_F_LAT] + 2 * n + 2 * p
            for i in range(n):
                mobility += qf[rows + i] * qf[col + h[SI_NZ] * i]
            out[SE_KIN_ROTOR] += (me * w * (-math.sin(angle + phase) * vx
                                            + math.cos(angle + phase) * vy)
                                  + 0.5 * mobility * me * me * w * w)
    ring_g = qs[nt + na, Q_RINGGRAVITY] * g
    extra = h[SI_F_EXTRA]
    for s in range(nt):
        px, py = _point(qf, h, s, y, 0)
        ring_energy(y, ring + NRING * s, ov, px, py, qf[extra + NEXTRA * s + EX_OFFX],
                    qf[extra + NEXTRA * s + EX_OFFY], ring_g, qs[s], out)
    if h[SI_NF] > 0:  # the axial direction: the rotor's and the rings' motion, the rings'
        # axial springs, the faces' contacts, gravity along z
        ax = h[SI_AXIAL]
        r = h[SI_F_AXIAL]
        out[SE_KIN_ROTOR] += 0.5 * qf[r + AX_MASS] * y[ov + ax] ** 2
        out[SE_GRAVITY] += qf[r + AX_MASS] * qf[r + AX_GZ] * y[ax]
        add_face_energy(y, qf, h, out)


@njit(**STRUCTURE_KERNEL)
def structure_energy_series(rec, qf, qi, qs, out):
    """:func:`structure_energy_terms` of every row of ``rec`` (shape (n_rows, NREC)) into
    ``out`` (shape (n_rows, NSE))."""
    y = np.empty(qi[SI_NY])
    for row in range(rec.shape[0]):
        for i in range(y.shape[0]):
            y[i] = rec[row, 1 + i]
        structure_energy_terms(y, qf, qi, qs, out[row])


@njit(**STRUCTURE_KERNEL)
def structure_face_series(rec, qf, qi, out):
    """Each face station's face force N_a (N, :func:`face_state`) at every row of ``rec``
    (shape (n_rows, NREC)) into ``out`` (shape (n_rows, nf)): the recording's reading."""
    h = header(qi)
    y = np.empty(h[SI_NY])
    for row in range(rec.shape[0]):
        for i in range(y.shape[0]):
            y[i] = rec[row, 1 + i]
        for k in range(h[SI_NF]):
            out[row, k] = face_state(y, qf, h, k)[3]
