"""Benchmark (``nox -s bench``): the RK4 kernel against LSODA, the cost of the Rerun recording,
and the paper's force sweep on one worker against all workers.

1. One 5 s drop at 1 us with the RK4 kernel against scipy's LSODA, both on the engine's compiled
   right-hand side (``rotordrop.kernels.structure_rhs_ode``), on the paper's velocity-damped case
   (fm = 40 N).
2. The same drop with and without its ``.rrd``: the added time and the file size.
3. The force sweep of the paper's Figs. 13-14 (velocity and whirl damping, 0 to 40 N in 2 N
   steps, 5 s at 1 us: 42 runs) on one worker and on every core.
4. The magnetic actuator: a 1 s recontrol run (150 N magnet, 0.5 s outage, velocity damping
   then pd) against the plain RK4 run of 1 s (velocity damping, ideal actuator), and the same
   law (velocity, 40 N) through the ideal and the magnetic actuator, in kernel time per step.
5. The adaptive solver against RK4 at 1 us on the three paper cases (5 s, a row every 10 us
   as RK4 records): wall time of simulate() and of the kernel, right-hand-side evaluations,
   best of three interleaved, and the agreement of the metrics; and the same without the
   dense recording (a row every 1 ms), which is what a study's case costs.
6. The RK4 kernel against the plain transcription of the equations
   (verification/plain_transcription.py: written from docs/model.md without the kernel's
   factoring, metrics or energy quadratures), kernel time per step, best of five interleaved.
7. The engine on every rotor: its RK4 step on the paper's rotor against the plain transcription
   (the yardstick of the 11-DOF kernel it replaced), its adaptive solver's kernel time, the
   rigid two-plane rotor's step, and the adaptive solver's speed-up on the flywheel (1 s drops,
   best of five interleaved).
8. What holds the adaptive step: its mean step on the three paper cases at tolerances 1 to
   1000 times the defaults, the fastest modes of the equations linearised in flight, in
   contact and in the rolling whirl, the longest step at which the Dormand-Prince step does
   not amplify each, and scipy's Radau (fully implicit) over 0.1 s of a bouncing phase and of
   the rolling whirl: the steps that an implicit treatment would need at these tolerances.

Everything is measured in this one run, and the figures that matter are ratios, because the
machines are shared and noisy. The cold compilation time is measured in a subprocess with an
empty Numba cache; the runs themselves use the warm cache.

Writes ``verification/bench.json`` (or the path given with ``--out``).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path


HERE = Path(__file__).resolve().parent
COLD = ("import time; t = time.perf_counter(); import rotordrop as rd; "
        "rd.simulate(duration=1e-3); print(time.perf_counter() - t)")


def cold_and_warm_start() -> tuple[float, float]:
    """Seconds to import and run a 1 ms drop with an empty cache, then with a warm one."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = [float(subprocess.run([sys.executable, "-c", COLD], env=env, check=True,
                                     capture_output=True, text=True).stdout) for _ in range(2)]
    return runs[0], runs[1]


def rk4_runs(repeats: int, duration: float) -> list[tuple[dict, float]]:
    """(metrics, seconds of the whole simulate() call) of each repeat: the metrics' wall_s is
    the kernel's time alone; the call adds the allocation of the records and the metrics."""
    import rotordrop as rd
    rd.simulate(duration=1e-3, rrd=False)
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = rd.simulate(control="velocity", force=40.0, duration=duration, dt=1e-6,
                             record_every=10, rrd=False)
        runs.append((result.metrics, time.perf_counter() - start))
    return runs


def lsoda_run(duration: float, rtol: float, atol: float) -> dict:
    """LSODA on the velocity-damped drop through the reference path (the same compiled rhs)."""
    from rotordrop.reference import solve_reference
    ref = solve_reference(None, "velocity", 40.0, duration, method="LSODA", rtol=rtol,
                          atol=atol, dense_output=False)
    return {"wall_s": ref.wall_s, "status": ref.status, "nfev": ref.nfev,
            "steps": int(ref.t.size - 1), "max_radial_force_N": float(ref.radial_force().max()),
            "mean_radial_force_N": ref.mean_radial_force_N, "rtol": rtol, "atol": atol}


