"""The adaptive integrator: the Dormand-Prince 5(4) pair with error control, dense output and
located contact events (tableau and controller constants as data).
"""

import math

import numpy as np
from numba import njit

from .actuator import law_at
from .contact import _rotate, as_tuple, normal_force
from .layout import (A_DELTA, A_N, KERNEL, M_EP_PEAK, M_EP_TPEAK, M_MAXDELTA, M_MAXN, M_SWITCH_T,
                     M_TMAXDELTA, M_TMAXN, NAUX, NMOTION, NY, PD, Q_AMB_OFF, Q_CLEARANCE,
                     Q_SWITCH_AUTO, STATUS_OK, STATUS_STEP_UNDERFLOW, VXB, VXS, VYB, VYS, XB, XS,
                     YB, YS)
from .metrics import _check, _record, _sample, _sample_amb, _sample_heat
from .paper import recorded_auxiliary, rhs, rhs_called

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
# the adaptive solver gives up (STATUS_STEP_UNDERFLOW) when the error test rejects a step this
# short (s)
DP_MIN_STEP = 1e-13
# at most this many trial steps to land one contact entry or exit within its tolerance
DP_EVENT_TRIES = 12

# --- the adaptive solver's carried state (float64 array, caller-owned, across chunks) -----------
(S_T, S_H, S_ERR_PREV, S_STEPS, S_REJECTED, S_RHS, S_MIN_H, S_MAX_H, S_NEXT_ROW, S_WINDOW,
 S_EVENTS, S_EVENT_MISSES, S_EVENT_TRIES, S_MAX_EVENT_DELTA, S_LANDING_TOL, S_REJECTED_LAST,
 S_H_PREV, S_HAVE_K1) = range(18)
NSTATE = 18
# rows of integrate_adaptive's scratch array (NWORK_DP, NY): k1..k7, stage state, new state,
# dense state, and four rows of auxiliary values
NWORK_DP = 14
# tolerance array rows: absolute tolerance of each state, relative tolerance of each state
TOL_ABS, TOL_REL = 0, 1


def initial_solver_state(h0, landing_tol):
    """A fresh carried state of :func:`integrate_adaptive`: t = 0, first trial step ``h0`` (s),
    contact entries and exits landed within ``landing_tol`` (m) of delta = 0."""
    st = np.zeros(NSTATE)
    st[S_H] = h0
    st[S_ERR_PREV] = 1e-4
    st[S_MIN_H] = np.inf
    st[S_LANDING_TOL] = landing_tol
    st[S_H_PREV] = h0
    return st


@njit(**KERNEL, _nrt=False, inline="always")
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


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_one(i, y, h, k, b1, b3, b4, b5, b6, b7):
    """State ``i`` of the dense output with the weights of :func:`_dense_weights`."""
    return y[i] + h * (b1 * k[0, i] + b3 * k[2, i] + b4 * k[3, i] + b5 * k[4, i]
                       + b6 * k[5, i] + b7 * k[6, i])


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_difference(i, j, y, h, k, w):
    """State ``i`` minus state ``j`` of the dense output with the weights ``w``."""
    b1, b3, b4, b5, b6, b7 = w
    return (_dense_one(i, y, h, k, b1, b3, b4, b5, b6, b7)
            - _dense_one(j, y, h, k, b1, b3, b4, b5, b6, b7))


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_contact(y, h, k, theta, q):
    """Penetration delta (m) and radial force N (N) on the dense output at ``theta``."""
    w = _dense_weights(theta)
    ex = _dense_difference(XS, XB, y, h, k, w)
    ey = _dense_difference(YS, YB, y, h, k, w)
    r = math.sqrt(ex * ex + ey * ey)
    delta = r - q[Q_CLEARANCE]
    if delta <= 0.0:
        return delta, 0.0
    dvx = _dense_difference(VXS, VXB, y, h, k, w)
    dvy = _dense_difference(VYS, VYB, y, h, k, w)
    n_force, _ = normal_force(delta, (dvx * ex + dvy * ey) / r, q)
    return delta, n_force


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_delta(y, h, k, theta, q):
    """Penetration delta (m) on the dense output at ``theta``."""
    w = _dense_weights(theta)
    ex = _dense_difference(XS, XB, y, h, k, w)
    ey = _dense_difference(YS, YB, y, h, k, w)
    return math.sqrt(ex * ex + ey * ey) - q[Q_CLEARANCE]


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_root(y, h, k, lo, hi, target, q):
    """theta in [lo, hi] where the dense output's delta equals ``target`` (m), by the Illinois
    variant of regula falsi; delta - target must change sign between lo and hi."""
    f_lo = _dense_delta(y, h, k, lo, q) - target
    f_hi = _dense_delta(y, h, k, hi, q) - target
    side = 0
    x = hi
    for _ in range(60):
        if f_hi == f_lo:
            break
        x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        f = _dense_delta(y, h, k, x, q) - target
        if f == 0.0 or hi - lo < 1e-14:
            break
        if (f > 0.0) == (f_hi > 0.0):
            hi, f_hi = x, f
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            lo, f_lo = x, f
            if side == -1:
                f_hi *= 0.5
            side = -1
    return x


