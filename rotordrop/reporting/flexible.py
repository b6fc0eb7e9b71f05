"""The report's section "A flexible rotor": ROSS's ``rotor_example()`` converted (the shipped
``ross-example``, and ``ross-example-bearings`` on ROSS's own bearings) and dropped.

:func:`flexible` runs what the section shows (each run cached in the report's work folder): the
Campbell diagram of the rotor on its bearings beside ROSS's own (when ROSS is installed); a drop
with each strategy, station by station, against the rigid rotor of the same mass, inertias and
stations; which modes the impacts excite (each mode pair's energy over time); and the peak
bending stress and deflection at the disks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..closed_loop import campbell, campbell_figure
from ..params import Params
from ..rotors import Rotor
from ..rotors.modal import bending_stress, deflection, modal_energies, mode_pairs
from ..rotors.structure import build

# the paper's 40 N against its rotor's 54.9 N weight, at this rotor's 432.5 N a plane
FORCE_PER_PLANE = 315.0
STRATEGIES = (("none", 0.0), ("velocity", FORCE_PER_PLANE), ("whirl", FORCE_PER_PLANE))
ROTOR = "ross-example"
ON_BEARINGS = "ross-example-bearings"


@dataclass(frozen=True)
class FlexiblePlan:
    """Durations and speeds of the section (``quick`` shrinks them for tests)."""

    case_s: float = 1.0
    solver: str = "adaptive"
    speeds: tuple = tuple(float(w) for w in np.linspace(0.0, 1200.0, 13))

    @classmethod
    def quick(cls):
        return cls(case_s=0.05, speeds=(0.0, 600.0, 1200.0))


def _svg(fig) -> str:
    from .figures import svg
    return svg(fig)


def ross_campbell(speeds) -> list[dict] | None:
    """ROSS's own Campbell diagram of ``rotor_example()`` (its lateral modes, Hz), or None
    when ROSS is not installed."""
    from ..errors import ParameterError
    from ..checks.ross_checks import ross_lateral_modes
    try:
        from ..rotors.from_ross import import_ross
        ross = import_ross()
    except ParameterError:
        return None
    model = ross.rotor_example()
    result = model.run_campbell(np.asarray(speeds, dtype=float), frequencies=10)
    rows = []
    for w in speeds:
        for m in ross_lateral_modes(result.modal_results[w]):
            rows.append({"speed_rad_s": float(w), "frequency_hz": m["frequency_hz"],
                         "whirl": m["whirl"]})
    return rows


def campbell_beside_ross(ours: list[dict], ross: list[dict] | None, top_hz: float) -> str:
    fig = campbell_figure([r for r in ours if r["frequency_hz"] <= top_hz],
                          "ROSS's rotor_example on its bearings: rotordrop (points) and ROSS "
                          "(crosses)" if ross else "ROSS's rotor_example on its bearings "
                          "(ROSS not installed here: its own diagram is absent)")
    ax = fig.axes[0]
    if ross:
        pts = [(r["speed_rad_s"], r["frequency_hz"]) for r in ross if r["frequency_hz"] <= top_hz]
        if pts:
            x, y = zip(*pts)
            ax.plot(x, y, "x", color="k", ms=4.0, mew=0.7, label="ROSS run_campbell")
    ax.set_ylim(0, top_hz)
    return _svg(fig)


def _station_rows(label: str, rotor_label: str, result) -> list[dict]:
    m = result.metrics
    return [{"case": label, "rotor": rotor_label, "station": name,
             **{k: s[k] for k in ("max_radial_force_N", "mean_radial_force_N",
                                  "backward_whirl_revolutions", "backward_whirl_s",
                                  "response_form")},
             "max_tilt_rad": m["max_tilt_rad"], "rrd": m.get("rrd"),
             # a drop whose contact ran past the model's range ends early: say where
             "end": "" if m["status"] == "ok" else m["status_message"]}
            for name, s in m["stations"].items()]


def modal_energy_figure(result, structure, pairs, title: str) -> str:
    """The energy of each flexible mode pair over the drop (J, log), the five that reach the
    most."""
    from .figures import envelope, pyplot
    plt = pyplot()
    energy = _energies(result, structure)
    flexible = [p for p in pairs if p["kind"] != "rigid"]
    top = sorted(flexible, key=lambda p: -energy[:, p["pair"]].max())[:5]
    fig, ax = plt.subplots(figsize=(6.4, 2.6))
    t = result.time
    for p, colour in zip(top, ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b")):
        tt, lo, hi = envelope(t, energy[:, p["pair"]])
        ax.fill_between(tt, np.maximum(lo, 1e-12), np.maximum(hi, 1e-12), color=colour,
                        alpha=0.6, lw=0.3, rasterized=True,
                        label=f"{p['kind']} {p['frequency_hz']:.4g} Hz")
    ax.set_yscale("log")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("energy of the mode pair (J)")
    ax.legend(fontsize=6, loc="lower right")
    ax.set_title(title, fontsize=8)
    return _svg(fig)


def _energies(result, structure) -> np.ndarray:
    """Each mode pair's energy (J) at each recorded row of a run, shape (rows, r)."""
    from ..rotors.structure import Layout
    n = structure.n
    npos = Layout.of(structure).npos
    return modal_energies(structure, result.records[:, 1:1 + n],
                          result.records[:, 1 + npos:1 + npos + n])