def rrd_overhead(duration: float) -> dict:
    """Wall time of one drop with and without its recording (best of three each, interleaved),
    and the recording's size."""
    import rotordrop as rd
    with tempfile.TemporaryDirectory() as folder:
        without, with_rrd = [], []
        rd.simulate(duration=1e-3, rrd=Path(folder) / "warm.rrd")  # imports rerun
        for i in range(3):
            start = time.perf_counter()
            rd.simulate(control="velocity", duration=duration, rrd=False)
            without.append(time.perf_counter() - start)
            path = Path(folder) / f"run{i}.rrd"
            start = time.perf_counter()
            rd.simulate(control="velocity", duration=duration, rrd=path)
            with_rrd.append(time.perf_counter() - start)
        size = path.stat().st_size / 1e6
    return {"without_s": min(without), "with_s": min(with_rrd),
            "overhead": min(with_rrd) / min(without) - 1.0, "size_MB": size, "interval_s": 1e-4}


def recontrol_overhead(repeats: int = 5) -> dict:
    """Kernel time per step (ns) of 1 s runs, interleaved, best of ``repeats``: the plain RK4
    run, a recontrol run, and the plain run's law through the magnetic actuator."""
    import rotordrop as rd
    magnet = rd.Params(actuator="magnetic", amb_capacity=150.0)
    runs = {
        "plain": dict(control="velocity", force=40.0),
        "recontrol": dict(params=magnet.replace(amb_off_s=0.5), control="velocity",
                          force=150.0, then="pd", switch_at="auto"),
        "magnetic_velocity": dict(params=magnet, control="velocity", force=40.0),
    }
    best = {name: float("inf") for name in runs}
    for _ in range(repeats):
        for name, kwargs in runs.items():
            m = rd.simulate(duration=1.0, dt=1e-6, record_every=10, rrd=False, **kwargs).metrics
            best[name] = min(best[name], m["ns_per_step"])
    return {"ns_per_step": best, "recontrol_over_plain": best["recontrol"] / best["plain"] - 1,
            "magnetic_over_ideal": best["magnetic_velocity"] / best["plain"] - 1}


def base_motion_overhead(repeats: int = 5) -> dict:
    """Kernel time per step (ns) of 0.2 s runs of the flywheel held by pd on RK4, interleaved,
    best of ``repeats``: the base standing still, and shaken all through by a sine across Y
    (1 g, 20 ms period), so that every evaluation takes the base's acceleration."""
    import rotordrop as rd
    shaken = [{"axis": "Y", "shape": "sine", "peak_g": 1.0, "duration": 0.02}]
    runs = {"still": None, "shaken": shaken}
    best = {name: float("inf") for name in runs}
    for name, base in runs.items():  # compiled outside the timing
        rd.simulate(rotor="flywheel", control="pd", duration=1e-3, rrd=False, base=base)
    for _ in range(repeats):
        for name, base in runs.items():
            m = rd.simulate(rotor="flywheel", control="pd", force=0.0, duration=0.2,
                            record_every=10, rrd=False, base=base).metrics
            best[name] = min(best[name], m["ns_per_step"])
    return {"ns_per_step": best, "shaken_over_still": best["shaken"] / best["still"] - 1}


def against_plain_transcription(repeats: int = 5, duration: float = 1.0) -> dict:
    """Kernel time per step (ns) of the RK4 kernel and of the plain transcription of the
    equations (verification/plain_transcription.py) on the velocity-damped drop (fm = 40 N,
    1 us, a row every 10 steps), interleaved, best of ``repeats``; and the mean radial force of
    each (the plain one over its recorded rows)."""
    import rotordrop as rd
    sys.path.insert(0, str(HERE))
    import plain_transcription as plain
    best = {"rk4": float("inf"), "plain": float("inf")}
    steps = int(round(duration / 1e-6))
    for _ in range(repeats):
        m = rd.simulate(control="velocity", force=40.0, duration=duration, dt=1e-6,
                        record_every=10, rrd=False).metrics
        best["rk4"] = min(best["rk4"], m["ns_per_step"])
        rows, wall, _ = plain.run("velocity", 40.0, duration, 1e-6, 10)
        best["plain"] = min(best["plain"], 1e9 * wall / steps)
    return {"ns_per_step": best, "rk4_over_plain": best["rk4"] / best["plain"],
            "rk4_mean_radial_force_N": m["mean_radial_force_N"],
            "plain_mean_radial_force_N": float(rows[:, -1].mean())}


