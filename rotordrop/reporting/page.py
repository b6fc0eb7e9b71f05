"""The HTML report: uncontrolled, velocity-damped and whirl-damped drops against the paper, the
force sweep, the regime map, the uncertainty studies, the recontrol maps, the discrepancy study,
the verification, the model's decisions, and provenance.

:func:`build_report` (also ``rotordrop report`` and ``rotordrop.report``) runs whatever is
missing in the output folder (each piece is cached there and resumed), draws the figures with
matplotlib as inline SVG, and renders ``index.html`` from the jinja2 template kept in the
package: one self-contained file with the ``.rrd`` recordings and the ``.rbl`` layout beside
it, linked.
"""

from __future__ import annotations

import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import kernels as K
from ..io import write_text_atomic
from ..paper import PAPER
from ..params import FIELDS, Params
from ..result import Result
from ..studies.sweeps import sweep
from .figures import envelope, pyplot, svg
from .flexible import FlexiblePlan, flexible
from .heat import HeatPlan, heat_and_life
from .sensitivity import WhirlSensitivityPlan, what_decides_whirl
from .bearing import BearingPlan, the_bearing_itself
from .vertical import VerticalPlan, vertical_flywheel
from .runs import recorded, study_folder, work_folder
from .two_planes import TwoPlanesPlan, own_rotors, two_planes

CASE_TITLES = {"none": "No control", "velocity": "Velocity damping, fm = 40 N",
               "whirl": "Whirl damping, fm = 40 N"}
@dataclass(frozen=True)
class ReportPlan:
    """Durations and grids of the report's runs (``quick`` shrinks them for tests)."""

    case_s: float = 5.0
    sweep_forces: tuple = tuple(float(f) for f in range(0, 41, 2))
    sweep_s: float = 5.0
    # the force sweep's integrator: over this very sweep the adaptive solver gives RK4's forms,
    # whirl verdicts and threshold brackets, its numbers outside the agreement in no more runs
    # than RK4 at half the step (check adaptive_force_sweep)
    sweep_solver: str = "adaptive"
    regime_x: tuple = (200.0, 400.0, 600.0, 800.0, 1000.0)
    regime_y: tuple = (30.0, 300.0, 3000.0, 30000.0)
    regime_s: float = 1.0
    # the regime map's integrator: the same form in every cell as RK4 (check
    # adaptive_regime_map)
    regime_solver: str = "adaptive"
    record_every: int = 100
    recontrol: dict = field(default_factory=dict)  # recontrol()'s grids; empty: its defaults
    # the recontrol maps' integrator: RK4's verdicts but at cells on a map's boundary, with no
    # lean (check adaptive_recontrol_maps)
    recontrol_solver: str = "adaptive"
    recontrol_example: dict = field(default_factory=lambda: dict(
        capacity=150.0, outage=0.5, duration=1.0))
    # the uncertainty studies: drops of uncertainty_s over the forces, `samples` draws each
    # (scatter_samples for the scattered study); the horizon check runs the first
    # horizon_samples draws at horizon_forces for horizon_s. 2.5 s: 1 s is not enough, the
    # check found whirls that start as late as 1.9 s (30 of 180 drops at 8-12 N).
    uncertainty_forces: tuple = tuple(float(f) for f in range(0, 21, 2))
    samples: int = 100
    scatter_samples: int = 50
    seed: int = 2024
    uncertainty_s: float = 2.5
    scatter: tuple = (("omega0", "normal:1000:50"), ("mu_d", "normal:0.3:0.03"))
    horizon_forces: tuple = (8.0, 10.0, 12.0)
    horizon_samples: int = 30
    horizon_s: float = 5.0
    # the integrator of the uncertainty studies' 5000 drops: adaptive, 10-13 times faster than
    # RK4 at a study's recording, with RK4's whirl verdicts over the force sweep but beside the
    # threshold, with no lean (check adaptive_force_sweep)
    uncertainty_solver: str = "adaptive"
    # the discrepancy study: discrepancy()'s arguments; empty: its defaults (every Table 1 key)
    discrepancy: dict = field(default_factory=dict)
    # its integrator: on a subset of its keys the adaptive solver gives RK4's verdicts, and the
    # changes nearest the paper within the scores' noise share one (check adaptive_discrepancy)
    discrepancy_solver: str = "adaptive"
    # the section "Two planes" (rotordrop.reporting.two_planes)
    two_planes: object = None
    # the section "A flexible rotor" (rotordrop.reporting.flexible)
    flexible: object = None
    # the section "Heat and life" (rotordrop.reporting.heat)
    heat: object = None
    # the section "What decides whirl" (rotordrop.reporting.sensitivity)
    whirl_sensitivity: object = None
    # the section "The bearing itself" (rotordrop.reporting.bearing)
    bearing: object = None
    # the section "A vertical flywheel" (rotordrop.reporting.vertical)
    vertical: object = None

    @classmethod
    def quick(cls):
        # 0.3 s cases: enough trace for the embedded viewer's pixel check
        return cls(case_s=0.3, sweep_forces=(0.0, 20.0, 40.0), sweep_s=0.05,
                   regime_x=(200.0, 1000.0), regime_y=(30.0, 3000.0), regime_s=0.05,
                   record_every=10,
                   recontrol=dict(capacities=(72.0, 150.0), outages=(0.0, 0.05),
                                  unbalances=(0.0, 3e-5), unbalance_outage_s=0.05,
                                  duration=0.3),
                   recontrol_example=dict(capacity=150.0, outage=0.05, duration=0.3),
                   uncertainty_forces=(0.0, 20.0), samples=3, scatter_samples=2,
                   uncertainty_s=0.05,
                   horizon_forces=(10.0,), horizon_samples=2, horizon_s=0.1,
                   discrepancy=dict(keys=("Jb", "Kb"), factors=(10.0,), duration=0.02,
                                    refine=1, iterations=2),
                   two_planes=TwoPlanesPlan.quick(), flexible=FlexiblePlan.quick(),
                   heat=HeatPlan.quick(), whirl_sensitivity=WhirlSensitivityPlan.quick(),
                   bearing=BearingPlan.quick(), vertical=VerticalPlan.quick())


