"""The adaptive integrator for rotor structures: the Dormand-Prince 5(4) pair of
:mod:`rotordrop.kernels.dopri` (the same tableau, controller and dense output) on the engine's
right-hand side (:mod:`rotordrop.kernels.structure`), with a contact event per touch-down
bearing and one per face station.

An event is a penetration: event e < nt is tdb station e's radial delta, event nt + k face
station k's face penetration. A trial step in which one or more events cross delta = 0 (or touch
inside the step while clear at its ends) is retaken, shortened to where the first of them
crosses on the dense output, until that crossing lands within the landing tolerance; an event
that ends the step already landed needs nothing more. Each station then keeps the paper's
metrics of its own, and the recording is the dense output on RK4's grid, each row with its
stations' auxiliary values (:func:`~rotordrop.kernels.structure.structure_recorded_auxiliary`:
the forces without the accelerations, not counted in ``st[S_RHS]``).
"""

import math

import numpy as np
from numba import literally, njit

from ..stations.amb import law_at
from ..stations.face import face_penetration
from ..stations.ring import normal_force
from .base import next_base_edge
from .dopri import (A21, A31, A32, A41, A42, A43, A51, A52, A53, A54, A61, A62, A63, A64, A65, A71,
                    A73, A74, A75, A76, DP_ALPHA, DP_BETA, DP_C, DP_EVENT_TRIES, DP_FAR,
                    DP_GROW_MAX, DP_SAFETY, DP_SHRINK_MAX, E1, E3, E4, E5, E6, E7, S_ERR_PREV,
                    S_EVENTS, S_EVENT_MISSES, S_EVENT_TRIES, S_FLOOR, S_H, S_HAVE_K1, S_H_PREV,
                    S_LANDING_TOL, S_MAX_EVENT_DELTA, S_MAX_H, S_MAX_RHS, S_MIN_H, S_MIN_STEP,
                    S_NEXT_ROW, S_REJECTED, S_REJECTED_LAST, S_RHS, S_STEPS, S_T, S_WINDOW, TOL_ABS,
                    TOL_REL, _dense_one, _dense_weights, fold_refined_peak, step_floor)
from .layout import (A_DELTA, A_N, FC_C, FC_DOWN, FC_STATION, FC_UP, FS_DELTA, M_EP_PEAK,
                     M_MAXDELTA, M_MAXN, M_SWITCH_T, M_TMAXDELTA, NFC, NFS, NRING, Q_AMB_OFF,
                     Q_CLEARANCE, Q_SWITCH_AUTO, RG_XB, RG_YB, SI_AXIAL, SI_F_FACES, SI_N, SI_NA,
                     SI_NBASE, SI_NF, SI_NMOTION, SI_NPOS, SI_NT, SI_NU, SI_NY, SI_RING, SI_S_FACE,
                     STATUS_EVALUATIONS, STATUS_OK, STATUS_STEP_UNDERFLOW, STRUCTURE_KERNEL)