@njit(**KERNEL, _nrt=False, inline="always")
def _dp_step(y, h, s0, c0, q, law, k, yt, y_new, aux_stage, aux_new, tol):
    """One Dormand-Prince trial step of ``h`` (s) from ``y`` with k[0] = f(y) given.

    Writes the stages k[1] .. k[6] (k[6] = f(y_new), with its auxiliary values in ``aux_new``)
    and the new state ``y_new``. Returns the scaled RMS error of the motion states (accept at
    <= 1) and the largest penetration (m) met in the inner stages (2 to 6), which reveals a
    contact entered and left within the step.
    """
    p0 = y[PD]
    stage_delta = -np.inf
    # one call site of the inlined rhs for the six stages (each inlined copy costs seconds of
    # compilation), with each stage's sum written out (a loop over the tableau as an array
    # costs 10-15 % of the step)
    for i in range(1, 7):
        if i == 1:
            for j in range(NMOTION):
                yt[j] = y[j] + h * A21 * k[0, j]
        elif i == 2:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A31 * k[0, j] + A32 * k[1, j])
        elif i == 3:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A41 * k[0, j] + A42 * k[1, j] + A43 * k[2, j])
        elif i == 4:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A51 * k[0, j] + A52 * k[1, j] + A53 * k[2, j]
                                    + A54 * k[3, j])
        elif i == 5:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A61 * k[0, j] + A62 * k[1, j] + A63 * k[2, j]
                                    + A64 * k[3, j] + A65 * k[4, j])
        else:
            for j in range(NY):
                y_new[j] = y[j] + h * (A71 * k[0, j] + A73 * k[2, j] + A74 * k[3, j]
                                       + A75 * k[4, j] + A76 * k[5, j])
        state = yt if i < 6 else y_new
        out = aux_stage if i < 6 else aux_new
        s, c = _rotate(s0, c0, state[PD] - p0)
        rhs(state, s, c, q, law, k[i], out)
        if i < 6:
            stage_delta = max(stage_delta, out[A_DELTA])
    total = 0.0
    for j in range(NMOTION):
        e = h * (E1 * k[0, j] + E3 * k[2, j] + E4 * k[3, j] + E5 * k[4, j] + E6 * k[5, j]
                 + E7 * k[6, j])
        scale = tol[TOL_ABS, j] + tol[TOL_REL, j] * max(abs(y[j]), abs(y_new[j]))
        total += (e / scale) * (e / scale)
    return math.sqrt(total / NMOTION), stage_delta


@njit(**KERNEL, _nrt=False, inline="always")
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


@njit(**KERNEL, _nrt=False, inline="always")
def _refine_peak(y, h, k, t, n_ends, q, m):
    """Refine the largest radial force and penetration of an accepted contact step between its
    ends on the dense output: N at theta = 1/4, 1/2, 3/4, then a golden-section search around
    the largest when it exceeds both ends' ``n_ends`` (N) and beats a running maximum."""
    best_theta = 0.0
    best_n = -1.0
    for j in range(1, 4):
        theta = 0.25 * j
        delta, n_force = _dense_contact(y, h, k, theta, q)
        if n_force > best_n:
            best_n, best_theta = n_force, theta
        if delta > m[M_MAXDELTA]:
            m[M_MAXDELTA] = delta
            m[M_TMAXDELTA] = t + theta * h
    if best_n <= n_ends or (best_n <= m[M_EP_PEAK] and best_n <= m[M_MAXN]):
        return
    lo = best_theta - 0.25
    hi = best_theta + 0.25
    g = 0.6180339887498949
    x1 = hi - g * (hi - lo)
    x2 = lo + g * (hi - lo)
    f1 = _dense_contact(y, h, k, x1, q)[1]
    f2 = _dense_contact(y, h, k, x2, q)[1]
    for _ in range(24):
        if f1 > f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = _dense_contact(y, h, k, x1, q)[1]
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = _dense_contact(y, h, k, x2, q)[1]
    theta = 0.5 * (lo + hi)
    delta, n_force = _dense_contact(y, h, k, theta, q)
    fold_refined_peak(m, n_force, delta, theta, best_n, best_theta, t, h)


