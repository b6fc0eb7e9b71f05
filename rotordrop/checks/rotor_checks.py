"""Verification of the structure engine and the rotors beyond one plane (part of
``nox -s verify``; :func:`rotordrop.checks.verification.run_checks` calls these).

- ``structure_paper``: the engine given the paper's rotor against the plain transcription of
  the paper's equations (``verification/plain_transcription.py``, written from docs/model.md
  and sharing no code with the kernels), both RK4 at 1 us: the first 30 ms of the three paper
  cases within 1e-9 of the clearance, and over their 5 s the mean contact force (the impulse
  over the duration) within 0.5 % (where the bouncing's chaos amplifies rounding, one run is
  one sample: the mean, not the peak; where one run of each parts, the means of eight runs of
  each, psi0 moved by 1e-6 rad a run, decide).
- ``rigid_symmetric``: the symmetric rigid rotor never tilts (|(a, b)| <= 1e-12 rad) and its
  two stations' metrics are equal.
- ``free_nutation``: the rigid flywheel, free (no gravity, no contact, no control) with a small
  initial tilt rate, nutates forward at Jp W / Jt.
- ``modes_closed_form``: ``rotordrop modes`` for the symmetric rigid rotor levitated by pd
  (ideal actuator, pd_D = 0) against MODEL's closed forms over 0-2000 rad/s: cylindrical
  sqrt(2 P / M), conical (Jp W +- sqrt((Jp W)^2 + 4 Jt k_t)) / (2 Jt), k_t = P (z_A^2 + z_B^2).
- ``modes_identified``: a levitated flywheel run (magnetic actuator, no unbalance, a 2 um
  offset): the matrix pencil's slowest modes against ``rotordrop modes`` with damping.
- ``structure_reference``: the flywheel's first 30 ms with velocity damping, RK4 at 1 us
  against scipy's DOP853 at rtol 1e-10 on the engine's right-hand side.
"""

from __future__ import annotations

import math

import numpy as np

CASES = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
CHAOS_MEAN_TOLERANCE = 5e-3  # relative, the 5 s mean force (chaos parts the peaks)
MEAN_REPEATS = 8  # runs of each whose means decide, where one run of each parts
METRICS = ("max_radial_force_N", "mean_radial_force_N", "backward_whirl_s", "response_form",
           "sustained_backward_whirl", "bouncing_stops_s")


def _relative(a, b) -> float:
    return abs(b - a) / abs(a) if a else abs(b)


def _plain_transcription():
    """``verification/plain_transcription.py``: ``verification/run.py`` runs the checks with
    its own folder on the path."""
    import importlib
    return importlib.import_module("plain_transcription")


