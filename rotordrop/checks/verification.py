"""Verification: named checks of the RK4 solver against scipy's adaptive solvers and physics,
and of the adaptive solver against RK4.

Each check has an id, a measured figure, a stated tolerance and a verdict. :func:`run_checks`
runs them all (or, with ``quick=True``, the fast subset that the mutation test uses) and
returns the object written to ``verification/results.json``:

``order_of_accuracy``
    RK4 on a smooth stretch (spinning, unbalanced, falling, no contact: the first 3 ms) at
    8, 4, 2 and 1 us against DOP853 at rtol 1e-13; the slope of log error against log step.
``energy_order``
    The energy-balance residual on a smooth stretch with energy in motion (no gravity, 100 rad/s,
    a large unbalance, 24 ms, no contact) at 64, 32, 16, 8 and 4 us: its slope over the steps
    whose residual stands above four times the rounding floor (16 eps times the energy in the
    system).
``first_impacts_<case>``
    The first 30 ms of each paper case, RK4 at 1 us against DOP853 at rtol 1e-10 sampled at the
    same instants: largest journal-position difference as a fraction of the clearance, and the
    first impact's peak force difference in per cent.
``full_run_<case>``
    The 5 s metrics at dt = 1 us, 0.5 us and with LSODA. The drop is chaotic after the first
    impacts, so the trajectories part; the statistics are compared, each with its own tolerance.
``v_eps_<case>``
    The metrics with the friction regularisation speed halved and doubled.
``amb_linearisation``
    Eq. 14 of the magnetic actuator against its linearisation: k_i and k_s from central
    differences of the kernel's force at the centre against F_sat / i0 and F_sat / s0, the
    force odd in (x, i) together, each magnet capped at F_sat.
``closed_loop_modes``
    The levitated rotor (pd, magnetic actuator, ed = 0, 2 um offset in Y): mean Xs within 1 um,
    and the slowest mode of each axis, identified from the run by the matrix pencil, against
    the eigenvalues of the independently linearised closed loop (:mod:`rotordrop.actuator`).
``recontrol_reference``
    An outage, velocity damping and pd through the magnets: RK4 at 1 us against DOP853 (which
    restarts at the outage's end and at the switch), and a 1 s re-levitation whose energy
    audit joins ``energy_balance``.
``adaptive_order``, ``adaptive_paper_cases``, ``adaptive_contact_events``, ``adaptive_stick``,
``adaptive_force_sweep``, ``adaptive_discrepancy``, ``adaptive_regime_map``,
``adaptive_recontrol_maps``, ``solver_probability``
    The adaptive solver (:mod:`rotordrop.checks.adaptive_checks`): its order at fixed steps,
    the paper cases, the force sweep, the discrepancy study, the regime and recontrol maps
    against RK4, its contact landings, its stick treatment, and the probability of backward
    whirl over random phases against RK4 at 0.5 us (no step of it beyond the friction's
    stability).
``structure_paper``, ``rigid_symmetric``, ``free_nutation``, ``modes_closed_form``,
``modes_identified``, ``structure_reference``
    The engine and the rotors beyond one plane (:mod:`rotordrop.checks.rotor_checks`): the
    engine given the paper's rotor against the plain transcription, the symmetric rigid rotor's
    symmetry, free nutation, the closed-loop modes against closed forms and a run, the engine's
    RK4 against DOP853.
``ross_modes``, ``ross_campbell``, ``ross_static``, ``ross_unbalance``, ``flexible_full``,
``flexible_stiff``
    A flexible rotor converted from ROSS (:mod:`rotordrop.checks.ross_checks`; needs the extra
    rotordrop[ross]): its modes, Campbell diagram, static deflection and unbalance response
    against ROSS's own, the reduced model against the unreduced one, and the stiffened shaft
    against the rigid rotor.
``heat_conservation``, ``thermal_closed_forms``, ``heat_over_every_step``, ``thermal_growth``
    The touch-down bearing's heat and life (:mod:`rotordrop.checks.heat_checks`): the heat into
    each thermal network against the friction the audit books, the network and the flash
    temperature against closed forms (the per-step flash rise too), the heat figures against
    the recording's interval, the growth's feedback against no feedback.
``sensitivity_ishigami``
    The global sensitivity pipeline (:mod:`rotordrop.checks.sensitivity_checks`): the Ishigami
    function's analytic Sobol' indices within the estimates' intervals, a dummy factor's
    exactly zero, the same seed giving the same file.
``hertz_ball_set``
    The touch-down bearing as a ball set (:mod:`rotordrop.checks.bearing_checks`): the exact
    Hertz constants against an independent evaluation and Hamrock and Brewe's fits, the largest
    ball load against Stribeck's 4.37 as the balls grow in number.
``ball_set_drop``
    The paper's rotor on a ball set: at rest as the static solution says, RK4 against DOP853 on
    the engine's right-hand side, the audit.
``ball_pass_frequency``
    Steady rolling on the ball set: the housing's spectrum peaks at the ball-pass frequency.
``axial_landing``
    The axial direction (:mod:`rotordrop.checks.axial_checks`): a vertical rotor's first axial
    contact at sqrt(2 c_axial / g), its face carrying M g, a frictionless face leaving the spin
    alone, a thrust load carried by a horizontal rotor's face.
``axial_reference``
    The vertical flywheel's landing, RK4 against DOP853 on the engine's right-hand side.
``gap_watch``
    The clearances watched without contact (an AMB's air gap, a ``[[gap]]``): a seal passed
    is flagged at exactly the step the recorded state passes it; those within are not.
``energy_balance``
    The energy audit of every run, RK4 and adaptive, any rotor: |residual| / energy that
    flowed.

The statistical tests of these checks (McNemar's and Fisher's exact tests of the solvers in
distribution) form one family, judged together by Holm's correction at a family-wise 1 %
(:mod:`rotordrop.checks.budget`); ``results.json`` carries the table as ``error_budget``.
"""

