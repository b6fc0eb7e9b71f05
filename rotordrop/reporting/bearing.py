"""The report's section "The bearing itself": the paper's drop and the flywheel's on Table 1's
lumped ring, on a ball set (``bearing_model = balls``) of the same bore and on a bushing
(``bearing_model = bushing``: the ring held still, worn by Archard's law), side by side: their
drops (with the bushing's wear), the threshold force of each strategy on the ring and the ball
set, and the ball-pass frequency in the housing's spectrum as the rotor rolls on the balls.

The ball set is a 6205's (the CWRU data's, ``rotordrop bearing show 6205``) made geometrically
similar at the 30 mm bore of Table 1's ring (the catalogue has no 30 mm ball set), with the
middle of the normal clearance; everything else as Table 1. The drops run on the studies' case
engine (cached and resumable in the report's work folder).
"""

from __future__ import annotations

from dataclasses import dataclass

CLEARANCE = 1.2e-5  # m, Pd
CASES = (("paper", "velocity", 40.0), ("paper", "whirl", 40.0), ("flywheel", "velocity", 40.0),
         ("flywheel", "whirl", 40.0))
STATION_KEYS = ("max_radial_force_N", "mean_radial_force_N", "first_contact_s",
                "response_form", "sustained_backward_whirl", "backward_whirl_s",
                "wear_depth_m", "drops_to_wear_limit", "drops_to_l10")
# the bearings each drop lands on
MODELS = ("lumped", "balls", "bushing")


@dataclass(frozen=True)
class BearingPlan:
    """The section's size (``quick`` shrinks it for tests): the drops' length and solver, the
    force sweeps' grid (N per plane) and drop length, the rolling run's length (s)."""

    duration_s: float = 1.0
    solver: str = "adaptive"
    sweep_forces: tuple = tuple(float(f) for f in range(0, 61, 5))
    sweep_s: float = 5.0
    rolling_s: float = 1.2

    @classmethod
    def quick(cls):
        return cls(duration_s=0.05, sweep_forces=(0.0, 40.0), sweep_s=0.05, rolling_s=0.3)


def ball_set() -> dict:
    """The section's ball set as parameter keys: a 6205 similar at Table 1's bore."""
    from ..bearings.catalogue import similar
    from ..params import Params
    return {"bearing_model": "balls", **similar("6205", 2.0 * Params().Rb), "Pd": CLEARANCE}


def _params(rotor: str, model: str) -> dict:
    if model == "lumped":
        return {}
    keys = ball_set() if model == "balls" else {"bearing_model": "bushing"}
    if rotor == "paper":
        return keys
    return {f"tdb.{s}.{k}": v for s in "AB" for k, v in keys.items()}


def the_bearing_itself(out, plan: BearingPlan, workers=None) -> dict:
    """Run (or read) the drops; return the section's rows and the ball set's figures."""
    from ..params import Params, ball_set as params_ball_set
    from ..solvers import solver_options
    from ..studies.sweeps import case_runner, make_case, sweep
    from .runs import study_folder
    labels = [(rotor, control, force, model) for rotor, control, force in CASES
              for model in MODELS]
    cases = [make_case(control, force, _params(rotor, model), duration=plan.duration_s,
                       record_every=1000, solver=solver_options(plan.solver), rotor=rotor)
             for rotor, control, force, model in labels]
    with case_runner(study_folder(out, "bearing-itself"), workers) as run:
        drops = run(cases)
    rows = [{"rotor": rotor, "control": control, "force": force, "model": model,
             "station": name, "engine": drop["engine"],
             "audit": drop["energy"]["relative_residual"],
             **{k: s.get(k) for k in STATION_KEYS}}
            for (rotor, control, force, model), drop in zip(labels, drops)
            for name, s in drop["stations"].items()]
    thresholds = {}
    for model in ("lumped", "balls"):
        swept = sweep(controls=("velocity", "whirl"), grid=[("force", list(plan.sweep_forces))],
                      params=_params("paper", model), duration=plan.sweep_s,
                      out=study_folder(out, f"bearing-itself-sweep-{model}"), rrd=False,
                      workers=workers, record_every=1000, solver=plan.solver,
                      name=f"paper force sweep on the {model} bearing")
        thresholds[model] = {t["control"]: t for t in swept["thresholds"]}
    spectrum = _rolling_spectrum(plan.rolling_s)
    table1 = Params()
    on_balls = table1.replace(**ball_set())
    balls = params_ball_set(on_balls)
    weight = (table1.Md + table1.Ms) * table1.g  # the paper's rotor at rest
    return {"plan": plan, "rows": rows, "ball_set": ball_set(), "K_ball": balls.K_ball,
            "kb": table1.Kb, "at_weight": balls.under_load(weight), "weight_N": weight,
            "C_N": balls.dynamic_rating(), "C0_N": balls.static_rating(),
            "thresholds": thresholds, "spectrum_figure": spectrum["figure"],
            "rolling": spectrum["rolling"]}


def _rolling_spectrum(duration: float) -> dict:
    """The check ``ball_pass_frequency``'s rolling run, its housing's spectrum as a figure."""
    from ..checks.bearing_checks import ROLLING_WINDOW, housing_spectrum, rolling_params
    from ..simulation import simulate
    from .figures import pyplot, svg
    plt = pyplot()
    r = simulate(params=rolling_params(), control="velocity", force=40.0, duration=duration,
                 record_every=20, rrd=False)
    s = housing_spectrum(r, min(ROLLING_WINDOW, 0.5 * duration))
    fig, ax = plt.subplots(figsize=(7, 3))
    shown = s["frequency_hz"] <= 3.0 * s["ball_pass_hz"]
    ax.semilogy(s["frequency_hz"][shown][1:], s["amplitude"][shown][1:], lw=0.8)
    ax.axvline(s["ball_pass_hz"], color="r", ls=":", label=f"Z theta_c'/(2 pi) = "
               f"{s['ball_pass_hz']:.1f} Hz")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|FFT of Xh| (m)")
    ax.legend(loc="upper right")
    fig.tight_layout()
    rolling = {k: v for k, v in s.items() if k not in ("frequency_hz", "amplitude")}
    return {"figure": svg(fig), "rolling": {**rolling, "duration_s": duration}}
