"""Verification of the touch-down bearing as a ball set (part of ``nox -s verify``;
:func:`rotordrop.checks.verification.run_checks` calls it; :mod:`rotordrop.bearings`).

- ``hertz_ball_set``: each shipped bearing's two Hertz constants (inner and outer contact), and
  those of point contacts of curvature ratios Ry / Rx from 1.5 to 100, against an independent
  evaluation of the same elliptic-integral solution (the integrals by adaptive quadrature of
  their definitions, the eccentricity by bisection on them; no scipy.special), to 1e-6
  relative; against Hamrock and Brewe's curve fits (1983) within 3 % over 3 <= Ry / Rx <= 40
  (ball bearings' contacts: the shipped ones' are 14 to 34); and the largest ball load of a set with no clearance
  under a radial load F, Z Q_max / F, approaching Stribeck's 1 / ((1/pi) int cos^2.5) = 4.37
  as Z grows (within 0.1 % at Z = 200).
- ``ball_set_drop``: the paper's rotor on a ball set (``bearing_model = balls``; a 6205's
  geometry scaled to the 30 mm bore): at rest on it (no spin, the shaft and disk damped, RK4 at
  0.25 us so that its audit, of the little energy that flows, closes within 1e-6), the
  journal carries the rotor's weight and the ring sits displaced from the housing by the
  deflection the ball set's static solution gives (``bearing show``), to 1e-9, with and without
  a clearance; the first 30 ms of a drop with velocity damping, RK4 at 1 us against scipy's
  DOP853 at rtol 1e-10 on the engine's right-hand side, within 0.01 of the clearance and 0.5 %
  of the peak force (the tolerances of ``structure_reference``; the balls' contacts, stiffer and
  with the kink of <delta>^1.5 where a ball takes load, part the two more than the lumped
  ring's: 1.4e-3 c against the flywheel's 4e-5 c); and 0.2 s drops on both solvers whose audits close within 1e-6 (the check
  ``energy_balance`` reads them too).
- ``ball_pass_frequency``: the paper's rotor in steady rolling on the ball set (Pd = 0, no
  unbalance, no load torque, no drag on the ring, the shaft and the disk damped by 2000 N s/m
  so that the drop's transients die within 0.2 s; velocity damping at 40 N; RK4 at 1 us, 1.2 s):
  over the last 0.5 s the journal rolls (|slip| below v_eps) and the housing's displacement
  along the load (X), Hann-windowed, peaks at the ball-pass frequency Z theta_c' / (2 pi) of
  the mean ring speed, within one bin of the spectrum (2 Hz; the ring's speed, and with it that
  frequency, drifts by 1.7 % about its mean over the window).
- ``gap_watch``: the clearances watched without contact (each AMB's air gap, each ``[[gap]]``).
  The symmetric rigid rotor with a seal whose clearance it passes (z 0.25 m, 0.21 mm) and an
  impeller's eye it stays within (z 0, 0.5 mm), dropped with no control: on RK4 with every
  step recorded, the point's radius computed here from the recorded state (X + z a, Y + z b)
  passes the seal's clearance first at exactly the step the run flags (``first_rub_s``), its
  least clearance is the run's to 1e-12 m, and the eye and both air gaps are not flagged; the
  adaptive solver flags the seal within 0.2 ms of RK4 and nothing else.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.special import gamma as gamma_function

CURVATURE_RATIOS = (1.5, 3.0, 10.0, 20.0, 40.0, 60.0, 100.0)
# where the fits hold their stiffness within 3 %: their ellipticity 1.0339 (Ry/Rx)^0.636 drifts
# beyond (+3.9 % at 60, +6.3 % at 100; the elliptic integrals' fits stay within 0.3 %)
HAMROCK_BREWE_RANGE = (3.0, 40.0)
HAMROCK_BREWE_TOLERANCE = 0.03
INDEPENDENT_TOLERANCE = 1e-6
STRIBECK_BALLS = (6, 9, 12, 24, 50, 200)


def _elliptic_integrals(m: float) -> tuple[float, float]:
    """K(m) and E(m) from their definitions by adaptive quadrature."""
    k = quad(lambda t: 1.0 / math.sqrt(1.0 - m * math.sin(t) ** 2), 0.0, math.pi / 2,
             epsabs=0.0, epsrel=1e-13, limit=200)[0]
    e = quad(lambda t: math.sqrt(1.0 - m * math.sin(t) ** 2), 0.0, math.pi / 2,
             epsabs=0.0, epsrel=1e-13, limit=200)[0]
    return k, e


def independent_stiffness(rx: float, ry: float, e_star: float) -> float:
    """Hertz's load-approach constant (N/m^1.5) by quadrature and bisection (module
    docstring)."""
    target = ry / rx
    lo, hi = 1e-10, 1.0 - 1e-15
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        k, e = _elliptic_integrals(mid)
        if (e / (1.0 - mid) - k) / (k - e) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    m = 0.5 * (lo + hi)
    k, e = _elliptic_integrals(m)
    a = (3.0 * (k - e) * 2.0 * ry / (2.0 * math.pi * m * e_star)) ** (1.0 / 3.0)
    delta = 3.0 * k / (2.0 * math.pi * a * e_star)
    return delta ** -1.5


def stribeck_limit() -> float:
    """1 / ((1/pi) int_0^(pi/2) cos^2.5): the ratio Z Q_max / F of infinitely many balls."""
    integral = math.sqrt(math.pi) / 2.0 * gamma_function(1.75) / gamma_function(2.25)
    return math.pi / integral


def check_hertz_ball_set(Check):
    """The ball set's Hertz constants and load distribution (module docstring)."""
    from ..bearings.ballset import BallSet
    from ..bearings.catalogue import load_bearing, names
    from ..bearings.hertz import hamrock_brewe_stiffness, point_contact
    e_star = 2.08e11 / (2.0 * (1.0 - 0.3 ** 2))
    rows, worst_exact, worst_hb = [], 0.0, 0.0
    cases = [(f"Ry/Rx = {r:g}", 1e-3, r * 1e-3, e_star) for r in CURVATURE_RATIOS]
    for name in names():
        b, _ = load_bearing(name)
        for side, rx, ry in (("inner", 0.5 * b.Dw * (1 - b.gamma), b.fi * b.Dw / (2 * b.fi - 1)),
                             ("outer", 0.5 * b.Dw * (1 + b.gamma), b.fo * b.Dw / (2 * b.fo - 1))):
            cases.append((f"{name} {side}", rx, ry, b.e_star))
    for label, rx, ry, es in cases:
        ours = point_contact(rx, ry, es).stiffness
        other = independent_stiffness(rx, ry, es)
        fits = hamrock_brewe_stiffness(rx, ry, es)
        exact_error = abs(ours / other - 1.0)
        hb_error = fits / ours - 1.0
        worst_exact = max(worst_exact, exact_error)
        in_range = HAMROCK_BREWE_RANGE[0] <= ry / rx <= HAMROCK_BREWE_RANGE[1]
        if in_range:
            worst_hb = max(worst_hb, abs(hb_error))
        rows.append({"contact": label, "Ry_over_Rx": ry / rx, "K_N_per_m1.5": ours,
                     "independent_relative_error": exact_error,
                     "hamrock_brewe_relative_error": hb_error,
                     "in_hamrock_brewe_range": in_range})
    limit = stribeck_limit()
    stribeck = []
    for z in STRIBECK_BALLS:
        b = BallSet(Z=z, Dw=0.008, dm=0.008 * z / 2.5, Pd=0.0)
        q = b.under_load(1000.0)["max_ball_load_N"]
        stribeck.append({"Z": z, "Z_Qmax_over_F": z * q / 1000.0})
    last = stribeck[-1]["Z_Qmax_over_F"]
    approach = all(abs(a["Z_Qmax_over_F"] - limit) >= abs(b["Z_Qmax_over_F"] - limit) - 1e-9
                   for a, b in zip(stribeck, stribeck[1:]))
    stribeck_error = abs(last / limit - 1.0)
    passed = (worst_exact <= INDEPENDENT_TOLERANCE and worst_hb <= HAMROCK_BREWE_TOLERANCE
              and stribeck_error <= 1e-3 and approach)
    return Check("hertz_ball_set", "the ball set's Hertz constants (exact solution) and its "
                 "largest ball load (Stribeck)", worst_exact,
                 "largest relative error against an independent evaluation",
                 f"<= {INDEPENDENT_TOLERANCE:g}; Hamrock and Brewe's fits within "
                 f"{HAMROCK_BREWE_TOLERANCE:.0%} for Ry/Rx from {HAMROCK_BREWE_RANGE[0]:g} to "
                 f"{HAMROCK_BREWE_RANGE[1]:g}; Z Q_max / F -> {limit:.4f} (within 0.1 % at "
                 f"Z = {STRIBECK_BALLS[-1]})", bool(passed),
                 {"contacts": rows, "hamrock_brewe_worst": worst_hb, "stribeck": stribeck,
                  "stribeck_limit": limit, "stribeck_error_at_largest_Z": stribeck_error,
                  "approaches_monotonically": approach})