from __future__ import annotations

import datetime
import math
import os
import platform
import subprocess
import time
from functools import partial
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .._version import __version__
from . import adaptive_checks as A
from .budget import apply_budget
from . import rotor_checks as R
from .. import kernels as K
from ..stations import amb
from ..params import Params
from ..reference import solve_reference
from ..simulation import simulate

CASES = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
SMOOTH_STRETCH_S = 3e-3
ORDER_STEPS = (8e-6, 4e-6, 2e-6, 1e-6)


@dataclass
class Check:
    """One verification check: what was measured, against what, and the verdict."""

    id: str
    name: str
    figure: float
    unit: str
    tolerance: str
    passed: bool
    details: dict = field(default_factory=dict)


def _slope(steps, errors) -> float:
    x = np.log(np.asarray(steps))
    y = np.log(np.asarray(errors))
    return float(np.polyfit(x, y, 1)[0])


class Runner:
    """Runs simulations for the checks, writes an .rrd for each, and keeps their audits."""

    def __init__(self, rrd_dir: Path | None):
        self.rrd_dir = rrd_dir
        self.audits: list[dict] = []
        self.references: list[dict] = []

    def simulate(self, name, **kwargs):
        rrd = False if self.rrd_dir is None else self.rrd_dir / f"{name}.rrd"
        result = simulate(name=name, rrd=rrd, **kwargs)
        energy = result.metrics["energy"]
        self.audits.append({"run": name, "solver": result.metrics["solver"],
                            "dt_s": result.dt, "duration_s": result.duration,
                            "relative_residual": energy["relative_residual"],
                            "residual_J": energy["residual_J"], "flow_J": energy["flow_J"],
                            # a warning of the integration (friction chatter, thermal
                            # blocks): not a clearance passed or the rotor's loading
                            "warned": result.metrics["integration_warned"],
                            "rrd": result.rrd_path})
        return result

    def reference(self, name, *args, **kwargs):
        """:func:`solve_reference` with the same arguments, recorded to ``NAME.rrd`` too."""
        ref = solve_reference(*args, **kwargs)
        rrd = None
        if self.rrd_dir is not None and ref.t.size > 1:
            from ..reference import record_reference
            rrd = str(record_reference(ref, self.rrd_dir / f"{name}.rrd", name))
        self.references.append({"run": name, "method": ref.method, "rtol": ref.rtol,
                                "atol": ref.atol, "steps": int(ref.t.size - 1),
                                "nfev": ref.nfev, "wall_s": ref.wall_s,
                                "status": ref.message, "rrd": rrd})
        return ref

    def structure_reference(self, name, rotor, **kwargs):
        """:func:`solve_reference` of ``rotor``, listed with the references (not recorded)."""
        ref = solve_reference(rotor=rotor, **kwargs)
        self.references.append({"run": name, "method": ref.method, "rtol": ref.rtol,
                                "atol": ref.atol, "steps": int(ref.t.size - 1),
                                "nfev": ref.nfev, "wall_s": ref.wall_s,
                                "status": ref.message, "rrd": None})
        return ref


