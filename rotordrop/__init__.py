"""rotordrop: a magnetic-bearing rotor falling onto its touch-down bearings (Zhang & Xu 2024).

The public API: :func:`simulate` one drop, :func:`sweep` a grid of drops, :class:`Params`
(Table 1 of MODEL.md) and :class:`Result`.
"""

__version__ = "0.1.0"

from .params import ParameterError, Params, load_toml  # noqa: E402
from .simulation import Result, simulate  # noqa: E402
from .sweep import sweep  # noqa: E402

__all__ = ["ParameterError", "Params", "Result", "load_toml", "simulate", "sweep",
           "__version__"]