def adaptive_against_rk4(repeats: int = 3) -> dict:
    """The three paper cases with both solvers, interleaved, best of ``repeats``."""
    import rotordrop as rd
    from rotordrop.checks.adaptive_checks import agreement
    rd.simulate(duration=1e-3, rrd=False, solver="adaptive")
    cases = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
    out = {}
    for record_every in (10, 1000):
        rows = {}
        for control, force in cases:
            best = {"rk4": None, "adaptive": None}
            calls = {"rk4": math.inf, "adaptive": math.inf}
            for _ in range(repeats):
                for solver in best:
                    start = time.perf_counter()
                    m = rd.simulate(control=control, force=force, duration=5.0, dt=1e-6,
                                    record_every=record_every, rrd=False,
                                    solver=solver).metrics
                    calls[solver] = min(calls[solver], time.perf_counter() - start)
                    if best[solver] is None or m["wall_s"] < best[solver]["wall_s"]:
                        best[solver] = m
            ok, diff = agreement(best["rk4"], best["adaptive"])
            rows[control] = {
                "rk4_kernel_s": best["rk4"]["wall_s"],
                "adaptive_kernel_s": best["adaptive"]["wall_s"],
                "rk4_simulate_s": calls["rk4"], "adaptive_simulate_s": calls["adaptive"],
                "rk4_rhs_evaluations": best["rk4"]["rhs_evaluations"],
                "adaptive_rhs_evaluations": best["adaptive"]["rhs_evaluations"],
                "adaptive_steps": best["adaptive"]["steps"],
                "adaptive_rejected_steps": best["adaptive"]["rejected_steps"],
                "adaptive_min_step_s": best["adaptive"]["min_step_s"],
                "kernel_ratio": best["rk4"]["wall_s"] / best["adaptive"]["wall_s"],
                # kernel time per right-hand-side evaluation (ns), everything else included
                "rk4_ns_per_evaluation": 1e9 * best["rk4"]["wall_s"]
                / best["rk4"]["rhs_evaluations"],
                "adaptive_ns_per_evaluation": 1e9 * best["adaptive"]["wall_s"]
                / best["adaptive"]["rhs_evaluations"],
                "simulate_ratio": calls["rk4"] / calls["adaptive"],
                "evaluation_ratio": (best["rk4"]["rhs_evaluations"]
                                     / best["adaptive"]["rhs_evaluations"]),
                "agrees": ok, "differences": diff,
                "rk4": {k: best["rk4"][k] for k in ("mean_radial_force_N", "max_radial_force_N",
                                                    "backward_whirl_s", "response_form")},
                "adaptive": {k: best["adaptive"][k] for k in (
                    "mean_radial_force_N", "max_radial_force_N", "backward_whirl_s",
                    "response_form")}}
        out[f"record_every_{record_every}"] = rows
    return out


def dp5_gain(z: complex) -> float:
    """|R(z)|: the Dormand-Prince 5th-order step's amplification of y' = lambda y at
    z = h lambda."""
    import numpy as np

    from rotordrop.kernels.dopri import DP_A, DP_B
    a = np.zeros((7, 7))
    for i, row in enumerate(DP_A):
        a[i + 1, :len(row)] = row
    return float(abs(1 + z * np.array(DP_B) @ np.linalg.solve(np.eye(7) - z * a, np.ones(7))))


def dp5_stable_step(eigenvalue: complex, resolution: float = 1e-3) -> float:
    """The longest step h (s) such that the Dormand-Prince step does not amplify the mode
    ``eigenvalue`` (1/s) at any step up to h: |R(h lambda)| <= 1, found on a grid of h |lambda|
    at ``resolution``."""
    scale = abs(eigenvalue)
    x = resolution
    while x < 5.0 and dp5_gain(x * eigenvalue / scale) <= 1.0 + 1e-12:
        x += resolution
    return (x - resolution) / scale


def _engine_model(control: str, force: float):
    """The paper's rotor as the engine integrates it, prepared for ``control`` at ``force``
    with the adaptive solver's stick treatment (its default ``stick_tau``): the structure, its
    layout and its ``(qf, qi, qs)``."""
    from rotordrop.params import Params
    from rotordrop.rotors.structure import Layout, paper_structure, prepare
    from rotordrop.solvers import DEFAULTS
    s = paper_structure(Params())
    return s, Layout.of(s), prepare(s, control, force, stick_tau=DEFAULTS["stick_tau"])


