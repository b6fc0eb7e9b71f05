"""Every Numba-compiled kernel of rotordrop, by role, and their array layouts.

:mod:`~rotordrop.kernels.layout` (indices and flags), :mod:`~rotordrop.kernels.friction` (the
friction law of every contact), :mod:`~rotordrop.kernels.structure` (the one engine: any rotor,
the paper's included, as a linear structure joined to stations, whose kinds are the modules of
:mod:`rotordrop.stations`; :mod:`~rotordrop.kernels.points` the structure's points;
:mod:`~rotordrop.kernels.pattern` its linear part in straight lines for the paper's rotor),
:mod:`~rotordrop.kernels.metrics` (the run's own folds at every step),
:mod:`~rotordrop.kernels.rk4` and :mod:`~rotordrop.kernels.dopri_structure` (the integrators;
:mod:`~rotordrop.kernels.dopri` the Dormand-Prince pair as data), :mod:`~rotordrop.kernels.thermal`
(the touch-down bearing's heat and its thermal network).
Validation and preparation happen in Python (:mod:`rotordrop.params`,
:mod:`rotordrop.rotors.structure`, :mod:`rotordrop.simulation`).

The compiled kernels are cached in one folder per machine keyed by the content of every source
file here and of :mod:`rotordrop.stations` (:mod:`rotordrop.kernel_cache`, installed below
before any kernel is decorated): an edit anywhere in these two packages compiles afresh,
nothing else does.
This package's namespace holds every layout constant and the kernels that callers use, so that
``from rotordrop import kernels as K`` gives ``K.A_N``, ``K.integrate_structure_chunk``, ...
"""

from ..kernel_cache import install as _install_cache

_install_cache()

from .friction import friction_coefficient, friction_slope  # noqa: F401
from .dopri import *  # noqa: F401,F403
from .dopri import initial_solver_state  # noqa: F401
from .dopri_structure import (finish_structure_adaptive,  # noqa: F401
                              integrate_pattern_adaptive, integrate_structure_adaptive)
from .layout import *  # noqa: F401,F403
from .rk4 import integrate_pattern_chunk, integrate_structure_chunk  # noqa: F401
from .thermal import network_steps, station_rows  # noqa: F401
from .structure import (structure_auxiliary_series, structure_energy_series,  # noqa: F401
                        structure_energy_terms, structure_face_series, structure_rhs_called,
                        structure_rhs_ode)
