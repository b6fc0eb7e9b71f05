"""rotordrop: a magnetic-bearing rotor falling onto its touch-down bearings (Zhang & Xu 2024).

The public API, with the names of the command's subcommands: :func:`simulate` one drop,
:func:`sweep` a grid of drops, :func:`sensitivity` which varied parameter decides
the outcome (SALib), :func:`recontrol` the recontrol maps, :func:`discrepancy` the
search for a slip in Table 1, :func:`modes` the levitated rotor's closed-loop modes,
:func:`bearing_show` a touch-down bearing as a ball set,
:func:`report` the HTML report; :class:`Params` (Table 1 and the actuator, ``docs/model.md``),
:class:`Rotor` (a rotor file or a shipped rotor) and :class:`Result`.

The names are imported on first use (PEP 562), so that ``import rotordrop`` is light and the
command (:mod:`rotordrop.entry`) can handle a Ctrl-C that arrives while numpy and numba load.
"""

from ._version import __version__

_LAZY = {"ParameterError": "errors", "Params": "params", "load_toml": "params",
         "Result": "result", "simulate": "simulation", "sweep": "studies.sweeps",
         "recontrol": "studies.recontrol_maps", "discrepancy": "studies.fidelity",
         "Rotor": "rotors", "modes": "closed_loop", "sensitivity": "studies.sensitivity",
         "bearing_show": "bearings.catalogue"}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rotordrop' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


def report(out="reports/site", verification="verification/results.json", quick=False,
           workers=None, rotors=()):
    """Run what is missing and render ``out/index.html`` (``rotordrop report``); see
    :func:`rotordrop.reporting.page.build_report`. Returns the page's path."""
    from .reporting.page import build_report
    return build_report(out=out, verification=verification, quick=quick, workers=workers,
                        rotors=rotors)


__all__ = ["ParameterError", "Params", "Result", "Rotor", "bearing_show", "discrepancy",
           "load_toml", "modes",
           "recontrol", "report", "sensitivity", "simulate", "sweep", "__version__"]
