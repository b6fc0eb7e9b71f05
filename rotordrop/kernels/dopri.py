"""The Dormand-Prince 5(4) pair as data (its tableau, error weights, dense output and the step
controller's constants), the adaptive solver's state vector and the dense output's kernels that
the engine's solver (:mod:`rotordrop.kernels.dopri_structure`) builds on.
"""

import numpy as np
from numba import njit

from .layout import (M_EP_PEAK, M_EP_TPEAK, M_MAXDELTA, M_MAXN, M_TMAXDELTA, M_TMAXN,
                     STRUCTURE_KERNEL)

# --- the adaptive solver: Dormand-Prince 5(4) -----------------------------------------------------
# The pair of Dormand & Prince (1980): nodes DP_C, stage matrix DP_A (row j: the weights of
# k_1 .. k_j in stage j+1), 5th-order weights DP_B (the 7th stage is f at the new state: first
# same as last), error weights DP_E = 5th minus 4th order (k_1 .. k_7), and the 4th-order dense
# output of Shampine (1986), y(t + theta h) = y + h sum_j k_j sum_p DP_P[j][p] theta^(p+1), as in
# Hairer, Norsett & Wanner (1993), II.6 and scipy's RK45.
DP_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
DP_A = ((1 / 5,),
        (3 / 40, 9 / 40),
        (44 / 45, -56 / 15, 32 / 9),
        (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
        (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
        (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
DP_B = DP_A[5] + (0.0,)
DP_E = (-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40)
DP_P = ((1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432),
        (0.0, 0.0, 0.0, 0.0),
        (0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799),
        (0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072),
        (0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632),
        (0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844),
        (0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423))
# the same numbers by name, as compile-time constants of the kernel
(A21,), (A31, A32), (A41, A42, A43), (A51, A52, A53, A54), (A61, A62, A63, A64, A65), \
    (A71, A72, A73, A74, A75, A76) = DP_A
E1, E2, E3, E4, E5, E6, E7 = DP_E
(P10, P11, P12, P13), _, (P30, P31, P32, P33), (P40, P41, P42, P43), (P50, P51, P52, P53), \
    (P60, P61, P62, P63), (P70, P71, P72, P73) = DP_P
# the order of the error estimate (4) plus one, and the PI controller of Hairer, Norsett and
# Wanner (DOPRI5): h_new = h err^-(1/5 - 0.75 beta) err_prev^beta / safety, within
# [h/DP_SHRINK_MAX, h * DP_GROW_MAX]
DP_BETA = 0.04
DP_ALPHA = 0.2 - 0.75 * DP_BETA
DP_SAFETY = 0.9
DP_GROW_MAX = 5.0
DP_SHRINK_MAX = 10.0
DP_STABILITY_RADIUS = 3.3  # on the negative real axis (3.31)
# gap (in clearances) beyond which a trial step that stays clear of the ring at its ends and its
# stages is not searched for a contact in between
DP_FAR = 0.02
# the adaptive solver's floor (s): it gives up (STATUS_STEP_UNDERFLOW) when the error test
# rejects a step shorter than the floor, or accepts one that it did not shorten to land an
# event or a window's end. The floor is the larger of DP_MIN_STEP and DP_MIN_STEP_ULPS spacings
# of the floating-point time at t (scipy's solve_ivp takes 10 spacings alone): below it a run
# of seconds would take more than 1e12 steps, and a contact or a friction law that needs such
# steps is stiffer than any explicit step can follow
DP_MIN_STEP = 1e-12
DP_MIN_STEP_ULPS = 10.0
# at most this many trial steps to land one contact entry or exit within its tolerance
DP_EVENT_TRIES = 12

# --- the adaptive solver's carried state (float64 array, caller-owned, across chunks) -----------
# S_MAX_RHS: the budget of right-hand-side evaluations (STATUS_EVALUATIONS once spent);
# S_MIN_STEP: the floor's fixed part (s; DP_MIN_STEP); S_FLOOR: the floor in force when the
# run gave up (s)
(S_T, S_H, S_ERR_PREV, S_STEPS, S_REJECTED, S_RHS, S_MIN_H, S_MAX_H, S_NEXT_ROW, S_WINDOW,
 S_EVENTS, S_EVENT_MISSES, S_EVENT_TRIES, S_MAX_EVENT_DELTA, S_LANDING_TOL, S_REJECTED_LAST,
 S_H_PREV, S_HAVE_K1, S_MAX_RHS, S_MIN_STEP, S_FLOOR) = range(21)
NSTATE = 21
# tolerance array rows: absolute tolerance of each state, relative tolerance of each state
TOL_ABS, TOL_REL = 0, 1


def initial_solver_state(h0, landing_tol, max_evaluations=np.inf, min_step=DP_MIN_STEP):
    """A fresh carried state of the adaptive solver
    (:func:`~rotordrop.kernels.dopri_structure.integrate_structure_adaptive`): t = 0, first
    trial step ``h0`` (s), contact entries and exits landed within ``landing_tol`` (m) of
    delta = 0, at most ``max_evaluations`` right-hand-side evaluations, the floor's fixed part
    ``min_step`` (s; :func:`step_floor`)."""
    st = np.zeros(NSTATE)
    st[S_MAX_RHS] = max_evaluations
    st[S_MIN_STEP] = min_step
    st[S_H] = h0
    st[S_ERR_PREV] = 1e-4
    st[S_MIN_H] = np.inf
    st[S_LANDING_TOL] = landing_tol
    st[S_H_PREV] = h0
    st[S_FLOOR] = min_step
    return st


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _dense_weights(theta):
    """The weights b_j(theta) / 1 of k_1 .. k_7 in the dense output at theta in [0, 1]."""
    b1 = theta * (P10 + theta * (P11 + theta * (P12 + theta * P13)))
    t2 = theta * theta
    b3 = t2 * (P31 + theta * (P32 + theta * P33))
    b4 = t2 * (P41 + theta * (P42 + theta * P43))
    b5 = t2 * (P51 + theta * (P52 + theta * P53))
    b6 = t2 * (P61 + theta * (P62 + theta * P63))
    b7 = t2 * (P71 + theta * (P72 + theta * P73))
    return b1, b3, b4, b5, b6, b7


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _dense_one(i, y, h, k, b1, b3, b4, b5, b6, b7):
    """State ``i`` of the dense output with the weights of :func:`_dense_weights`."""
    return y[i] + h * (b1 * k[0, i] + b3 * k[2, i] + b4 * k[3, i] + b5 * k[4, i]
                       + b6 * k[5, i] + b7 * k[6, i])


@njit(**STRUCTURE_KERNEL, _nrt=False)
def fold_refined_peak(m, n_force, delta, theta, best_n, best_theta, t, h):
    """Fold a refined peak into a station's accumulators ``m`` (NM layout): the force
    ``n_force`` and penetration ``delta`` found at ``theta`` of the step [t, t + h], or the
    best quarter point's ``best_n`` at ``best_theta`` where the search found less."""
    if n_force < best_n:
        n_force, theta = best_n, best_theta
    if n_force > m[M_MAXN]:
        m[M_MAXN] = n_force
        m[M_TMAXN] = t + theta * h
    if n_force > m[M_EP_PEAK]:
        m[M_EP_PEAK] = n_force
        m[M_EP_TPEAK] = t + theta * h
    if delta > m[M_MAXDELTA]:
        m[M_MAXDELTA] = delta
        m[M_TMAXDELTA] = t + theta * h



@njit(**STRUCTURE_KERNEL, _nrt=False)
def step_floor(t, min_step):
    """The adaptive solver's floor (s) at time ``t`` (s): ``min_step`` (s; DP_MIN_STEP unless
    a caller sets another), or DP_MIN_STEP_ULPS spacings of the floating-point time at ``t``
    where that is larger."""
    return max(min_step, DP_MIN_STEP_ULPS * (np.nextafter(abs(t), np.inf) - abs(t)))
