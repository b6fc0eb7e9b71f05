"""Classical fourth-order Runge-Kutta at a fixed step, the paper's integrator, for any rotor
structure (:func:`integrate_structure_chunk`; :func:`integrate_pattern_chunk` for the rotor of
:mod:`rotordrop.kernels.pattern`).
"""

import math

from numba import literally, njit

from ..stations.amb import law_at
from .layout import (M_SWITCH_T, SINCOS_RESYNC, SI_M, SI_N, SI_NA, SI_NMOTION, SI_NT, SI_NU, SI_NY,
                     STATUS_OK, STRUCTURE_KERNEL)
from ..stations.ring import fold_contact
from .pattern import PATTERN_HEADER
from .structure import (_rotate, first_on_its_spin, header, structure_check, structure_record,
                        structure_rhs, structure_sample, structure_sample_heat, unbalance_spin)


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def _stage_trig(trig0, dest, state, p0, qi, h):
    """sin and cos of the angle of each spin that carries an unbalance (the only ones read,
    :func:`~rotordrop.kernels.structure.unbalance_spin`) of ``state`` into ``dest`` (shape
    (m, 2)), rotated from ``trig0`` (those of the angles ``p0``) by the angle-addition
    series."""
    n = h[SI_N]
    for u in range(h[SI_NU]):
        if not first_on_its_spin(qi, h, u):
            continue
        j = unbalance_spin(qi, h, u)
        dest[j, 0], dest[j, 1] = _rotate(trig0[j, 0], trig0[j, 1], state[n + j] - p0[j])


@njit(**STRUCTURE_KERNEL, _nrt=False, nogil=True)
def integrate_structure_chunk(y, qf, qi, qs, dt, step0, n_steps, record_every, rec, mt, ma, mg,
                              windows, steps_per_window, impacts, work, aux, scr, trig, closing):
    """RK4 steps of any rotor structure with its stations (``qf``, ``qi``, ``qs``:
    :mod:`rotordrop.kernels.structure`), its layout header read from ``qi``. The arguments,
    the outputs and the status: :func:`_structure_chunk`."""
    return _structure_chunk(False, y, qf, qi, qs, dt, step0, n_steps, record_every, rec, mt,
                            ma, mg, windows, steps_per_window, impacts, work, aux, scr, trig,
                            closing)


@njit(**STRUCTURE_KERNEL, _nrt=False, nogil=True)
def integrate_pattern_chunk(y, qf, qi, qs, dt, step0, n_steps, record_every, rec, mt, ma, mg,
                            windows, steps_per_window, impacts, work, aux, scr, trig, closing):
    """:func:`integrate_structure_chunk` for a rotor that takes the straight-line code
    (``qi[SI_PATTERN]`` set, :mod:`rotordrop.kernels.pattern`): the header is that module's
    constant, so that the compiler knows every offset and size (the paper's rotor: a step in
    about 15 % less time, the same bits)."""
    return _structure_chunk(True, y, qf, qi, qs, dt, step0, n_steps, record_every, rec, mt,
                            ma, mg, windows, steps_per_window, impacts, work, aux, scr, trig,
                            closing)


