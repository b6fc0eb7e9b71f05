"""The linear structure's points: a station's (or an unbalance's, a gap's) displacement and
velocity as rows of the prepared point matrices times the state (docs/model.md, "Rotors beyond
one plane"), read by the engine and by the station kinds that watch a point."""

from numba import njit

from .layout import SI_F_PTS, SI_N, STRUCTURE_KERNEL


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def row_dot(qf, at, size, x, offset):
    """qf[at:at + size] . x[offset:offset + size]: one row of a dense block times a vector."""
    total = 0.0
    for j in range(size):
        total += qf[at + j] * x[offset + j]
    return total


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def station_point(qf, h, p, y, offset):
    """(X, Y) of point ``p`` from the coordinates y[offset:offset + n] (or its velocity)."""
    n = h[SI_N]
    at = h[SI_F_PTS] + 2 * n * p
    return row_dot(qf, at, n, y, offset), row_dot(qf, at + n, n, y, offset)
