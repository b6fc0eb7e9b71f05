"""The metrics of one drop, read out after its integration: each touch-down bearing's (from
what every step folded into its accumulators), their heat and life (:mod:`rotordrop.thermal`),
the faces', the AMBs' and the gaps', the relevitation and the switch, and the JSON they fill
(:func:`run_metrics`)."""

from __future__ import annotations

import math

import numpy as np

from ._version import __version__
from . import base_motion, kernels as K
from .drivers import worst_station
from .rotors.structure import Layout
from .run_plan import RunPlan
from .stations import bushing
from .thermal import (HEAT_KEYS, Folded, GrowthLoop, StationSeries, static_equivalent_load,
                      station_heat)
from .thermal import SERIES as THERMAL_SERIES

# relevitated: N = 0 and the journal within c/2 of the centre at every step from t_r to the end,
# and at least this much of the run after t_r (s)
RELEVITATION_HOLD_S = 0.2

# a rotor with faces: each station's axial keys (docs/model.md, "The axial direction")
AXIAL_KEYS = ("max_axial_force_N", "mean_axial_force_N", "first_axial_contact_s",
              "axial_contact_fraction")
# the keys of each station in the JSON's ``stations`` (the top-level keys are the worst's)
STATION_KEYS = ("max_radial_force_N", "max_radial_force_time_s", "mean_radial_force_N",
                "max_penetration_m", "first_contact_s", "contact_fraction", "contact_onsets",
                "backward_whirl_revolutions", "forward_whirl_revolutions", "response_form",
                "backward_whirl_s", "sustained_backward_whirl", "bouncing_stops_s", "impacts",
                "forms", *HEAT_KEYS, *bushing.OUTPUT_KEYS)


# thermal.SERIES as the records name them; None where the shaft's spin rate W goes (its
# column is the rotor's spin, not the station's)
HEAT_SERIES = tuple(None if key == "W" else key for key in THERMAL_SERIES)


def heat_stations(run: RunPlan) -> dict:
    """The touch-down bearings whose heat is counted: their parameters by name."""
    if run.structure is None:
        return {"A": run.params}
    return {st.name: st.params for st in run.structure.tdb}


def station_series(result, run: RunPlan, name: str, rows: slice) -> StationSeries:
    """Where :func:`rotordrop.thermal.station_heat` reads one station over ``rows`` of the
    records (during the run too: the arrays are read in place, the structure not rebuilt)."""
    records = result.records[rows]
    names = result.names
    if run.structure is None:
        columns = tuple(names.index(key or "psi_s_dot") for key in HEAT_SERIES)
        motion = tuple(names.index(k) for k in ("Xs", "Ys", "Xs_dot", "Ys_dot"))
        return StationSeries(records, columns, records, motion)
    s = run.structure
    st = next(st for st in s.tdb if st.name == name)
    columns = tuple(names.index(f"tdb.{name}.{key}" if key else f"{s.spins[st.spin]}_dot")
                    for key in HEAT_SERIES)
    npos = Layout.of(s).npos
    q, v = records[:, 1:1 + s.n], records[:, 1 + npos:1 + npos + s.n]
    motion = np.column_stack([q @ st.rows[0], q @ st.rows[1], v @ st.rows[0], v @ st.rows[1]])
    return StationSeries(records, columns, motion, (0, 1, 2, 3))


def heat_and_life(result, run, stations: dict, window_s: float | None = None,
                   t_end: float | None = None, totals: dict | None = None,
                   axial: dict | None = None) -> dict:
    """Each touch-down bearing's heat and life over the run
    (:func:`rotordrop.thermal.station_heat`): from what every step folded into the result's
    windows (``window_s`` s long, up to ``t_end``; ``totals`` each station's Miner's sum and
    friction heat at the end, :meth:`StructureDriver.heat_totals`), or from the recorded rows where
    the result keeps no windows (the scipy reference path); ``axial``: each face station's
    axial metrics (its largest face force loads the static safety). The temperatures, flash
    temperature, clearance and preload series at the rows go to ``result.heat_series`` (for
    the recording and the report)."""
    out, series = {}, {}
    t = result.time
    if len(t) == 0:
        return {name: {key: None for key in HEAT_KEYS} for name in stations}
    windows = np.asarray(result.windows)
    for i, (name, p) in enumerate(heat_stations(run).items()):
        arrays = station_series(result, run, name, slice(None))
        folded = None
        if window_s is not None and windows.size:
            rows = windows if windows.ndim == 2 else windows[i]
            folded = Folded(rows, window_s, t_end, None if totals is None else totals[name])
        face = (axial or {}).get(name)
        load = static_equivalent_load(stations[name]["max_radial_force_N"],
                                      face["max_axial_force_N"] if face else 0.0)
        heat = station_heat(p, t, arrays, load, folded)
        series[name] = heat.pop("series")
        out[name] = heat
    result.heat_series = series
    return out


