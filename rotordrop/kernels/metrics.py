"""The metrics that every integrator folds in at every step: the radial force's maximum and its
impacts, first contact, the contact angle's travel (whirl revolutions), the per-window statistics
that the response forms read, the AMB's maxima, the clearances watched without contact (the air
gaps, the seals), the automatic switch and the levitation; and the
recording of a row and the state check.
"""

import math

import numpy as np
from numba import njit

from .layout import (A_DELTA, A_FMU, A_N, A_NX, A_NY, A_SLIP, IMP_PEAK, IMP_T_END, IMP_T_ONSET,
                     IMP_T_PEAK, M_BACK_REVS, M_CHATTER_STEPS, M_CLIPPED_STEPS, M_CONTACT_STEPS,
                     M_DELTA_PREV, M_EP_PEAK, M_EP_T0, M_EP_TPEAK, M_FRICTION_EXCESS, M_FWD_REVS,
                     M_GAP_FIRST_RUB, M_GAP_MAX_R2, M_IMPACTS, M_LEVITATED_SINCE, M_LOWER_SINCE,
                     M_MAXDELTA, M_MAXN, M_MAXN_FREE, M_MAX_AMB_F, M_MAX_I, M_MINN,
                     M_MIN_FRICTION_POWER, M_NX_PREV, M_NY_PREV, M_ONSETS, M_PREV_CONTACT,
                     M_SAMPLES, M_SWITCH_T, M_TFIRST, M_THETA, M_THETA_REF, M_TMAXDELTA, M_TMAXN,
                     Q_AMB_OFF, Q_MUS, Q_SLIP_MOBILITY, Q_SWITCH_AUTO, Q_SWITCH_HOLD, Q_VEPS,
                     RK4_STABILITY_RADIUS, STRUCTURE_KERNEL, TWO_PI, WIN_ANGLE, WIN_CONTACT_STEPS,
                     WIN_MINDELTA, WIN_NMAX, WIN_NSUM, WIN_ONSETS, WIN_STEPS)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _amb_maxima(fx, fy, ix, iy, magnetic, clipped, m, counted, wt):
    """Fold one AMB station's sample into ``m``: the largest delivered force |f|^2 (N^2; the
    root is taken at the end) and, with the ``magnetic`` actuator, current |i| (A), and (when
    ``counted``) the steps with a clipped current command, weighed by ``wt`` as in
    :func:`_sample`."""
    f2 = fx * fx + fy * fy
    if f2 > m[M_MAX_AMB_F]:
        m[M_MAX_AMB_F] = f2
    if magnetic:  # with the ideal actuator the currents stay 0
        i = max(abs(ix), abs(iy))
        if i > m[M_MAX_I]:
            m[M_MAX_I] = i
    if counted:
        m[M_CLIPPED_STEPS] += wt * clipped


@njit(**STRUCTURE_KERNEL, _nrt=False)
def fold_gap(t, dx, dy, clearance, m):
    """Fold a watched clearance's sample at time ``t`` (s) into ``m``: the point's displacement
    (dx, dy) (m) from the gap's centre, its largest square (``M_GAP_MAX_R2``, m^2) and the first
    time it passed ``clearance`` (m; ``M_GAP_FIRST_RUB``, s, -1 until it does). Nothing pushes
    back there: the model has no contact at a gap, it only says that the rotor rubbed."""
    r2 = dx * dx + dy * dy
    if r2 > m[M_GAP_MAX_R2]:
        m[M_GAP_MAX_R2] = r2
        if m[M_GAP_FIRST_RUB] < 0.0 and r2 > clearance * clearance:
            m[M_GAP_FIRST_RUB] = t


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _levitation(t, levitated, m):
    """Track since when the rotor has been ``levitated`` (no contact, and near the centre) in
    ``m[M_LEVITATED_SINCE]`` (s; -1 while it is not)."""
    if levitated:
        if m[M_LEVITATED_SINCE] < 0.0:
            m[M_LEVITATED_SINCE] = t
    else:
        m[M_LEVITATED_SINCE] = -1.0


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _auto_switch(t, dt, lower, q, m):
    """The automatic switch (``Q_SWITCH_AUTO``): once the journal has stayed in the lower half of
    the bearing (``lower``) for ``Q_SWITCH_HOLD`` s with the AMB on, the second law takes over
    at the next step, ``t + dt`` (``m[M_SWITCH_T]``). A backward whirl would have carried the
    journal over the top."""
    if q[Q_SWITCH_AUTO] != 0.0 and m[M_SWITCH_T] == np.inf and t >= q[Q_AMB_OFF]:
        if lower:
            if m[M_LOWER_SINCE] < 0.0:
                m[M_LOWER_SINCE] = t
            elif t - m[M_LOWER_SINCE] >= q[Q_SWITCH_HOLD]:
                m[M_SWITCH_T] = t + dt
        else:
            m[M_LOWER_SINCE] = -1.0