def _job_in_worker(indexed: tuple, rrd_dir) -> tuple:
    """One job of :func:`side_by_side` in a worker process, ``indexed`` = (its place, the
    job), on a Runner of its own: its place, its result, its wall time (s), its audits and its
    references."""
    place, job = indexed
    own = Runner(rrd_dir)
    start = time.perf_counter()
    result = job(own)
    return place, result, time.perf_counter() - start, own.audits, own.references


def side_by_side(runner: Runner, jobs: list, workers=None) -> list[tuple]:
    """Run the checks ``jobs`` (each a module's function of a :class:`Runner`, with its other
    arguments bound by :func:`functools.partial`; it must return what can be pickled, so
    metrics rather than whole runs) at once on ``workers`` local processes (every core when
    None; one after the other in this process with ``workers=1``), the sweeps' executor: a
    check of single drops then shares the cores as a sweep does. Each job runs on a Runner of
    its own, whose audits and references then join ``runner``'s in the order of ``jobs``, so
    that results.json does not depend on which finished first. Returns each job's result and
    its wall time (s), in that order."""
    from ..studies.sweeps import CaseExecutor
    done = [None] * len(jobs)
    with CaseExecutor(max(1, min(len(jobs), workers or os.cpu_count() or 1))) as executor:
        for place, *outcome in executor.map(list(enumerate(jobs)), runner.rrd_dir,
                                             fn=_job_in_worker):
            done[place] = outcome
    for _, _, audits, references in done:
        runner.audits += audits
        runner.references += references
    return [(result, wall_s) for result, wall_s, _, _ in done]


def _full_run_metrics(runner: Runner, control: str, force: float) -> tuple:
    """:func:`check_full_run` with the metrics of its two RK4 runs, not the runs themselves."""
    check, runs = check_full_run(runner, control, force)
    return check, {k: r.metrics for k, r in runs.items()}


def check_order(runner: Runner) -> Check:
    """RK4's order of accuracy on a smooth stretch (the first 3 ms of the uncontrolled drop)."""
    p = Params()
    ref = runner.reference("order-DOP853", p, "none", 0.0, SMOOTH_STRETCH_S, method="DOP853",
                           rtol=1e-13, atol=1e-20, dense_output=False)
    x_ref, y_ref = ref.state("Xs")[-1], ref.state("Ys")[-1]
    c = p.clearance
    errors = []
    for dt in ORDER_STEPS:
        r = runner.simulate(f"order-dt{dt * 1e6:g}us", params=p, control="none",
                            duration=SMOOTH_STRETCH_S, dt=dt, record_every=1)
        errors.append(math.hypot(r["Xs"][-1] - x_ref, r["Ys"][-1] - y_ref) / c)
    slope = _slope(ORDER_STEPS, errors)
    return Check("order_of_accuracy", "RK4 order of accuracy (smooth stretch, no contact)",
                 slope, "", "4 +/- 0.3", abs(slope - 4.0) <= 0.3,
                 {"dt_s": list(ORDER_STEPS), "journal_error_over_clearance": errors,
                  "reference": "DOP853 rtol 1e-13", "stretch_s": SMOOTH_STRETCH_S})


ENERGY_STEPS = (64e-6, 32e-6, 16e-6, 8e-6, 4e-6)


def check_energy_order(runner: Runner) -> Check:
    """The energy residual shrinks at least as dt^4 until it reaches the rounding floor."""
    p = Params(g=0.0, ed=1e-4, omega0=100.0)
    duration = 0.024
    residuals, floors = [], []
    for dt in ENERGY_STEPS:
        r = runner.simulate(f"energy-order-dt{dt * 1e6:g}us", params=p, control="none",
                            duration=duration, dt=dt, record_every=100)
        energy = r.metrics["energy"]
        residuals.append(abs(energy["residual_J"]))
        scale = sum(abs(v) for v in energy["initial_J"].values()) + energy["flow_J"]
        floors.append(16 * np.finfo(float).eps * scale)
    above = [i for i, (res, floor) in enumerate(zip(residuals, floors)) if res > 4 * floor]
    slope = (_slope([ENERGY_STEPS[i] for i in above], [residuals[i] for i in above])
             if len(above) >= 2 else math.nan)
    return Check("energy_order", "energy-balance residual shrinks as dt^4 (smooth stretch)",
                 slope, "", ">= 4 - 0.5 over the steps above the rounding floor",
                 slope >= 3.5 and len(above) >= 2,
                 {"dt_s": list(ENERGY_STEPS), "residual_J": residuals,
                  "rounding_floor_J": floors, "fitted_steps_s": [ENERGY_STEPS[i] for i in above],
                  "stretch": "g = 0, omega0 = 100 rad/s, ed = 1e-4 m, 24 ms, no contact"})