BALL_CLEARANCE = 1.2e-5  # m, Pd of the drops


def check_ball_set_drop(runner, Check):
    """The ball set in drops (module docstring)."""
    from .. import kernels as K
    from ..bearings.catalogue import similar
    from ..params import Params, ball_set
    # a 6205 made geometrically similar at the paper's 30 mm bore (the catalogue has no 30 mm set)
    balls = {"bearing_model": "balls", **similar("6205", 2.0 * Params().Rb)}
    rest, worst_rest = [], 0.0
    for pd in (0.0, BALL_CLEARANCE):
        p = Params().replace(**balls, Pd=pd, omega0=0.0, Cd=400.0, Cs=400.0)
        # at 0.25 us: a drop of 0.2 mm with no spin lets only 0.011 J flow, and at 1 us the
        # stiff contacts' integration error, 4e-8 J, is 3.6e-6 of it (the lumped ring's alike,
        # 5.7e-6), beyond the audit's 1e-6; at 0.25 us it is 2.6e-8
        r = runner.simulate(f"balls-at-rest-Pd-{pd * 1e6:g}um", params=p, control="none",
                            duration=0.5, dt=2.5e-7, record_every=400)
        weight = (p.Md + p.Ms) * p.g
        load = float(r["tdb.A.N"][-1])
        deflection = float(r["tdb.A.Xb"][-1] - r["tdb.A.Xh"][-1])
        expected = ball_set(p).under_load(weight)["deflection_m"]
        error = max(abs(load / weight - 1.0), abs(deflection / expected - 1.0))
        worst_rest = max(worst_rest, error)
        rest.append({"Pd_m": pd, "load_N": load, "weight_N": weight, "deflection_m": deflection,
                     "bearing_show_deflection_m": expected, "relative_error": error,
                     "engine": r.engine})
    p = Params().replace(**balls, Pd=BALL_CLEARANCE)
    r = runner.simulate("first-impacts-balls", params=p, control="velocity", force=40.0,
                        duration=0.03, record_every=1)
    ref = runner.structure_reference("first-impacts-balls-DOP853", "paper", params=p,
                                     control="velocity", force=40.0, duration=0.03)
    y = ref.sol(r.time)
    aux = ref.auxiliaries(y, r.time)
    st = ref.structure.tdb[0]
    x = st.rows[0] @ y[:ref.structure.n]
    yy = st.rows[1] @ y[:ref.structure.n]
    position = float(np.max(np.hypot(r["tdb.A.X"] - x, r["tdb.A.Y"] - yy)) / p.clearance)
    peak = float(r["tdb.A.N"].max())
    peak_error = abs(peak / float(aux[:, 0, K.A_N].max()) - 1.0)
    audits = {}
    for solver in ("rk4", "adaptive"):
        run = runner.simulate(f"balls-velocity-{solver}", params=p, control="velocity",
                              force=40.0, duration=0.2, record_every=100, solver=solver)
        audits[solver] = {"relative_residual": run.metrics["energy"]["relative_residual"],
                          "max_radial_force_N": run.metrics["max_radial_force_N"],
                          "mean_radial_force_N": run.metrics["mean_radial_force_N"]}
    worst_audit = max(abs(a["relative_residual"]) for a in audits.values())
    passed = (worst_rest <= 1e-9 and position < 0.01 and peak_error < 5e-3
              and worst_audit <= 1e-6 and all(row["engine"] == "structure" for row in rest))
    return Check("ball_set_drop", "the paper's rotor on a ball set: at rest as the static "
                 "solution says, RK4 against DOP853, the audit", worst_rest,
                 "largest relative error at rest (load, deflection)",
                 "<= 1e-9 at rest; RK4 within 0.01 c and its peak within 0.5 % of DOP853's; "
                 "audits within 1e-6", bool(passed),
                 {"at_rest": rest, "first_30ms": {"position_over_clearance": position,
                                                  "peak_N": peak, "peak_relative": peak_error},
                  "audits": audits})


