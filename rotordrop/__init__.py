"""rotordrop: a magnetic-bearing rotor falling onto its touch-down bearings (Zhang & Xu 2024).

The public API, with the names of the command's subcommands: :func:`simulate` one drop,
:func:`sweep` a grid of drops, :func:`report` the HTML report; :class:`Params` (Table 1 of
MODEL.md) and :class:`Result`.
"""

__version__ = "0.1.0"

from .params import ParameterError, Params, load_toml  # noqa: E402
from .simulation import Result, simulate  # noqa: E402
from .sweep import sweep  # noqa: E402


def report(out="reports/site", verification="verification/results.json", quick=False,
           workers=None):
    """Run what is missing and render ``out/index.html`` (``rotordrop report``); see
    :func:`rotordrop.reporting.build_report`. Returns the page's path."""
    from .reporting import build_report
    return build_report(out=out, verification=verification, quick=quick, workers=workers)


__all__ = ["ParameterError", "Params", "Result", "load_toml", "report", "simulate", "sweep",
           "__version__"]
