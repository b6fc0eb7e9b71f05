"""Classical fourth-order Runge-Kutta at a fixed step: the paper's integrator and the reference.
"""

import math

import numpy as np
from numba import njit

from .actuator import law_at
from .contact import _rotate, as_tuple
from .layout import (KERNEL, M_COS_PD, M_SIN_PD, M_SWITCH_T, NAUX, NMOTION, NY, PD, Q_CLEARANCE,
                     SINCOS_RESYNC, STATUS_OK)
from .metrics import _check, _record, _sample, _sample_amb
from .paper import rhs


@njit(**KERNEL, _nrt=False, nogil=True)
def integrate_chunk(y, q, dt, step0, n_steps, record_every, rec, m, windows, steps_per_window,
                    impacts, work):
    """Advance ``y`` by ``n_steps`` classical RK4 steps of ``dt`` from step index ``step0``.

    Every step's starting state is folded into the metric accumulators ``m`` (shape (NM,)),
    ``windows`` (shape (n_windows, NWIN)) and ``impacts`` (shape (capacity, NIMP)); every state
    whose step index is a multiple of ``record_every`` is written to row index/record_every of
    ``rec`` (shape (n_records, NREC)). ``work`` (shape (NWORK, NY)) is scratch space owned by the
    caller. Each step runs under the control law in force at its start (:func:`law_at`, with
    the switch time ``m[M_SWITCH_T]``). Time is step index times ``dt``, so splitting a run into
    chunks gives bit-identical results. The GIL is released, so that a recording can be written
    by another thread while the kernel runs.

    Returns
    -------
    status : int
        STATUS_OK, or STATUS_NONFINITE / STATUS_PENETRATION at the sample that failed.
    done : int
        Steps completed; ``y`` is the state at step ``step0 + done``.
    """
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    yt = work[4]
    aux = work[5, :NAUX]
    aux_stage = work[6, :NAUX]
    half = 0.5 * dt
    sixth = dt / 6.0
    clearance = q[Q_CLEARANCE]
    qt = as_tuple(q)
    # integer divisions are slow: advance the record and window counters instead
    next_record = -(-step0 // record_every) * record_every
    window = step0 // steps_per_window
    next_window = (window + 1) * steps_per_window
    s0 = m[M_SIN_PD]
    c0 = m[M_COS_PD]
    for i in range(n_steps):
        n = step0 + i
        t = n * dt
        p0 = y[PD]
        if n % SINCOS_RESYNC == 0:
            s0 = math.sin(p0)
            c0 = math.cos(p0)
        if n == next_window:
            window += 1
            next_window += steps_per_window
        law = law_at(t, qt, m[M_SWITCH_T])
        rhs(y, s0, c0, qt, law, k1, aux)
        _sample(n, t, dt, aux, qt, m, windows, window, impacts, True, 1.0)
        _sample_amb(t, dt, y, aux, qt, m, True, 1.0)
        if n == next_record:
            _record(rec, n // record_every, t, y, aux)
            next_record += record_every
        status = _check(y, k1, aux, clearance)
        if status != STATUS_OK:
            m[M_SIN_PD] = s0
            m[M_COS_PD] = c0
            return status, i
        for j in range(NMOTION):
            yt[j] = y[j] + half * k1[j]
        s, c = _rotate(s0, c0, yt[PD] - p0)
        rhs(yt, s, c, qt, law, k2, aux_stage)
        for j in range(NMOTION):
            yt[j] = y[j] + half * k2[j]
        s, c = _rotate(s0, c0, yt[PD] - p0)
        rhs(yt, s, c, qt, law, k3, aux_stage)
        for j in range(NMOTION):
            yt[j] = y[j] + dt * k3[j]
        s, c = _rotate(s0, c0, yt[PD] - p0)
        rhs(yt, s, c, qt, law, k4, aux_stage)
        for j in range(NY):
            y[j] += sixth * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
        s0, c0 = _rotate(s0, c0, y[PD] - p0)
    m[M_SIN_PD] = s0
    m[M_COS_PD] = c0
    return STATUS_OK, n_steps


@njit(**KERNEL)
def finish(y, q, dt, n_total, record_every, rec, m, windows, impacts):
    """Fold the final state (step ``n_total``) into the maxima, record it if it falls on the
    recording grid, and close a contact episode still open. Returns the status of that state."""
    k = np.empty(NY)
    aux = np.empty(NAUX)
    t = n_total * dt
    rhs(y, math.sin(y[PD]), math.cos(y[PD]), q, law_at(t, q, m[M_SWITCH_T]), k, aux)
    _sample(n_total, t, dt, aux, q, m, windows, 0, impacts, False, 1.0)
    _sample_amb(t, dt, y, aux, q, m, False, 1.0)
    if n_total % record_every == 0 and n_total // record_every < rec.shape[0]:
        _record(rec, n_total // record_every, t, y, aux)
    return _check(y, k, aux, q[Q_CLEARANCE])

