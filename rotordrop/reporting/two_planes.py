"""The report's section "Two planes": rotors beyond the paper's single plane.

:func:`two_planes` runs what the section shows (each run cached in the report's work folder):
the symmetric rigid rotor against the paper's (what the shaft's flexibility does to the
impacts); the flywheel's drop with each strategy at 40 N per plane, station by station; its
force sweep with the threshold per strategy; a misaligned housing (touch-down bearing B raised by
half the clearance); and its Campbell diagram. :func:`station_figures` draws one drop of any
rotor station by station, for the report's section on the user's own rotors too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..closed_loop import campbell, campbell_figure
from ..params import Params
from ..rotors import Rotor
from ..rotors.structure import build
from ..studies.sweeps import sweep

STRATEGIES = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
STATION_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")


@dataclass(frozen=True)
class TwoPlanesPlan:
    """Durations and grids of the section (``quick`` shrinks them for tests)."""

    case_s: float = 5.0
    sweep_forces: tuple = tuple(float(f) for f in range(0, 41, 4))
    sweep_s: float = 5.0
    sweep_solver: str = "adaptive"
    speeds: tuple = tuple(float(w) for w in np.linspace(0.0, 2000.0, 41))
    misalignment: float = 0.5  # of the clearance

    @classmethod
    def quick(cls):
        # the paper's quick cases last 0.3 s: the comparison compares like with like
        return cls(case_s=0.3, sweep_forces=(0.0, 40.0), sweep_s=0.05,
                   speeds=(0.0, 1000.0, 2000.0))


def _svg(fig) -> str:
    from .figures import svg
    return svg(fig)


def station_figures(result, title: str) -> dict:
    """One drop of a rotor with stations: the journal's orbit relative to each ring, the
    radial force at each station (envelope, with every impact's peak), and the axis's tilt
    (SVG text)."""
    from .figures import envelope, pyplot
    plt = pyplot()
    stations = list(result.metrics["stations"])
    t = result.time
    figs = {}
    fig, axes = plt.subplots(1, len(stations), figsize=(3.0 * len(stations), 3.1),
                             squeeze=False)
    angle = np.linspace(0, 2 * np.pi, 361)
    rotor = Rotor.from_dict(result.rotor, name=result.metrics.get("rotor", "rotor"))
    structure = build(rotor, result.params)
    for ax, name, colour in zip(axes[0], stations, STATION_COLOURS):
        st = next(s for s in structure.tdb if s.name == name)
        c = st.params.clearance * 1e6
        ax.plot(c * np.sin(angle), c * np.cos(angle), color="#c83232", lw=1.0)
        x = (result[f"tdb.{name}.X"] - result[f"tdb.{name}.Xb"]) * 1e6
        y = (result[f"tdb.{name}.Y"] - result[f"tdb.{name}.Yb"]) * 1e6
        step = max(1, len(x) // 20000)
        ax.plot(y[::step], x[::step], lw=0.3, color=colour, rasterized=True)
        ax.set_xlim(-1.15 * c, 1.15 * c)
        ax.set_ylim(1.15 * c, -1.15 * c)
        ax.set_aspect("equal")
        ax.set_title(f"TDB {name} (z = {st.z:+.3g} m)", fontsize=7)
        ax.set_xlabel("Y (um)")
    axes[0][0].set_ylabel("X, down (um)")
    fig.suptitle(f"{title}: the journal relative to each ring", fontsize=8)
    fig.tight_layout()
    figs["orbits"] = _svg(fig)
    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    for name, colour in zip(stations, STATION_COLOURS):
        tt, lo, hi = envelope(t, result[f"tdb.{name}.N"])
        ax.fill_between(tt, lo, hi, color=colour, alpha=0.5, lw=0.4, rasterized=True,
                        label=f"N at {name}")
        impacts = result.station_impacts.get(name)
        if impacts is not None and len(impacts):
            ax.plot(impacts[:, 1], impacts[:, 2], ".", color=colour, ms=1.5)
    ax.set_yscale("symlog", linthresh=100)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("radial force (N)")
    ax.legend(fontsize=6, loc="upper right")
    ax.set_title(f"{title}: radial force per station (dots: every impact's peak)", fontsize=8)
    figs["forces"] = _svg(fig)
    fig, ax = plt.subplots(figsize=(6.4, 1.8))
    tilt = result["tilt"] * 1e3
    tt, lo, hi = envelope(t, tilt)
    ax.fill_between(tt, lo, hi, color="#444444", lw=0.4, rasterized=True)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tilt |(a, b)| (mrad)")
    figs["tilt"] = _svg(fig)
    return figs


def sweep_figure(rows: list[dict], thresholds, title: str) -> str:
    """Max and mean radial force of each station against fm, both strategies; dotted: the
    backward-whirl threshold."""
    from .figures import pyplot
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 2.8), layout="constrained")
    styles = {"velocity": "-", "whirl": "--"}
    stations = sorted({name for r in rows for name in r.get("stations", {})})
    for control, style in styles.items():
        sub = sorted((r for r in rows if r["control"] == control), key=lambda r: r["force_N"])
        f = [r["force_N"] for r in sub]
        for name, colour in zip(stations, STATION_COLOURS):
            axes[0].plot(f, [r["stations"][name]["max_radial_force_N"] for r in sub], style,
                         marker="o", ms=2.5, color=colour, label=f"{control}, TDB {name}")
            axes[1].plot(f, [r["stations"][name]["mean_radial_force_N"] for r in sub], style,
                         marker="o", ms=2.5, color=colour)
        for entry in thresholds or []:
            if entry["control"] == control and entry.get("threshold_N") is not None:
                for ax in axes:
                    ax.axvline(entry["threshold_N"], color="k", ls=":" if control == "velocity"
                               else "-.", lw=0.8)
    axes[0].set_ylabel("max radial force (N)")
    axes[1].set_ylabel("mean radial force (N)")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("AMB force per plane fm (N)")
    axes[0].legend(fontsize=5.5)
    fig.suptitle(title, fontsize=8)
    return _svg(fig)


def _station_rows(label: str, result) -> list[dict]:
    m = result.metrics
    return [{"case": label, "station": name, **{k: s[k] for k in (
        "max_radial_force_N", "mean_radial_force_N", "first_contact_s", "contact_fraction",
        "backward_whirl_revolutions", "backward_whirl_s", "response_form")},
        "max_tilt_rad": m["max_tilt_rad"], "worst": name == m["worst_station"],
        "rrd": m.get("rrd")} for name, s in m["stations"].items()]


def two_planes(out, plan: TwoPlanesPlan, workers=None, paper_cases: dict | None = None) -> dict:
    """Run (or read from the cache) what the section shows; return its tables and figures."""
    from .runs import recorded_runs, study_folder
    clearance = Params().clearance
    offset = -plan.misalignment * clearance
    drop = {"duration": plan.case_s, "record_every": 1000, "interval_s": 1e-3}
    runs = recorded_runs(out, {
        **{f"rigid-symmetric-{c}": dict(drop, rotor="rigid-symmetric", control=c, force=f)
           for c, f in STRATEGIES},
        **{f"flywheel-{c}": dict(drop, rotor="flywheel", control=c, force=f)
           for c, f in STRATEGIES},
        "flywheel-misaligned": dict(drop, params={"tdb.B.offset_x": offset},
                                    rotor="flywheel", control="velocity", force=40.0)},
        workers)
    rigid = {c: runs[f"rigid-symmetric-{c}"] for c, _ in STRATEGIES}
    comparison = []
    for control, force in STRATEGIES:
        paper = (paper_cases or {}).get(control)
        for label, result in (("paper (one plane, flexible shaft)", paper),
                              ("rigid-symmetric (two planes, rigid)", rigid[control])):
            if result is None:
                continue
            m = result.metrics
            comparison.append({"rotor": label, "control": control, "force_N": force,
                               "max_radial_force_N": m["max_radial_force_N"],
                               "mean_radial_force_N": m["mean_radial_force_N"],
                               "response_form": m["response_form"],
                               "backward_whirl_s": m["backward_whirl_s"],
                               "max_tilt_rad": m.get("max_tilt_rad")})
    flywheel = {}
    station_rows = []
    figures = {}
    for control, force in STRATEGIES:
        result = runs[f"flywheel-{control}"]
        flywheel[control] = result
        station_rows += _station_rows(f"{control}" + (f", {force:g} N per plane" if force
                                                      else ""), result)
        for key, fig in station_figures(result, f"flywheel, {control}").items():
            figures[f"flywheel-{control}-{key}"] = fig
    misaligned = runs["flywheel-misaligned"]
    misaligned_rows = (_station_rows("aligned, velocity 40 N", flywheel["velocity"])
                       + _station_rows(f"TDB B raised by {plan.misalignment:g} c, velocity "
                                       "40 N", misaligned))
    for key, fig in station_figures(misaligned, "flywheel, TDB B raised by half the "
                                                "clearance").items():
        figures[f"flywheel-misaligned-{key}"] = fig
    force_sweep = sweep(controls=("velocity", "whirl"), grid=[("force",
                                                                list(plan.sweep_forces))],
                        duration=plan.sweep_s, rotor="flywheel",
                        out=study_folder(out, "two-planes"),
                        rrd=False, workers=workers, record_every=1000,
                        solver=plan.sweep_solver, name="flywheel force sweep")
    figures["flywheel-sweep"] = sweep_figure(
        force_sweep["rows"], force_sweep["thresholds"],
        f"flywheel force sweep, {plan.sweep_s:g} s drops (dotted: velocity's threshold, "
        "dash-dot: whirl's)")
    structure = build(Rotor.load("flywheel"), Params())
    modes_rows = campbell(structure, plan.speeds)
    magnetic_rows = campbell(structure, [1000.0], "magnetic")
    figures["flywheel-campbell"] = _svg(campbell_figure(
        modes_rows, "flywheel levitated by pd at both planes (ideal actuator): Campbell "
        "diagram"))
    at_speed = [r for r in modes_rows if r["speed_rad_s"] == min(
        plan.speeds, key=lambda w: abs(w - 1000.0))]
    return {"comparison": comparison, "stations": station_rows,
            "misaligned": misaligned_rows, "sweep": force_sweep, "figures": figures,
            "modes_ideal": at_speed, "modes_magnetic": magnetic_rows, "plan": plan,
            "flywheel": {c: r.metrics for c, r in flywheel.items()},
            "misaligned_result": misaligned.metrics}


def own_rotors(out, rotors, plan: TwoPlanesPlan) -> list[dict]:
    """The section "Your rotors" of ``rotordrop report --rotor FILE``: each rotor's drop with
    each strategy (only ``none`` without an AMB), station by station, and, with AMBs, its
    Campbell diagram."""
    from .runs import recorded
    sections = []
    for given in rotors:
        rotor = Rotor.load(given)
        strategies = STRATEGIES if rotor.amb else (("none", 0.0),)
        rows, figures = [], {}
        for control, force in strategies:
            result = recorded(out, f"rotor-{rotor.name}-{control}", plan.case_s, 1000,
                              interval_s=1e-3, rotor=rotor, control=control, force=force)
            rows += _station_rows(control, result)
            for key, fig in station_figures(result, f"{rotor.name}, {control}").items():
                figures[f"rotor-{rotor.name}-{control}-{key}"] = fig
        if rotor.amb:
            structure = build(rotor, Params())
            figures[f"rotor-{rotor.name}-campbell"] = _svg(campbell_figure(
                campbell(structure, plan.speeds), f"{rotor.name} levitated by pd: Campbell "
                "diagram"))
        sections.append({"name": rotor.name, "kind": rotor.kind,
                         "description": rotor.description, "source": rotor.source,
                         "rows": rows, "figures": figures})
    return sections
