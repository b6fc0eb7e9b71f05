"""A touch-down bearing as a ball set (docs/model.md, "The touch-down bearing as a ball bearing"):
its geometry, the Hertz constants of its contacts, its static deflection under a radial load, its
load ratings and the inner ring's mass and inertia from its dimensions.

Keys and units: ``Z`` balls of diameter ``Dw`` (m) on the pitch diameter ``dm`` (m), the nominal
contact angle ``alpha0`` (rad), the groove curvature ratios ``fi`` and ``fo`` (groove radius over
Dw, inner and outer), the diametral clearance ``Pd`` (m), the bore ``d``, outside diameter ``D``
and width ``B`` (m), and the steel's ``E_contact`` (Pa) and ``nu_contact`` (1). With
gamma = Dw cos(alpha0) / dm the ball's contacts have the relative radii

    inner: Rx = Dw (1 - gamma) / 2,   Ry = fi Dw / (2 fi - 1)
    outer: Rx = Dw (1 + gamma) / 2,   Ry = fo Dw / (2 fo - 1)

and a ball between its raceways the constant K_n = (K_i^(-2/3) + K_o^(-2/3))^(-3/2) (the two
contacts in series, Q = K delta^1.5). Under a radial load F with a ball on the load line the
rings approach by delta_r with

    F = sum_j K_n <delta_r cos(phi_j) - Pd / 2>^1.5 cos(phi_j),   phi_j = 2 pi j / Z.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError
from ..materials import STEEL, contact_modulus

if TYPE_CHECKING:
    from .hertz import PointContact
# scipy (the Hertz solution, the static root) is imported where it is used, so that the keys and
# the checks of a ball set cost the command's start nothing

# ISO 281:2007, Table 2, single-row radial contact groove ball bearings: f_c against
# Dw cos(alpha) / Dpw (linear interpolation between the rows, as the standard says)
ISO281_FC_GAMMA = (0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.12, 0.14, 0.16,
                   0.18, 0.20, 0.22, 0.24, 0.26, 0.28, 0.30, 0.32, 0.34, 0.36, 0.38, 0.40)
ISO281_FC = (29.1, 35.8, 40.3, 43.8, 46.7, 49.1, 51.1, 52.8, 54.3, 55.5, 57.5, 58.8, 59.6, 59.9,
             59.9, 59.6, 59.0, 58.2, 57.1, 56.0, 54.6, 53.2, 51.7, 50.0, 48.4)
# ISO 281:2007, 6.1.1: b_m for radial ball bearings (except filling-slot and insert bearings)
ISO281_BM = 1.3
# ISO 76:2006, 6.1.1: the contact stress (Pa) at the centre of the most heavily loaded contact
# that defines the basic static load rating of a radial ball bearing (not self-aligning), with
# the most heavily loaded ball carrying 5 F / (Z cos alpha) (Stribeck's rounded factor)
ISO76_STRESS = 4.2e9
ISO76_STRIBECK = 5.0


@dataclass(frozen=True)
class BallSet:
    """The ball set's geometry (SI units; see the module docstring for the keys)."""

    Z: int
    Dw: float
    dm: float
    alpha0: float = 0.0
    fi: float = 0.52
    fo: float = 0.53
    Pd: float = 0.0
    d: float = math.nan
    D: float = math.nan
    B: float = math.nan
    E_contact: float = STEEL.E
    nu_contact: float = STEEL.nu

    def __post_init__(self):
        check(self)

    @property
    def gamma(self) -> float:
        """Dw cos(alpha0) / dm (1)."""
        return self.Dw * math.cos(self.alpha0) / self.dm

    @property
    def e_star(self) -> float:
        """Johnson's contact modulus E* = E / (2 (1 - nu^2)) of two steel bodies (Pa)."""
        return contact_modulus(self.E_contact, self.nu_contact)

    def inner_contact(self) -> PointContact:
        """The ball's contact with the inner raceway (exact Hertz)."""
        from .hertz import point_contact
        return point_contact(0.5 * self.Dw * (1.0 - self.gamma),
                             self.fi * self.Dw / (2.0 * self.fi - 1.0), self.e_star)

    def outer_contact(self) -> PointContact:
        """The ball's contact with the outer raceway (exact Hertz)."""
        from .hertz import point_contact
        return point_contact(0.5 * self.Dw * (1.0 + self.gamma),
                             self.fo * self.Dw / (2.0 * self.fo - 1.0), self.e_star)

    @property
    def K_inner(self) -> float:
        """Load-approach constant of the inner contact (N/m^1.5)."""
        return self.inner_contact().stiffness

    @property
    def K_outer(self) -> float:
        """Load-approach constant of the outer contact (N/m^1.5)."""
        return self.outer_contact().stiffness

    @property
    def K_ball(self) -> float:
        """K_n of a ball between its raceways, its two contacts in series (N/m^1.5)."""
        return (self.K_inner ** (-2.0 / 3.0) + self.K_outer ** (-2.0 / 3.0)) ** -1.5

    def ball_angles(self, cage_angle: float = 0.0) -> np.ndarray:
        """The balls' angles phi_j = cage_angle + 2 pi j / Z (rad), shape (Z,)."""
        return cage_angle + 2.0 * math.pi * np.arange(self.Z) / self.Z

    def ball_loads(self, deflection: float, cage_angle: float = 0.0) -> np.ndarray:
        """Each ball's load Q_j (N) when the rings approach by ``deflection`` (m) along phi = 0,
        shape (Z,)."""
        approach = deflection * np.cos(self.ball_angles(cage_angle)) - 0.5 * self.Pd
        return self.K_ball * np.maximum(approach, 0.0) ** 1.5

    def radial_force(self, deflection: float, cage_angle: float = 0.0) -> float:
        """The ball set's force (N) along phi = 0 at ``deflection`` (m)."""
        return float(np.sum(self.ball_loads(deflection, cage_angle)
                            * np.cos(self.ball_angles(cage_angle))))

    def radial_stiffness(self, deflection: float, cage_angle: float = 0.0) -> float:
        """dF/d(deflection) (N/m) at ``deflection`` (m) along phi = 0."""
        phi = self.ball_angles(cage_angle)
        approach = np.maximum(deflection * np.cos(phi) - 0.5 * self.Pd, 0.0)
        return float(1.5 * self.K_ball * np.sum(np.sqrt(approach) * np.cos(phi) ** 2))

    def under_load(self, load: float) -> dict:
        """The static state under a radial ``load`` (N) with a ball on the load line:
        ``deflection_m`` (the rings' approach), ``stiffness_N_per_m`` (dF/d deflection there)
        and ``max_ball_load_N``."""
        from scipy.optimize import brentq
        if not load > 0.0:
            raise ParameterError(f"--load {load!r} is not allowed: a radial load > 0 N")
        half = 0.5 * self.Pd
        # the ball on the load line alone carries the load at this approach: beyond it, more
        hi = half + 1.001 * (load / self.K_ball) ** (2.0 / 3.0)
        deflection = brentq(lambda x: self.radial_force(x) - load, half, hi, xtol=1e-18,
                            rtol=1e-14)
        return {"deflection_m": deflection,
                "stiffness_N_per_m": self.radial_stiffness(deflection),
                "max_ball_load_N": float(self.ball_loads(deflection).max())}

    def cage_rate(self, ring_rate: float) -> float:
        """The cage's angular speed (rad/s) when the inner ring turns at ``ring_rate`` inside a
        still outer ring, the balls rolling without slip: ring_rate (1 - gamma) / 2."""
        return 0.5 * ring_rate * (1.0 - self.gamma)

    def ball_pass_frequency(self, ring_rate: float) -> float:
        """The frequency (Hz) at which balls pass a point of the outer ring (the housing):
        Z theta_c' / (2 pi)."""
        return self.Z * self.cage_rate(ring_rate) / (2.0 * math.pi)

    def dynamic_rating(self) -> float:
        """ISO 281's basic dynamic radial load rating C_r (N) of a single-row deep-groove
        bearing of this geometry: b_m f_c (cos alpha)^0.7 Z^(2/3) Dw^1.8 (Dw in mm, up to
        25.4 mm; 3.647 b_m f_c (cos alpha)^0.7 Z^(2/3) Dw^1.4 beyond), f_c interpolated in
        Table 2. NaN outside the table (gamma from 0.01 to 0.40)."""
        if not ISO281_FC_GAMMA[0] <= self.gamma <= ISO281_FC_GAMMA[-1]:
            return math.nan
        fc = float(np.interp(self.gamma, ISO281_FC_GAMMA, ISO281_FC))
        dw_mm = self.Dw * 1e3
        scale = dw_mm ** 1.8 if dw_mm <= 25.4 else 3.647 * dw_mm ** 1.4
        return ISO281_BM * fc * math.cos(self.alpha0) ** 0.7 * self.Z ** (2.0 / 3.0) * scale

    def static_rating(self) -> float:
        """The basic static radial load rating C_0r (N) by ISO 76's definition: the load at
        which the most heavily loaded ball, carrying 5 F / (Z cos alpha), presses its more
        heavily stressed raceway contact to 4200 MPa (exact Hertz, this geometry and steel)."""
        ball = min(c.load_at_pressure(ISO76_STRESS)
                   for c in (self.inner_contact(), self.outer_contact()))
        return ball * self.Z * math.cos(self.alpha0) / ISO76_STRIBECK

    def inner_ring(self) -> dict:
        """The inner ring's mass ``Mb`` (kg) and polar inertia ``Jb`` (kg m^2), a steel annulus
        from the bore ``d`` to the raceway's bottom dm - Dw over the width ``B`` (the groove
        and the shoulders left out), its bore radius ``Rb`` = d / 2 and pitch radius
        ``Rm`` = dm / 2 (m)."""
        outer = self.dm - self.Dw
        if not (self.d > 0.0 and self.B > 0.0):
            raise ParameterError("the inner ring's mass and inertia need the bore d and the width "
                                 f"B (m): d={self.d!r}, B={self.B!r}")
        mass = STEEL.density * math.pi / 4.0 * (outer ** 2 - self.d ** 2) * self.B
        return {"Mb": mass, "Jb": mass * (outer ** 2 + self.d ** 2) / 8.0, "Rb": 0.5 * self.d,
                "Rm": 0.5 * self.dm}