ROLLING_DAMPING = 2000.0   # N s/m, Cd and Cs: the drop's transients die within 0.2 s
ROLLING_DURATION = 1.2     # s
ROLLING_WINDOW = 0.5       # s, the last of the run: the spectrum's


def rolling_params():
    """The paper's rotor rolling steadily on the ball set (``ball_pass_frequency``): Pd = 0,
    no unbalance, no load torque, no drag on the ring, the shaft and the disk damped."""
    from ..bearings.catalogue import similar
    from ..params import Params
    return Params().replace(bearing_model="balls", **similar("6205", 2.0 * Params().Rb), Pd=0.0,
                            ed=0.0, Td=0.0, Cb_psi=0.0, Cd=ROLLING_DAMPING, Cs=ROLLING_DAMPING)


def housing_spectrum(r, window_s: float = ROLLING_WINDOW) -> dict:
    """The housing's displacement along the load (X) over the last ``window_s`` of run ``r``
    (Hann window, its mean removed): frequencies (Hz) and amplitude, its peak, and the
    ball-pass frequency of the ring's mean speed there (and its least and largest)."""
    from ..params import ball_set
    t = r.time
    keep = t >= t[-1] - window_s
    x = r["tdb.A.Xh"][keep]
    rate = np.abs(r["tdb.A.psi_b_dot"][keep])
    step = float(t[1] - t[0])
    amplitude = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x))))
    frequency = np.fft.rfftfreq(len(x), step)
    peak = int(np.argmax(amplitude[1:])) + 1
    balls = ball_set(r.params)
    return {"frequency_hz": frequency, "amplitude": amplitude,
            "peak_hz": float(frequency[peak]), "bin_hz": float(frequency[1]),
            "ball_pass_hz": balls.ball_pass_frequency(float(rate.mean())),
            "ball_pass_range_hz": [balls.ball_pass_frequency(float(rate.min())),
                                   balls.ball_pass_frequency(float(rate.max()))],
            "ring_rate_rad_s": float(rate.mean()), "Z": int(balls.Z),
            "max_abs_slip_m_s": float(np.abs(r["tdb.A.slip"][keep]).max())}