from ..stations.ring import fold_contact
from .pattern import PATTERN_HEADER
from .structure import (_point, _points, _rotate, first_on_its_spin, fold_tilt, header,
                        structure_check, structure_record, structure_recorded_auxiliary,
                        structure_rhs, structure_rhs_called, structure_sample,
                        structure_sample_heat, unbalance_spin)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _trig_of(state, trig, qi, hd):
    """sin and cos of the angle of each spin that carries an unbalance, the only ones read
    (:func:`~rotordrop.kernels.structure.unbalance_spin`), of ``state`` into ``trig`` (shape
    (m, 2); the other rows are left as they are)."""
    n = hd[SI_N]
    for u in range(hd[SI_NU]):
        if not first_on_its_spin(qi, hd, u):
            continue
        j = unbalance_spin(qi, hd, u)
        trig[j, 0] = math.sin(state[n + j])
        trig[j, 1] = math.cos(state[n + j])


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _trig_from(trig0, dest, state, y, qi, hd):
    """sin and cos of the angles of ``state`` that :func:`_trig_of` keeps into ``dest``,
    rotated from ``trig0`` (those of ``y``'s angles) by the angle-addition series."""
    n = hd[SI_N]
    for u in range(hd[SI_NU]):
        if not first_on_its_spin(qi, hd, u):
            continue
        j = unbalance_spin(qi, hd, u)
        dest[j, 0], dest[j, 1] = _rotate(trig0[j, 0], trig0[j, 1], state[n + j] - y[n + j])


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _dense(y, h, k, theta, out, count):
    """The dense output of the first ``count`` states at ``theta`` into ``out``."""
    b1, b3, b4, b5, b6, b7 = _dense_weights(theta)
    for j in range(count):
        out[j] = _dense_one(j, y, h, k, b1, b3, b4, b5, b6, b7)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _station_delta(state, s, qf, hd, qs):
    """Penetration (m) of tdb station ``s`` at ``state`` (positions only)."""
    px, py = _point(qf, hd, s, state, 0)
    b = hd[SI_RING] + NRING * s
    ex = px - state[b + RG_XB]
    ey = py - state[b + RG_YB]
    return math.sqrt(ex * ex + ey * ey) - qs[s, Q_CLEARANCE]


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _event_delta(state, e, qf, hd, qs):
    """Penetration (m) of event ``e`` at ``state`` (positions only): tdb station e's radial
    contact for e < nt, else face station e - nt's face."""
    nt = hd[SI_NT]
    if e < nt:
        return _station_delta(state, e, qf, hd, qs)
    k = e - nt
    ax = hd[SI_AXIAL]
    f = hd[SI_F_FACES] + NFC * k
    return face_penetration(state[ax] - state[ax + 1 + k], 0.0, qf[f + FC_DOWN],
                            qf[f + FC_UP], qf[f + FC_C])[0]


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _dense_event_delta(y, h, k, theta, e, yd, qf, hd, qs):
    """Penetration (m) of event ``e`` on the dense output at ``theta``."""
    _dense(y, h, k, theta, yd, hd[SI_NPOS])
    return _event_delta(yd, e, qf, hd, qs)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _dense_station_contact(y, h, k, theta, s, yd, qf, hd, qs):
    """Penetration (m) and radial force (N) of station ``s`` on the dense output at ``theta``."""
    npos = hd[SI_NPOS]
    _dense(y, h, k, theta, yd, hd[SI_NMOTION])
    px, py = _point(qf, hd, s, yd, 0)
    vx, vy = _point(qf, hd, s, yd, npos)
    b = hd[SI_RING] + NRING * s
    ex = px - yd[b + RG_XB]
    ey = py - yd[b + RG_YB]
    r = math.sqrt(ex * ex + ey * ey)
    delta = r - qs[s, Q_CLEARANCE]
    if delta <= 0.0:
        return delta, 0.0
    dvx = vx - yd[npos + b + RG_XB]
    dvy = vy - yd[npos + b + RG_YB]
    n_force, _ = normal_force(delta, (dvx * ex + dvy * ey) / r, qs[s])
    return delta, n_force


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _dense_event_root(y, h, k, lo, hi, target, e, yd, qf, hd, qs):
    """theta in [lo, hi] where event ``e``'s dense delta equals ``target`` (m), by the Illinois
    variant of regula falsi; delta - target must change sign between lo and hi. One evaluation
    site in a loop: lo, hi, then up to 60 iterates."""
    f_lo = f_hi = 0.0
    side = 0
    x = hi
    for it in range(62):
        if it == 0:
            theta = lo
        elif it == 1:
            theta = hi
        else:
            if f_hi == f_lo:
                break
            x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            theta = x
        f = _dense_event_delta(y, h, k, theta, e, yd, qf, hd, qs) - target
        if it == 0:
            f_lo = f
            continue
        if it == 1:
            f_hi = f
            continue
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


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _structure_dp_step(t, y, h, trig0, trigs, qf, qi, hd, qs, law, k, yt, y_new, aux_stage,
                       aux_new, tol, scr, sdelta):
    """One Dormand-Prince trial step of ``h`` (s) from ``y`` at ``t`` (s) with k[0] = f(t, y)
    given (the tableau of :mod:`rotordrop.kernels.dopri`). Writes k[1] .. k[6], ``y_new`` and its
    auxiliary rows ``aux_new``, and each event's largest penetration in the inner stages into
    ``sdelta`` (shape (nt + nf,)). Returns the scaled RMS error of the motion states."""
    nmotion = hd[SI_NMOTION]
    ny = hd[SI_NY]
    nt = hd[SI_NT]
    for e in range(nt + hd[SI_NF]):
        sdelta[e] = -np.inf
    for i in range(1, 7):
        if i == 1:
            for j in range(nmotion):
                yt[j] = y[j] + h * A21 * k[0, j]
        elif i == 2:
            for j in range(nmotion):
                yt[j] = y[j] + h * (A31 * k[0, j] + A32 * k[1, j])
        elif i == 3:
            for j in range(nmotion):
                yt[j] = y[j] + h * (A41 * k[0, j] + A42 * k[1, j] + A43 * k[2, j])
        elif i == 4:
            for j in range(nmotion):
                yt[j] = y[j] + h * (A51 * k[0, j] + A52 * k[1, j] + A53 * k[2, j]
                                    + A54 * k[3, j])
        elif i == 5:
            for j in range(nmotion):
                yt[j] = y[j] + h * (A61 * k[0, j] + A62 * k[1, j] + A63 * k[2, j]
                                    + A64 * k[3, j] + A65 * k[4, j])
        else:
            for j in range(ny):
                y_new[j] = y[j] + h * (A71 * k[0, j] + A73 * k[2, j] + A74 * k[3, j]
                                       + A75 * k[4, j] + A76 * k[5, j])
        state = yt if i < 6 else y_new
        out = aux_stage if i < 6 else aux_new
        _trig_from(trig0, trigs, state, y, qi, hd)
        structure_rhs(t + DP_C[i] * h, state, trigs, qf, qi, hd, qs, law, k[i], out, scr)
        if i < 6:
            for s in range(nt):
                sdelta[s] = max(sdelta[s], out[s, A_DELTA])
            for f in range(hd[SI_NF]):  # the stage's face penetration, from the faces' scratch
                at = hd[SI_S_FACE] + NFS * int(qf[hd[SI_F_FACES] + NFC * f + FC_STATION])
                sdelta[nt + f] = max(sdelta[nt + f], scr[at + FS_DELTA])
    total = 0.0
    for j in range(nmotion):
        e = h * (E1 * k[0, j] + E3 * k[2, j] + E4 * k[3, j] + E5 * k[4, j] + E6 * k[5, j]
                 + E7 * k[6, j])
        scale = tol[TOL_ABS, j] + tol[TOL_REL, j] * max(abs(y[j]), abs(y_new[j]))
        total += (e / scale) * (e / scale)
    return math.sqrt(total / nmotion)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _structure_refine_peak(y, h, k, t, s, n_ends, yd, qf, hd, qs, m):
    """Refine station ``s``'s largest radial force and penetration of an accepted contact step
    on the dense output: the quarter points, then a golden-section search of 24 narrowings
    about the best, then its midpoint. One evaluation site in a loop (each inlined copy of the
    dense contact costs compilation)."""
    best_theta = 0.0
    best_n = -1.0
    g = 0.6180339887498949
    lo = hi = x1 = x2 = f1 = f2 = 0.0
    left = False   # whether the search's last evaluation was at x1
    theta = 0.25
    for it in range(30):
        delta, n_force = _dense_station_contact(y, h, k, theta, s, yd, qf, hd, qs)
        if it < 3:  # the quarter points
            if n_force > best_n:
                best_n, best_theta = n_force, theta
            if delta > m[M_MAXDELTA]:
                m[M_MAXDELTA] = delta
                m[M_TMAXDELTA] = t + theta * h
            if it < 2:
                theta = 0.25 * (it + 2)
                continue
            if best_n <= n_ends or (best_n <= m[M_EP_PEAK] and best_n <= m[M_MAXN]):
                return
            lo = best_theta - 0.25
            hi = best_theta + 0.25
            x1 = hi - g * (hi - lo)
            x2 = lo + g * (hi - lo)
            theta = x1
        elif it == 3:
            f1 = n_force
            theta = x2
        elif it < 29:  # f2, then each narrowing's new point, and the next narrowing
            if not left:
                f2 = n_force
            else:
                f1 = n_force
            if it == 28:
                theta = 0.5 * (lo + hi)
            elif f1 > f2:
                hi, x2, f2 = x2, x1, f1
                x1 = hi - g * (hi - lo)
                theta = x1
                left = True
            else:
                lo, x1, f1 = x1, x2, f2
                x2 = lo + g * (hi - lo)
                theta = x2
                left = False
        else:  # the midpoint
            fold_refined_peak(m, n_force, delta, theta, best_n, best_theta, t, h)