@njit(**KERNEL, _nrt=False, nogil=True)
def integrate_adaptive(y, q, t_stop, t_end, tol, h_max, dt_nominal, record_dt, rec, m, windows,
                       window_s, impacts, work, st):
    """Advance ``y`` with error-controlled Dormand-Prince 5(4) steps until t >= ``t_stop``.

    The carried state ``st`` (shape (NSTATE,), from :func:`initial_solver_state`) holds the time,
    the next trial step, the controller's memory and the counters; calling again with a later
    ``t_stop`` continues exactly where the call stopped, so that chunking does not change a run.
    ``tol`` (shape (2, NMOTION)) holds the absolute and relative tolerance of each motion state;
    a step is accepted when the RMS of its error estimates scaled by
    atol_i + rtol_i max(|y_i|, |y_new_i|) is at most 1, and the next step follows from the PI
    controller. Steps never exceed ``h_max`` and end exactly on the form windows' boundaries
    (``window_s``), on the outage's end and on a fixed switch time, and at ``t_end``.

    Contact: a trial step whose end lies on the other side of delta = 0 than its start (or whose
    inner stages or dense output touch the ring) is not accepted until it ends past the crossing
    by at most ``st[S_LANDING_TOL]`` m (a contact entry lands with 0 < delta <= tol, an exit
    with -tol <= delta < 0): the crossing is found on the dense output, then by regula falsi on
    retaken steps. So no impact is stepped over, and every step sees a smooth right-hand side.

    Every accepted step's starting state is folded into ``m``, ``windows`` and ``impacts`` with
    the step's length in units of ``dt_nominal`` as its weight, the largest force and
    penetration are refined on the dense output, and the states on the recording grid
    (multiples of ``record_dt``) are written to ``rec`` from the dense output, each with its
    auxiliary values (:func:`~rotordrop.kernels.paper.recorded_auxiliary`: the forces without
    the accelerations, not counted in ``st[S_RHS]``).

    Returns
    -------
    status : int
        STATUS_OK, or STATUS_NONFINITE / STATUS_PENETRATION at the state that failed, or
        STATUS_STEP_UNDERFLOW when the error test rejects steps shorter than DP_MIN_STEP.
    """
    k = work[0:7]
    yt = work[7]
    y_new = work[8]
    yd = work[9]
    aux = work[10, :NAUX]
    aux_stage = work[11, :NAUX]
    aux_new = work[12, :NAUX]
    aux_rec = work[13, :NAUX]
    qt = as_tuple(q)
    clearance = q[Q_CLEARANCE]
    land = st[S_LANDING_TOL]
    # a step whose ends and stages all keep this far from the ring cannot touch it in between
    # (the dense output's bulge between nodes at most 50 us apart under 1000 m/s^2 of relative
    # acceleration is 3e-7 m)
    far = DP_FAR * clearance
    t = st[S_T]
    h = st[S_H]
    err_prev = st[S_ERR_PREV]
    rejected_last = st[S_REJECTED_LAST] != 0.0
    window = int(st[S_WINDOW])
    next_window_t = (window + 1) * window_s
    row = int(st[S_NEXT_ROW])
    n_rows = rec.shape[0]
    law = law_at(t, qt, m[M_SWITCH_T])
    s0 = math.sin(y[PD])
    c0 = math.cos(y[PD])
    status = STATUS_OK
    if st[S_HAVE_K1] == 0.0:  # a continued run finds f(y) and its auxiliaries in ``work``
        rhs_called(y, s0, c0, q, law, k[0], aux)
        st[S_RHS] += 1.0
        st[S_HAVE_K1] = 1.0
        status = _check(y, k[0], aux, clearance)
        if status != STATUS_OK:
            return status
    while t < t_stop and t < t_end:
        # the next boundary that a step must land on: window, law change, end
        bound = min(next_window_t, t_end)
        if t < q[Q_AMB_OFF]:
            bound = min(bound, q[Q_AMB_OFF])
        elif t < m[M_SWITCH_T] and q[Q_SWITCH_AUTO] == 0.0:
            bound = min(bound, m[M_SWITCH_T])
        delta0 = aux[A_DELTA]
        inside = delta0 > 0.0
        target = -0.5 * land if inside else 0.5 * land
        h_try = min(h, h_max)
        cut = False
        if t + h_try >= bound:
            h_try = bound - t
            cut = True
        # crossing bookkeeping of this step: the longest step known to stay on this side (and
        # the delta it reached), the shortest known to cross
        lo = 0.0
        d_lo = delta0
        hi = np.inf
        d_hi = 0.0
        tries = 0
        side = 0
        while True:
            err, stage_delta = _dp_step(y, h_try, s0, c0, qt, law, k, yt, y_new, aux_stage,
                                        aux_new, tol)
            st[S_RHS] += 6.0
            if not math.isfinite(err):
                err = 1e10
            delta1 = aux_new[A_DELTA]
            crossed = (delta1 > 0.0) != inside
            hidden = False
            theta_b = 1.0
            if not crossed and not inside and max(delta0, delta1, stage_delta) > -far:
                # a contact entered and left inside the step: look on the dense output
                if stage_delta > 0.0:
                    hidden = True
                for j in range(1, 4):
                    if _dense_delta(y, h_try, k, 0.25 * j, qt) > 0.0:
                        hidden = True
                        theta_b = 0.25 * j
                        break
            landed = crossed and abs(delta1 - target) <= 0.5 * land
            if (crossed or hidden) and not landed and tries < DP_EVENT_TRIES:
                tries += 1
                st[S_EVENT_TRIES] += 1.0
                if crossed:
                    if h_try < hi:
                        hi, d_hi = h_try, delta1
                    if hi == h_try and side == 0:
                        # first estimate from this step's dense output
                        theta = _dense_root(y, h_try, k, 0.0, 1.0, target, qt)
                        h_next = theta * h_try
                    else:
                        h_next = lo + (target - d_lo) * (hi - lo) / (d_hi - d_lo)
                        if side == 1:  # Illinois: the same end twice, halve the other's weight
                            d_lo = target + 0.5 * (d_lo - target)
                    side = 1
                elif hidden:
                    if stage_delta > 0.0 and theta_b == 1.0:
                        h_next = 0.5 * h_try  # the dense output misses it: halve
                    else:
                        theta = _dense_root(y, h_try, k, 0.0, theta_b, target, qt)
                        h_next = theta * h_try
                        hi = h_try * theta_b
                        d_hi = _dense_delta(y, h_try, k, theta_b, qt)
                else:
                    lo, d_lo = h_try, delta1
                    if hi < np.inf:
                        h_next = lo + (target - d_lo) * (hi - lo) / (d_hi - d_lo)
                        if side == -1:
                            d_hi = target + 0.5 * (d_hi - target)
                    else:
                        h_next = 2.0 * h_try
                    side = -1
                if not (h_next > lo and h_next < hi):
                    h_next = 0.5 * (lo + min(hi, 2.0 * h_try))
                cut = False
                if t + h_next >= bound:
                    h_next = bound - t
                    cut = True
                h_try = h_next
                continue
            if err <= 1.0:
                if (crossed and not landed) or hidden:
                    st[S_EVENT_MISSES] += 1.0
                break
            if h_try < DP_MIN_STEP:
                status = STATUS_STEP_UNDERFLOW
                break
            # rejected: the controller shrinks the step (and forgets the crossing bookkeeping:
            # a shorter step starts the search again)
            st[S_REJECTED] += 1.0
            h_try = h_try / min(DP_SHRINK_MAX, err ** DP_ALPHA / DP_SAFETY)
            rejected_last = True
            cut = False
            lo = 0.0
            d_lo = delta0
            hi = np.inf
            tries = 0
            side = 0
        if status != STATUS_OK:
            break
        # accepted: the sample at the step's start, weighted by its length
        if crossed:
            st[S_EVENTS] += 1.0
            if abs(delta1) > st[S_MAX_EVENT_DELTA]:
                st[S_MAX_EVENT_DELTA] = abs(delta1)
        wt = h_try / dt_nominal
        n = int(st[S_STEPS])
        _sample(n, t, st[S_H_PREV], aux, qt, m, windows, window, impacts, True, wt)
        _sample_amb(t, h_try, y, aux, qt, m, True, wt)
        _sample_heat(t, window, True, y, aux, qt, m, windows)
        if inside or delta1 > 0.0:
            _refine_peak(y, h_try, k, t, max(aux[A_N], aux_new[A_N]), qt, m)
        t_new = bound if cut else t + h_try
        while row < n_rows and row * record_dt < t_new:
            theta = (row * record_dt - t) / h_try
            b1, b3, b4, b5, b6, b7 = _dense_weights(theta)
            for j in range(NY):
                yd[j] = _dense_one(j, y, h_try, k, b1, b3, b4, b5, b6, b7)
            recorded_auxiliary(yd, q, law, aux_rec)
            _record(rec, row, row * record_dt, yd, aux_rec)
            row += 1
        st[S_STEPS] += 1.0
        st[S_H_PREV] = h_try
        if not cut and tries == 0:
            if h_try < st[S_MIN_H]:
                st[S_MIN_H] = h_try
            if h_try > st[S_MAX_H]:
                st[S_MAX_H] = h_try
        # the next trial step from the PI controller
        e = max(err, 1e-10)
        fac = e ** DP_ALPHA / err_prev ** DP_BETA / DP_SAFETY
        fac = max(1.0 / DP_GROW_MAX, min(DP_SHRINK_MAX, fac))
        h_next = h_try / fac
        if rejected_last:
            h_next = min(h_next, h_try)
        if cut or tries > 0:  # a step shortened to land somewhere says little of the next
            h_next = max(h_next, h)
        h = h_next
        err_prev = max(err, 1e-4)
        rejected_last = False
        for j in range(NY):
            y[j] = y_new[j]
        t = t_new
        if cut and t == next_window_t:
            window += 1
            next_window_t = (window + 1) * window_s
        s0 = math.sin(y[PD])
        c0 = math.cos(y[PD])
        new_law = law_at(t, qt, m[M_SWITCH_T])
        if new_law != law:
            law = new_law
            rhs_called(y, s0, c0, q, law, k[0], aux)
            st[S_RHS] += 1.0
        else:
            for j in range(NY):
                k[0, j] = k[6, j]
            for j in range(NAUX):
                aux[j] = aux_new[j]
        status = _check(y, k[0], aux, clearance)
        if status != STATUS_OK:
            break
    st[S_T] = t
    st[S_H] = h
    st[S_ERR_PREV] = err_prev
    st[S_REJECTED_LAST] = 1.0 if rejected_last else 0.0
    st[S_WINDOW] = window
    st[S_NEXT_ROW] = row
    return status