def check_structure_paper(runner, Check, paper_runs: dict | None = None,
                          duration: float = 5.0):
    """The engine on the paper's rotor against the plain transcription (module docstring);
    ``paper_runs`` the engine's 5 s metrics by control (RK4, 1 us), when the caller has them."""
    plain = _plain_transcription()
    details = {"first_30ms": {}, "full_runs": {}}
    worst_position = 0.0
    ok = True
    xs, ys = 1 + plain.STATE_NAMES.index("Xs"), 1 + plain.STATE_NAMES.index("Ys")
    for control, force in CASES:
        theirs = plain.run(control, force, 0.03, 1e-6, 1).rows
        ours = runner.simulate(f"first-impacts-{control}-engine", control=control, force=force,
                               duration=0.03, record_every=1)
        apart = np.hypot(ours["Xs"] - theirs[:, xs], ours["Ys"] - theirs[:, ys])
        position = float(np.max(apart) / ours.params.clearance)
        worst_position = max(worst_position, position)
        details["first_30ms"][control] = {
            "journal_difference_over_clearance": position,
            "first_peak_transcription_N": float(theirs[:, -1].max()),
            "first_peak_engine_N": ours.metrics["max_radial_force_N"]}
        ok &= position <= 1e-9
    for control, force in CASES:
        theirs = plain.run(control, force, duration, 1e-6, 1000)
        m = (paper_runs or {}).get(control)  # the engine's 5 s metrics, when run
        if m is None:
            m = runner.simulate(f"paper-{control}", control=control, force=force,
                                duration=duration, record_every=10).metrics
        means = {"transcription": [theirs.mean_N], "engine": [m["mean_radial_force_N"]]}
        difference = _relative(theirs.mean_N, m["mean_radial_force_N"])
        if difference > CHAOS_MEAN_TOLERANCE:
            # one chaotic run is one sample (the whirl case's means spread by 0.2 %): the mean
            # of MEAN_REPEATS runs each, psi0 moved by 1e-6 rad a run, decides
            from ..params import Params
            for k in range(1, MEAN_REPEATS):
                p = Params(psi0=k * 1e-6)
                means["transcription"].append(plain.run(control, force, duration, 1e-6,
                                                        100_000, params=p).mean_N)
                means["engine"].append(runner.simulate(
                    f"paper-{control}-psi0-{k}e-6", params=p, control=control, force=force,
                    duration=duration, record_every=1000).metrics["mean_radial_force_N"])
            difference = _relative(float(np.mean(means["transcription"])),
                                   float(np.mean(means["engine"])))
        ok &= difference <= CHAOS_MEAN_TOLERANCE
        details["full_runs"][control] = {
            "mean_radial_force_N": means,
            "relative_difference_of_the_mean": difference,
            "max_N_of_the_rows_every_ms": {"transcription": float(theirs.rows[:, -1].max())},
            "engine": {k: m[k] for k in METRICS},
            "wall_s_transcription": theirs.wall_s, "wall_s_engine": m["wall_s"]}
    return Check("structure_paper", "the engine given the paper's rotor against the plain "
                 "transcription of the paper's equations", worst_position,
                 "fraction of clearance (first 30 ms)", "first 30 ms within 1e-9 c; the 5 s "
                 "mean contact force within 0.5 %", bool(ok), details)


def check_rigid_symmetric(runner, Check, duration: float = 1.0):
    """The symmetric rigid rotor never tilts and both its stations see the same forces."""
    r = runner.simulate("rigid-symmetric-none", rotor="rigid-symmetric", control="none",
                        force=0.0, duration=duration, record_every=100)
    m = r.metrics
    a, b = m["stations"]["A"], m["stations"]["B"]
    diffs = {k: _relative(a[k], b[k]) for k in ("max_radial_force_N", "mean_radial_force_N",
                                                "backward_whirl_revolutions")}
    equal_forms = a["response_form"] == b["response_form"]
    tilt = m["max_tilt_rad"]
    passed = tilt <= 1e-12 and max(diffs.values()) <= 1e-12 and equal_forms
    return Check("rigid_symmetric", "the symmetric rigid rotor's drop (no control): no tilt, "
                 "the same forces at both stations", tilt, "rad (largest tilt)",
                 "tilt <= 1e-12 rad; stations' forces equal to 1e-12; same form", bool(passed),
                 {"stations": {k: {x: v[x] for x in ("max_radial_force_N",
                                                      "mean_radial_force_N",
                                                      "backward_whirl_revolutions",
                                                      "response_form")}
                               for k, v in m["stations"].items()},
                  "relative_differences": diffs, "response_form": m["response_form"],
                  "backward_whirl_s": m["backward_whirl_s"]})


def nutation(duration: float = 0.03, rate: float = 1e-3) -> dict:
    """The free flywheel (g = 0, Td = 0, no spin damping, no control) started with a tilt rate
    ``rate`` (rad/s) about X: the frequency and direction of its tilt's rotation, against
    Jp W / Jt. Driven through the engine's RK4 kernel with the initial state set by hand."""
    from .. import kernels as K
    from ..drivers import StructureDriver
    from ..run_plan import plan
    rotor_changes = {"rotor.Td": 0.0, "rotor.Cd_psi": 0.0, "rotor.unbalance_scale": 0.0}
    run = plan({"g": 0.0, **rotor_changes}, "none", 0.0, duration, 1e-6, 1, rotor="flywheel")
    driver = StructureDriver(run, 0.0, 1000)
    y = driver.y0.copy()
    lay = driver.lay
    y[lay.npos + 2] = rate  # a' : the axis starts to swing in the XZ plane
    from ..compiled import compile_kernels
    compile_kernels(pattern=driver.pattern)
    status, done = driver.rk4(y, 0, run.steps)
    rec = driver.records[:done]
    t = rec[:, 0]
    # the tilt rate (a', b') of the free gyroscopic rotor turns at the nutation frequency:
    # u' = u'(0) exp(i Jp W t / Jt) with u = a + i b (the tilt itself circles an offset)
    u = rec[:, 1 + lay.npos + 2] + 1j * rec[:, 1 + lay.npos + 3]
    omega = float(np.polyfit(t, np.unwrap(np.angle(u)), 1)[0])
    s = run.structure
    w = float(s.omega0)
    jp, jt = s.G[2, 3], s.M[2, 2]
    expected = jp * w / jt
    contact = float(max(driver.mt[:, K.M_MAXN].max(), 0.0))
    return {"measured_rad_s": omega, "expected_rad_s": expected, "status": int(status),
            "contact_N": contact, "spin_rad_s": w, "forward": omega > 0,
            "relative_error": abs(omega / expected - 1)}