def check_first_impacts(runner: Runner, control: str, force: float,
                        duration: float = 0.03) -> Check:
    """RK4 at 1 us against DOP853 at rtol 1e-10 through the first impacts."""
    p = Params()
    r = runner.simulate(f"first-impacts-{control}", params=p, control=control, force=force,
                        duration=duration, dt=1e-6, record_every=1)
    # atol 1e-14: at 1e-16 DOP853 stalls at the contact onset, where N jumps by Cc delta_dot
    ref = runner.reference(f"first-impacts-{control}-DOP853", p, control, force, duration,
                           method="DOP853", rtol=1e-10, atol=1e-14, dense_output=True,
                           events=True)
    if ref.status != 0:
        return Check(f"first_impacts_{control}", f"first {duration * 1e3:g} ms of '{control}'",
                     math.nan, "fraction of clearance", "DOP853 must finish", False,
                     {"dop853_message": ref.message})
    t = r.time
    y_ref = ref.sol(t)
    c = p.clearance
    position = np.hypot(r["Xs"] - ref.state("Xs", y_ref), r["Ys"] - ref.state("Ys", y_ref)) / c
    n_ref = ref.radial_force(y_ref, t)
    n_rk4 = r["N"]
    first = r.impacts[0] if len(r.impacts) else None
    if first is None:
        peak_diff = math.nan
    else:
        window = (t >= first[K.IMP_T_ONSET]) & (t <= first[K.IMP_T_END])
        peak_rk4 = n_rk4[window].max()
        peak_ref = n_ref[window].max()
        peak_diff = 100.0 * abs(peak_rk4 - peak_ref) / peak_ref
    worst = float(position.max())
    passed = worst < 0.01 and peak_diff < 0.5
    return Check(f"first_impacts_{control}",
                 f"first {duration * 1e3:g} ms of '{control}': RK4 1 us against DOP853 "
                 "rtol 1e-10", worst, "fraction of clearance",
                 "position < 0.01 c and first peak force within 0.5 %", passed,
                 {"first_peak_force_difference_percent": peak_diff,
                  "first_peak_force_rk4_N": float(peak_rk4) if first is not None else None,
                  "first_peak_force_dop853_N": float(peak_ref) if first is not None else None,
                  "dop853_contact_onsets_s": ref.contact_onsets[:5].tolist(),
                  "rk4_first_contact_s": r.metrics["first_contact_s"],
                  "dop853_steps": int(ref.t.size - 1), "dop853_wall_s": ref.wall_s,
                  "rk4_wall_s": r.metrics["wall_s"]})


# the full-run tolerances: robust statistics tight, sensitive ones loose
FULL_RUN_TOLERANCES = {
    "mean_radial_force_N": ("relative", 0.03),
    "max_radial_force_N": ("relative", 0.25),
    "backward_whirl_s": ("absolute", 0.5),
    "response_form": ("equal", None),
    "sustained_backward_whirl": ("equal", None),
}


def _compare(metric, base, other):
    kind, tol = FULL_RUN_TOLERANCES[metric]
    if kind == "equal":
        return base == other, 0.0
    if kind == "relative":
        diff = abs(other - base) / abs(base) if base else abs(other)
        return diff <= tol, diff
    diff = abs(other - base)
    return diff <= tol, diff


def _metric_row(metrics) -> dict:
    return {k: metrics[k] for k in FULL_RUN_TOLERANCES} | {
        "backward_whirl_revolutions": metrics["backward_whirl_revolutions"],
        "bouncing_stops_s": metrics["bouncing_stops_s"]}


