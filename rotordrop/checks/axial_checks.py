"""Verification of the axial direction: a touch-down bearing's faces, thrust loads and vertical
rotors (part of ``nox -s verify``; :func:`rotordrop.checks.verification.run_checks` calls it;
docs/model.md, "The axial direction and vertical rotors").

- ``axial_landing``: the vertical flywheel centred, balanced and at rest laterally (no radial
  contact), its axial damping to ground off, dropped with no control (the thrust AMB fails with
  the radial ones): on both solvers its first axial contact at sqrt(2 c_axial / g) to 1e-4
  relative (free fall; the kernel interpolates the crossing within its step); after 2 s the face
  carries M g to 0.1 % (its force computed here from the recorded state); with mu = 0 at the
  face the spin decays as its damping alone makes it, W0 exp(-Cd_psi t / Jp), to 1e-9, and the
  inner ring stays still; and a horizontal rigid rotor pressed onto an up face by an axial load
  of 150 N alone carries it to 0.1 %. Their audits are the check ``energy_balance``'s.
- ``axial_reference``: the vertical flywheel's landing with velocity damping (its radial and
  axial contacts), RK4 at 1 us against scipy's DOP853 at rtol 1e-10 on the engine's right-hand
  side: Zc within 0.01 of the face clearance, the face's peak force within 0.5 %.
"""

from __future__ import annotations

import math

import numpy as np

LANDING_TOLERANCE = 1e-4    # relative, the first axial contact
LOAD_TOLERANCE = 1e-3       # relative, the settled face force
SETTLE_S = 2.0              # s, the settled runs
PRESS_LOAD = 150.0          # N


def _vertical(**rotor_keys):
    """The shipped vertical flywheel with ``rotor_keys`` (dotted keys) changed."""
    from ..rotors.description import Rotor
    return Rotor.load("vertical-flywheel").replace(rotor_keys)


def recorded_face_force(r, station: str = "A") -> np.ndarray:
    """Station ``station``'s face force (N) at each recorded row of run ``r``, from its state
    (:func:`rotordrop.rotors.structure.face_forces`: Kc_axial delta + Cc_axial delta',
    clipped at 0)."""
    from ..rotors.structure import face_forces
    s = r.structure()
    k = [s.tdb[f["station"]].name for f in s.axial["faces"]].index(station)
    return face_forces(s, r.records[:, 1:])[:, k]  # the state, then the auxiliary columns