@njit(**STRUCTURE_KERNEL, _nrt=False, nogil=True)
def _structure_chunk(pattern, y, qf, qi, qs, dt, step0, n_steps, record_every, rec, mt, ma,
                     mg, windows, steps_per_window, impacts, work, aux, scr, trig, closing):
    """The structure's RK4 chunk; with ``pattern`` the layout header is
    :mod:`rotordrop.kernels.pattern`'s, else read from ``qi``. ``pattern`` is taken as a literal
    (``numba.literally``): one compiled specialisation per value, each called by its entry,
    rather than this body inlined into both entries (merging its IR into an entry cost about
    16 s of Numba's inlining pass per entry).

    Each tdb station s folds every step into its own ``mt[s]`` (shape (nt, NM)),
    ``windows[s]`` (shape (nt, n_windows, NWIN)) and ``impacts[s]`` (shape (nt, capacity,
    NIMP)); each AMB station into ``ma[a]``; the tilt, the levitation and the switch go into
    ``mg`` (NM). ``rec`` rows hold time, state and every station's auxiliary row. Scratch owned
    by the caller: ``work`` (shape (6, NY): the four stages, the stage state, the spin angles at
    the step's start), ``aux`` (shape (2, nt + na, NAUX)), ``scr`` (SI_NSCRATCH) and ``trig``
    (shape (2, m, 2)), whose first row carries the sin and cos of the spins from step to step
    and across chunks. With ``closing`` (bool) the state after the ``n_steps`` steps (step
    ``step0 + n_steps``, the run's last) is then folded into the maxima as their closing
    sample, not counted, recorded if it falls on the grid, and its contact episodes still open
    are closed: the run's finish, by the loop's own first stage, so that the right-hand side
    is inlined once.

    Returns
    -------
    status : int
        STATUS_OK, or STATUS_NONFINITE / STATUS_PENETRATION at the sample that failed.
    done : int
        Steps completed.
    """
    literally(pattern)
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    yt = work[4]
    p0 = work[5]
    aux0 = aux[0]
    aux1 = aux[1]
    trig0 = trig[0]
    trig1 = trig[1]
    h = PATTERN_HEADER if pattern else header(qi)
    n_lat = h[SI_N]
    m = h[SI_M]
    nt = h[SI_NT]
    nmotion = h[SI_NMOTION]
    ny = h[SI_NY]
    run = qs[nt + h[SI_NA]]
    half = 0.5 * dt
    sixth = dt / 6.0
    next_record = -(-step0 // record_every) * record_every
    window = step0 // steps_per_window
    next_window = (window + 1) * steps_per_window
    for i in range(n_steps + 1 if closing else n_steps):
        n = step0 + i
        t = n * dt
        last = i == n_steps  # the closing sample: the first stage alone, not counted
        for j in range(m):
            p0[j] = y[n_lat + j]
        if n % SINCOS_RESYNC == 0 and not last:
            for u in range(h[SI_NU]):
                if not first_on_its_spin(qi, h, u):
                    continue
                j = unbalance_spin(qi, h, u)
                trig0[j, 0] = math.sin(p0[j])
                trig0[j, 1] = math.cos(p0[j])
        if n == next_window and not last:
            window += 1
            next_window += steps_per_window
        law = law_at(t, run, mg[M_SWITCH_T])
        # the four stages in one loop, so that the right-hand side is inlined once (each
        # inlined copy of it costs about 30 s of compilation)
        for stage in range(4):
            if stage == 0:
                state, stage_trig, stage_aux = y, trig0, aux0
            else:
                weight = dt if stage == 3 else half
                previous = work[stage - 1]
                for j in range(nmotion):
                    yt[j] = y[j] + weight * previous[j]
                _stage_trig(trig0, trig1, yt, p0, qi, h)
                state, stage_trig, stage_aux = yt, trig1, aux1
            structure_rhs(t + (dt if stage == 3 else (half if stage > 0 else 0.0)), state,
                          stage_trig, qf, qi, h, qs, law, work[stage], stage_aux, scr)
            if stage == 0:
                counted = not last
                for s in range(nt):
                    fold_contact(n, t, dt, aux0[s], qs[s], mt[s], windows[s], window, impacts[s],
                            counted, 1.0)
                structure_sample_heat(t, window, counted, y, aux0, qf, qi, h, qs, mt, windows,
                                      scr)
                structure_sample(t, dt, y, aux0, qf, qi, h, qs, mg, ma, counted, 1.0)
                if n == next_record and n // record_every < rec.shape[0]:
                    structure_record(rec, n // record_every, t, y, aux0, qi, h)
                    next_record += record_every
                status = structure_check(y, k1, aux0, qi, h, qs)
                if status != STATUS_OK or last:
                    return status, i
        for j in range(ny):
            y[j] += sixth * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
        _stage_trig(trig0, trig0, y, p0, qi, h)
    return STATUS_OK, n_steps