def check_full_run(runner: Runner, control: str, force: float, duration: float = 5.0,
                   lsoda: bool = True) -> tuple[Check, dict]:
    """The 5 s metrics at 1 us, 0.5 us and with LSODA."""
    rows = {}
    base = runner.simulate(f"paper-{control}", control=control, force=force,
                           duration=duration, dt=1e-6, record_every=10)
    rows["RK4 1 us"] = _metric_row(base.metrics)
    half = runner.simulate(f"paper-{control}-dt0.5us", control=control, force=force,
                           duration=duration, dt=5e-7, record_every=20)
    rows["RK4 0.5 us"] = _metric_row(half.metrics)
    if lsoda:
        ref = runner.reference(f"paper-{control}-LSODA", None, control, force, duration,
                               method="LSODA", rtol=1e-6, atol=1e-12, dense_output=False)
        n = ref.radial_force()
        rows["LSODA rtol 1e-6"] = {"mean_radial_force_N": ref.mean_radial_force_N,
                                   "max_radial_force_N": float(n.max()),
                                   "wall_s": ref.wall_s, "steps": int(ref.t.size - 1)}
    verdicts, diffs = {}, {}
    for label, row in rows.items():
        if label == "RK4 1 us":
            continue
        for metric in FULL_RUN_TOLERANCES:
            if metric in row:
                ok, diff = _compare(metric, rows["RK4 1 us"][metric], row[metric])
                verdicts[f"{metric} ({label})"] = ok
                diffs[f"{metric} ({label})"] = diff
    worst_mean = max(v for k, v in diffs.items() if k.startswith("mean_radial_force_N"))
    tolerance = "; ".join(f"{m}: {k} {t if t is not None else ''}".strip()
                          for m, (k, t) in FULL_RUN_TOLERANCES.items())
    check = Check(f"full_run_{control}", f"5 s metrics of '{control}' at 1 us, 0.5 us and "
                  "LSODA", worst_mean, "relative difference of the mean radial force",
                  tolerance, all(verdicts.values()),
                  {"rows": rows, "differences": diffs, "verdicts": verdicts})
    return check, {"base": base, "half": half}


def check_v_eps(runner: Runner, control: str, force: float, duration: float = 5.0) -> Check:
    """Sensitivity of the metrics to the friction regularisation speed v_eps (D3)."""
    rows = {}
    default = Params().v_eps
    for factor in (0.5, 1.0, 2.0):
        p = Params(v_eps=default * factor)
        dt = 1e-6 if factor >= 1 else 5e-7
        r = runner.simulate(f"v_eps-{control}-x{factor:g}", params=p, control=control,
                            force=force, duration=duration, dt=dt, record_every=10)
        rows[f"v_eps = {p.v_eps:g} m/s"] = _metric_row(r.metrics) | {"dt_s": dt}
    base = rows[f"v_eps = {default:g} m/s"]
    verdicts, diffs = {}, {}
    for label, row in rows.items():
        for metric in ("mean_radial_force_N", "response_form", "sustained_backward_whirl"):
            ok, diff = _compare(metric, base[metric], row[metric])
            verdicts[f"{metric} ({label})"] = ok
            diffs[f"{metric} ({label})"] = diff
    worst = max(v for k, v in diffs.items() if k.startswith("mean_radial_force_N"))
    return Check(f"v_eps_{control}", f"sensitivity of '{control}' to v_eps (half, double)",
                 worst, "relative difference of the mean radial force",
                 "mean radial force within 3 %, same response form and whirl verdict",
                 all(verdicts.values()), {"rows": rows, "differences": diffs,
                                          "max_force_spread_N": max(
                                              r["max_radial_force_N"] for r in rows.values())
                                          - min(r["max_radial_force_N"] for r in rows.values())})


def check_amb_linearisation() -> Check:
    """Eq. 14's slopes at the centre against k_i = F_sat / i0 and k_s = F_sat / s0; oddness and
    saturation on a grid of positions and currents."""
    from ..params import prepare
    p = Params(actuator="magnetic")
    q = prepare(p)
    f = amb.magnet_pair_force
    h_x, h_i = 1e-9, 1e-6
    k_i = (f(0.0, h_i, q) - f(0.0, -h_i, q)) / (2 * h_i)
    k_s = (f(h_x, 0.0, q) - f(-h_x, 0.0, q)) / (2 * h_x)
    err_i = abs(k_i / (p.amb_capacity / p.amb_i0) - 1)
    err_s = abs(k_s / (p.amb_capacity / p.amb_gap) - 1)
    xs = np.linspace(-0.99, 0.99, 41) * p.amb_gap
    currents = np.linspace(-1.0, 1.0, 41) * p.amb_i0
    odd = max(abs(f(x, i, q) + f(-x, -i, q)) for x in xs for i in currents)
    cap = max(abs(f(x, i, q)) for x in xs for i in currents)
    worst = max(err_i, err_s)
    passed = worst < 1e-6 and odd < 1e-12 * p.amb_capacity and cap <= p.amb_capacity
    return Check("amb_linearisation", "eq. 14 against k_i = F_sat/i0 and k_s = F_sat/s0",
                 worst, "relative error of the slopes",
                 "< 1e-6; odd in (x, i) to 1e-12 F_sat; |f| <= F_sat", passed,
                 {"k_i_N_per_A": k_i, "k_i_expected": p.amb_capacity / p.amb_i0,
                  "k_s_N_per_m": k_s, "k_s_expected": p.amb_capacity / p.amb_gap,
                  "max_odd_defect_N": odd, "max_force_N": cap, "F_sat_N": p.amb_capacity,
                  "grid": "41 positions in +-0.99 s0 x 41 currents in +-i0"})