def check_free_nutation(Check):
    n = nutation()
    passed = n["forward"] and n["relative_error"] < 1e-3 and n["contact_N"] == 0.0
    return Check("free_nutation", "the free rigid flywheel nutates forward at Jp W / Jt",
                 n["relative_error"], "relative error of the nutation frequency",
                 "< 1e-3, forward (the tilt turns from X towards Y), no contact", bool(passed), n)


def modes_closed_form(speeds=None) -> dict:
    """``rotordrop modes`` for the pd-levitated symmetric rigid rotor (ideal actuator,
    pd_D = 0) against the closed forms, at each speed; returns the worst relative error."""
    from ..closed_loop import modes
    speeds = list(np.linspace(0.0, 2000.0, 21)) if speeds is None else list(speeds)
    result = modes("rigid-symmetric", speeds, {"pd_D": 0.0, "actuator": "ideal"})
    from ..rotors import Rotor
    rotor = Rotor.load("rigid-symmetric")
    mass, jp, jt = (rotor.values[k] for k in ("M", "Jp", "Jt"))
    from ..params import Params
    gain = Params().pd_P
    z = [entry["z"] for entry in rotor.amb.values()]
    k_t = gain * sum(v * v for v in z)
    worst, rows = 0.0, []
    for w in speeds:
        found = sorted((r for r in result["rows"] if r["speed_rad_s"] == w),
                       key=lambda r: r["frequency_hz"])
        root = math.sqrt((jp * w) ** 2 + 4 * jt * k_t)
        cyl = math.sqrt(2 * gain / mass) / (2 * math.pi)
        expected = {("cylindrical", "forward"): cyl, ("cylindrical", "backward"): cyl,
                    ("conical", "forward"): (jp * w + root) / (2 * jt) / (2 * math.pi),
                    ("conical", "backward"): (-jp * w + root) / (2 * jt) / (2 * math.pi)}
        for r in found:
            key = (r["kind"], r["whirl"])
            e = abs(r["frequency_hz"] / expected[key] - 1) if key in expected else math.inf
            worst = max(worst, e)
            rows.append({"speed_rad_s": w, "kind": r["kind"], "whirl": r["whirl"],
                         "frequency_hz": r["frequency_hz"], "closed_form_hz": expected.get(key),
                         "relative_error": e})
        if len(found) != 4:
            worst = math.inf
    return {"worst_relative_error": worst, "rows": rows, "k_t_N_m_per_rad": k_t}


def check_modes_closed_form(Check):
    m = modes_closed_form()
    return Check("modes_closed_form", "rotordrop modes: the pd-levitated symmetric rigid rotor "
                 "against the closed forms (0-2000 rad/s)", m["worst_relative_error"],
                 "largest relative frequency error", "< 1e-3 (0.1 %), four modes at each speed",
                 m["worst_relative_error"] < 1e-3,
                 {"k_t_N_m_per_rad": m["k_t_N_m_per_rad"], "rows": m["rows"][::4]})


