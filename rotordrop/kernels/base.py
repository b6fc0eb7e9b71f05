"""The base's motion: the machine's base accelerates, and every body, held in coordinates
relative to the base, feels the inertial force -m a_B (docs/model.md, "Base motion, shocks and
sudden loads").

The base's acceleration a_B(t) (m/s^2, along the base's X, Y and Z) is the sum of SI_NBASE
pulses (BP_* records in qf). :func:`base_acceleration` writes it into the scratch once per
evaluation of the right-hand side; :func:`add_base_inertia` adds the rotor's share, -T a_B on
its lateral accelerations (T the coordinates of a unit rigid translation: M^-1 (-M T a_B)), and
returns its power. The rings, the housings and the faces' rings take theirs in their own
station modules (:func:`rotordrop.stations.ring.ring_base_inertia`,
:func:`rotordrop.stations.face.face_base_inertia`).
"""

import math

from numba import njit

from .layout import (BP_AXIS, BP_DURATION, BP_PEAK, BP_RATE, BP_SHAPE, BP_START, NBP, PULSE_HALF_SINE,
                     PULSE_HAVERSINE, PULSE_SINE, SI_F_BASE, SI_F_BASE_T, SI_N, SI_NBASE,
                     SI_NPOS, SI_S_BASE, STRUCTURE_KERNEL)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def pulse_value(shape, peak, duration, start, rate, t):
    """One pulse's value at time ``t`` (s): ``peak`` times its ``shape`` (PULSE_*) of
    ``duration`` (s; a sine's period) from ``start`` (s), ``rate`` (1/s) its shape's rate
    (BP_RATE); 0 before ``start`` and, but for a sine, after its duration."""
    s = t - start
    if s < 0.0:
        return 0.0
    if shape == PULSE_SINE:
        return peak * math.sin(rate * s)
    if s > duration:
        return 0.0
    if shape == PULSE_HALF_SINE:
        return peak * math.sin(rate * s)
    if shape == PULSE_HAVERSINE:
        v = math.sin(rate * s)
        return peak * v * v
    return peak * rate * s  # the sawtooth, its peak at its end


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def base_acceleration(t, qf, h, scr):
    """The base's acceleration a_B (m/s^2, X, Y, Z) at time ``t`` (s): the sum of the pulses,
    into ``scr[SI_S_BASE:SI_S_BASE + 3]``."""
    at = h[SI_S_BASE]
    scr[at] = 0.0
    scr[at + 1] = 0.0
    scr[at + 2] = 0.0
    r = h[SI_F_BASE]
    for k in range(h[SI_NBASE]):
        scr[at + int(qf[r + BP_AXIS])] += pulse_value(
            int(qf[r + BP_SHAPE]), qf[r + BP_PEAK], qf[r + BP_DURATION], qf[r + BP_START],
            qf[r + BP_RATE], t)
        r += NBP


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def add_base_inertia(y, qf, h, dy, ax, ay):
    """The rotor's lateral accelerations gain -T a_B, (ax, ay) (m/s^2) the base's acceleration
    in its plane; returns the power (W) of the inertial force -M T a_B on the rotor's
    velocities, -a_B . (M T)^T q'."""
    n = h[SI_N]
    ov = h[SI_NPOS]
    rows = h[SI_F_BASE_T]
    power = 0.0
    for i in range(n):
        dy[ov + i] -= ax * qf[rows + i] + ay * qf[rows + n + i]
        power -= (ax * qf[rows + 2 * n + i] + ay * qf[rows + 3 * n + i]) * y[ov + i]
    return power


@njit(**STRUCTURE_KERNEL, _nrt=False)
def next_base_edge(t, qf, h):
    """The first edge of a pulse after ``t`` (s): a start, or the end of a pulse that ends
    (every shape but the sine); inf if none. The adaptive solver lands its steps on them, so
    that no step straddles the kink (or, at a sawtooth's end, the jump) of a_B."""
    edge = math.inf
    r = h[SI_F_BASE]
    for k in range(h[SI_NBASE]):
        start = qf[r + BP_START]
        if start > t:
            edge = min(edge, start)
        elif int(qf[r + BP_SHAPE]) != PULSE_SINE:
            end = start + qf[r + BP_DURATION]
            if end > t:
                edge = min(edge, end)
        r += NBP
    return edge
