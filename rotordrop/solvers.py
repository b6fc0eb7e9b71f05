"""The two integrators of a drop and their options: RK4 at a fixed step, or adaptive.

``rk4`` is the paper's method: classical Runge-Kutta at the fixed step ``dt`` (1 us), the
default and the reference. ``adaptive`` is the Dormand-Prince 5(4) pair of
:func:`rotordrop.kernels.integrate_structure_adaptive`: error-controlled steps, contact entries
and exits landed on delta = 0, and the friction's stick handled semi-implicitly. This module validates
its options and turns them into what the kernel reads; :mod:`rotordrop.simulation` drives it.

Defaults, and why
-----------------
``rtol = 1e-7``
    relative tolerance of every state but the three angles.
``atol = 1e-10`` (m)
    absolute tolerance of the displacements: 5e-7 of the clearance, 0.05 N of contact force at
    Kc = 5e8 N/m. The velocities get ``atol * omega_c``, omega_c = sqrt(Kc (1/Ms + 1/Mb)) the
    contact's own frequency (39500 rad/s with Table 1), so that a displacement error and a
    velocity error of one tolerance carry the same energy in contact; the angles and spins get
    ``atol / Rs`` and ``atol * omega_c / Rs`` (the arc at the journal's radius) and no relative
    part, because the disk angle grows to thousands of radians while the shaft's twist, which
    the torsion spring reads, is 1e-5 rad; the currents get ``atol / amb_gap * amb_i0``.
    Measured on the three paper cases (5 s): the steps are not set by the error test, so these
    cost what rtol = 1e-6, atol = 1e-9 cost (120000-128000 steps) while the energy balance
    closes to 2e-7 instead of 2e-5 and the uncontrolled whirl's rejected steps fall from 23800
    to 280. What sets them is stability: the housing's support mode (Khx = 1e9 N/m on
    Mh = 1 kg, 31670 rad/s, damping ratio 0.0015) is amplified by a Dormand-Prince step longer
    than 45.7 us, in flight and in contact alike (the contact's own mode, 39600 rad/s at
    damping ratio 0.083, only beyond 65.7 us), and the mean step stays at 28-45 us with
    tolerances 1 to 1000 times these (``nox -s bench``, section 8). An implicit method would
    hardly take longer steps where the rotor bounces: the housing's ringing after each impact
    (1.3e-8 m) is followed to ``atol``, and scipy's Radau takes as many steps there.
``max_step = 1e-4`` (s)
    0.1 rad of the disk's phase at 1000 rad/s, and 100 steps in each 10 ms form window.
``stick_tau = 1e-5`` (s)
    the relaxation time of the semi-implicit stick treatment (``_stick_corrections`` in
    :mod:`rotordrop.kernels.structure`): without it, the friction slope mu_s N / v_eps makes the explicit step
    stable only below 3.3 v_eps / (mu_s N m*^-1), about 1 us at 1.5 kN, and an uncontrolled
    whirl then takes 535000 steps a second. With it the fast slip mode relaxes in at most 10 us
    instead of 0.4 us while the quasi-steady slip, and the force on the slow motion, stay those
    of the friction law; 0 switches it off.
``landing_tol = 1e-10`` (m)
    a contact entry ends its step with 0 < delta <= 1e-10 m, an exit with -1e-10 <= delta < 0
    (0.05 N of elastic force at Kc = 5e8 N/m).
``max_evaluations``: ``EVALUATIONS_PER_S`` a second of the duration, plus ``EVALUATIONS_BASE``
    the last guard of a run that cannot make progress (status ``evaluations_exhausted``; the
    step's floor, status ``step_too_small``, comes first:
    :func:`rotordrop.kernels.dopri.step_floor`).
    7e7 a simulated second is a step of 0.1 us on average, 4 to 10 times shorter than the
    shortest step the shipped rotors' drops take (0.26-1 us, 0.3 s adaptive drops) and 100 times
    the evaluations of the vertical flywheel's 314 s spin-down (2.4e8, 7.7e5 a second).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernels as K
from .params import ParameterError, Params

SOLVERS = ("rk4", "adaptive")
DEFAULTS = {"rtol": 1e-7, "atol": 1e-10, "max_step": 1e-4, "stick_tau": 1e-5,
            "landing_tol": 1e-10}
# allowed ranges: below rtol 1e-12 the error estimate is rounding; above 1e-2 it is not a drop
RTOL_RANGE = (1e-12, 1e-2)
# a run's status from its kernel's code
STATUS_TEXT = {K.STATUS_OK: "ok", K.STATUS_NONFINITE: "diverged",
               K.STATUS_PENETRATION: "diverged", K.STATUS_STEP_UNDERFLOW: "step_too_small",
               K.STATUS_EVALUATIONS: "evaluations_exhausted"}
# the statuses of a run that ended before its duration because it could not go on (the
# command exits 3 on each; what was computed up to there is kept)
ENDED_EARLY = ("diverged", "step_too_small", "evaluations_exhausted")
# the default budget of right-hand-side evaluations: this many a simulated second, plus a base
EVALUATIONS_PER_S = 7e7
EVALUATIONS_BASE = 1e6


def default_max_evaluations(duration: float) -> int:
    """The adaptive solver's default budget of right-hand-side evaluations for a run of
    ``duration`` (s)."""
    return int(EVALUATIONS_BASE + EVALUATIONS_PER_S * duration)


@dataclass(frozen=True)
class SolverOptions:
    """Validated integrator options of one run (see the module docstring for the defaults)."""

    solver: str = "rk4"
    rtol: float = DEFAULTS["rtol"]
    atol: float = DEFAULTS["atol"]
    max_step: float = DEFAULTS["max_step"]
    stick_tau: float = DEFAULTS["stick_tau"]
    landing_tol: float = DEFAULTS["landing_tol"]
    # the budget of right-hand-side evaluations; None: default_max_evaluations of the duration
    max_evaluations: int | None = None

    @property
    def adaptive(self) -> bool:
        return self.solver == "adaptive"

    def to_dict(self) -> dict:
        """The options as JSON keys (``solver`` alone for RK4; ``max_evaluations`` where it was
        given: a run's JSON gives the budget it had, default or not)."""
        if not self.adaptive:
            return {"solver": self.solver}
        given = {} if self.max_evaluations is None else {"max_evaluations": self.max_evaluations}
        return {"solver": self.solver, "rtol": self.rtol, "atol": self.atol,
                "max_step": self.max_step, "stick_tau": self.stick_tau,
                "landing_tol": self.landing_tol, **given}

    def evaluations(self, duration: float) -> int:
        """The budget of right-hand-side evaluations of a run of ``duration`` (s)."""
        return (default_max_evaluations(duration) if self.max_evaluations is None
                else self.max_evaluations)


def _positive(name: str, value, allowed: str, zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(f"{name}={value!r} is not allowed: {allowed}")
    value = float(value)
    if not math.isfinite(value) or value < 0 or (value == 0 and not zero):
        raise ParameterError(f"{name}={value} is not allowed: {allowed}")
    return value


def solver_options(solver="rk4", rtol=None, atol=None, max_step=None, stick_tau=None,
                   landing_tol=None, max_evaluations=None) -> SolverOptions:
    """Validate the integrator options; ``None`` means the default. The tolerances and the
    budget of evaluations belong to the adaptive solver: given with ``rk4`` they are
    refused."""
    if solver not in SOLVERS:
        raise ParameterError(f"solver={solver!r} is not allowed: choose one of "
                             + ", ".join(SOLVERS))
    given = {"rtol": rtol, "atol": atol, "max_step": max_step, "stick_tau": stick_tau,
             "landing_tol": landing_tol, "max_evaluations": max_evaluations}
    if solver == "rk4":
        for name, value in given.items():
            if value is not None:
                raise ParameterError(f"{name}={value!r} is not allowed with solver=rk4: RK4 "
                                     "takes the fixed step dt; tolerances need --solver "
                                     "adaptive")
        return SolverOptions("rk4")
    if max_evaluations is not None:
        if isinstance(max_evaluations, bool) or not isinstance(
                max_evaluations, (int, np.integer)) or max_evaluations < 1:
            raise ParameterError(f"max_evaluations={max_evaluations!r} is not allowed: give a "
                                 "whole number >= 1 of right-hand-side evaluations")
        max_evaluations = int(max_evaluations)
    values = {name: DEFAULTS[name] if value is None else value for name, value in given.items()
              if name != "max_evaluations"}
    low, high = RTOL_RANGE
    rtol = _positive("rtol", values["rtol"], f"give a relative tolerance in [{low:g}, {high:g}]")
    if not low <= rtol <= high:
        raise ParameterError(f"rtol={rtol:g} is not allowed: give a relative tolerance in "
                             f"[{low:g}, {high:g}]")
    atol = _positive("atol", values["atol"], "give an absolute tolerance > 0 in m")
    max_step = _positive("max_step", values["max_step"], "give a largest step > 0 in s")
    stick_tau = _positive("stick_tau", values["stick_tau"],
                          "give a relaxation time >= 0 in s (0: the friction law unchanged)",
                          zero=True)
    landing_tol = _positive("landing_tol", values["landing_tol"],
                            "give a landing tolerance > 0 in m")
    return SolverOptions("adaptive", rtol, atol, max_step, stick_tau, landing_tol,
                         max_evaluations)


def contact_frequency(p: Params, point_mobility: float | None = None) -> float:
    """omega_c = sqrt(k (1/Ms + 1/Mb)) (rad/s): the contact's frequency, k = Kc (linear law) or
    the Hunt-Crossley stiffness at the static load; ``point_mobility`` (1/kg) replaces 1/Ms
    for a journal that is a point of a rotor structure."""
    if p.contact_law == "hunt_crossley":
        load = max((p.Md + p.Ms) * p.g, p.N0)
        k = 1.5 * p.Kc_hc * math.sqrt((load / p.Kc_hc) ** (2.0 / 3.0))
    else:
        k = p.Kc
    mobility = 1.0 / p.Ms if point_mobility is None else point_mobility
    return math.sqrt(k * (mobility + 1.0 / p.Mb))


def structure_tolerances(s, options: SolverOptions) -> np.ndarray:
    """The kernel's tolerance array for a rotor structure
    (:class:`rotordrop.rotors.structure.Structure`), shape (2, nmotion): absolute and relative
    tolerance of each motion state, in that state's unit (module docstring). Each lateral
    coordinate's absolute tolerance is ``atol`` metres at the point that moves most with it (a
    slope's is atol / its largest arm), its rate's ``atol`` times the fastest contact
    frequency; the spins' and rings' ``atol`` over the smallest journal radius (rates times
    the contact frequency); the AMB currents' ``atol / amb_gap * amb_i0``."""
    from .rotors.structure import Layout
    lay = Layout.of(s)
    tol = np.zeros((2, lay.nmotion))
    points = [st.rows for st in s.tdb + s.amb] + [u.rows for u in s.unbalances]
    reach = np.abs(np.vstack(points)).max(axis=0)
    omega_c = max(contact_frequency(st.params, float(np.linalg.eigvalsh(
        s.point_mobility(st.rows)).max())) for st in s.tdb)
    atol = options.atol
    radius = min(st.params.Rs for st in s.tdb)
    for i in range(lay.n):
        tol[K.TOL_ABS, i] = atol / reach[i] if reach[i] > 0 else atol
        tol[K.TOL_ABS, lay.npos + i] = tol[K.TOL_ABS, i] * omega_c
    for j in range(lay.m):
        tol[K.TOL_ABS, lay.n + j] = atol / radius
        tol[K.TOL_ABS, lay.npos + lay.n + j] = atol * omega_c / radius
    for i, st in enumerate(s.tdb):
        b = lay.ring + K.NRING * i
        for j in (K.RG_XB, K.RG_YB, K.RG_XH, K.RG_YH):
            tol[K.TOL_ABS, b + j] = atol
            tol[K.TOL_ABS, lay.npos + b + j] = atol * omega_c
        tol[K.TOL_ABS, b + K.RG_PB] = atol / st.params.Rs
        tol[K.TOL_ABS, lay.npos + b + K.RG_PB] = atol * omega_c / st.params.Rs
    for a, st in enumerate(s.amb):
        tol[K.TOL_ABS, lay.current + 2 * a:lay.current + 2 * a + 2] = (
            atol / st.params.amb_gap * st.params.amb_i0)
    if lay.nf:  # Zc and each face station's Zb: atol metres, their rates at the faces' speed
        omega_a = max(math.sqrt(f["kc"] * (1.0 / s.axial["mass"] + 1.0 / f["mb"]))
                      for f in s.axial["faces"])
        for i in range(lay.axial, lay.axial + 1 + lay.nf):
            tol[K.TOL_ABS, i] = atol
            tol[K.TOL_ABS, lay.npos + i] = atol * omega_a
    tol[K.TOL_REL, :] = options.rtol
    for j in range(lay.m):
        tol[K.TOL_REL, lay.n + j] = 0.0
    for i in range(len(s.tdb)):
        tol[K.TOL_REL, lay.ring + K.NRING * i + K.RG_PB] = 0.0
    return tol
