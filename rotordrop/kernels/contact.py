"""The contact between a journal and a touch-down bearing's inner ring: the radial force law,
the friction law and its slope, and the regularised signs of D3 and D6.

Each function reads the station's parameter row ``q`` (layout :mod:`rotordrop.kernels.layout`),
so that the paper's one bearing and every bearing of a multi-station rotor share them.
"""

import math

from numba import njit

from .layout import (CONTACT_HUNT_CROSSLEY, FRICTION_STRIBECK, Q_ALPHAHC, Q_CB, Q_CBPSI,
                     Q_CC, Q_CHX, Q_CHY, Q_CLEARANCE, Q_CLIP, Q_CONTACTLAW, Q_FRICTION, Q_IJB,
                     Q_IMB, Q_IMH, Q_KB, Q_KC, Q_KCHC, Q_KHX, Q_KHY, Q_MB, Q_MH, Q_MUD, Q_MUPSI,
                     Q_MUS, Q_N0, Q_RB, Q_RM, Q_RS, Q_VEPS, Q_VSTRIBECK, STRUCTURE_KERNEL)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _sign(x, eps):
    """Regularised sign x / sqrt(x^2 + eps^2): odd, continuous, |result| < 1 (D6)."""
    return x / math.sqrt(x * x + eps * eps)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _spin_sign(x, eps):
    """The regularised sign x / sqrt(x^2 + eps^2) (D6); for |x| > 100 eps by its series in
    (eps/x)^2, which is exact to rounding there and needs no square root."""
    if abs(x) > 100.0 * eps:
        r = eps * eps / (x * x)
        return math.copysign(1.0 - r * (0.5 - r * (0.375 - r * 0.3125)), x)
    return x / math.sqrt(x * x + eps * eps)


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


@njit(**STRUCTURE_KERNEL, _nrt=False)
def friction_coefficient(u, q):
    """Friction coefficient mu(u) for slip speed u (m/s); odd in u, |mu| <= mu_s (D3).

    ``coulomb``: a linear ramp to mu_s at |u| = v_eps, then mu_d + (mu_s - mu_d) v_eps/|u|.
    ``stribeck``: sign_eps(u) (mu_d + (mu_s - mu_d) exp(-(u/v_stribeck)^2)).
    Both have the slope mu_s/v_eps at zero slip.
    """
    veps = q[Q_VEPS]
    mus = q[Q_MUS]
    mud = q[Q_MUD]
    if q[Q_FRICTION] == FRICTION_STRIBECK:
        x = u / q[Q_VSTRIBECK]
        return _sign(u, veps) * (mud + (mus - mud) * math.exp(-x * x))
    au = abs(u)
    if au <= veps:
        return mus * u / veps
    mag = mud + (mus - mud) * veps / au
    return mag if u > 0.0 else -mag


@njit(**STRUCTURE_KERNEL, _nrt=False)
def friction_slope(u, q):
    """d mu / d u (s/m) of :func:`friction_coefficient` at slip speed u (m/s): mu_s / v_eps on
    the ramp of ``coulomb``, the derivative of the Stribeck curve otherwise."""
    veps = q[Q_VEPS]
    mus = q[Q_MUS]
    mud = q[Q_MUD]
    if q[Q_FRICTION] == FRICTION_STRIBECK:
        x = u / q[Q_VSTRIBECK]
        e = math.exp(-x * x)
        root = math.sqrt(u * u + veps * veps)
        return (veps * veps / (root * root * root) * (mud + (mus - mud) * e)
                - u / root * (mus - mud) * e * 2.0 * x / q[Q_VSTRIBECK])
    au = abs(u)
    if au <= veps:
        return mus / veps
    return -(mus - mud) * veps / (au * au)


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