def _mode_table(results: dict, structure, pairs) -> list[dict]:
    """Each flexible mode pair: its frequency, kind and, per strategy, its peak energy and its
    share of the flexible pairs' energy averaged over the drop."""
    rows = {p["pair"]: {"mode": p["pair"], "frequency_hz": p["frequency_hz"],
                        "kind": p["kind"]} for p in pairs if p["kind"] != "rigid"}
    for control, result in results.items():
        energy = _energies(result, structure)
        flexible = list(rows)
        total = energy[:, flexible].mean(axis=0).sum()
        for k in flexible:
            rows[k][f"{control}_peak_J"] = float(energy[:, k].max())
            rows[k][f"{control}_share"] = (float(energy[:, k].mean() / total) if total > 0
                                           else 0.0)
    return sorted(rows.values(), key=lambda r: r["frequency_hz"])


def flexible(out, plan: FlexiblePlan, workers=None) -> dict:
    """Run (or read from the cache) what the section shows, its drops side by side on
    ``workers`` processes; return its tables and figures."""
    from ..checks.ross_checks import rigid_version
    from .runs import recorded_runs
    from .two_planes import station_figures
    rotor = Rotor.load(ROTOR)
    rigid = rigid_version(rotor)
    structure = build(rotor, Params())
    pairs = mode_pairs(structure)
    figures, stations, stress_rows = {}, [], []
    results = {}
    drop = {"duration": plan.case_s, "record_every": 100, "interval_s": 1e-3,
            "solver": plan.solver}
    runs = recorded_runs(out, {
        **{f"{ROTOR}-{c}": dict(drop, rotor=ROTOR, control=c, force=f) for c, f in STRATEGIES},
        **{f"{ROTOR}-rigid-{c}": dict(drop, rotor=rigid, control=c, force=f)
           for c, f in STRATEGIES}}, workers)
    for control, force in STRATEGIES:
        label = control + (f", {force:g} N per plane" if force else "")
        flex = runs[f"{ROTOR}-{control}"]
        stiff = runs[f"{ROTOR}-rigid-{control}"]
        results[control] = flex
        stations += _station_rows(label, "flexible", flex) + _station_rows(label, "rigid",
                                                                            stiff)
        for key, fig in station_figures(flex, f"{ROTOR}, {control}").items():
            if key != "tilt":
                figures[f"flexible-{control}-{key}"] = fig
        figures[f"flexible-{control}-modes"] = modal_energy_figure(
            flex, structure, pairs, f"{ROTOR}, {control}: the five flexible mode pairs that "
            "take the most energy")
        q = flex.records[:, 1:1 + structure.n]
        sigma = bending_stress(structure, q)
        bent = deflection(structure, q)
        for j, node in enumerate(structure.extras["stress_nodes"]):
            stress_rows.append({"case": label, "node": int(node),
                                "max_stress_MPa": float(sigma[:, j].max()) / 1e6,
                                "initial_stress_MPa": float(sigma[0, j]) / 1e6,
                                "max_deflection_um": float(bent[:, int(node)].max()) * 1e6,
                                "initial_deflection_um": float(bent[0, int(node)]) * 1e6})
    modes = _mode_table(results, structure, pairs)
    on_bearings = build(Rotor.load(ON_BEARINGS), Params())
    ours = campbell(on_bearings, plan.speeds)
    ross = ross_campbell(plan.speeds)
    figures["flexible-campbell"] = campbell_beside_ross(ours, ross, 400.0)
    mm = rotor.matrices
    return {"stations": stations, "stress": stress_rows, "modes": modes, "figures": figures,
            "plan": plan, "ross_available": ross is not None, "force": FORCE_PER_PLANE,
            "rotor": {"name": ROTOR, "provenance": rotor.provenance, "coordinates": mm.n,
                      "nodes": mm.nodes, "free_free_hz": sorted({round(p["frequency_hz"], 2)
                                                                 for p in pairs
                                                                 if p["kind"] == "flexible"}),
                      "rigid": rigid.values},
            "campbell_rows": len(ours), "ross_rows": len(ross or [])}