def check_ball_pass_frequency(runner, Check):
    """The housing's spectrum in steady rolling on the ball set (module docstring)."""
    p = rolling_params()
    r = runner.simulate("balls-rolling", params=p, control="velocity", force=40.0,
                        duration=ROLLING_DURATION, record_every=20)
    s = housing_spectrum(r)
    tolerance = s["bin_hz"]
    error = abs(s["peak_hz"] - s["ball_pass_hz"])
    rolling = s["max_abs_slip_m_s"] < p.v_eps
    details = {k: v for k, v in s.items() if k not in ("frequency_hz", "amplitude")}
    return Check("ball_pass_frequency", "steady rolling on the ball set: the housing's spectrum "
                 "peaks at the ball-pass frequency Z theta_c' / (2 pi)", error,
                 "Hz (peak against the ball-pass frequency)",
                 f"<= {tolerance:.3g} Hz (one bin of the spectrum), rolling (|slip| < v_eps)", bool(error <= tolerance and rolling),
                 {**details, "tolerance_hz": tolerance, "window_s": ROLLING_WINDOW})


GAP_ROTOR_GAPS = ({"name": "seal", "z": 0.25, "clearance": 2.1e-4},
                  {"name": "impeller", "z": 0.0, "clearance": 5e-4})


def gap_rotor():
    """The symmetric rigid rotor with a seal it passes and an impeller's eye it does not
    (``gap_watch``; the tests use it too)."""
    from ..rotors.description import Rotor
    data = Rotor.load("rigid-symmetric").to_dict()
    data["gap"] = [dict(g) for g in GAP_ROTOR_GAPS]
    return Rotor.from_dict(data, name="rigid-symmetric-gaps")