def check_closed_loop(runner: Runner) -> Check:
    """The levitated rotor's slowest modes against the linearised closed loop, both axes."""
    from ..actuator import closed_loop_modes, pencil_modes
    p = Params(actuator="magnetic", ed=0.0, y0=2e-6)
    r = runner.simulate("closed-loop-levitated", params=p, control="pd", duration=0.3,
                        record_every=100)
    details, errors = {}, []
    for axis, position, disk in (("X", "Xs", "Xd"), ("Y", "Ys", "Yd")):
        signals = np.vstack([r[position] - r[position][-1], r[disk] - r[disk][-1]])
        found = pencil_modes(r.time, signals, order=5)[0]
        predicted = closed_loop_modes(p, axis)[0]
        ef = abs(found.frequency_hz / predicted.frequency_hz - 1)
        ez = abs(found.damping_ratio / predicted.damping_ratio - 1)
        errors += [ef, ez]
        details[axis] = {"identified_hz": found.frequency_hz,
                         "identified_damping": found.damping_ratio,
                         "linearised_hz": predicted.frequency_hz,
                         "linearised_damping": predicted.damping_ratio,
                         "linearised_damped_hz": predicted.damped_frequency_hz}
    mean_x = float(np.mean(r["Xs"]))
    contact = r.metrics["max_radial_force_N"] > 0
    worst = max(errors)
    return Check("closed_loop_modes", "levitated rotor (pd, magnetic AMB): slowest mode of each "
                 "axis against the linearised closed loop", worst,
                 "largest relative error of frequency or damping ratio",
                 "< 5 %; mean Xs within 1 um; no contact",
                 worst < 0.05 and abs(mean_x) < 1e-6 and not contact,
                 {**details, "mean_Xs_m": mean_x, "contact": contact,
                  "final_current_x_A": float(r["i_x"][-1]),
                  "method": "matrix pencil on journal and disk, order 5, 0.3 s at 0.1 ms"})


def check_recontrol_reference(runner: Runner, duration: float = 0.03) -> Check:
    """A recontrol sequence through the magnets: RK4 at 1 us against DOP853 at rtol 1e-10."""
    p = Params(actuator="magnetic", amb_capacity=150.0, amb_off_s=0.01, ed=0.0)
    kwargs = dict(control="velocity", force=40.0, then="pd", switch_at=0.015)
    r = runner.simulate("recontrol-sequence", params=p, duration=duration, dt=1e-6,
                        record_every=1, **kwargs)
    ref = runner.reference("recontrol-sequence-DOP853", p, kwargs["control"], kwargs["force"],
                           duration, method="DOP853", rtol=1e-10, atol=1e-14, dense_output=True,
                           then="pd", switch_at=0.015)
    y = ref.sol(r.time)
    position = float(np.max(np.hypot(r["Xs"] - ref.state("Xs", y), r["Ys"] - ref.state("Ys", y)))
                     / p.clearance)
    current = float(np.max(np.abs(r["i_x"] - ref.state("amb.A.i_x", y))) / p.amb_i0)
    aux = ref.auxiliaries(y, r.time)
    force = float(np.max(np.abs(r["fx"] - aux[:, ref.station("amb.A"), K.A_FX]))
                  / p.amb_capacity)
    long = runner.simulate("recontrol-150N-outage0.5s", params=Params(
        actuator="magnetic", amb_capacity=150.0, amb_off_s=0.5), control="velocity",
        force=150.0, then="pd", switch_at="auto", duration=1.0, record_every=100)
    passed = ref.status == 0 and position < 0.01 and current < 1e-3 and force < 0.01
    return Check("recontrol_reference", "outage, velocity damping then pd through the magnets: "
                 "RK4 1 us against DOP853 rtol 1e-10", position, "fraction of clearance",
                 "position < 0.01 c, current < 1e-3 i0, AMB force < 0.01 F_sat", passed,
                 {"current_difference_over_i0": current, "force_difference_over_F_sat": force,
                  "dop853_steps": int(ref.t.size - 1), "dop853_status": ref.message,
                  "relevitation_run": {k: long.metrics[k] for k in (
                      "relevitated", "relevitation_time_s", "switch_time_s",
                      "max_radial_force_N", "max_amb_force_N", "amb_saturated_fraction")}})


