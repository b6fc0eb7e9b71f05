"""The touch-down bearing's radial contact on a lumped inner ring (docs/model.md, "Contact"): the
station kind of the paper's rotor and of every tdb station, whose ring is carried by Kb (the
lumped ring), by a ball set (:mod:`rotordrop.stations.ballset`) or held still (the bushing,
:mod:`rotordrop.stations.bushing`).

Its kernel leaves, which the engine (:mod:`rotordrop.kernels.structure`) calls once a station:
the contact (:func:`ring_contact`: the radial force law and the friction of
:mod:`rotordrop.kernels.friction`), the ring's and its housing's rates with the station's
dissipations and quadratures (:func:`ring_rates`), its energy (:func:`ring_energy`) and its
share of the stick treatment's mobility (:func:`add_ring_slip_mobility`), and the fold of its
contact's metrics at every step (:func:`fold_contact`: the peak force and its impacts, first
contact, the contact angle's travel, the per-window statistics). Each reads the
station's parameter row ``q`` (layout :mod:`rotordrop.kernels.layout`), so that the paper's one
bearing and every bearing of a multi-station rotor share them.
"""

import math

from numba import njit

from ..kernels.friction import _spin_sign, friction_coefficient
from ..kernels.layout import (A_DDOT, A_DELTA, A_FMU, A_LAW, A_N, A_NEL, A_NX, A_NY, A_SLIP,
                              CONTACT_HUNT_CROSSLEY, IMP_PEAK, IMP_T_END, IMP_T_ONSET, IMP_T_PEAK,
                              M_BACK_REVS, M_CHATTER_STEPS, M_CONTACT_STEPS, M_DELTA_PREV,
                              M_EP_PEAK, M_EP_T0, M_EP_TPEAK, M_FRICTION_EXCESS, M_FWD_REVS,
                              M_IMPACTS, M_MAXDELTA, M_MAXN, M_MAXN_FREE, M_MINN,
                              M_MIN_FRICTION_POWER, M_NX_PREV, M_NY_PREV, M_ONSETS, M_PREV_CONTACT,
                              M_SAMPLES, M_TFIRST, M_THETA, M_THETA_REF, M_TMAXDELTA, M_TMAXN,
                              Q_ALPHAHC, Q_BALLS, Q_CB, Q_CBPSI, Q_CC, Q_CHX, Q_CHY, Q_CLEARANCE,
                              Q_CLIP, Q_CONTACTLAW, Q_IJB, Q_IMB, Q_IMH, Q_JB, Q_KB, Q_KC, Q_KCHC,
                              Q_KHX, Q_KHY, Q_MB, Q_MH, Q_MUPSI, Q_MUS, Q_N0, Q_RB, Q_RM, Q_RS,
                              Q_SLIP_MOBILITY, Q_VEPS, Q_WEPS, RG_PB, RG_XB, RG_XH, RG_YB, RG_YH,
                              RK4_STABILITY_RADIUS, SE_CONTACT, SE_GRAVITY, SE_HOUSING,
                              SE_KIN_HOUSING, SE_KIN_RING, SE_RING, STRUCTURE_KERNEL, ST_E_CONTACT,
                              ST_E_HOUSING, ST_E_RING, ST_E_RING_ROTATION, ST_E_ROLLING,
                              ST_E_SLIDING, ST_INT_MINER, ST_INT_N, ST_INT_SLIP, TWO_PI, WIN_ANGLE,
                              WIN_CONTACT_STEPS, WIN_MINDELTA, WIN_NMAX, WIN_NSUM, WIN_ONSETS,
                              WIN_STEPS)
from ..kernels.thermal import miner_rate
from .ballset import add_ball_set_rates, ball_set_energy
from .face import pair_equivalent_load

# the ring's own keys (Params): its inertia, its drag and its raceway's radius, which a ring that
# turns has and a ring held still (the bushing) has no use for
RING_KEYS = ("Jb", "mu_psi", "N0", "Cb_psi", "Rm")