def check_modes_identified(runner, Check, duration: float = 0.3):
    """A levitated flywheel run against the closed loop's modes at its speed (magnetic
    actuator, with the current loop and the operating currents' stiffness)."""
    from ..actuator import pencil_modes
    from ..closed_loop import modes_at
    from ..rotors.structure import build
    from ..run_plan import resolve
    changes = {"actuator": "magnetic", "y0": 2e-6, "rotor.Td": 0.0, "rotor.Cd_psi": 0.0,
               "rotor.unbalance_scale": 0.0}
    r = runner.simulate("flywheel-levitated", rotor="flywheel", params=changes, control="pd",
                        duration=duration, record_every=50)
    p, rotor = resolve(changes, "flywheel")
    predicted = modes_at(build(rotor, p), rotor.value("omega0", p))
    signals = np.vstack([r[f"tdb.{name}.{axis}"] - r[f"tdb.{name}.{axis}"][-1]
                         for name in ("A", "B") for axis in ("X", "Y")])
    found = pencil_modes(r.time, signals, order=2 * len(predicted) + 4)
    details, errors = [], []
    # the slowest oscillating modes (damping ratio below 0.7: a nearly critical root leaves
    # no oscillation to identify), which the offset excites best
    for mode in [m for m in predicted if m.damping_ratio < 0.7][:3]:
        match = min(found, key=lambda f: abs(f.damped_frequency_hz - mode.frequency_hz))
        ef = abs(match.damped_frequency_hz / mode.frequency_hz - 1)
        ez = abs(match.damping_ratio - mode.damping_ratio)
        errors.append(max(ef, ez))
        details.append({"predicted_hz": mode.frequency_hz, "identified_hz":
                        match.damped_frequency_hz, "predicted_damping": mode.damping_ratio,
                        "identified_damping": match.damping_ratio, "whirl": mode.whirl,
                        "kind": mode.kind})
    worst = max(errors)
    contact = r.metrics["max_radial_force_N"] > 0
    return Check("modes_identified", "a levitated flywheel run (magnetic AMBs) against rotordrop "
                 "modes at its speed", worst,
                 "largest relative frequency error or damping-ratio difference",
                 "< 5 %; no contact", bool(worst < 0.05 and not contact),
                 {"modes": details, "contact": contact,
                  "method": f"matrix pencil on both stations' X and Y, {duration:g} s"})


def check_structure_reference(runner, Check, duration: float = 0.03):
    """RK4 at 1 us against DOP853 at rtol 1e-10 on the engine's right-hand side (flywheel,
    velocity damping, the first impacts at both stations)."""
    from .. import kernels as K
    r = runner.simulate("first-impacts-flywheel", rotor="flywheel", control="velocity",
                        force=40.0, duration=duration, record_every=1)
    ref = runner.structure_reference("first-impacts-flywheel-DOP853", "flywheel",
                                     control="velocity", force=40.0, duration=duration)
    y = ref.sol(r.time)
    aux = ref.auxiliaries(y, r.time)
    details, worst, peaks = {}, 0.0, []
    for i, st in enumerate(ref.structure.tdb):
        x = st.rows[0] @ y[:ref.structure.n]
        yy = st.rows[1] @ y[:ref.structure.n]
        position = float(np.max(np.hypot(r[f"tdb.{st.name}.X"] - x, r[f"tdb.{st.name}.Y"] - yy))
                         / st.params.clearance)
        peak_rk4 = float(r[f"tdb.{st.name}.N"].max())
        peak_ref = float(aux[:, i, K.A_N].max())
        peak = 100 * abs(peak_rk4 / peak_ref - 1) if peak_ref > 0 else 0.0
        worst = max(worst, position)
        peaks.append(peak)
        details[st.name] = {"position_over_clearance": position, "peak_rk4_N": peak_rk4,
                            "peak_dop853_N": peak_ref, "peak_difference_percent": peak}
    passed = ref.status == 0 and worst < 0.01 and max(peaks) < 0.5
    return Check("structure_reference", f"flywheel, first {duration * 1e3:g} ms: RK4 1 us "
                 "against DOP853 rtol 1e-10 on the engine's right-hand side", worst,
                 "fraction of clearance", "position < 0.01 c and peak force within 0.5 % at "
                 "each station", bool(passed),
                 {**details, "dop853_steps": int(ref.t.size - 1), "dop853_status": ref.message})