@njit(**STRUCTURE_KERNEL, _nrt=False, nogil=True)
def integrate_structure_adaptive(y, qf, qi, qs, t_stop, t_end, tol, h_max, dt_nominal,
                                 record_dt, rec, mt, ma, mg, windows, window_s, impacts, work,
                                 aux, scr, trig, ev, st):
    """The adaptive solver for any rotor with its stations (:func:`_structure_adaptive`), its
    layout header read from ``qi``."""
    return _structure_adaptive(False, y, qf, qi, qs, t_stop, t_end, tol, h_max, dt_nominal,
                               record_dt, rec, mt, ma, mg, windows, window_s, impacts, work, aux,
                               scr, trig, ev, st)


@njit(**STRUCTURE_KERNEL, _nrt=False, nogil=True)
def integrate_pattern_adaptive(y, qf, qi, qs, t_stop, t_end, tol, h_max, dt_nominal,
                               record_dt, rec, mt, ma, mg, windows, window_s, impacts, work,
                               aux, scr, trig, ev, st):
    """:func:`integrate_structure_adaptive` for a rotor that takes the straight-line code
    (``qi[SI_PATTERN]`` set), with :mod:`rotordrop.kernels.pattern`'s header as a constant, as
    :func:`rotordrop.kernels.rk4.integrate_pattern_chunk`."""
    return _structure_adaptive(True, y, qf, qi, qs, t_stop, t_end, tol, h_max, dt_nominal,
                               record_dt, rec, mt, ma, mg, windows, window_s, impacts, work, aux,
                               scr, trig, ev, st)