def check_energy_balance(runner: Runner) -> Check:
    """Every run's energy audit (RK4 and adaptive) closes: 1e-6 of the energy that flowed, or
    1e-3 where an RK4 run warned that its step is beyond the friction's stability limit
    (chatter)."""
    worst_clean = max((abs(a["relative_residual"]) for a in runner.audits if not a["warned"]),
                      default=0.0)
    worst_warned = max((abs(a["relative_residual"]) for a in runner.audits if a["warned"]),
                       default=0.0)
    passed = worst_clean < 1e-6 and worst_warned < 1e-3
    return Check("energy_balance", f"energy audit of all {len(runner.audits)} runs",
                 worst_clean, "largest |residual| / energy that flowed",
                 "< 1e-6 (< 1e-3 for runs that warn of friction chatter)", passed,
                 {"worst_warned_run": worst_warned, "audits": runner.audits})


def provenance() -> dict:
    """Package version, git commit of the working folder, date, machine, Python, package path."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit = ""
    return {"version": __version__, "git_commit": commit or "unknown",
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.machine()}, {os.cpu_count()} cores, {platform.system()} "
                       f"{platform.release()}", "python": platform.python_version(),
            "package_path": str(Path(__file__).resolve().parents[1])}


def run_checks(rrd_dir: Path | None = None, quick: bool = False, log=print) -> dict:
    """Run the checks; ``quick`` runs the fast subset (order, first impacts, energy balance on
    short runs) in well under a minute."""
    start = time.perf_counter()
    runner = Runner(rrd_dir)
    checks: list[Check] = []
    full_runs = {}
    last = [start]

    def add(check, wall_s=None):
        checks.append(check)
        # a statistical check's verdict waits for the error budget over the whole run
        verdict = ("pass" if check.passed else "FAIL") if "statistical_tests" not in \
            check.details else ("crit" if check.passed else "FAIL")
        # the wall time since the previous check: this check's, its runs and studies included
        # (a check run side by side with others: its own)
        now = time.perf_counter()
        log(f"  {verdict}  {check.id:<28} {check.figure:.4g} "
            f"{check.unit} (tolerance {check.tolerance}) "
            f"[{now - last[0] if wall_s is None else wall_s:.0f} s]")
        last[0] = now

    add(check_order(runner))
    add(check_energy_order(runner))
    for control, force in CASES:
        add(check_first_impacts(runner, control, force, duration=0.03 if not quick else 0.015))
    add(check_amb_linearisation())
    add(check_closed_loop(runner))
    if not quick:
        add(check_recontrol_reference(runner))
        # single drops of 5 s (and LSODA), one core each
        v_eps_cases = (("none", 0.0), ("velocity", 40.0))
        outcomes = side_by_side(runner, [partial(_full_run_metrics, control=c, force=f)
                                         for c, f in CASES]
                                + [partial(check_v_eps, control=c, force=f)
                                   for c, f in v_eps_cases])
        for (control, _), ((check, metrics), wall_s) in zip(CASES, outcomes):
            add(check, wall_s)
            full_runs[control] = metrics
        for check, wall_s in outcomes[len(CASES):]:
            add(check, wall_s)
    if not quick:  # the quick subset (the mutation test) keeps to RK4: fewer compilations
        add(A.check_adaptive_order(runner, Check))
        rk4 = {c: runs["base"] for c, runs in full_runs.items()}
        check, adaptive = A.check_adaptive_paper_cases(runner, Check, CASES, rk4)
        add(check)
        stick = A.check_stick(runner, Check, rk4["none"])
        add(stick)
        add(A.check_contact_events(Check, adaptive))
        add(A.check_force_sweep(Check))
        add(A.check_discrepancy(Check))
        add(A.check_regime_map(Check))
        add(A.check_recontrol_maps(Check))
        add(A.check_solver_probability(Check))
        (paper, wall_paper), (rigid, wall_rigid), (modes, wall_modes), (ref, wall_ref) = \
            side_by_side(runner, [partial(R.check_structure_paper, Check=Check, paper_runs=rk4),
                                  partial(R.check_rigid_symmetric, Check=Check),
                                  partial(R.check_modes_identified, Check=Check),
                                  partial(R.check_structure_reference, Check=Check)])
        add(paper, wall_paper)
        add(rigid, wall_rigid)
        add(R.check_free_nutation(Check))
        add(R.check_modes_closed_form(Check))
        add(modes, wall_modes)
        add(ref, wall_ref)
        from . import ross_checks
        ross_checks.run_ross_checks(runner, Check, add)
        from . import heat_checks as H
        add(H.check_heat_conservation(runner, Check))
        add(H.check_thermal_closed_forms(Check))
        add(H.check_heat_over_every_step(Check))
        add(H.check_thermal_growth(runner, Check))
        from .sensitivity_checks import check_sensitivity_ishigami
        add(check_sensitivity_ishigami(Check))
        from .bearing_checks import (check_ball_pass_frequency, check_ball_set_drop,
                                     check_gap_watch, check_hertz_ball_set)
        add(check_hertz_ball_set(Check))
        add(check_ball_set_drop(runner, Check))
        add(check_ball_pass_frequency(runner, Check))
        add(check_gap_watch(runner, Check))
        from .axial_checks import check_axial_landing, check_axial_reference
        add(check_axial_landing(runner, Check))
        add(check_axial_reference(runner, Check))
        from .base_checks import check_base_shock
        add(check_base_shock(runner, Check))
    add(check_energy_balance(runner))
    budget = apply_budget(checks)
    if budget["tests"]:
        for c in checks:
            if "statistical_tests" in c.details:
                smallest = min(t["holm_adjusted_p"] for t in c.details["statistical_tests"])
                log(f"  {'pass' if c.passed else 'FAIL'}  {c.id:<28} smallest Holm-adjusted "
                    f"p {smallest:.3g} (error budget: {budget['family_alpha']:g} family-wise "
                    f"over {len(budget['tests'])} tests)")
    out = {"provenance": provenance(), "quick": quick,
           "checks": [asdict(c) for c in checks], "error_budget": budget,
           "reference_runs": runner.references,
           "passed": all(c.passed for c in checks),
           "wall_s": time.perf_counter() - start}
    if full_runs:
        out["paper_runs"] = {c: {k: _summary(m) for k, m in runs.items()}
                             for c, runs in full_runs.items()}
    return out


def _summary(metrics: dict) -> dict:
    keys = ("max_radial_force_N", "max_radial_force_time_s", "mean_radial_force_N",
            "backward_whirl_revolutions", "backward_whirl_s", "response_form",
            "bouncing_stops_s", "wall_s", "rrd", "warnings")
    return {k: metrics.get(k) for k in keys}


def format_table(results: dict) -> str:
    """The checks as a plain-text table."""
    lines = [f"{'check':<26} {'figure':>12}  {'verdict':<7} tolerance", "-" * 100]
    for c in results["checks"]:
        lines.append(f"{c['id']:<26} {c['figure']:>12.4g}  {'pass' if c['passed'] else 'FAIL':<7}"
                     f" {c['tolerance']}  [{c['unit']}]")
    lines.append("-" * 100)
    lines.append(f"{'all checks pass' if results['passed'] else 'SOME CHECKS FAIL'}  "
                 f"({len(results['checks'])} checks, {results['wall_s']:.0f} s)")
    return "\n".join(lines)


def main(argv=None) -> int:
    """``python verification/run.py``: run the checks, write results.json, exit 1 on a failure."""
    import argparse

    from ..io import write_json_atomic
    parser = argparse.ArgumentParser(description="Run rotordrop's verification checks.")
    parser.add_argument("--out", type=Path, default=Path("verification/results.json"))
    parser.add_argument("--rrd-dir", type=Path, default=Path("verification/runs"))
    parser.add_argument("--no-rrd", action="store_true")
    parser.add_argument("--quick", action="store_true", help="the fast subset only")
    args = parser.parse_args(argv)
    rrd_dir = None if args.no_rrd else args.rrd_dir
    if rrd_dir is not None:
        rrd_dir.mkdir(parents=True, exist_ok=True)
    results = run_checks(rrd_dir=rrd_dir, quick=args.quick)
    write_json_atomic(args.out, results)
    print(format_table(results))
    print(f"wrote {args.out}")
    return 0 if results["passed"] else 1