@njit(**STRUCTURE_KERNEL, _nrt=False)
def normal_force(delta, ddot, q):
    """Radial contact force (N) at penetration ``delta`` > 0 (m) and penetration rate ``ddot``
    (m/s), and its elastic part (N): Kc delta + Cc ddot, or Hunt-Crossley
    Kc_hc delta^1.5 (1 + 1.5 alpha ddot); clipped at 0 when ``clip`` is on."""
    if q[Q_CONTACTLAW] == CONTACT_HUNT_CROSSLEY:
        n_elastic = q[Q_KCHC] * delta * math.sqrt(delta)
        n_force = n_elastic * (1.0 + 1.5 * q[Q_ALPHAHC] * ddot)
    else:
        n_elastic = q[Q_KC] * delta
        n_force = n_elastic + q[Q_CC] * ddot
    if q[Q_CLIP] != 0.0 and n_force < 0.0:
        n_force = 0.0
    return n_force, n_elastic


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def contact_forces(ex, ey, r, inv_r, dvx, dvy, w_journal, w_ring, q):
    """The contact of one touch-down bearing (docs/model.md, "Contact").

    ``(ex, ey)`` (m) is the journal centre relative to the inner ring's, ``r`` its length and
    ``inv_r`` = 1 / r, ``(dvx, dvy)`` (m/s) the journal's velocity relative to the ring's,
    ``w_journal`` and ``w_ring`` (rad/s) their spins. Returns (delta, N, N_elastic, F_mu, u,
    delta_dot, nx, ny): penetration (m), radial force and its elastic part (N), friction force
    (N), slip speed (m/s), penetration rate (m/s), and the contact normal (1, 0 out of contact).
    The journal feels -N n - F_mu t (t = (-ny, nx)) and the torque -F_mu Rs; the ring the
    opposite force and +F_mu Rb.
    """
    delta = r - q[Q_CLEARANCE]
    n_force = 0.0
    n_elastic = 0.0
    f_mu = 0.0
    slip = 0.0
    ddot = 0.0
    nx = 1.0
    ny = 0.0
    if delta > 0.0:
        nx = ex * inv_r
        ny = ey * inv_r
        ddot = dvx * nx + dvy * ny
        n_force, n_elastic = normal_force(delta, ddot, q)
        slip = -dvx * ny + dvy * nx + q[Q_RS] * w_journal - q[Q_RB] * w_ring
        f_mu = friction_coefficient(slip, q) * n_force
    return delta, n_force, n_elastic, f_mu, slip, ddot, nx, ny


@njit(**STRUCTURE_KERNEL, _nrt=False)
def rolling_torque(n_force, sign_wb, q):
    """The inner ring's rolling friction torque (N m), mu_psi (N0 + N) Rm sign(psi_b'), with the
    regularised sign ``sign_wb`` of its spin."""
    return q[Q_MUPSI] * (q[Q_N0] + n_force) * q[Q_RM] * sign_wb


@njit(**STRUCTURE_KERNEL, _nrt=False)
def ring_accelerations(xb, yb, vxb, vyb, wb, xh, yh, vxh, vyh, fjx, fjy, f_mu, t_roll, ring_g,
                       off_x, off_y, q):
    """Accelerations of one touch-down bearing's inner ring (m/s^2, rad/s^2) and outer ring with
    its housing (m/s^2), given the contact force (fjx, fjy) (N) on the journal, the friction
    force ``f_mu`` (N), the rolling torque ``t_roll`` (N m), the ring's gravity ``ring_g``
    (m/s^2; 0 without D7) and the housing's seat (off_x, off_y) (m), where its support springs
    pull it. Returns (axb, ayb, awb, axh, ayh)."""
    cb = q[Q_CB]
    kb = q[Q_KB]
    axb = (-cb * (vxb - vxh) - kb * (xb - xh) - fjx + q[Q_MB] * ring_g) * q[Q_IMB]
    ayb = (-cb * (vyb - vyh) - kb * (yb - yh) - fjy) * q[Q_IMB]
    awb = (-q[Q_CBPSI] * wb + f_mu * q[Q_RB] - t_roll) * q[Q_IJB]
    axh = (-(q[Q_CHX] + cb) * vxh + cb * vxb - (kb + q[Q_KHX]) * xh + kb * xb
           + q[Q_KHX] * off_x + q[Q_MH] * ring_g) * q[Q_IMH]
    ayh = (-(q[Q_CHY] + cb) * vyh + cb * vyb - (kb + q[Q_KHY]) * yh + kb * yb
           + q[Q_KHY] * off_y) * q[Q_IMH]
    return axb, ayb, awb, axh, ayh


