"""The friction law of every contact (the journal on its inner ring, the rotor on a face) and the
regularised signs (docs/model.md, D3 and D6): odd, continuous functions of the slip that each
contact kind reads from its station's parameter row ``q`` (:mod:`rotordrop.kernels.layout`).
"""

import math

from numba import njit

from .layout import (FRICTION_STRIBECK, Q_FRICTION, Q_MUD, Q_MUS, Q_VEPS, Q_VSTRIBECK,
                     STRUCTURE_KERNEL)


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
