"""The touch-down bearing's thermal network stepped over a run's rows: the exact recurrence of
a linear network under a heat input held constant over each step (:mod:`rotordrop.thermal`
prepares the propagators and reads the result)."""

from numba import njit

from .layout import KERNEL


@njit(**KERNEL, _nrt=False, nogil=True)
def network_steps(e, s, forcing, rise):
    """``rise[k + 1] = e @ rise[k] + s @ forcing[k]`` for every row k of ``forcing``.

    Parameters
    ----------
    e, s : ndarray, shape (3, 3)
        The step's propagators exp(A h) and int_0^h exp(A s) ds (1).
    forcing : ndarray, shape (steps, 3)
        The heat rate into each body over each step over its capacity (K/s).
    rise : ndarray, shape (steps + 1, 3)
        In: ``rise[0]``, the rise above the ambient at the start (K). Out: every row.
    """
    for k in range(forcing.shape[0]):
        for i in range(3):
            total = 0.0
            for j in range(3):
                total += e[i, j] * rise[k, j] + s[i, j] * forcing[k, j]
            rise[k + 1, i] = total
