"""A linear station: a bearing or seal whose stiffness and damping depend on the spin speed
(docs/model.md, "Linear stations"), tabulated at rising speeds and interpolated linearly in
between, held at the table's ends.

The force on the rotor at the station's point, displaced by d = (X, Y) and moving at v, is
``-(K(W) d + C(W) v)``; K may be cross-coupled (K_xy != K_yx), so the engine books its power as
work (``SQ_W_LINEAR``) rather than as a potential and a dissipation.
"""

from numba import njit

from ..kernels.layout import (LN_CXX, LN_CXY, LN_CYX, LN_CYY, LN_KXX, LN_KXY, LN_KYX, LN_KYY, NLIN,
                     STRUCTURE_KERNEL)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def speed_interval(qf, at, count, w):
    """The interval of the speed table ``qf[at:at + count]`` (rad/s, rising) that holds ``w``:
    ``(k, f)`` such that a tabulated value at ``w`` is ``(1 - f) c[k] + f c[k + 1]``; ``f = 0``
    at and beyond either end (the end value held)."""
    if count < 2 or w <= qf[at]:
        return 0, 0.0
    if w >= qf[at + count - 1]:
        return count - 1, 0.0
    lo = 0
    hi = count - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if qf[at + mid] <= w:
            lo = mid
        else:
            hi = mid
    return lo, (w - qf[at + lo]) / (qf[at + hi] - qf[at + lo])


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _coefficient(qf, at, k, f, i):
    if f == 0.0:
        return qf[at + NLIN * k + i]
    return (1.0 - f) * qf[at + NLIN * k + i] + f * qf[at + NLIN * (k + 1) + i]


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def linear_station_force(x, y, vx, vy, qf, at, k, f):
    """The force (N) of one linear station on the rotor, ``-(K d + C v)``, at its point's
    displacement (x, y) (m) and velocity (vx, vy) (m/s), with its table's records from
    ``qf[at]`` interpolated at (k, f) (:func:`speed_interval`)."""
    fx = -(_coefficient(qf, at, k, f, LN_KXX) * x + _coefficient(qf, at, k, f, LN_KXY) * y
           + _coefficient(qf, at, k, f, LN_CXX) * vx + _coefficient(qf, at, k, f, LN_CXY) * vy)
    fy = -(_coefficient(qf, at, k, f, LN_KYX) * x + _coefficient(qf, at, k, f, LN_KYY) * y
           + _coefficient(qf, at, k, f, LN_CYX) * vx + _coefficient(qf, at, k, f, LN_CYY) * vy)
    return fx, fy