class Growth:
    """thermal = on: after each block of the mechanics, the block's recorded rows go into the
    thermal network (:class:`rotordrop.thermal.GrowthLoop`) and the clearance and preload it
    gives go back into the driver's contact."""

    BLOCK_S = 1e-3       # the mechanics' longest block: the geometry is held over at most this
    MIN_BLOCK_S = 2e-5   # and its shortest
    # a block's change of clearance beyond this fraction of it halves the next block (a step
    # of penetration every block is an impulse of the model's making); below a quarter of it
    # the block doubles again (D20)
    STEP_LIMIT = 1e-3

    def __init__(self, run: RunPlan):
        self.run = run
        self.loop = GrowthLoop(heat_stations(run))
        self.clearance = {name: p.clearance for name, p in self.loop.params.items()}
        self.block_s = self.BLOCK_S
        self.shortest_block_s = self.BLOCK_S
        self.excess = 0.0   # the largest step (fraction of the clearance) in a shortest block

    def block_steps(self, dt: float) -> int:
        """The next block in steps of ``dt``."""
        return max(1, int(round(self.block_s / dt)))

    def report(self, metrics: dict) -> None:
        """Add the blocks' warning, if any, and the shortest block to a run's ``metrics``."""
        blocks = self.warnings()
        metrics["warnings"] += blocks
        metrics["integration_warned"] = metrics["integration_warned"] or bool(blocks)
        metrics["shortest_growth_block_s"] = self.shortest_block_s

    def warnings(self) -> list[str]:
        if self.excess <= self.STEP_LIMIT:
            return []
        return [f"thermal = on: the clearance changed by up to {self.excess:.2g} of itself in "
                f"one block of {self.MIN_BLOCK_S * 1e6:g} us, the shortest (more than "
                f"{self.STEP_LIMIT:g}): the growth outpaces the blocks, and each block's step of "
                "penetration is an impulse of the model's making"]

    def feed(self, result, driver, y, rows: int) -> bool:
        """Fold in the rows up to ``rows`` and set the geometry they give; whether any were."""
        first = self.loop.row
        if rows - 1 <= first:
            return False
        span = slice(first, rows)
        step = 0.0
        series = {name: station_series(result, self.run, name, span)
                  for name in self.loop.params}
        for name, (clearance, preload) in self.loop.advance(result.records[span, K.REC_T],
                                                            series).items():
            p = self.loop.params[name]
            step = max(step, abs(clearance - self.clearance[name]) / p.clearance)
            self.clearance[name] = clearance
            driver.set_geometry(name, clearance, preload, y)
        if step > self.STEP_LIMIT and self.block_s <= self.MIN_BLOCK_S:
            self.excess = max(self.excess, step)
        if step > self.STEP_LIMIT:
            self.block_s = max(self.MIN_BLOCK_S, 0.5 * self.block_s)
        elif step < 0.25 * self.STEP_LIMIT:
            self.block_s = min(self.BLOCK_S, 2.0 * self.block_s)
        self.shortest_block_s = min(self.shortest_block_s, self.block_s)
        return True


def rub_warnings(gaps: dict) -> list[str]:
    """The warnings of the watched clearances (JSON ``gaps``) that a run passed."""
    return [f"{name}: the rotor passed this clearance at t = {gap['first_rub_s']:.6g} s (by "
            f"{-gap['min_clearance_m']:.3g} m at most); the model has no contact there, so what "
            "follows is not what the machine would do"
            for name, gap in gaps.items() if gap["first_rub_s"] is not None]