def fastest_modes(res, control: str, force: float, phase: str, count: int = 3) -> list[dict]:
    """The ``count`` fastest distinct modes (rad/s, with their damping ratio and the coordinate
    that moves most) of the adaptive solver's right-hand side (its stick treatment on, at the
    default ``stick_tau``) linearised, by central differences, at the middle sample of the
    ``phase`` ("contact" or "flight") of the RK4 drop ``res`` of ``control`` at ``force``."""
    import numpy as np

    from rotordrop import kernels as K
    from rotordrop.params import Params
    from rotordrop.rotors.structure import state_names
    s, lay, model = _engine_model(control, force)
    names, units = state_names(s)
    states = np.column_stack([res[name] for name in names])
    n_force = res["N"]
    where = np.flatnonzero(n_force > 0 if phase == "contact" else n_force == 0)
    if where.size == 0:
        return []
    y = states[where[where.size // 2]].copy()
    law = int(res["law"][where[where.size // 2]])
    n = lay.nmotion
    jac = np.zeros((n, n))
    for j in range(n):
        h = 1e-7 * max(1e-6, abs(y[j]))
        up, down = y.copy(), y.copy()
        up[j] += h
        down[j] -= h
        jac[:, j] = (K.structure_rhs_ode(0.0, up, *model, law)[:n]
                     - K.structure_rhs_ode(0.0, down, *model, law)[:n]) / (2 * h)
    values, vectors = np.linalg.eig(jac)
    order = np.argsort(-abs(values))
    # angles as arcs at the journal's radius, so that every coordinate is in metres
    arc = np.array([Params().Rs if units[k] == "rad" else 1.0 for k in range(lay.npos)])
    modes = []
    for i in order:
        omega = float(abs(values[i]))
        if values[i].imag < 0 or any(abs(omega - m["omega_rad_s"]) < 1e-3 * omega
                                     for m in modes):
            continue
        which = int(np.argmax(abs(vectors[:lay.npos, i]) * arc))
        modes.append({"omega_rad_s": omega, "damping_ratio": float(-values[i].real / omega),
                      "growth_rate_1_s": max(0.0, float(values[i].real)),
                      "moves_most": names[which],
                      "slip_m_s": float(res["slip"][where[where.size // 2]]),
                      "dp5_stable_step_s": (dp5_stable_step(complex(values[i]))
                                            if values[i].real <= 0.0 else None)})
        if len(modes) == count:
            break
    return modes


def housing_ringing(duration: float = 2.0, window_s: float = 0.01) -> dict:
    """The housing's ringing at its support mode (sqrt(Khx / Mh)) on the three paper cases
    (RK4, a row every 5 us): in each ``window_s`` window, the largest Hann-windowed Fourier
    amplitude (m) of Xh within 20 % of that frequency, after a cubic fit is removed; the
    median over the windows, and the windows' share of contact time."""
    import numpy as np

    import rotordrop as rd
    from rotordrop.params import Params
    p = Params()
    f_support = math.sqrt(p.Khx / p.Mh) / (2 * math.pi)
    out = {}
    for control, force in (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0)):
        res = rd.simulate(control=control, force=force, duration=duration, record_every=5,
                          rrd=False)
        t, xh, n_force = res["time"], res["Xh"], res["N"]
        dt = t[1] - t[0]
        n = int(round(window_s / dt))
        freq = np.fft.rfftfreq(n, dt)
        band = (freq > 0.8 * f_support) & (freq < 1.2 * f_support)
        amplitudes = []
        for k in range(0, t.size - n, n):
            seg = xh[k:k + n] - np.polyval(np.polyfit(t[k:k + n], xh[k:k + n], 3), t[k:k + n])
            spectrum = np.fft.rfft(seg * np.hanning(n))
            amplitudes.append(4.0 * np.abs(spectrum[band]).max() / n)
        out[control] = {"median_m": float(np.median(amplitudes)),
                        "contact_share": float(np.mean(n_force > 0))}
    return out


def implicit_ceiling(window_s: float = 0.1) -> dict:
    """What an implicit step could gain at the adaptive solver's tolerances: scipy's Radau (fully
    implicit, 5th order, the Jacobian by differences) against our Dormand-Prince steps over
    ``window_s`` of a bouncing phase (velocity 40 N from 0.3 s) and of the uncontrolled rolling
    whirl (from 1.0 s), with the same tolerances and the same right-hand side (stick treatment
    on). Radau starts from the RK4 run's state at the window's start; our count is the steps
    of an adaptive run from t = 0 that fall in the window (the difference of two runs' counts:
    the same phase of motion, not the same trajectory, which chaos would not keep). Radau
    locates no contact event (a kink crossed costs it rejected steps instead), so its count
    estimates what an implicit step of its order needs there, not a bound for every method."""
    import numpy as np
    from scipy.integrate import solve_ivp

    import rotordrop as rd
    from rotordrop import kernels as K
    from rotordrop.reference import rhs as reference_rhs
    from rotordrop.rotors.structure import state_names
    from rotordrop.solvers import solver_options, structure_tolerances
    options = solver_options("adaptive")
    out = {}
    for label, control, force, t0 in (("bouncing", "velocity", 40.0, 0.3),
                                      ("rolling_whirl", "none", 0.0, 1.0)):
        t1 = t0 + window_s
        res = rd.simulate(control=control, force=force, duration=t0, rrd=False)
        s, lay, model = _engine_model(control, force)
        names = state_names(s)[0]
        y0 = np.array([res[name][-1] for name in names])
        law = int(res["law"][-1])
        atol = np.full(lay.ny, 1e3)  # the energy quadratures are not in the error norm
        atol[:lay.nmotion] = structure_tolerances(s, options)[K.TOL_ABS]
        ours = [rd.simulate(control=control, force=force, duration=t, rrd=False,
                            solver="adaptive").metrics["steps"] for t in (t0, t1)]
        with warnings.catch_warnings():
            # the quadratures' columns of the Jacobian are zero: scipy's difference step
            # grows there until it overflows, harmlessly
            warnings.simplefilter("ignore", RuntimeWarning)
            sol = solve_ivp(reference_rhs, (t0, t1), y0, method="Radau",
                            rtol=options.rtol, atol=atol, args=(*model, law))
        out[label] = {"window_s": [t0, t1], "dormand_prince_steps": ours[1] - ours[0],
                      "radau_steps": int(sol.t.size - 1), "radau_evaluations": int(sol.nfev),
                      "radau_jacobians": int(sol.njev), "radau_status": int(sol.status)}
    return out


def step_bound() -> dict:
    """What holds the adaptive solver's step: its mean step on the three paper cases (1 s)
    at the default tolerances and 10, 100 and 1000 times looser ones (a step that does not grow
    with them is held by stability, not by accuracy), the fastest modes of the linearised
    equations in flight, in contact and in the rolling whirl with the longest step at which
    DP5 does not amplify each, the housing's ringing (:func:`housing_ringing`) and scipy's
    Radau over the same windows (:func:`implicit_ceiling`)."""
    import rotordrop as rd
    cases = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
    loosen = (1, 10, 100, 1000)
    steps = {}
    for control, force in cases:
        steps[control] = {}
        for factor in loosen:
            m = rd.simulate(control=control, force=force, duration=1.0, record_every=1000,
                            rrd=False, solver="adaptive", atol=1e-10 * factor,
                            rtol=1e-7 * factor).metrics
            steps[control][f"x{factor}"] = {"steps": m["steps"],
                                            "mean_step_s": 1.0 / m["steps"],
                                            "rejected_steps": m["rejected_steps"]}
    drops = {control: rd.simulate(control=control, force=force, duration=0.5, rrd=False)
             for control, force in (("velocity", 40.0), ("none", 0.0))}
    modes = {"flight": fastest_modes(drops["velocity"], "velocity", 40.0, "flight"),
             "contact": fastest_modes(drops["velocity"], "velocity", 40.0, "contact"),
             "rolling_whirl": fastest_modes(drops["none"], "none", 0.0, "contact")}
    return {"dp5_undamped_limit": dp5_stable_step(1j), "mean_steps": steps,
            "modes": modes, "housing_ringing": housing_ringing(),
            "implicit_ceiling": implicit_ceiling(),
            "stable_step_s": {phase: min(m["dp5_stable_step_s"] for m in ms
                                         if m["dp5_stable_step_s"] is not None)
                              for phase, ms in modes.items() if ms}}


def structure_engine(repeats: int = 5) -> dict:
    """Kernel time per RK4 step (ns) of 1 s drops, interleaved, best of ``repeats``: the
    paper's rotor through the engine and through the plain transcription of the equations
    (verification/plain_transcription.py, the yardstick of the 11-DOF kernel that the engine
    replaced), the symmetric rigid rotor and the flywheel; the paper's rotor with the adaptive
    solver (kernel time of the 1 s drop); and the flywheel with the adaptive solver (kernel
    time of the 1 s drop, evaluations, and the agreement with RK4)."""
    import rotordrop as rd
    from rotordrop.checks.adaptive_checks import agreement
    sys.path.insert(0, str(HERE))
    import plain_transcription as plain
    plain.run("velocity", 40.0, 1e-3, 1e-6, 1000)  # compiled outside the timing
    runs = {
        "paper": dict(control="velocity", force=40.0),
        "paper_adaptive": dict(control="velocity", force=40.0, solver="adaptive"),
        "rigid_symmetric": dict(rotor="rigid-symmetric", control="velocity", force=40.0),
        "flywheel": dict(rotor="flywheel", control="velocity", force=40.0),
        "flywheel_adaptive": dict(rotor="flywheel", control="velocity", force=40.0,
                                  solver="adaptive"),
    }
    for kwargs in runs.values():
        rd.simulate(duration=1e-3, rrd=False, **kwargs)  # compiled outside the timing
    best = {name: None for name in runs}
    plain_s = float("inf")
    for _ in range(repeats):
        for name, kwargs in runs.items():
            m = rd.simulate(duration=1.0, dt=1e-6, record_every=1000, rrd=False,
                            **kwargs).metrics
            if best[name] is None or m["wall_s"] < best[name]["wall_s"]:
                best[name] = m
        plain_s = min(plain_s, plain.run("velocity", 40.0, 1.0, 1e-6, 1000).wall_s)
    ns = {name: 1e9 * best[name]["wall_s"] / 1e6 for name in runs if "adaptive" not in name}
    ns["paper_plain"] = 1e9 * plain_s / 1e6
    ok, diff = agreement(best["flywheel"], best["flywheel_adaptive"])
    return {"ns_per_rk4_step": ns,
            "engine_over_plain": ns["paper"] / ns["paper_plain"],
            "paper_adaptive_kernel_s": best["paper_adaptive"]["wall_s"],
            "flywheel_adaptive_kernel_s": best["flywheel_adaptive"]["wall_s"],
            "flywheel_rk4_kernel_s": best["flywheel"]["wall_s"],
            "flywheel_adaptive_speedup": best["flywheel"]["wall_s"]
            / best["flywheel_adaptive"]["wall_s"],
            "flywheel_adaptive_evaluations": best["flywheel_adaptive"]["rhs_evaluations"],
            "flywheel_adaptive_steps": best["flywheel_adaptive"]["steps"],
            "flywheel_agreement": ok, "flywheel_differences": diff}


def sweep_benchmark() -> dict:
    """The 42-run force sweep of Figs. 13-14 on one worker and on every core."""
    import rotordrop as rd
    grid = [("force", [float(f) for f in range(0, 41, 2)])]
    times = {}
    for workers in (1, os.cpu_count() or 1):
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            rd.sweep(controls=("velocity", "whirl"), grid=grid, duration=5.0, dt=1e-6,
                     out=folder, workers=workers, threshold=False)
            times[workers] = time.perf_counter() - start
        print(f"force sweep, 42 runs of 5 s at 1 us with their .rrd, {workers} worker(s): "
              f"{times[workers]:.1f} s")
    cores = os.cpu_count() or 1
    print(f"  speed-up on {cores} cores: {times[1] / times[cores]:.2f} (goal: 42 runs in "
          "under 60 s)")
    return {"one_worker_s": times[1], "all_workers_s": times[cores], "workers": cores}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--rtol", type=float, default=1e-6)
    parser.add_argument("--atol", type=float, default=1e-12)
    parser.add_argument("--out", type=Path, default=HERE / "bench.json")
    parser.add_argument("--no-sweep", action="store_true", help="skip the 42-run sweep")
    args = parser.parse_args(argv)

    cold, warm = cold_and_warm_start()
    print(f"start-up with an empty Numba cache: {cold:.1f} s; with a warm cache: {warm:.1f} s "
          f"(compilation about {cold - warm:.1f} s, not counted below)")

    runs = rk4_runs(args.repeats, args.duration)
    kernel = [m["wall_s"] for m, _ in runs]
    walls = [total for _, total in runs]
    steps = runs[0][0]["steps"]
    ns = [1e9 * w / steps for w in kernel]
    rk4 = runs[0][0]
    print(f"RK4, {steps} steps of 1 us, one thread: {', '.join(f'{v:.0f}' for v in ns)} ns/step "
          f"in the kernel (median {statistics.median(ns):.0f}); simulate() takes "
          f"{statistics.median(walls):.2f} s a drop (median) with its allocation and metrics")

    lsoda = lsoda_run(args.duration, args.rtol, args.atol)
    ratio = lsoda["wall_s"] / statistics.median(walls)
    print(f"LSODA rtol={args.rtol:g} atol={args.atol:g}: {lsoda['wall_s']:.2f} s, "
          f"{lsoda['steps']} steps, {lsoda['nfev']} evaluations")
    print(f"  max radial force  RK4 {rk4['max_radial_force_N']:.1f} N, LSODA "
          f"{lsoda['max_radial_force_N']:.1f} N")
    print(f"  mean radial force RK4 {rk4['mean_radial_force_N']:.3f} N, LSODA "
          f"{lsoda['mean_radial_force_N']:.3f} N")
    best = lsoda["wall_s"] / min(walls)
    print(f"RK4 is {ratio:.1f} times faster than LSODA (whole simulate() calls: median run; "
          f"{best:.1f} for the fastest) (goal: 20); {statistics.median(ns):.0f} ns/step median, "
          f"{min(ns):.0f} fastest (goal: 150) in the kernel.")
    recording = rrd_overhead(args.duration)
    print(f"Rerun recording of a {args.duration:g} s drop: {recording['overhead'] * 100:+.1f} % "
          f"time ({recording['without_s']:.2f} s without, {recording['with_s']:.2f} s with), "
          f"{recording['size_MB']:.1f} MB, one row every {recording['interval_s'] * 1e3:g} ms "
          "(goals: under 20 %, under 50 MB)")
    actuator = recontrol_overhead()
    ns_act = actuator["ns_per_step"]
    print(f"magnetic actuator, 1 s runs, kernel: plain RK4 {ns_act['plain']:.0f} ns/step, "
          f"recontrol run {ns_act['recontrol']:.0f} ns/step "
          f"({actuator['recontrol_over_plain'] * 100:+.1f} %), the plain law through the magnets "
          f"{ns_act['magnetic_velocity']:.0f} ns/step "
          f"({actuator['magnetic_over_ideal'] * 100:+.1f} %) (goal: at most +25 %)")
    shaking = base_motion_overhead()
    print(f"the base's motion, the flywheel on pd, 0.2 s, kernel: standing still "
          f"{shaking['ns_per_step']['still']:.0f} ns/step, shaken by a sine all through "
          f"{shaking['ns_per_step']['shaken']:.0f} ns/step "
          f"({shaking['shaken_over_still'] * 100:+.1f} %) (goal: at most +10 %)")
    transcription = against_plain_transcription()
    ns_p = transcription["ns_per_step"]
    print(f"RK4 kernel against the plain transcription of the equations, 1 s drops, best of "
          f"five: {ns_p['rk4']:.0f} against {ns_p['plain']:.0f} ns/step "
          f"({transcription['rk4_over_plain']:.2f}x; goal: at most 0.36x); mean radial force "
          f"{transcription['rk4_mean_radial_force_N']:.3f} N against "
          f"{transcription['plain_mean_radial_force_N']:.3f} N")
    adaptive = adaptive_against_rk4()
    for key, rows in adaptive.items():
        every = key.rsplit("_", 1)[1]
        print(f"adaptive against RK4 at 1 us, 5 s, a row every {every} us:")
        for control, r in rows.items():
            d = r["differences"]
            print(f"  {control:<9} simulate() {r['rk4_simulate_s']:.3f} s -> "
                  f"{r['adaptive_simulate_s']:.3f} s ({r['simulate_ratio']:.1f}x), kernel "
                  f"{r['kernel_ratio']:.1f}x, evaluations {r['rk4_rhs_evaluations']} -> "
                  f"{r['adaptive_rhs_evaluations']} ({r['evaluation_ratio']:.1f}x; "
                  f"{r['rk4_ns_per_evaluation']:.0f} against "
                  f"{r['adaptive_ns_per_evaluation']:.0f} ns of kernel an evaluation), "
                  f"{r['adaptive_steps']} steps, {r['adaptive_rejected_steps']} rejected; mean "
                  f"{100 * d['mean_radial_force_N']:.3f} %, max {100 * d['max_radial_force_N']:.2f} "
                  f"%, whirl time {d['backward_whirl_s']:.3f} s, same form "
                  f"{d['response_form']} (goals: simulate() 5x, kernel 20x; agreement "
                  f"{'met' if r['agrees'] else 'NOT met'})")
    engine = structure_engine()
    ns_e = engine["ns_per_rk4_step"]
    ad_e = engine["paper_adaptive_kernel_s"]
    print(f"the engine, 1 s drops, kernel: the paper's rotor {ns_e['paper']:.0f} ns/step, "
          f"{ns_e['paper_plain']:.0f} through the plain transcription "
          f"({engine['engine_over_plain']:.2f}x); its adaptive solver "
          f"{1e3 * ad_e:.1f} ms; the symmetric rigid "
          f"rotor {ns_e['rigid_symmetric']:.0f}, the flywheel {ns_e['flywheel']:.0f} ns/step; the "
          f"flywheel's adaptive solver {engine['flywheel_rk4_kernel_s']:.3f} s -> "
          f"{engine['flywheel_adaptive_kernel_s']:.3f} s "
          f"({engine['flywheel_adaptive_speedup']:.1f}x, "
          f"{engine['flywheel_adaptive_evaluations']} evaluations; agreement "
          f"{'met' if engine['flywheel_agreement'] else 'NOT met'})")
    bound = step_bound()
    print(f"what holds the adaptive step: DP5 amplifies an undamped oscillation of omega beyond "
          f"h omega = {bound['dp5_undamped_limit']:.3f}; the fastest modes of the velocity case "
          "(40 N) in flight and in contact and of the uncontrolled whirl (rolling contact), "
          "each with the longest step that DP5 does not amplify it at:")
    for phase, modes in bound["modes"].items():
        print(f"  {phase:<8} " + ", ".join(
            f"{m['omega_rad_s']:.0f} rad/s (zeta {m['damping_ratio']:.4f}, {m['moves_most']}, "
            f"{m['dp5_stable_step_s'] * 1e6:.1f} us)" if m["dp5_stable_step_s"] is not None
            else f"a mode growing at {m['growth_rate_1_s']:.3g} 1/s ({m['moves_most']}; slip "
                 f"{m['slip_m_s'] * 1e3:.2f} mm/s)" for m in modes))
    print("  mean steps (us, 1 s drops) at the default tolerances and 10, 100, 1000 times "
          "looser:")
    for control, rows in bound["mean_steps"].items():
        print(f"  {control:<9} " + ", ".join(f"{r['mean_step_s'] * 1e6:.1f}"
                                              for r in rows.values()))
    print("  the housing's ringing at its support mode, median over 10 ms windows of 2 s: " +
          ", ".join(f"{c} {r['median_m']:.1e} m ({100 * r['contact_share']:.0f} % in contact)"
                    for c, r in bound["housing_ringing"].items()) + " (atol 1e-10 m)")
    for label, r in bound["implicit_ceiling"].items():
        t0, t1 = r["window_s"]
        print(f"  an implicit step's ceiling, {label.replace('_', ' ')} ({t0:g}-{t1:g} s): "
              f"Radau {r['radau_steps']} steps against our {r['dormand_prince_steps']} "
              f"({r['dormand_prince_steps'] / r['radau_steps']:.2f}x)")
    sweep_times = None if args.no_sweep else sweep_benchmark()
    result = {"rerun": recording, "sweep": sweep_times, "actuator": actuator,
              "base_motion": shaking,
              "plain_transcription": transcription,
              "adaptive": adaptive, "structure_engine": engine, "step_bound": bound,
              "cold_start_s": cold,
              "warm_start_s": warm, "rk4_ns_per_step": ns,
              "rk4_kernel_s": kernel, "rk4_simulate_s": walls, "rk4_steps": steps,
              "rk4_max_radial_force_N": rk4["max_radial_force_N"],
              "rk4_mean_radial_force_N": rk4["mean_radial_force_N"], "lsoda": lsoda,
              "speed_ratio_lsoda_over_rk4": ratio, "machine": os.uname().machine,
              "cpus": os.cpu_count()}
    from rotordrop.io import write_json_atomic
    write_json_atomic(args.out, result)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
