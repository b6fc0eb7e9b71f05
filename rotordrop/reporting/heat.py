"""The report's section "Heat and life": what one drop costs the touch-down bearing.

:func:`heat_and_life` runs what the section shows (each run cached in the report's work folder):
the paper's rotor dropped at 1000 rad/s and run until it stops, with each strategy (the
temperatures, the flash temperature, the clearance; the heat, the life one drop uses, the drops
to L10, the static safety); and a drop where growth matters, with ``thermal = on`` against
``off``: a machine in vacuum (the journal and the housing nearly insulated) dropped at
3000 rad/s under velocity damping, where the journal's sleeve takes most of the sliding heat.
"""

from __future__ import annotations

from dataclasses import dataclass


from ..params import Params

STRATEGIES = (("none", 0.0), ("velocity", 40.0), ("whirl", 40.0))
# a vacuum machine: the journal's sleeve conducts into a hollow hub, the housing radiates
VACUUM = {"G_journal": 0.5, "G_housing": 0.2}
GROWTH_SPEED = 3000.0   # rad/s
BODIES = ("journal sleeve", "inner ring", "outer ring and housing")
COLOURS = ("#c44e52", "#4c72b0", "#55a868")


@dataclass(frozen=True)
class HeatPlan:
    """Time limits of the section's runs (``quick`` shrinks them for tests)."""

    limit_s: float = 10.0          # a coast-down's time limit
    growth_limit_s: float = 20.0   # the growth case's
    solver: str = "adaptive"
    stop_speed: float = 1.0

    @classmethod
    def quick(cls):
        return cls(limit_s=0.2, growth_limit_s=0.2)


def _svg(fig) -> str:
    from .figures import svg
    return svg(fig)


def _row(label: str, result) -> dict:
    m = result.metrics
    heat = m["friction_heat_J"]
    return {"case": label, "stopped_at_s": m["stopped_at_s"], "end_s": float(result.time[-1]),
            "final_spin_rad_s": m["final_spin_rad_s"],
            "max_radial_force_N": m["max_radial_force_N"],
            "mean_radial_force_N": m["mean_radial_force_N"],
            "response_form": m["response_form"], "backward_whirl_s": m["backward_whirl_s"],
            "sliding_J": heat["sliding"], "rolling_J": heat["rolling"],
            "ring_rotation_J": heat["ring_rotation"],
            **{k: m[k] for k in ("max_flash_temperature_K", "max_flash_temperature_time_s",
                                 "max_journal_temperature_K", "max_ring_temperature_K",
                                 "min_clearance_m", "max_preload_N", "l10_fraction",
                                 "drops_to_l10", "static_safety")},
            "rrd": m.get("rrd")}


def coast_down_figure(result, title: str) -> str:
    """The bulk temperatures and the flash temperature (top) and the clearance (bottom) of a
    run's touch-down bearing over time."""
    from .figures import envelope, pyplot
    plt = pyplot()
    series = result.heat()["A"]
    t = result.time
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 4.2), sharex=True)
    tt, lo, hi = envelope(t, series["flash_K"])
    top.fill_between(tt, lo, hi, color="#dd8452", alpha=0.6, lw=0.3, rasterized=True,
                     label="flash (hotter surface)")
    for j, (body, colour) in enumerate(zip(BODIES, COLOURS)):
        top.plot(t, series["temperatures_K"][:, j], color=colour, lw=1.0, label=body)
    top.set_ylabel("temperature (K)")
    top.legend(fontsize=6, loc="upper right")
    bottom.plot(t, series["clearance_m"] * 1e6, color="#4c72b0", lw=1.0)
    bottom.set_ylabel("clearance (um)")
    bottom.set_xlabel("t (s)")
    top.set_title(title, fontsize=8)
    fig.tight_layout()
    return _svg(fig)


def growth_figure(off, on, title: str) -> str:
    """The journal's temperature and the clearance with and without the growth fed back."""
    from .figures import pyplot
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 4.0), sharex=True)
    for result, label, style in ((off, "thermal = off", "-"), (on, "thermal = on", "--")):
        series = result.heat()["A"]
        top.plot(result.time, series["temperatures_K"][:, 0], style, color="#c44e52", lw=1.0,
                 label=f"journal sleeve, {label}")
        bottom.plot(result.time, series["clearance_m"] * 1e6, style, color="#4c72b0", lw=1.0,
                    label=label)
    top.set_ylabel("temperature (K)")
    top.legend(fontsize=6)
    bottom.set_ylabel("clearance (um)")
    bottom.set_xlabel("t (s)")
    bottom.legend(fontsize=6)
    top.set_title(title, fontsize=8)
    fig.tight_layout()
    return _svg(fig)


# the site keeps one recording of this section (the uncontrolled coast-down), a row every 5 ms
# (the temperatures change over seconds; the figures use every recorded row)
RRD_INTERVAL_S = 5e-3


def heat_and_life(out, plan: HeatPlan) -> dict:
    """Run (or read from the cache) what the section shows; return its tables and figures."""
    from .runs import recorded
    figures, rows = {}, []
    for control, force in STRATEGIES:
        label = control + (f" {force:g} N" if force else "")
        r = recorded(out, f"heat-{control}", plan.limit_s, 100, interval_s=RRD_INTERVAL_S,
                     on_site=control == "none",
                     control=control, force=force, solver=plan.solver, until_stop=True,
                     stop_speed=plan.stop_speed)
        rows.append(_row(label, r))
        figures[f"heat-{control}"] = coast_down_figure(
            r, f"paper rotor, {label}: dropped at 1000 rad/s, run until it stops")
    growth = {}
    for thermal in ("off", "on"):
        p = Params(omega0=GROWTH_SPEED, thermal=thermal, **VACUUM)
        growth[thermal] = recorded(out, f"heat-growth-{thermal}", plan.growth_limit_s, 100,
                                   params=p, interval_s=RRD_INTERVAL_S, on_site=False,
                                   control="velocity", force=40.0,
                                   solver=plan.solver, until_stop=True,
                                   stop_speed=plan.stop_speed)
    figures["heat-growth"] = growth_figure(
        growth["off"], growth["on"], f"velocity 40 N from {GROWTH_SPEED:g} rad/s in vacuum "
        f"(G_journal {VACUUM['G_journal']:g}, G_housing {VACUUM['G_housing']:g} W/K)")
    off, on = growth["off"].metrics, growth["on"].metrics
    change = {k: (on[k] / off[k] - 1.0) if off[k] else None
              for k in ("max_radial_force_N", "mean_radial_force_N")}
    change["backward_whirl_s"] = on["backward_whirl_s"] - off["backward_whirl_s"]
    growth_rows = [_row(f"thermal = {k}", growth[k]) for k in ("off", "on")]
    p = Params()
    return {"rows": rows, "growth_rows": growth_rows, "change": change, "figures": figures,
            "plan": plan, "vacuum": VACUUM, "growth_speed": GROWTH_SPEED,
            "bearing": {"C": p.bearing_C, "C0": p.bearing_C0, "width": p.bearing_width},
            "growth_block_s": on.get("shortest_growth_block_s"),
            "clearance_m": p.clearance}