KEYS = tuple(f.name for f in fields(BallSet))
# the keys of a station that give its ball set's geometry (rotordrop.params: bearing_model = balls)
BALL_KEYS = ("Z", "Dw", "dm", "alpha0", "fi", "fo", "Pd")


def check(b: BallSet) -> None:
    """One line naming the key, its value and what is allowed, for a geometry that cannot be a
    ball set; nothing for one that can."""
    if not (isinstance(b.Z, (int, np.integer)) and not isinstance(b.Z, bool) and b.Z >= 3):
        raise ParameterError(f"parameter Z={b.Z!r} is not allowed: a whole number of balls >= 3")
    for key in ("Dw", "dm", "E_contact"):
        value = getattr(b, key)
        if not (isinstance(value, (int, float)) and value > 0.0 and math.isfinite(value)):
            raise ParameterError(f"parameter {key}={value!r} is not allowed: a length or "
                                 "modulus > 0")
    if not b.Dw < b.dm:
        raise ParameterError(f"parameter Dw={b.Dw!r} is not allowed: the ball diameter must be "
                             f"smaller than the pitch diameter dm={b.dm!r}")
    if not 0.0 <= b.alpha0 < math.pi / 2.0:
        raise ParameterError(f"parameter alpha0={b.alpha0!r} is not allowed: a contact angle "
                             "from 0 to pi/2 rad")
    for key in ("fi", "fo"):
        value = getattr(b, key)
        if not (value > 0.5 and math.isfinite(value)):
            raise ParameterError(f"parameter {key}={value!r} is not allowed: a groove curvature "
                                 "ratio > 0.5 (the groove's radius over Dw)")
    if not (b.Pd >= 0.0 and math.isfinite(b.Pd)):
        raise ParameterError(f"parameter Pd={b.Pd!r} is not allowed: a diametral clearance "
                             ">= 0 m")
    if not 0.0 <= b.nu_contact < 0.5:
        raise ParameterError(f"parameter nu_contact={b.nu_contact!r} is not allowed: Poisson's "
                             "ratio from 0 to 0.5")
    if b.Z * b.Dw >= math.pi * b.dm:
        raise ParameterError(f"parameter Z={b.Z} is not allowed: {b.Z} balls of {b.Dw:g} m do "
                             f"not fit on the pitch circle of {b.dm:g} m")
    if b.d == b.d and not 0.0 < b.d < b.dm - b.Dw:
        raise ParameterError(f"parameter d={b.d!r} is not allowed: a bore > 0 and below the "
                             f"inner raceway's bottom dm - Dw = {b.dm - b.Dw:g} m")
    if b.D == b.D and not b.D > b.dm + b.Dw:
        raise ParameterError(f"parameter D={b.D!r} is not allowed: an outside diameter above "
                             f"the outer raceway's bottom dm + Dw = {b.dm + b.Dw:g} m")


def with_values(b: BallSet, values: dict) -> BallSet:
    """``b`` with ``values`` (key: value) replaced, each key checked."""
    unknown = sorted(set(values) - set(KEYS))
    if unknown:
        raise ParameterError(f"parameter {unknown[0]!r} is not a ball-set key: one of "
                             f"{', '.join(KEYS)}")
    return replace(b, **values)


def as_dict(b: BallSet) -> dict:
    """The geometry as key: value (SI)."""
    return asdict(b)