@njit(**STRUCTURE_KERNEL, _nrt=False, nogil=True)
def _structure_adaptive(pattern, y, qf, qi, qs, t_stop, t_end, tol, h_max, dt_nominal,
                        record_dt, rec, mt, ma, mg, windows, window_s, impacts, work, aux, scr,
                        trig, ev, st):
    """Advance ``y`` until t >= ``t_stop`` with error-controlled steps, each landing every
    touch-down bearing's contact entry and exit and every face's (module docstring). With
    ``pattern`` the layout header is :mod:`rotordrop.kernels.pattern`'s, else read from ``qi``;
    ``pattern`` is a literal, one compiled specialisation per value, as in
    :func:`rotordrop.kernels.rk4._structure_chunk`.

    The accumulators are those of :func:`rotordrop.kernels.rk4.integrate_structure_chunk`;
    ``st`` the carried solver state; scratch owned by the caller: ``work`` (shape (11, NY): the
    seven stages, the stage state, the new state, the dense state, one spare), ``aux`` (shape
    (4, nt + na, NAUX)), ``scr``, ``trig`` (shape (2, m, 2)) and ``ev`` (shape (3, nt + nf)).

    Returns
    -------
    status : int
        STATUS_OK, or STATUS_NONFINITE / STATUS_PENETRATION at the state that failed, or
        STATUS_STEP_UNDERFLOW when the error test rejects a step shorter than the floor
        (:func:`~rotordrop.kernels.dopri.step_floor`) or accepts one that was not shortened
        to land somewhere (``st[S_FLOOR]`` the floor, the state the last accepted step's), or
        STATUS_EVALUATIONS before a trial step once ``st[S_RHS]`` has reached
        ``st[S_MAX_RHS]``.
    """
    literally(pattern)
    hd = PATTERN_HEADER if pattern else header(qi)
    nt = hd[SI_NT]
    na = hd[SI_NA]
    ny = hd[SI_NY]
    k = work[0:7]
    yt = work[7]
    y_new = work[8]
    yd = work[9]
    aux0 = aux[0]
    aux_stage = aux[1]
    aux_new = aux[2]
    aux_rec = aux[3]
    trig0 = trig[0]
    trigs = trig[1]
    delta0 = ev[0]
    sdelta = ev[1]
    run = qs[nt + na]
    land = st[S_LANDING_TOL]
    nev = nt + hd[SI_NF]  # the events: each tdb station's radial contact, then each face
    # a step whose ends and stages all keep this far from a ring or a face cannot touch it in
    # between
    clearance = np.inf
    for s in range(nt):
        clearance = min(clearance, qs[s, Q_CLEARANCE])
    for f in range(hd[SI_NF]):
        clearance = min(clearance, qf[hd[SI_F_FACES] + NFC * f + FC_C])
    far = DP_FAR * clearance
    t = st[S_T]
    h = st[S_H]
    err_prev = st[S_ERR_PREV]
    rejected_last = st[S_REJECTED_LAST] != 0.0
    window = int(st[S_WINDOW])
    next_window_t = (window + 1) * window_s
    row = int(st[S_NEXT_ROW])
    n_rows = rec.shape[0]
    law = law_at(t, run, mg[M_SWITCH_T])
    _trig_of(y, trig0, qi, hd)
    status = STATUS_OK
    if st[S_HAVE_K1] == 0.0:  # a continued run finds f(y) and its auxiliaries in ``work``
        structure_rhs_called(t, y, trig0, qf, qi, hd, qs, law, k[0], aux0, scr)
        st[S_RHS] += 1.0
        st[S_HAVE_K1] = 1.0
        status = structure_check(y, k[0], aux0, qi, hd, qs)
        if status != STATUS_OK:
            return status
    while t < t_stop and t < t_end:
        bound = min(next_window_t, t_end)
        if t < run[Q_AMB_OFF]:
            bound = min(bound, run[Q_AMB_OFF])
        elif t < mg[M_SWITCH_T] and run[Q_SWITCH_AUTO] == 0.0:
            bound = min(bound, mg[M_SWITCH_T])
        edge = math.inf
        if hd[SI_NBASE] > 0:  # a step lands on each edge of the base's pulses
            edge = next_base_edge(t, qf, hd)
            bound = min(bound, edge)
        for s in range(nt):
            delta0[s] = aux0[s, A_DELTA]
        for e in range(nt, nev):
            delta0[e] = _event_delta(y, e, qf, hd, qs)
        h_try = min(h, h_max)
        cut = False
        if t + h_try >= bound:
            h_try = bound - t
            cut = True
        tries = 0
        events = 0
        while True:
            if st[S_RHS] >= st[S_MAX_RHS]:
                status = STATUS_EVALUATIONS
                break
            err = _structure_dp_step(t, y, h_try, trig0, trigs, qf, qi, hd, qs, law, k, yt,
                                     y_new, aux_stage, aux_new, tol, scr, sdelta)
            st[S_RHS] += 6.0
            if not math.isfinite(err):
                err = 1e10
            # the first event of the step: a crossing that has not landed, or a contact
            # entered and left inside the step; theta_next where to retake the step
            events = 0
            theta_next = 2.0
            for e in range(nev):
                inside = delta0[e] > 0.0
                d1 = aux_new[e, A_DELTA] if e < nt else _event_delta(y_new, e, qf, hd, qs)
                target = -0.5 * land if inside else 0.5 * land
                theta_b = 2.0  # the end of the bracket of a crossing to find, if any
                if (d1 > 0.0) != inside:
                    if abs(d1 - target) <= 0.5 * land:
                        continue  # landed on its crossing
                    theta_b = 1.0
                elif not inside and max(delta0[e], d1, sdelta[e]) > -far:
                    for j in range(1, 4):
                        if _dense_event_delta(y, h_try, k, 0.25 * j, e, yd, qf, hd, qs) > 0.0:
                            theta_b = 0.25 * j
                            break
                    if theta_b > 1.0 and sdelta[e] > 0.0:  # the dense output misses it: halve
                        events += 1
                        theta_next = min(theta_next, 0.5)
                if theta_b <= 1.0:  # one root site (each inlined copy costs compilation)
                    events += 1
                    theta_next = min(theta_next, _dense_event_root(
                        y, h_try, k, 0.0, theta_b, target, e, yd, qf, hd, qs))
            if events > 0 and tries < DP_EVENT_TRIES:
                tries += 1
                st[S_EVENT_TRIES] += 1.0
                h_next = theta_next * h_try
                if not (h_next > 0.0 and h_next < h_try):
                    h_next = 0.5 * h_try
                cut = False
                if t + h_next >= bound:
                    h_next = bound - t
                    cut = True
                h_try = h_next
                continue
            if err <= 1.0:
                if events > 0:
                    st[S_EVENT_MISSES] += events
                break
            floor = step_floor(t, st[S_MIN_STEP])
            if h_try < floor:
                st[S_FLOOR] = floor
                status = STATUS_STEP_UNDERFLOW
                break
            st[S_REJECTED] += 1.0
            h_try = h_try / min(DP_SHRINK_MAX, err ** DP_ALPHA / DP_SAFETY)
            rejected_last = True
            cut = False
            tries = 0
        if status != STATUS_OK:
            break
        # accepted: each station's sample at the step's start, weighted by its length
        for e in range(nev):
            d1 = aux_new[e, A_DELTA] if e < nt else _event_delta(y_new, e, qf, hd, qs)
            if (d1 > 0.0) != (delta0[e] > 0.0):
                st[S_EVENTS] += 1.0
                if abs(d1) > st[S_MAX_EVENT_DELTA]:
                    st[S_MAX_EVENT_DELTA] = abs(d1)
        wt = h_try / dt_nominal
        n = int(st[S_STEPS])
        for s in range(nt):
            fold_contact(n, t, st[S_H_PREV], aux0[s], qs[s], mt[s], windows[s], window, impacts[s],
                    True, wt)
        # the points of y: the right-hand sides since its own have overwritten them
        _points(y, qf, qi, hd, scr, 0, nt)
        structure_sample_heat(t, window, True, y, aux0, qf, qi, hd, qs, mt, windows, scr)
        structure_sample(t, h_try, y, aux0, qf, qi, hd, qs, mg, ma, True, wt)
        for s in range(nt):
            if delta0[s] > 0.0 or aux_new[s, A_DELTA] > 0.0:
                _structure_refine_peak(y, h_try, k, t, s, max(aux0[s, A_N], aux_new[s, A_N]),
                                       yd, qf, hd, qs, mt[s])
        t_new = bound if cut else t + h_try
        while row < n_rows and row * record_dt < t_new:
            # the row's stations at the dense state; the stages recompute the points in scr
            _dense(y, h_try, k, (row * record_dt - t) / h_try, yd, ny)
            structure_recorded_auxiliary(yd, qf, qi, qs, law, yt, aux_rec, scr)
            structure_record(rec, row, row * record_dt, yd, aux_rec, qi, hd)
            fold_tilt(yd, qf, hd, mg)  # the recorded rows between the steps count too
            row += 1
        st[S_STEPS] += 1.0
        st[S_H_PREV] = h_try
        crawled = False  # an error-controlled step below the floor: the last one taken
        if not cut and tries == 0:
            if h_try < st[S_MIN_H]:
                st[S_MIN_H] = h_try
            if h_try > st[S_MAX_H]:
                st[S_MAX_H] = h_try
            floor = step_floor(t, st[S_MIN_STEP])
            if h_try < floor:
                st[S_FLOOR] = floor
                crawled = True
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
        for j in range(ny):
            y[j] = y_new[j]
        t = t_new
        if cut and t == next_window_t:
            window += 1
            next_window_t = (window + 1) * window_s
        _trig_of(y, trig0, qi, hd)
        new_law = law_at(t, run, mg[M_SWITCH_T])
        if new_law != law or t == edge:
            # a new law, or a pulse's edge (where a_B may jump, as a sawtooth's end does):
            # f(y) again, past the edge (the last stage took a_B's value before it)
            law = new_law
            structure_rhs_called(np.nextafter(t, math.inf) if t == edge else t, y, trig0, qf,
                                 qi, hd, qs, law, k[0], aux0, scr)
            st[S_RHS] += 1.0
        else:
            for j in range(ny):
                k[0, j] = k[6, j]
            for s in range(aux0.shape[0]):
                for j in range(aux0.shape[1]):
                    aux0[s, j] = aux_new[s, j]
        status = structure_check(y, k[0], aux0, qi, hd, qs)
        if status != STATUS_OK:
            break
        if crawled:
            status = STATUS_STEP_UNDERFLOW
            break
    st[S_T] = t
    st[S_H] = h
    st[S_ERR_PREV] = err_prev
    st[S_REJECTED_LAST] = 1.0 if rejected_last else 0.0
    st[S_WINDOW] = window
    st[S_NEXT_ROW] = row
    return status