def recorded_gap(r, z: float, clearance: float, centre=(0.0, 0.0)) -> dict:
    """A rigid rotor's watched clearance at ``z`` computed from the recorded rows of run
    ``r``: the least clearance (m) and the first recorded time the point passed it (s; None)."""
    radius = np.hypot(r["X"] + z * r["a"] - centre[0], r["Y"] + z * r["b"] - centre[1])
    past = np.flatnonzero(radius > clearance)
    return {"min_clearance_m": float(clearance - radius.max()),
            "first_rub_s": float(r.time[past[0]]) if len(past) else None}


def check_gap_watch(runner, Check):
    """The clearances watched without contact (module docstring)."""
    rotor = gap_rotor()
    r = runner.simulate("gaps-rk4", rotor=rotor, control="none", force=0.0, duration=0.03,
                        record_every=1)
    a = runner.simulate("gaps-adaptive", rotor=rotor, control="none", force=0.0,
                        duration=0.03, record_every=10, solver="adaptive")
    expected = {g["name"]: recorded_gap(r, g["z"], g["clearance"]) for g in GAP_ROTOR_GAPS}
    for name, entry in rotor.amb.items():
        expected[f"amb.{name}"] = recorded_gap(
            r, entry["z"], rotor.station_params("amb", name, r.params).amb_gap)
    got = r.metrics["gaps"]
    worst = max(abs(got[name]["min_clearance_m"] - e["min_clearance_m"])
                for name, e in expected.items())
    same_flags = all(got[name]["first_rub_s"] == e["first_rub_s"]
                     for name, e in expected.items())
    flagged = {name for name, g in got.items() if g["first_rub_s"] is not None}
    flagged_adaptive = {name for name, g in a.metrics["gaps"].items()
                        if g["first_rub_s"] is not None}
    seal_rk4 = got["seal"]["first_rub_s"]
    seal_adaptive = a.metrics["gaps"]["seal"]["first_rub_s"]
    warned = [w for w in r.metrics["warnings"] if w.startswith("seal:")]
    passed = (same_flags and worst <= 1e-12 and flagged == {"seal"}
              and flagged_adaptive == {"seal"} and len(warned) == 1
              and abs(seal_adaptive - seal_rk4) <= 2e-4)
    return Check("gap_watch", "the clearances watched without contact: a seal passed is "
                 "flagged at its step, an impeller's eye and the air gaps within are not",
                 worst, "m (largest difference of least clearance from the recorded state)",
                 "<= 1e-12 m; the first passing at the recorded step; only the seal flagged, "
                 "on both solvers (adaptive within 0.2 ms)", bool(passed),
                 {"rk4": got, "from_recording": expected, "adaptive": a.metrics["gaps"],
                  "warnings": r.metrics["warnings"]})