def run_metrics(result, run: RunPlan, driver, y, counts, status_code, status,
             wall) -> dict:
    p = run.params
    t_end = counts["t_end"]
    done = counts["steps"]
    stations = driver.station_metrics(y, t_end)
    worst = worst_station(stations) if stations else None
    top = stations[worst] if worst else {}
    # the stations' warnings concern the integration (friction chatter); the rotor's loading
    # and the clearances passed do not (they say nothing of the audit)
    integration = [w if len(stations) == 1 else f"tdb.{name}: {w}"
                   for name, m in stations.items() for w in m["warnings"]]
    warnings = run.rotor.warnings() + integration
    gaps = driver.gap_metrics()
    warnings += rub_warnings(gaps)
    ambs = driver.amb_station_metrics()
    if ambs:  # the AMB keys of the run: the largest over the planes
        amb = {key: max(a[key] for a in ambs.values()) for key in next(iter(ambs.values()))}
    else:
        amb = {"max_amb_force_N": 0.0, "max_control_current_A": 0.0,
               "amb_saturated_fraction": 0.0}
    reason = ""
    if status_code == K.STATUS_NONFINITE:
        reason = f"diverged: non-finite state at t = {t_end:.9g} s"
    elif status_code == K.STATUS_STEP_UNDERFLOW:
        floor = counts["step_floor_s"]
        fixed = counts["min_step_floor_s"]
        which = (f"its floor of {fixed:g} s" if floor <= fixed else
                 f"its floor of {floor:.3g} s, {K.DP_MIN_STEP_ULPS:g} spacings of the "
                 "floating-point time there")
        reason = (f"step_too_small: the adaptive solver's step fell below {which} at "
                  f"t = {t_end:.9g} s (a contact or friction law stiffer than an explicit step "
                  "can follow; the results stop there)")
    elif status_code == K.STATUS_EVALUATIONS:
        reason = (f"evaluations_exhausted: the adaptive solver spent its budget of "
                  f"{counts['max_evaluations']} right-hand-side evaluations at t = "
                  f"{t_end:.9g} s of {run.duration:g} s (--max-evaluations; the results stop "
                  "there)")
    elif status_code == K.STATUS_PENETRATION:
        clearance = (p.clearance if run.structure is None
                     else ", ".join(f"{st.params.clearance:g}" for st in run.structure.tdb))
        reason = (f"diverged: penetration beyond the clearance ({clearance} m) at "
                  f"t = {t_end:.9g} s")
    elif status == "interrupted":
        reason = f"interrupted at t = {t_end:.9g} s"
    axial, axial_run = driver.axial_metrics(y, t_end)
    totals = driver.heat_totals(y)
    heat = heat_and_life(result, run, stations, run.steps_per_window * run.dt, t_end,
                          totals, axial)
    kinds = heat_stations(run)
    for name, m in stations.items():
        m.update({key: heat[name][key] for key in HEAT_KEYS})
        face_slip = None
        if name in axial:  # a rotor with faces: the face's heat beside the radial contact's
            face = dict(axial[name])
            m["friction_heat_J"] = {**m["friction_heat_J"], "face": face.pop("face_heat_J")}
            face_slip = face.pop("face_slip_work", None)
            m.update(face)
        # a bushing's wear in place of its fatigue life (null on a ring or a ball set)
        m.update(bushing.outputs(kinds[name], totals[name]["slip_work"], face_slip))
    # the heat figures are folded at every step; what still depends on the recording
    recording_dependent = ([] if p.thermal != "on" else [
        "thermal = on: the growth is fed back block by block from the recorded rows, so the "
        "trajectory and every heat figure depend on --record-every"])
    t_lev = driver.levitated_since()
    # to half a step: a run's end, steps times dt, is rounded (200000 x 1e-6 < 0.2)
    relevitated = bool(t_lev >= 0.0 and t_end - t_lev >= RELEVITATION_HOLD_S - 0.5 * run.dt)
    switch_t = driver.switch_time()
    return {
        "name": result.name,
        "status": status,
        "status_message": reason or "ok",
        "write_errors": [],
        "warnings": warnings,
        "friction_chatter_steps": sum(m["friction_chatter_steps"] for m in stations.values()),
        "integration_warned": bool(integration),
        **{key: top[key] for key in (
            "max_radial_force_N", "max_radial_force_time_s", "mean_radial_force_N",
            "max_penetration_m", "max_penetration_time_s", "first_contact_s",
            "contact_fraction", "contact_onsets", "backward_whirl_revolutions",
            "forward_whirl_revolutions", "net_contact_angle_rad", "response_form",
            "dominant_form", "forms", "form_time_s", "longest_stretch_s", "backward_whirl_s",
            "sustained_backward_whirl", "bouncing_stops_s", *HEAT_KEYS,
            *bushing.OUTPUT_KEYS)},
        **driver.spins(y, worst),
        "energy": driver.energy(y),
        "invariants": top["invariants"],
        "heat_recording_dependent": recording_dependent,
        "impacts": top["impacts"],
        "rotor": run.rotor.name,
        "engine": result.engine,
        "worst_station": worst,
        "stations": {name: {key: m[key] for key in STATION_KEYS + tuple(AXIAL_KEYS if axial
                                                                       else ())} | (
            {"amb": ambs[name]} if name in ambs and len(stations) > 1 else {})
            for name, m in stations.items()},
        "amb_stations": ambs,
        "max_tilt_rad": driver.max_tilt(),
        **axial_run,
        "gaps": gaps,
        "base": (base_motion.summary(run.rotor.base, run.duration) if run.rotor.base
                 else None),
        "relevitated": relevitated,
        "relevitation_time_s": float(t_lev) if relevitated else None,
        **amb,
        "switch_time_s": (float(switch_t) if math.isfinite(switch_t) and switch_t <= t_end
                          else None),
        "steps": int(done),
        "rhs_evaluations": counts["rhs_evaluations"],
        "rejected_steps": counts["rejected_steps"],
        "min_step_s": counts["min_step_s"],
        "max_step_s": counts["max_step_s"],
        **{key: counts[key] for key in ("contact_events", "event_retakes", "unlanded_events",
                                        "max_landing_delta_m", "max_evaluations")
           if key in counts},
        **run.solver.to_dict(),
        "wall_s": wall,
        "ns_per_step": 1e9 * wall / done if done else None,
        "params": p.to_dict(),
        "control": result.control,
        "then": result.then,
        "switch_at": result.switch_at,
        "actuator": p.actuator,
        "force_N": result.force,
        "duration_s": run.duration,
        "until_stop": run.stop_speed is not None,
        "stop_speed_rad_s": run.stop_speed,
        "stopped_at_s": result.stopped_at,
        "dt_s": run.dt,
        "record_every": run.record_every,
        "rrd": result.rrd_path,
        "version": __version__,
    }