@njit(**STRUCTURE_KERNEL)
def finish_structure_adaptive(y, qf, qi, qs, t, dt_nominal, record_dt, rec, mt, ma, mg, windows,
                              impacts, aux, scr, trig, st):
    """The adaptive run's closing sample, as RK4's is
    :func:`rotordrop.kernels.rk4.integrate_structure_chunk`'s with ``closing``: fold the state
    at time ``t`` (s) into the maxima, close the contact episodes still open, and record it if
    ``t`` is the next time on the recording grid. Returns the status of that state."""
    hd = header(qi)
    k = np.empty(hd[SI_NY])
    aux0 = aux[0]
    trig0 = trig[0]
    _trig_of(y, trig0, qi, hd)
    structure_rhs_called(t, y, trig0, qf, qi, hd, qs,
                         law_at(t, qs[hd[SI_NT] + hd[SI_NA]], mg[M_SWITCH_T]), k, aux0, scr)
    st[S_RHS] += 1.0
    for s in range(hd[SI_NT]):
        fold_contact(int(st[S_STEPS]), t, st[S_H_PREV], aux0[s], qs[s], mt[s], windows[s], 0,
                impacts[s], False, 1.0)
    structure_sample_heat(t, 0, False, y, aux0, qf, qi, hd, qs, mt, windows, scr)
    structure_sample(t, st[S_H_PREV], y, aux0, qf, qi, hd, qs, mg, ma, False, 1.0)
    row = int(st[S_NEXT_ROW])
    if row < rec.shape[0] and row * record_dt <= t * (1.0 + 1e-12):
        structure_record(rec, row, t, y, aux0, qi, hd)
        st[S_NEXT_ROW] = row + 1
    return structure_check(y, k, aux0, qi, hd, qs)
