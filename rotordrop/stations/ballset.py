"""The ball set between a touch-down bearing's inner ring and its housing (docs/model.md, "The
touch-down bearing as a ball set"): the force of Z Hertz contacts in place of the lumped ring's
spring Kb, and the energy they store. A station of the engine takes it where its row
says ``Q_BALLS`` > 0 (``bearing_model = balls``); the prepared row then has Kb = 0. Its kernel
leaves: :func:`ball_set_force`, and what the lumped ring's station
(:mod:`rotordrop.stations.ring`) adds with it, :func:`add_ball_set_rates` and
:func:`ball_set_energy`; its keys and its geometry: :mod:`rotordrop.bearings.ballset`.

The balls sit at phi_j = theta_c + 2 pi j / Z, the cage turning (1 - gamma) / 2 as fast as the
inner ring inside the still housing (rolling without slip), so theta_c = theta_c0 +
(1 - gamma) psi_b / 2 with the ring's angle psi_b. Ball j is compressed by
delta_j = dx cos(phi_j) + dy sin(phi_j) - Pd / 2 (dx, dy the ring's displacement from the
housing) and pushes back with Q_j = K_n <delta_j>^1.5. The energy the balls store,
sum 2/5 K_n <delta_j>^2.5, depends on the cage's angle too: its derivative is a torque on the
inner ring, -(1 - gamma) / 2 dE/d(theta_c) = (1 - gamma) / 2 sum Q_j (dx sin phi_j -
dy cos phi_j), kept so that the ball set returns what it stores (the energy audit closes).
"""

import math

from numba import njit

from ..kernels.layout import (Q_BALLS, Q_BALL_CAGE, Q_BALL_COS, Q_BALL_HALF_PD, Q_BALL_KN,
                              Q_BALL_SIN, Q_BALL_THETA0, Q_IJB, Q_IMB, Q_IMH, RG_PB, RG_XB, RG_XH,
                              RG_YB, RG_YH, STRUCTURE_KERNEL)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def ball_set_force(dx, dy, ring_angle, q):
    """The ball set's force on the inner ring (N; the housing feels the opposite), its torque
    on the inner ring (N m) and the energy it stores (J), for the ring displaced by (dx, dy) (m)
    from the housing and turned by ``ring_angle`` (rad) since the drop: (-sum Q_j cos phi_j,
    -sum Q_j sin phi_j, (1 - gamma)/2 sum Q_j (dx sin phi_j - dy cos phi_j),
    sum 2/5 K_n <delta_j>^2.5)."""
    theta = q[Q_BALL_THETA0] + q[Q_BALL_CAGE] * ring_angle
    c = math.cos(theta)
    s = math.sin(theta)
    step_c = q[Q_BALL_COS]
    step_s = q[Q_BALL_SIN]
    half_pd = q[Q_BALL_HALF_PD]
    kn = q[Q_BALL_KN]
    fx = 0.0
    fy = 0.0
    turn = 0.0
    energy = 0.0
    for _ in range(int(q[Q_BALLS])):
        delta = dx * c + dy * s - half_pd
        if delta > 0.0:
            load = kn * delta * math.sqrt(delta)
            fx -= load * c
            fy -= load * s
            turn += load * (dx * s - dy * c)
            energy += 0.4 * load * delta
        c, s = c * step_c - s * step_s, s * step_c + c * step_s
    return fx, fy, q[Q_BALL_CAGE] * turn, energy


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def add_ball_set_rates(dy, at, dx, dy_, ring_angle, q):
    """Add the ball set's force and torque (:func:`ball_set_force`, the ring displaced by
    (dx, dy_) (m) from its housing, turned by ``ring_angle`` (rad)) to the ring's and the
    housing's accelerations in ``dy`` at ``at + RG_*`` (the station's rates)."""
    fbx, fby, tb, _ = ball_set_force(dx, dy_, ring_angle, q)
    dy[at + RG_XB] += fbx * q[Q_IMB]
    dy[at + RG_YB] += fby * q[Q_IMB]
    dy[at + RG_PB] += tb * q[Q_IJB]
    dy[at + RG_XH] -= fbx * q[Q_IMH]
    dy[at + RG_YH] -= fby * q[Q_IMH]


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def ball_set_energy(dx, dy, ring_angle, q):
    """The energy (J) the ball set stores (:func:`ball_set_force`)."""
    return ball_set_force(dx, dy, ring_angle, q)[3]

