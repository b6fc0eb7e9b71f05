"""The run's own metrics that every integrator folds in at every step: the automatic switch and
the levitation. Each station kind folds its own (:mod:`rotordrop.stations`: the contact's in
:func:`rotordrop.stations.ring.fold_contact`, the AMB's in
:func:`rotordrop.stations.amb.fold_amb`, the watched gaps' in :mod:`rotordrop.stations.gap`, the
faces' in :func:`rotordrop.stations.face.fold_faces`).
"""

import numpy as np
from numba import njit

from .layout import (M_LEVITATED_SINCE, M_LOWER_SINCE, M_SWITCH_T, Q_AMB_OFF, Q_SWITCH_AUTO,
                     Q_SWITCH_HOLD, STRUCTURE_KERNEL)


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
