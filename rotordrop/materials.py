"""The materials of the model, held once: the steel of the journal, the rings, the balls and
the housing (its elasticity for the contacts, its density for the rings' masses and the heat's
diffusivity, its thermal properties), and Johnson's contact modulus of two bodies of it.

The values are a bearing steel's (AISI 52100, as Harris and Kotzalas tabulate it, rounded as
Table 1's extensions take them): they are the defaults of :class:`rotordrop.Params`' keys
``E_contact``, ``nu_contact``, ``rho_steel``, ``c_steel``, ``k_thermal`` and
``alpha_thermal``, and of a ball set's geometry (:mod:`rotordrop.bearings.ballset`), whose
inner ring's mass they give.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    """An isotropic material (SI units)."""

    name: str
    E: float            # Young's modulus (Pa)
    nu: float           # Poisson's ratio (1)
    density: float      # kg/m^3
    c: float            # specific heat, J/(kg K)
    k: float            # thermal conductivity, W/(m K)
    alpha: float        # thermal expansion coefficient, 1/K


STEEL = Material(name="bearing steel", E=2.08e11, nu=0.3, density=7800.0, c=460.0, k=46.0,
                 alpha=1.2e-5)


def contact_modulus(E: float, nu: float) -> float:
    """Johnson's contact modulus E* = E / (2 (1 - nu^2)) (Pa) of two bodies of Young's modulus
    ``E`` (Pa) and Poisson's ratio ``nu`` (1): 1 / E* = (1 - nu^2) / E + (1 - nu^2) / E."""
    return E / (2.0 * (1.0 - nu ** 2))
