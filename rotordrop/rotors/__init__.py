"""Rotor descriptions and the structures the engine integrates.

:mod:`~rotordrop.rotors.description` the rotor file (TOML), the shipped rotors (``paper``,
``rigid-symmetric``, ``flywheel``) and their keys; :mod:`~rotordrop.rotors.structure` the linear
structure joined to stations that every rotor becomes, and its preparation for the kernels.
"""

from .description import SHIPPED, Rotor  # noqa: F401