@njit(**STRUCTURE_KERNEL, _nrt=False)
def station_dissipation(vxb, vyb, wb, vxh, vyh, n_force, n_elastic, ddot, f_mu, slip, t_roll,
                        q):
    """The power (W) that one touch-down bearing's elements take out of the motion: ring-to-
    housing damping, the ring's rotational damping, the housing support's damping, the contact
    damping, sliding friction and rolling friction, in that order."""
    dvbx = vxb - vxh
    dvby = vyb - vyh
    return (q[Q_CB] * (dvbx * dvbx + dvby * dvby), q[Q_CBPSI] * wb * wb,
            q[Q_CHX] * vxh * vxh + q[Q_CHY] * vyh * vyh, (n_force - n_elastic) * ddot,
            f_mu * slip, t_roll * wb)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def contact_energy(delta, q):
    """The elastic energy (J) of a contact at penetration ``delta`` (m; none at delta <= 0):
    Kc delta^2 / 2, or 0.4 Kc_hc delta^2.5 for Hunt-Crossley."""
    if delta <= 0.0:
        return 0.0
    if q[Q_CONTACTLAW] == CONTACT_HUNT_CROSSLEY:
        return 0.4 * q[Q_KCHC] * delta * delta * math.sqrt(delta)
    return 0.5 * q[Q_KC] * delta * delta


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def ring_contact(ex, ey, dvx, dvy, w_journal, w_ring, law, q, row):
    """One station's contact (:func:`contact_forces`) for the journal at (ex, ey) (m) from the
    inner ring's centre, moving at (dvx, dvy) (m/s) relative to it, into the station's
    auxiliary row ``row`` (A_* layout; ``law`` the control law in force). Returns the distance
    r (m) between the centres."""
    r = math.sqrt(ex * ex + ey * ey)
    delta, n_force, n_elastic, f_mu, slip, ddot, nx, ny = contact_forces(
        ex, ey, r, 1.0 / r, dvx, dvy, w_journal, w_ring, q)
    row[A_N] = n_force
    row[A_FMU] = f_mu
    row[A_SLIP] = slip
    row[A_DELTA] = delta
    row[A_NX] = nx
    row[A_NY] = ny
    row[A_NEL] = n_elastic
    row[A_DDOT] = ddot
    row[A_LAW] = law
    return r


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def ring_rates(y, dy, b, ov, e, row, fjx, fjy, faces, n_axial, ring_g, off_x, off_y, q):
    """One station's ring and housing accelerations into ``dy`` (at ``ov + b + RG_*``: the
    ring's X, Y and spin, the housing's X, Y; ``b`` the station's first ring coordinate, ``ov``
    where the rates begin), the ball set's forces where it carries the ring
    (:mod:`rotordrop.stations.ballset`), and the station's quadratures at ``dy[e + ST_*]``: the
    power of each dissipating element, the integral of N and of N |u|, and Miner's rate.
    ``row`` is the station's auxiliary row (its contact), (fjx, fjy) (N) the contact's force on
    the journal, ``n_axial`` (N) the face's load where the station has faces (``faces``: the
    ring's drag and life take it with the radial load, D22), ``ring_g`` (m/s^2) the rings'
    gravity, (off_x, off_y) (m) the housing's seat."""
    xb, yb, wb = y[b + RG_XB], y[b + RG_YB], y[ov + b + RG_PB]
    vxb, vyb = y[ov + b + RG_XB], y[ov + b + RG_YB]
    xh, yh = y[b + RG_XH], y[b + RG_YH]
    vxh, vyh = y[ov + b + RG_XH], y[ov + b + RG_YH]
    n_force = row[A_N]
    f_mu = row[A_FMU]
    # the ring's drag takes the radial and the axial load together
    n_drag = n_force + n_axial if faces else n_force
    t_roll = rolling_torque(n_drag, _spin_sign(wb, q[Q_WEPS]), q)
    (dy[ov + b + RG_XB], dy[ov + b + RG_YB], dy[ov + b + RG_PB], dy[ov + b + RG_XH],
     dy[ov + b + RG_YH]) = ring_accelerations(
        xb, yb, vxb, vyb, wb, xh, yh, vxh, vyh, fjx, fjy, f_mu, t_roll, ring_g, off_x, off_y, q)
    if q[Q_BALLS] > 0.0:  # the ball set in place of Kb (whose row then holds 0)
        add_ball_set_rates(dy, ov + b, xb - xh, yb - yh, y[b + RG_PB], q)
    (dy[e + ST_E_RING], dy[e + ST_E_RING_ROTATION], dy[e + ST_E_HOUSING],
     dy[e + ST_E_CONTACT], dy[e + ST_E_SLIDING], dy[e + ST_E_ROLLING]) = station_dissipation(
        vxb, vyb, wb, vxh, vyh, n_force, row[A_NEL], row[A_DDOT], f_mu, row[A_SLIP], t_roll, q)
    dy[e + ST_INT_N] = n_force
    dy[e + ST_INT_SLIP] = n_force * abs(row[A_SLIP])
    # a face station's life under the radial and the axial load together (D22)
    dy[e + ST_INT_MINER] = miner_rate(pair_equivalent_load(n_force, n_axial) if faces
                                      else n_force, wb, q)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def ring_base_inertia(y, dy, b, ov, ax, ay, q):
    """The inertial force of the base's acceleration (ax, ay) (m/s^2) on one station's inner
    ring and housing, relative to the base: -a_B on each one's accelerations at
    ``dy[ov + b + RG_*]`` (a body held still, of inverse mass 0, stays so). Returns its power
    (W), -a_B . (Mb v_b + Mh v_h)."""
    power = 0.0
    if q[Q_IMB] > 0.0:
        dy[ov + b + RG_XB] -= ax
        dy[ov + b + RG_YB] -= ay
        power -= q[Q_MB] * (ax * y[ov + b + RG_XB] + ay * y[ov + b + RG_YB])
    if q[Q_IMH] > 0.0:
        dy[ov + b + RG_XH] -= ax
        dy[ov + b + RG_YH] -= ay
        power -= q[Q_MH] * (ax * y[ov + b + RG_XH] + ay * y[ov + b + RG_YH])
    return power


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def ring_energy(y, b, ov, px, py, off_x, off_y, ring_g, q, out):
    """Add one station's energy (J) into ``out`` (SE_* layout): the kinetic energy of its ring
    and of its housing, the ring's spring (or ball set), the housing support's springs, the
    contact's, and the rings' gravity (under D7), for the journal's point (px, py) (m) and the
    housing's seat (off_x, off_y) (m)."""
    xb, yb, xh, yh = y[b + RG_XB], y[b + RG_YB], y[b + RG_XH], y[b + RG_YH]
    # a ring held still (a bushing: Jb infinite, 1 / Jb = 0) keeps no energy of rotation
    out[SE_KIN_RING] += (0.5 * q[Q_MB] * (y[ov + b + RG_XB] ** 2 + y[ov + b + RG_YB] ** 2)
                         + (0.5 * q[Q_JB] * y[ov + b + RG_PB] ** 2 if q[Q_IJB] > 0.0 else 0.0))
    out[SE_KIN_HOUSING] += 0.5 * q[Q_MH] * (y[ov + b + RG_XH] ** 2 + y[ov + b + RG_YH] ** 2)
    out[SE_RING] += 0.5 * q[Q_KB] * ((xb - xh) ** 2 + (yb - yh) ** 2)
    if q[Q_BALLS] > 0.0:
        out[SE_RING] += ball_set_energy(xb - xh, yb - yh, y[b + RG_PB], q)
    out[SE_HOUSING] += 0.5 * (q[Q_KHX] * (xh - off_x) ** 2 + q[Q_KHY] * (yh - off_y) ** 2)
    ex = px - xb
    ey = py - yb
    out[SE_CONTACT] += contact_energy(math.sqrt(ex * ex + ey * ey) - q[Q_CLEARANCE], q)
    out[SE_GRAVITY] -= ring_g * (q[Q_MB] * xb + q[Q_MH] * xh)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def add_ring_slip_mobility(total, q):
    """``total`` plus the ring's own slip mobility 1 / Mb + Rb^2 / Jb (1/kg; 1 / Mb for a ring
    held still), the stick treatment's diagonal term of the station."""
    return total + 1.0 / q[Q_MB] + q[Q_RB] * q[Q_RB] / q[Q_JB]


