"""A watched gap, the station kind that only watches: a clearance of the rotor (a seal, an
impeller's tip, the AMB's air gap) where nothing pushes back; the model has no contact there
and says only how close the rotor came and when it first rubbed (docs/model.md, "Rotors
beyond one plane"). Its kernel leaves: :func:`fold_gap`, one clearance's sample, and
:func:`fold_gaps`, every watched gap of a rotor, which the engine calls once a step.
"""

from numba import njit

from ..kernels.layout import (GP_CLEARANCE, GP_OFFX, GP_OFFY, M_GAP_FIRST_RUB, M_GAP_MAX_R2, NGP,
                              SI_F_GAPS, SI_NA, SI_NG, SI_NL, SI_NT, SI_NU, STRUCTURE_KERNEL)
from ..kernels.points import station_point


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


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def fold_gaps(t, y, qf, h, mg):
    """Each watched gap's sample at time ``t`` (s) into its row of ``mg`` (NM layout each,
    :func:`fold_gap`): its point's displacement from the gap's centre (the gap's offset)."""
    first_gap = h[SI_NT] + h[SI_NA] + h[SI_NU] + h[SI_NL] + 1
    gaps = h[SI_F_GAPS]
    for g in range(h[SI_NG]):
        x, yy = station_point(qf, h, first_gap + g, y, 0)
        at = gaps + NGP * g
        fold_gap(t, x - qf[at + GP_OFFX], yy - qf[at + GP_OFFY], qf[at + GP_CLEARANCE], mg[g])