def check_axial_landing(runner, Check):
    """The faces' closed forms (module docstring)."""
    from ..params import Params
    still = {"rotor.VX0": 0.0, "unbalance.1.me": 0.0, "rotor.Cd_axial": 0.0}
    rotor = _vertical(**still)
    p = Params()
    c = p.c_axial
    expected = math.sqrt(2.0 * c / p.g)
    landing = {}
    for solver in ("rk4", "adaptive"):
        r = runner.simulate(f"vertical-landing-{solver}", rotor=rotor, control="none",
                            force=0.0, duration=0.02, record_every=10, solver=solver)
        t = r.metrics["stations"]["A"]["first_axial_contact_s"]
        landing[solver] = {"first_axial_contact_s": t,
                           "relative_error": abs(t / expected - 1.0) if t else math.inf,
                           "radial_contact": r.metrics["stations"]["A"]["first_contact_s"]}
    settled = runner.simulate("vertical-settled", rotor=rotor, control="none", force=0.0,
                              duration=SETTLE_S, record_every=100, solver="adaptive")
    mass = settled.structure().axial["mass"]
    face = recorded_face_force(settled)
    tail = settled.time >= settled.time[-1] - 0.1
    carried = float(face[tail].mean())
    load_error = abs(carried / (mass * p.g) - 1.0)
    frictionless = _vertical(**still, **{"tdb.A.mu_d": 0.0, "tdb.A.mu_s": 0.0})
    f = runner.simulate("vertical-frictionless-face", rotor=frictionless, control="none",
                        force=0.0, duration=0.3, record_every=100)
    jp, cd_psi, w0 = (frictionless.value(key, p) for key in ("Jp", "Cd_psi", "omega0"))
    spin_expected = w0 * math.exp(-cd_psi * f.time[-1] / jp)
    spin_error = abs(f.metrics["final_spin_rad_s"] / spin_expected - 1.0)
    ring_still = float(np.abs(f["tdb.A.psi_b_dot"]).max())
    from ..rotors.description import Rotor
    pressed_rotor = Rotor.load("rigid-symmetric").replace(
        {"tdb.B.axial": "up", "rotor.axial_load": PRESS_LOAD})
    pressed = runner.simulate("horizontal-pressed-by-thrust", rotor=pressed_rotor,
                              control="velocity", force=40.0, duration=SETTLE_S,
                              record_every=100, solver="adaptive")
    up_face = recorded_face_force(pressed, "B")
    tail = pressed.time >= pressed.time[-1] - 0.1
    press_error = abs(float(up_face[tail].mean()) / PRESS_LOAD - 1.0)
    worst_landing = max(v["relative_error"] for v in landing.values())
    passed = (worst_landing <= LANDING_TOLERANCE and load_error <= LOAD_TOLERANCE
              and spin_error <= 1e-9 and ring_still == 0.0 and press_error <= LOAD_TOLERANCE
              and all(v["radial_contact"] is None for v in landing.values()))
    return Check("axial_landing", "a vertical rotor lands on its face as it falls freely and "
                 "settles carrying its weight; a thrust load presses a horizontal one onto its "
                 "face", worst_landing, "relative error of the first axial contact",
                 f"<= {LANDING_TOLERANCE:g} (sqrt(2 c / g) = {expected * 1e3:.4f} ms); the face "
                 f"carries M g and the axial load to {LOAD_TOLERANCE:g}; a frictionless face "
                 "leaves the spin to its damping (1e-9) and the ring still", bool(passed),
                 {"landing": landing, "expected_s": expected,
                  "settled": {"face_force_N": carried, "weight_N": mass * p.g,
                              "relative_error": load_error},
                  "frictionless": {"final_spin_rad_s": f.metrics["final_spin_rad_s"],
                                   "expected_rad_s": spin_expected, "relative_error": spin_error,
                                   "largest_ring_rate_rad_s": ring_still},
                  "pressed": {"face_force_N": float(up_face[tail].mean()),
                              "axial_load_N": PRESS_LOAD, "relative_error": press_error}})


def check_axial_reference(runner, Check, duration: float = 0.012):
    """The vertical flywheel's landing (velocity damping at 40 N, its radial and its axial
    contacts), RK4 at 1 us against scipy's DOP853 at rtol 1e-10 on the engine's right-hand
    side: the rotor's Zc within 0.01 of the face clearance and the face's peak force within
    0.5 % (the tolerances of ``structure_reference``)."""
    from ..rotors.structure import Layout
    r = runner.simulate("vertical-landing-velocity", rotor="vertical-flywheel",
                        control="velocity", force=40.0, duration=duration, record_every=1)
    ref = runner.structure_reference("vertical-landing-velocity-DOP853", "vertical-flywheel",
                                     control="velocity", force=40.0, duration=duration)
    from ..rotors.structure import face_forces
    s = ref.structure
    lay = Layout.of(s)
    y = ref.sol(r.time)
    position = float(np.max(np.abs(r["Zc"] - y[lay.axial])) / s.tdb[0].params.c_axial)
    face_ref = face_forces(s, y.T)[:, 0]
    peak_rk4 = float(recorded_face_force(r).max())
    peak_ref = float(face_ref.max())
    peak = 100 * abs(peak_rk4 / peak_ref - 1) if peak_ref > 0 else math.inf
    passed = ref.status == 0 and position < 0.01 and peak < 0.5
    return Check("axial_reference", f"vertical flywheel, first {duration * 1e3:g} ms (its "
                 "landing on the face): RK4 1 us against DOP853 rtol 1e-10 on the engine's "
                 "right-hand side", position, "fraction of the face clearance",
                 "Zc < 0.01 c_axial and the face's peak force within 0.5 %", bool(passed),
                 {"peak_rk4_N": peak_rk4, "peak_dop853_N": peak_ref,
                  "peak_difference_percent": peak, "dop853_steps": int(ref.t.size - 1),
                  "dop853_status": ref.message})