@njit(**STRUCTURE_KERNEL, _nrt=False)
def fold_contact(n, t, dt, aux, q, m, windows, w, impacts, counted, wt):
    """Fold the sample at step ``n`` (time ``t``, step ``dt`` s) into the metric accumulators.

    ``w`` is the index of the window that holds step ``n``. ``counted`` is False for the closing
    sample at the end of the run: it enters the maxima and closes an open contact episode, but
    not the per-step counts (which cover [0, T)). ``wt`` is the step's weight in those counts:
    1 for RK4's equal steps, the step's length in RK4 steps for the adaptive solver, so that
    every count is a time in units of the nominal step and every fraction a time fraction.
    """
    n_force = aux[A_N]
    delta = aux[A_DELTA]
    if n_force > m[M_MAXN]:
        m[M_MAXN] = n_force
        m[M_TMAXN] = t
    if delta > m[M_MAXDELTA]:
        m[M_MAXDELTA] = delta
        m[M_TMAXDELTA] = t
    contact = delta > 0.0
    prev_contact = m[M_PREV_CONTACT] != 0.0
    if counted:
        m[M_SAMPLES] += wt
        windows[w, WIN_STEPS] += wt
        if delta < windows[w, WIN_MINDELTA]:
            windows[w, WIN_MINDELTA] = delta
    if contact:
        nx = aux[A_NX]
        ny = aux[A_NY]
        if counted:
            m[M_CONTACT_STEPS] += wt
            windows[w, WIN_CONTACT_STEPS] += wt
            windows[w, WIN_NSUM] += wt * n_force
            if n_force > windows[w, WIN_NMAX]:
                windows[w, WIN_NMAX] = n_force
        if not prev_contact:
            if counted:
                m[M_ONSETS] += 1.0
                windows[w, WIN_ONSETS] += 1.0
            if m[M_TFIRST] < 0.0:
                dprev = m[M_DELTA_PREV]
                if n > 0 and dprev < 0.0:
                    m[M_TFIRST] = t - dt * delta / (delta - dprev)
                else:
                    m[M_TFIRST] = t
            m[M_EP_T0] = t
            m[M_EP_PEAK] = n_force
            m[M_EP_TPEAK] = t
        else:
            cr = m[M_NX_PREV] * ny - m[M_NY_PREV] * nx
            dot = m[M_NX_PREV] * nx + m[M_NY_PREV] * ny
            if dot > 0.99:
                c2 = cr * cr
                dtheta = cr * (1.0 + c2 * (1.0 / 6.0 + c2 * 0.075))
            else:
                dtheta = math.atan2(cr, dot)
            m[M_THETA] += dtheta
            if counted:
                windows[w, WIN_ANGLE] += dtheta
            while m[M_THETA] - m[M_THETA_REF] <= -TWO_PI:
                m[M_BACK_REVS] += 1.0
                m[M_THETA_REF] -= TWO_PI
            while m[M_THETA] - m[M_THETA_REF] >= TWO_PI:
                m[M_FWD_REVS] += 1.0
                m[M_THETA_REF] += TWO_PI
            if n_force > m[M_EP_PEAK]:
                m[M_EP_PEAK] = n_force
                m[M_EP_TPEAK] = t
        m[M_NX_PREV] = nx
        m[M_NY_PREV] = ny
        if n_force < m[M_MINN]:
            m[M_MINN] = n_force
        # a step in the stick region of the friction law, where its slope mu_s N / v_eps on
        # the slip's effective mass puts RK4 beyond its stability radius: friction chatters
        if (abs(aux[A_SLIP]) < q[Q_VEPS] and q[Q_MUS] * n_force * q[Q_SLIP_MOBILITY] * dt
                > RK4_STABILITY_RADIUS * q[Q_VEPS]):
            m[M_CHATTER_STEPS] += wt
        excess = abs(aux[A_FMU]) - q[Q_MUS] * abs(n_force)
        if excess > m[M_FRICTION_EXCESS]:
            m[M_FRICTION_EXCESS] = excess
        power = aux[A_FMU] * aux[A_SLIP]
        if power < m[M_MIN_FRICTION_POWER]:
            m[M_MIN_FRICTION_POWER] = power
    else:
        if abs(n_force) > m[M_MAXN_FREE]:
            m[M_MAXN_FREE] = abs(n_force)
    if (prev_contact and not contact) or (contact and not counted):
        k = int(m[M_IMPACTS])
        if k < impacts.shape[0]:
            impacts[k, IMP_T_ONSET] = m[M_EP_T0]
            impacts[k, IMP_T_PEAK] = m[M_EP_TPEAK]
            impacts[k, IMP_PEAK] = m[M_EP_PEAK]
            impacts[k, IMP_T_END] = t
        m[M_IMPACTS] += 1.0
    m[M_PREV_CONTACT] = 1.0 if contact else 0.0
    m[M_DELTA_PREV] = delta