@njit(**KERNEL)
def finish_adaptive(y, q, t, dt_nominal, record_dt, rec, m, windows, impacts, st):
    """The adaptive run's closing sample, as RK4's is
    :func:`rotordrop.kernels.rk4.integrate_chunk`'s with ``closing``: fold the state at time
    ``t`` (s) into the maxima, close a contact episode still open, and record it if ``t`` is
    the next time on the recording grid. Returns the status of that state."""
    k = np.empty(NY)
    aux = np.empty(NAUX)
    rhs_called(y, math.sin(y[PD]), math.cos(y[PD]), q, law_at(t, q, m[M_SWITCH_T]), k, aux)
    st[S_RHS] += 1.0
    _sample(int(st[S_STEPS]), t, st[S_H_PREV], aux, q, m, windows, 0, impacts, False, 1.0)
    _sample_amb(t, st[S_H_PREV], y, aux, q, m, False, 1.0)
    _sample_heat(t, 0, False, y, aux, q, m, windows)
    row = int(st[S_NEXT_ROW])
    if row < rec.shape[0] and row * record_dt <= t * (1.0 + 1e-12):
        _record(rec, row, t, y, aux)
        st[S_NEXT_ROW] = row + 1
    return _check(y, k, aux, q[Q_CLEARANCE])