@njit(**STRUCTURE_KERNEL, _nrt=False)
def _sample(n, t, dt, aux, q, m, windows, w, impacts, counted, wt):
    """Fold the sample at step ``n`` (time ``t``, step ``dt`` s) into the metric accumulators.

    ``w`` is the index of the window that holds step ``n``. ``counted`` is False for the closing
    sample at the end of the run: it enters the maxima and closes an open contact episode, but
    not the per-step counts (which cover [0, T)). ``wt`` is the step's weight in those counts:
    1 for RK4's equal steps, the step's length in RK4 steps for the adaptive solver, so that
    every count is a time in units of the nominal step and every fraction a time fraction.
    """
    n_force = aux[A_N]
    delta = aux[A_DELTA]
    if n_force > m[M_MAXN]:
        m[M_MAXN] = n_force
        m[M_TMAXN] = t
    if delta > m[M_MAXDELTA]:
        m[M_MAXDELTA] = delta
        m[M_TMAXDELTA] = t
    contact = delta > 0.0
    prev_contact = m[M_PREV_CONTACT] != 0.0
    if counted:
        m[M_SAMPLES] += wt
        windows[w, WIN_STEPS] += wt
        if delta < windows[w, WIN_MINDELTA]:
            windows[w, WIN_MINDELTA] = delta
    if contact:
        nx = aux[A_NX]
        ny = aux[A_NY]
        if counted:
            m[M_CONTACT_STEPS] += wt
            windows[w, WIN_CONTACT_STEPS] += wt
            windows[w, WIN_NSUM] += wt * n_force
            if n_force > windows[w, WIN_NMAX]:
                windows[w, WIN_NMAX] = n_force
        if not prev_contact:
            if counted:
                m[M_ONSETS] += 1.0
                windows[w, WIN_ONSETS] += 1.0
            if m[M_TFIRST] < 0.0:
                dprev = m[M_DELTA_PREV]
                if n > 0 and dprev < 0.0:
                    m[M_TFIRST] = t - dt * delta / (delta - dprev)
                else:
                    m[M_TFIRST] = t
            m[M_EP_T0] = t
            m[M_EP_PEAK] = n_force
            m[M_EP_TPEAK] = t
        else:
            cr = m[M_NX_PREV] * ny - m[M_NY_PREV] * nx
            dot = m[M_NX_PREV] * nx + m[M_NY_PREV] * ny
            if dot > 0.99:
                c2 = cr * cr
                dtheta = cr * (1.0 + c2 * (1.0 / 6.0 + c2 * 0.075))
            else:
                dtheta = math.atan2(cr, dot)
            m[M_THETA] += dtheta
            if counted:
                windows[w, WIN_ANGLE] += dtheta
            while m[M_THETA] - m[M_THETA_REF] <= -TWO_PI:
                m[M_BACK_REVS] += 1.0
                m[M_THETA_REF] -= TWO_PI
            while m[M_THETA] - m[M_THETA_REF] >= TWO_PI:
                m[M_FWD_REVS] += 1.0
                m[M_THETA_REF] += TWO_PI
            if n_force > m[M_EP_PEAK]:
                m[M_EP_PEAK] = n_force
                m[M_EP_TPEAK] = t
        m[M_NX_PREV] = nx
        m[M_NY_PREV] = ny
        if n_force < m[M_MINN]:
            m[M_MINN] = n_force
        # a step in the stick region of the friction law, where its slope mu_s N / v_eps on
        # the slip's effective mass puts RK4 beyond its stability radius: friction chatters
        if (abs(aux[A_SLIP]) < q[Q_VEPS] and q[Q_MUS] * n_force * q[Q_SLIP_MOBILITY] * dt
                > RK4_STABILITY_RADIUS * q[Q_VEPS]):
            m[M_CHATTER_STEPS] += wt
        excess = abs(aux[A_FMU]) - q[Q_MUS] * abs(n_force)
        if excess > m[M_FRICTION_EXCESS]:
            m[M_FRICTION_EXCESS] = excess
        power = aux[A_FMU] * aux[A_SLIP]
        if power < m[M_MIN_FRICTION_POWER]:
            m[M_MIN_FRICTION_POWER] = power
    else:
        if abs(n_force) > m[M_MAXN_FREE]:
            m[M_MAXN_FREE] = abs(n_force)
    if (prev_contact and not contact) or (contact and not counted):
        k = int(m[M_IMPACTS])
        if k < impacts.shape[0]:
            impacts[k, IMP_T_ONSET] = m[M_EP_T0]
            impacts[k, IMP_T_PEAK] = m[M_EP_TPEAK]
            impacts[k, IMP_PEAK] = m[M_EP_PEAK]
            impacts[k, IMP_T_END] = t
        m[M_IMPACTS] += 1.0
    m[M_PREV_CONTACT] = 1.0 if contact else 0.0
    m[M_DELTA_PREV] = delta