# --- figures --------------------------------------------------------------------------------------
def contact_whirl_limits(whirl: np.ndarray, force: np.ndarray) -> tuple[float, float] | None:
    """The whirl-rate axis's limits (rad/s): the range while in contact (``force`` > 0), with a
    tenth of it to spare; None without contact.

    The whirl rate is the orbit's angular speed about the bearing's centre: as the journal passes
    near the centre in flight it spikes without bound (one sample of the whirl-damping case
    reached -4e5 rad/s), while in contact its radius is the clearance."""
    touching = whirl[force > 0]
    if not touching.size:
        return None
    low, high = float(touching.min()), float(touching.max())
    margin = 0.1 * max(high - low, 1.0)
    return low - margin, high + margin


def case_figures(result: Result) -> dict:
    """The six figures of one case, as SVG text."""
    plt = pyplot()
    p = result.params
    t = result.time
    figs = {}
    c_um = p.clearance * 1e6
    fig, ax = plt.subplots(figsize=(3.6, 3.6))
    angle = np.linspace(0, 2 * np.pi, 361)
    ax.plot(c_um * np.sin(angle), c_um * np.cos(angle), color="#c83232", lw=1.2,
            label="clearance")
    x = (result["Ys"] - result["Yb"]) * 1e6
    y = (result["Xs"] - result["Xb"]) * 1e6
    step = max(1, len(x) // 20000)
    ax.plot(x[::step], y[::step], lw=0.3, color="#1f77b4", rasterized=True, label="journal")
    ax.set_xlim(-1.15 * c_um, 1.15 * c_um)
    ax.set_ylim(1.15 * c_um, -1.15 * c_um)
    ax.set_aspect("equal")
    ax.set_xlabel("Y, horizontal (um)")
    ax.set_ylabel("X, down (um)")
    ax.set_title("orbit of the journal relative to the ring")
    figs["orbit"] = svg(fig)

    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    tt, lo, hi = envelope(t, result["N"])
    ax.fill_between(tt, lo, hi, color="#1f77b4", lw=0.5, rasterized=True, label="N (envelope)")
    if len(result.impacts):
        ax.plot(result.impacts[:, K.IMP_T_PEAK], result.impacts[:, K.IMP_PEAK], ".",
                color="#c83232", ms=2, label="impact peaks (every step)")
    ax.axhline((p.Md + p.Ms) * p.g, color="k", lw=0.6, ls="--", label="(Md + Ms) g")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("radial force N (N)")
    ax.set_yscale("symlog", linthresh=100)
    ax.legend(fontsize=6, loc="upper right")
    figs["force"] = svg(fig)

    fig, ax = plt.subplots(figsize=(6.4, 2.4))
    for name, label in (("psi_d_dot", "disk"), ("psi_s_dot", "journal"),
                        ("psi_b_dot", "inner ring")):
        ax.plot(t, result[name], lw=0.8, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("spin (rad/s)")
    ax.legend(fontsize=6, ncol=3, loc="lower left")
    whirl_ax = ax.twinx()
    whirl = result["whirl_rate"]
    tt, lo, hi = envelope(t, whirl)
    whirl_ax.fill_between(tt, lo, hi, color="#c83232", alpha=0.35, lw=0, rasterized=True)
    whirl_ax.set_ylabel("whirl rate (rad/s, red)", color="#c83232")
    limits = contact_whirl_limits(whirl, result["N"])
    if limits is not None:
        whirl_ax.set_ylim(*limits)
        if lo.min() < limits[0] or hi.max() > limits[1]:
            whirl_ax.set_ylabel("whirl rate (rad/s, red, in contact)", color="#c83232")
    whirl_ax.grid(False)
    figs["spins"] = svg(fig)

    fig, ax = plt.subplots(figsize=(6.4, 2.2))
    if result.control == "none":
        ax.text(0.5, 0.5, "no AMB force (control = none)", ha="center", va="center",
                transform=ax.transAxes)
    else:
        for name in ("fx", "fy"):
            tt, lo, hi = envelope(t, result[name])
            ax.fill_between(tt, lo, hi, lw=0.3, alpha=0.6, rasterized=True, label=name)
        ax.legend(fontsize=6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("AMB force (N)")
    figs["control"] = svg(fig)

    energy = result.metrics["energy"]
    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    dissipated = {name: value for name, value in energy["dissipated_J"].items()
                  if name not in energy.get("bare_names", {})}   # each element once
    names = list(dissipated) + list(energy["external_work_J"])
    values = list(dissipated.values()) + [-v for v in energy["external_work_J"].values()]
    colours = ["#4c72b0"] * len(dissipated) + ["#dd8452"] * len(energy["external_work_J"])
    ax.barh([n.replace("_J", "").replace("_", " ") for n in names], values, color=colours)
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_xlabel("J: dissipated (blue); work taken out by each source (orange)")
    ax.set_title(f"energy budget: residual {energy['residual_J']:.2e} J = "
                 f"{energy['relative_residual']:.1e} of {energy['flow_J']:.4g} J that flowed")
    figs["energy"] = svg(fig)

    from ..studies.sweeps import FORM_COLOURS
    fig, ax = plt.subplots(figsize=(6.4, 0.9))
    for s in result.metrics["forms"]:
        ax.broken_barh([(s["start_s"], s["end_s"] - s["start_s"])], (0, 1),
                       color=FORM_COLOURS[s["form"]])
    from matplotlib.patches import Patch
    ax.legend(handles=[Patch(color=v, label=k.replace("_", " ")) for k, v in
                       FORM_COLOURS.items()], ncol=5, fontsize=6, loc="upper center",
              bbox_to_anchor=(0.5, -0.6))
    ax.set_yticks([])
    ax.set_xlim(0, result.duration)
    ax.set_xlabel("t (s)")
    figs["forms"] = svg(fig)
    return figs


def recontrol_figures(result: Result) -> dict:
    """The re-levitation run in full, as SVG text: the journal's orbit about the stator centre
    against the touch-down clearance and the AMB air gap; the control currents with their
    commands; the radial force with the delivered and commanded AMB force; the law in force."""
    from ..params import LAW_NAMES
    plt = pyplot()
    p = result.params
    t = result.time
    figs = {}
    fig, ax = plt.subplots(figsize=(3.6, 3.6))
    angle = np.linspace(0, 2 * np.pi, 361)
    for radius, colour, label in ((p.clearance, "#c83232", "TDB clearance"),
                                  (p.amb_gap, "#777777", "AMB air gap s0")):
        ax.plot(radius * 1e6 * np.sin(angle), radius * 1e6 * np.cos(angle), color=colour,
                lw=1.2, label=label)
    step = max(1, len(t) // 20000)
    ax.plot(result["Ys"][::step] * 1e6, result["Xs"][::step] * 1e6, lw=0.3, color="#1f77b4",
            rasterized=True, label="journal")
    lim = 1.1 * p.amb_gap * 1e6
    ax.set_xlim(-lim, lim)
    ax.set_ylim(lim, -lim)
    ax.set_aspect("equal")
    ax.set_xlabel("Ys, horizontal (um)")
    ax.set_ylabel("Xs, down (um)")
    ax.legend(fontsize=6, loc="lower right")
    ax.set_title("journal about the stator centre")
    figs["orbit"] = svg(fig)

    fig, ax = plt.subplots(figsize=(6.4, 2.4))
    for name, colour in (("i_x", "#1f77b4"), ("i_y", "#ff7f0e")):
        ax.plot(t, result[name], lw=0.8, color=colour, label=name.replace("_", ""))
    for name, colour in (("ix_cmd", "#1f77b4"), ("iy_cmd", "#ff7f0e")):
        tt, lo, hi = envelope(t, result[name])
        ax.fill_between(tt, lo, hi, color=colour, alpha=0.25, lw=0, rasterized=True,
                        label=name.replace("_cmd", " command"))
    ax.axhline(p.amb_i0, color="k", lw=0.6, ls="--")
    ax.axhline(-p.amb_i0, color="k", lw=0.6, ls="--", label="current limit i0")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("control current (A)")
    ax.legend(fontsize=6, ncol=5, loc="lower left")
    figs["currents"] = svg(fig)

    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    tt, lo, hi = envelope(t, result["N"])
    ax.fill_between(tt, lo, hi, color="#1f77b4", lw=0.5, rasterized=True, label="radial N")
    tt, lo, hi = envelope(t, result["amb_force"])
    ax.fill_between(tt, lo, hi, color="#2ca02c", alpha=0.7, lw=0.5, rasterized=True,
                    label="AMB |f| delivered")
    tt, lo, hi = envelope(t, np.hypot(result["fx_cmd"], result["fy_cmd"]))
    ax.fill_between(tt, lo, hi, color="#98df8a", alpha=0.5, lw=0, rasterized=True,
                    label="AMB |f| commanded")
    ax.axhline(p.amb_capacity, color="k", lw=0.6, ls="--", label="one magnet's F_sat")
    ax.set_yscale("symlog", linthresh=100)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("force (N)")
    ax.legend(fontsize=6, loc="upper right")
    figs["forces"] = svg(fig)

    fig, ax = plt.subplots(figsize=(6.4, 1.2))
    law = result["law"]
    codes = sorted(LAW_NAMES)
    ax.step(t, law, where="post", color="k", lw=1.0)
    ax.set_yticks(codes, [LAW_NAMES[c] for c in codes])
    ax.set_ylim(min(codes) - 0.5, max(codes) + 0.5)
    ax.set_xlabel("t (s)")
    ax.set_title("control law in force", fontsize=8)
    figs["law"] = svg(fig)
    return figs


def sweep_figure(rows: list[dict], thresholds) -> str:
    """The paper's Figs. 13-14: max and average radial force against fm, both strategies."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 2.8), layout="constrained")
    colours = {"velocity": "#1f77b4", "whirl": "#d62728"}
    for control in ("velocity", "whirl"):
        sub = sorted((r for r in rows if r["control"] == control), key=lambda r: r["force_N"])
        f = [r["force_N"] for r in sub]
        axes[0].plot(f, [r["max_radial_force_N"] for r in sub], "o-", ms=3,
                     color=colours[control], label=control)
        axes[1].plot(f, [r["mean_radial_force_N"] for r in sub], "o-", ms=3,
                     color=colours[control], label=control)
        axes[0].plot([40], [PAPER[control]["max_radial_force_N"]], "x", ms=7,
                     color=colours[control], label=f"paper, {control}")
        axes[1].plot([40], [PAPER[control]["mean_radial_force_N"]], "x", ms=7,
                     color=colours[control], label=f"paper, {control}")
        for entry in thresholds or []:
            if entry["control"] == control and entry.get("threshold_N") is not None:
                for ax in axes:
                    ax.axvline(entry["threshold_N"], color=colours[control], ls=":", lw=1)
    axes[0].set_ylabel("max radial force (N)")
    axes[1].set_ylabel("average radial force (N)")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("AMB force fm (N)")
    axes[0].legend(fontsize=6)
    fig.suptitle("force sweep (dotted: backward-whirl threshold)", fontsize=8)
    return svg(fig)


def _step_axis(ax, dt, ylabel: str, title: str) -> None:
    """Label a log-log axis against the step ``dt`` (s), ticked at the steps in us."""
    ax.set_xticks(dt * 1e6, [f"{v:g}" for v in dt * 1e6])
    ax.minorticks_off()
    ax.set_xlabel("dt (us)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=6)
    ax.set_title(title)


def convergence_figure(results: dict) -> str:
    """The order-of-accuracy and energy-order checks as log-log plots."""
    plt = pyplot()
    checks = {c["id"]: c for c in results["checks"]}
    fig, axes = plt.subplots(1, 2, figsize=(7.2, 2.8), layout="constrained")
    order = checks.get("order_of_accuracy")
    if order:
        dt = np.array(order["details"]["dt_s"])
        err = np.array(order["details"]["journal_error_over_clearance"])
        axes[0].loglog(dt * 1e6, err, "o-", label=f"RK4 (slope {order['figure']:.2f})")
        axes[0].loglog(dt * 1e6, err[-1] * (dt / dt[-1]) ** 4, "k--", lw=0.8, label="slope 4")
        _step_axis(axes[0], dt, "journal position error / clearance",
                   "order of accuracy (smooth stretch)")
    energy = checks.get("energy_order")
    if energy:
        dt = np.array(energy["details"]["dt_s"])
        res = np.array(energy["details"]["residual_J"])
        floor = np.array(energy["details"]["rounding_floor_J"])
        axes[1].loglog(dt * 1e6, np.maximum(res, 1e-18), "o-",
                       label=f"|residual| (slope {energy['figure']:.2f})")
        axes[1].loglog(dt * 1e6, floor, "k:", lw=0.8, label="rounding floor")
        _step_axis(axes[1], dt, "energy residual (J)", "energy balance (smooth stretch)")
    return svg(fig)


def residual_figure(results: dict) -> str:
    """|relative energy residual| of every verification run."""
    plt = pyplot()
    audits = next((c["details"]["audits"] for c in results["checks"]
                   if c["id"] == "energy_balance"), [])
    fig, ax = plt.subplots(figsize=(7.2, 0.18 * max(4, len(audits)) + 0.6))
    names = [a["run"] for a in audits]
    values = [max(abs(a["relative_residual"]), 1e-18) for a in audits]
    ax.barh(names, values, color=["#dd8452" if a["warned"] else "#4c72b0" for a in audits])
    ax.set_xscale("log")
    ax.axvline(1e-6, color="k", ls="--", lw=0.8)
    ax.set_xlabel("|energy residual| / energy that flowed (orange: run warned of friction "
                  "chatter)")
    ax.tick_params(axis="y", labelsize=6)
    return svg(fig)


# --- data -----------------------------------------------------------------------------------------
def _publish(out: Path) -> None:
    """Copy each study's tables and figures (CSV, JSON, JSONL, SVG) from the work folder into
    the site, under the same names: not their caches, nor the uncertainty studies' JSONL
    (every drop's full metrics, several MB: their CSV is there), nor the sensitivity study's
    tables of every drop's metrics (``results.*``, 6 MB: its samples and outputs are there)."""
    import shutil
    work = work_folder(out)
    for path in work.rglob("*"):
        parts = path.relative_to(work).parts
        # the sampled studies' full rows (several MB) stay out
        if path.is_file() and path.suffix in (".csv", ".json", ".jsonl", ".svg") \
                and "cases" not in parts and parts[0] != "runs" \
                and not (parts[0] == "uncertainty" and path.suffix == ".jsonl") \
                and not (parts[0] == "what-decides-whirl" and path.stem == "results"):
            target = out / path.relative_to(work)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, target)


def site_bytes(out: Path) -> int:
    """Bytes of every file in the site folder but the documentation's (``docs/``, which
    ``nox -s docs`` publishes there, before or after the report)."""
    return sum(p.stat().st_size for p in Path(out).rglob("*")
               if p.is_file() and p.relative_to(out).parts[0] != "docs")


def _paper_case(out: Path, control: str, plan: ReportPlan) -> Result:
    # one row a 0.4 ms on the site (7.5 MB a 5 s case: the site's 150 MB); the metrics use
    # every step regardless, and every impact's peak is marked at its step
    return recorded(out, f"paper-{control}", plan.case_s, plan.record_every, interval_s=4e-4,
                    control=control, force=40.0 if control != "none" else 0.0)


def _discrepancy(out: Path, plan: ReportPlan, workers) -> dict:
    """The discrepancy study (cached in ``out/discrepancy``): its best ten changes, its
    refinement and conclusion, and the decisions' rows (the switches) for the model section."""
    from ..studies.fidelity import discrepancy
    study = discrepancy(out=study_folder(out, "discrepancy"), workers=workers,
                        **{"solver": plan.discrepancy_solver, **plan.discrepancy})
    baseline = next(r for r in study["rows"] if r["key"] == "" and r["factor"] is None)
    decisions = [r for r in study["rows"] if r["factor"] is None and r["key"]]
    order = {code: i for i, code in enumerate(["D1", "D2", "D3", "D4", "D5", "D6", "D7",
                                               "D8", "contact law"])}
    decisions.sort(key=lambda r: order.get(r["key"], 99))
    best = next((r for r in study["rows"] if r["factor"] is not None and r["status"] == "ok"),
                None)
    example = None
    if best is not None:
        value = getattr(Params(), best["key"]) * best["factor"]
        example = recorded(out, "discrepancy-best", study["duration_s"], 1000,
                           Params().replace(**{best["key"]: value}), interval_s=1e-3,
                           control="none", force=0.0)
    return {"study": study, "best": study["rows"][:10], "baseline": baseline,
            "decisions": [baseline] + decisions, "example": example}


def _recontrol(out: Path, plan: ReportPlan, workers) -> dict:
    """The recontrol maps (cached in ``out/recontrol``) and the example run, velocity damping
    then pd at ``plan.recontrol_example``'s capacity after its outage, recorded in
    ``out/runs``."""
    from ..studies.recontrol_maps import map_figure, recontrol
    study = recontrol(out=study_folder(out, "recontrol"), workers=workers,
                      **{"solver": plan.recontrol_solver, **plan.recontrol})
    ex = plan.recontrol_example
    params = Params(actuator="magnetic", amb_capacity=ex["capacity"], amb_off_s=ex["outage"])
    result = recorded(out, "recontrol-example", ex["duration"], plan.record_every, params,
                      control="velocity", force=ex["capacity"], then="pd", switch_at="auto")
    maps = {s: svg(map_figure(study["rows"], s)) for s in study["plan"]["strategies"]}
    return {"study": study, "maps": maps, "example": result,
            "example_figures": recontrol_figures(result), "example_plan": ex}


PSI0_UNIFORM = ("psi0", "uniform:0:6.283185307179586")


def _uncertainty(out: Path, plan: ReportPlan, workers) -> dict:
    """The probability of backward whirl against force over random drops (cached in
    ``out/uncertainty``): psi0 uniform; psi0 with omega0 and mu_d scattered; and the check that
    ``uncertainty_s`` decides the whirl (the same draws run for ``horizon_s``)."""
    common = dict(controls=("velocity", "whirl"), seed=plan.seed, record_every=1000, rrd=False,
                  workers=workers, threshold=False, solver=plan.uncertainty_solver)
    forces = [("force", list(plan.uncertainty_forces))]
    studies = {}
    for name, vary, samples, title in (
            ("psi0", [PSI0_UNIFORM], plan.samples, "psi0 uniform"),
            ("scattered", [PSI0_UNIFORM, *plan.scatter], plan.scatter_samples,
             "psi0 uniform, " + ", ".join(f"{k} {v}" for k, v in plan.scatter))):
        result = sweep(grid=forces, samples=samples, vary=dict(vary),
                       duration=plan.uncertainty_s, out=study_folder(out, f"uncertainty/{name}"),
                       name=f"uncertainty: {title}", **common)
        studies[name] = {"title": title, "result": result,
                         "drops_per_s": result["cases_run"] / result["wall_s"]
                         if result["cases_run"] else None}
    horizon = {}
    for duration in (plan.uncertainty_s, plan.horizon_s):
        horizon[duration] = sweep(grid=[("force", list(plan.horizon_forces))],
                                  samples=plan.horizon_samples, vary=dict([PSI0_UNIFORM]),
                                  duration=duration, name="uncertainty: horizon check",
                                  out=study_folder(out, f"uncertainty/horizon-{duration:g}s"),
                                  **common)["rows"]
    short, long = horizon[plan.uncertainty_s], horizon[plan.horizon_s]
    pairs = list(zip(short, long))
    assert all((a["control"], a["force_N"], a["sample"]) == (b["control"], b["force_N"],
                                                             b["sample"]) for a, b in pairs)
    differ = [{"control": a["control"], "force_N": a["force_N"], "sample": a["sample"],
               "psi0": a["psi0"], "short": a["sustained_backward_whirl"],
               "long": b["sustained_backward_whirl"], "long_whirl_s": b["backward_whirl_s"]}
              for a, b in pairs if a["sustained_backward_whirl"] != b["sustained_backward_whirl"]]
    latest_onset = max((f["start_s"] for r in long for f in r["forms"]
                        if f["form"] == "backward_whirl"), default=None)
    check = {"pairs": len(pairs), "agree": len(pairs) - len(differ), "differ": differ,
             "short_s": plan.uncertainty_s, "long_s": plan.horizon_s,
             "forces_N": list(plan.horizon_forces), "samples": plan.horizon_samples,
             "latest_whirl_onset_s": latest_onset}
    rows = studies["psi0"]["result"]["rows"]
    near = min((r["force_N"] for r in rows), key=lambda f: abs(f - 10.0))
    whirling = [r for r in rows if r["control"] == "velocity" and r["force_N"] == near
                and r["sustained_backward_whirl"]] or [r for r in rows if r["force_N"] == near]
    pick = whirling[0]
    example = recorded(out, "uncertainty-example", plan.uncertainty_s, 1000,
                       Params(psi0=pick["psi0"]), interval_s=1e-3, control=pick["control"],
                       force=pick["force_N"], solver=plan.uncertainty_solver)
    return {"studies": studies, "horizon": check, "example": example,
            "example_sample": pick["sample"],
            "figure": probability_figure(studies, plan)}


def probability_figure(studies: dict, plan: ReportPlan, thresholds=None) -> str:
    """P(sustained backward whirl) against fm with the Wilson 95 % intervals, both strategies,
    one panel a study; the paper's 10 N and the 5 % and 1 % levels marked."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(studies), figsize=(7.6, 2.9), layout="constrained",
                             sharey=True, squeeze=False)
    colours = {"velocity": "#1f77b4", "whirl": "#d62728"}
    for ax, study in zip(axes[0], studies.values()):
        table = study["result"]["probability"]
        for k, control in enumerate(("velocity", "whirl")):
            rows = [r for r in table if r["control"] == control]
            f = np.array([r["force_N"] for r in rows]) + (k - 0.5) * 0.25
            p = np.array([r["p"] for r in rows])
            err = np.array([[r["p"] - r["p_low"] for r in rows],
                            [r["p_high"] - r["p"] for r in rows]])
            ax.errorbar(f, p, yerr=err, fmt="o-", ms=3, lw=1, capsize=2,
                        color=colours[control], label=control)
        ax.axvline(10.0, color="k", ls=":", lw=1, label="paper: about 10 N")
        for level in (0.05, 0.01):
            ax.axhline(level, color="#777777", ls="--", lw=0.6)
        ax.set_xlabel("AMB force fm (N)")
        ax.set_title(f"{study['title']} ({study['result']['samples']} samples a point)",
                     fontsize=7)
    axes[0][0].set_ylabel("P(sustained backward whirl)")
    axes[0][0].legend(fontsize=6)
    return svg(fig)


def _provenance(wall: float) -> dict:
    from ..checks.verification import provenance
    return {**provenance(), "build_s": wall}


def _model_tables() -> list[dict]:
    defaults = Params()
    return [{"key": k, "value": getattr(defaults, k), "unit": f.metadata["unit"],
             "meaning": f.metadata["meaning"]} for k, f in FIELDS.items()]


def model_text() -> str:
    """The text of ``docs/model.md``: installed beside the package as ``rotordrop/model.md``,
    or read from the repository that holds an editable install."""
    from importlib import resources
    try:
        return resources.files("rotordrop").joinpath("model.md").read_text(encoding="utf-8")
    except (FileNotFoundError, OSError):
        return (Path(__file__).resolve().parents[2] / "docs" / "model.md").read_text(
            encoding="utf-8")


def _code_spans(text: str):
    """Escape ``text`` for HTML and set its `backtick` spans as <code>."""
    from markupsafe import Markup, escape
    return Markup(re.sub(r"`([^`]+)`", r"<code>\1</code>", str(escape(text))))


def _decision_text() -> list[dict]:
    """D1-D16 as ``docs/model.md`` words them: one dict a decision, ``code`` and ``text``."""
    found = re.findall(r"^- \*\*(D\d+)\*\* (.+?)(?=^- \*\*D\d+\*\* |^\S|\Z)", model_text(),
                       re.S | re.M)
    return [{"code": c, "text": " ".join(t.split())} for c, t in found]


def build_report(out="reports/site", verification="verification/results.json", quick=False,
                 workers=None, log=print, rotors=()) -> Path:
    """Run what is missing and write ``out/index.html``; return its path. ``rotors`` (rotor
    files or names) get a section of their own, "Your rotors"."""
    from jinja2 import Environment, PackageLoader, select_autoescape
    start = time.perf_counter()

    def stage(text):  # a stage's start, at the seconds since the report began
        log(f"report: {text} (at {time.perf_counter() - start:.0f} s)")

    plan = ReportPlan.quick() if quick else ReportPlan()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    from ..recording import save_blueprint
    save_blueprint(out / "runs" / "rotordrop.rbl")
    stage("the Rerun web viewer, copied beside the page")
    from .webviewer import copy_viewer
    copy_viewer(out / "viewer")
    stage("the three paper cases")
    cases = {c: _paper_case(out, c, plan) for c in ("none", "velocity", "whirl")}
    stage("the force sweep")
    force_sweep = sweep(controls=("velocity", "whirl"), grid=[("force", list(plan.sweep_forces))],
                        duration=plan.sweep_s, out=study_folder(out, "sweep"), rrd=False,
                        workers=workers, solver=plan.sweep_solver,
                        name="force sweep (paper Figs. 13-14)")
    lows = [e["refined_bracket_N"][0] for e in force_sweep["thresholds"] or []
            if e["control"] == "velocity" and e.get("refined_bracket_N")]
    sweep_example = recorded(out, "sweep-example", plan.sweep_s, 1000, interval_s=1e-3,
                             control="velocity", force=lows[0] if lows else 0.0)
    stage("the regime map")
    regime = sweep(controls=("none",), grid=[("omega0", list(plan.regime_x)),
                                             ("Cb", list(plan.regime_y))],
                   duration=plan.regime_s, record_every=1000, out=study_folder(out, "regime"),
                   rrd=False,
                   workers=workers, threshold=False, name="regime map",
                   solver=plan.regime_solver)
    stage("the discrepancy study (the decisions and what the peak is sensitive to)")
    fidelity = _discrepancy(out, plan, workers)
    stage("the recontrol maps")
    recontrol = _recontrol(out, plan, workers)
    stage("the uncertainty studies")
    uncertainty = _uncertainty(out, plan, workers)
    stage("two planes (the rigid rotors, the flywheel)")
    two_planes_plan = plan.two_planes or TwoPlanesPlan()
    planes = two_planes(out, two_planes_plan, workers, cases)
    stage("a flexible rotor (ROSS's example, dropped)")
    flex = flexible(out, plan.flexible or FlexiblePlan(), workers)
    stage("heat and life (coast-downs, thermal growth)")
    heat = heat_and_life(out, plan.heat or HeatPlan())
    stage("what decides whirl (Sobol' indices over the unknowns)")
    decides = what_decides_whirl(out, plan.whirl_sensitivity or WhirlSensitivityPlan(), workers)
    stage("the bearing itself (the lumped ring, a ball set and a bushing)")
    bearing = the_bearing_itself(out, plan.bearing or BearingPlan(), workers)
    stage("a vertical flywheel (its faces, the thrust AMB)")
    vertical = vertical_flywheel(out, plan.vertical or VerticalPlan(), workers)
    yours = own_rotors(out, rotors, two_planes_plan)
    verification = Path(verification)
    if verification.exists():
        checks = json.loads(verification.read_text())
    else:
        log(f"report: {verification} is missing; running the quick verification")
        from ..checks.verification import run_checks
        checks = run_checks(rrd_dir=None, quick=True, log=lambda *_: None)
    from ..studies.sweeps import regime_figure
    figures = {
        "sweep": sweep_figure(force_sweep["rows"], force_sweep["thresholds"]),
        "regime": svg(regime_figure(regime["regime"]["none"],
                                    f"response form without control, {plan.regime_s:g} s")),
        "convergence": convergence_figure(checks),
        "uncertainty": uncertainty["figure"],
        "residuals": residual_figure(checks),
    }
    summary = []
    for control, result in cases.items():
        m = result.metrics
        paper = PAPER[control]
        summary.append({
            "control": control, "title": CASE_TITLES[control], "m": m, "paper": paper,
            "max_diff": 100 * (m["max_radial_force_N"] / paper["max_radial_force_N"] - 1),
            "mean_diff": 100 * (m["mean_radial_force_N"] / paper["mean_radial_force_N"] - 1),
            "figures": case_figures(result), "rrd": m.get("rrd")})
    write_text_atomic(out / "model.md", model_text())
    import shutil
    for stale in ("sweep", "regime", "recontrol", "uncertainty", "discrepancy", "two-planes"):
        # what earlier builds kept in the site (caches, the sweep's recordings)
        if (out / stale).exists():
            shutil.rmtree(out / stale)
    _publish(out)
    from .webviewer import size_bytes
    site = {"bytes": site_bytes(out) - ((out / "index.html").stat().st_size
                                        if (out / "index.html").exists() else 0),
            "viewer_bytes": size_bytes(out / "viewer"),
            "recordings_bytes": sum(p.stat().st_size for p in (out / "runs").glob("*.rrd"))}
    env = Environment(loader=PackageLoader("rotordrop.reporting", "templates"),
                      autoescape=select_autoescape(["html", "j2"]))
    env.filters["ticks"] = _code_spans
    env.filters["g"] = lambda v, fmt="%.4g": "" if v is None else (
        fmt % v if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v))
    expected_figures = (["sweep", "regime", "convergence", "residuals", "uncertainty"]
                        + [f"{c}-{k}" for c in cases for k in
                           ("orbit", "force", "spins", "control", "energy", "forms")]
                        + [f"recontrol-{s}" for s in recontrol["maps"]]
                        + [f"recontrol-example-{k}" for k in recontrol["example_figures"]]
                        + list(planes["figures"]) + list(flex["figures"])
                        + list(heat["figures"]) + ["whirl-indices"]
                        + [key for section in yours for key in section["figures"]])
    expected_tables = ["summary", "thresholds", "recontrol-answers", "recontrol-smallest",
                       "design-force", "checks", "decisions", "sensitivity", "refinement",
                       "parameters", "provenance", "two-planes-comparison",
                       "two-planes-stations", "two-planes-thresholds", "two-planes-misaligned",
                       "two-planes-modes", "flexible-stations", "flexible-modes",
                       "flexible-stress", "heat-coast-down", "heat-growth", "whirl-indices",
                       "whirl-mean-force-indices", "bearing-drops"] + [
                           f"rotor-{s['name']}" for s in yours]
    if checks.get("reference_runs"):
        expected_tables.append("references")
    if (checks.get("error_budget") or {}).get("tests"):
        expected_tables.append("error-budget")
    html = env.get_template("report.html.j2").render(
        summary=summary, sweep=force_sweep, sweep_example=sweep_example,
        regime=regime["regime"]["none"], regime_study=regime, checks=checks,
        recontrol=recontrol, uncertainty=uncertainty,
        fidelity=fidelity, site=site, planes=planes, flex=flex, heat=heat, decides=decides,
        bearing=bearing, vertical=vertical,
        yours=yours, decision_text=_decision_text(), parameters=_model_tables(), figures=figures,
        provenance=_provenance(time.perf_counter() - start), quick=quick, plan=plan,
        expected_figures=expected_figures, expected_tables=expected_tables)
    path = out / "index.html"
    write_text_atomic(path, html)
    log(f"report: wrote {path} ({len(html) / 1e6:.1f} MB) in {time.perf_counter() - start:.0f} s")
    return path
