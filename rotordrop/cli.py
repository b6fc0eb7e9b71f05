"""The ``rotordrop`` command: ``rotordrop simulate`` runs one drop, ``rotordrop sweep`` a grid of
drops, ``rotordrop sensitivity`` a global sensitivity study (SALib), ``rotordrop recontrol`` the
recontrol maps, ``rotordrop discrepancy`` the search for a
slip in Table 1, ``rotordrop report`` renders the HTML report,
``rotordrop params`` lists the parameter keys.

Bad input, and an output path that cannot be written, are answered before any work with one
line on stderr that names the parameter or path, the value and what is allowed, and exit code
2; a run that diverges, or whose adaptive step falls below its floor or spends its budget of
evaluations (``step_too_small``, ``evaluations_exhausted``), exits with 3; an output that fails
while or after it is written (a full disk) with 4, after one line naming the file and the reason, with every other output written
and the metrics on stdout (and in ``--json``, status ``write_failed``); Ctrl-C exits with 130.
Whatever was computed is written before the command exits.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

from ._version import __version__
from . import base_motion
from .bearings.catalogue import names as bearing_names
from .io import OutputError, check_file, check_folder, write_json_atomic
from .params import CONTROLS, ParameterError, Params, describe, load_toml, parse_assignment
from .rotors import SHIPPED, Rotor
from .solvers import DEFAULTS, SOLVERS

EXIT_OK, EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_WRITE_FAILED, EXIT_INTERRUPTED = 0, 2, 3, 4, 130


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit code 2."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _float(flag):
    def convert(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag}={text!r} is not allowed: give a number")
        return value
    return convert


def _nodes(flag):
    def parse(text):
        try:
            return [int(v) for v in text.split(",") if v.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {text!r} is not allowed: give node "
                                             "numbers NODE,NODE") from None
    return parse


def _positive(flag):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not value > 0:
            raise argparse.ArgumentTypeError(f"{flag} {text!r} is not allowed: give a number "
                                             "> 0")
        return value
    return parse


def _unbalance(text):
    try:
        node, me, phase = text.split(",")
        value = (int(node), float(me), float(phase))
        if value[1] < 0 or not (math.isfinite(value[1]) and math.isfinite(value[2])):
            raise ValueError
        return value
    except ValueError:
        raise argparse.ArgumentTypeError(f"--unbalance {text!r} is not allowed: give "
                                         "NODE,ME,PHASE (me >= 0 in kg m, phase in rad)") from None


def _whole(flag, low=1):
    def convert(text):
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag}={text!r} is not allowed: give a whole "
                                             f"number >= {low}")
    return convert


def _add_solver_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--solver", default="rk4", choices=SOLVERS,
                        help="rk4: the fixed step --dt (default, the reference); adaptive: "
                             "Dormand-Prince 5(4) with error control and contact events")
    parser.add_argument("--rtol", type=_float("--rtol"), metavar="R",
                        help=f"adaptive: relative tolerance (default {DEFAULTS['rtol']:g})")
    parser.add_argument("--atol", type=_float("--atol"), metavar="M",
                        help=f"adaptive: absolute tolerance of the displacements in m (default "
                             f"{DEFAULTS['atol']:g}; the other states' follow)")
    parser.add_argument("--max-step", type=_float("--max-step"), metavar="S",
                        help=f"adaptive: largest step in s (default {DEFAULTS['max_step']:g})")
    parser.add_argument("--stick-tau", type=_float("--stick-tau"), metavar="S",
                        help="adaptive: relaxation time of the semi-implicit stick treatment "
                             f"in s, 0 for none (default {DEFAULTS['stick_tau']:g})")


def solver_from_args(args) -> dict:
    """The integrator keyword arguments of simulate(), sweep() and the studies."""
    return {"solver": args.solver, "rtol": args.rtol, "atol": args.atol,
            "max_step": args.max_step, "stick_tau": args.stick_tau}


def _add_rotor_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--rotor", default="paper", metavar="FILE|NAME",
                        help="the rotor: a rotor file or " + ", ".join(SHIPPED)
                             + " (default: paper)")
    parser.add_argument("--params", metavar="FILE", help="TOML file of parameter keys")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override one parameter, or a rotor key (tdb.B.offset_x, "
                             "rotor.Jt, base.pulse.1.peak_g; repeatable)")
    parser.add_argument("--base", metavar="FILE",
                        help="the base's motion: a TOML file whose [base] table holds "
                             "[[base.pulse]] entries (axis, shape, peak or peak_g, duration, "
                             "start); it replaces the rotor file's [base]")


def _add_step_flags(parser: argparse.ArgumentParser) -> None:
    """--duration, --dt and --record-every: each drop's time, RK4 step and recording."""
    parser.add_argument("--duration", type=_float("--duration"), default=5.0,
                        metavar="S", help="simulated time in s (default: 5)")
    parser.add_argument("--dt", type=_float("--dt"), default=1e-6, metavar="S",
                        help="RK4 step in s (default: 1e-6)")
    parser.add_argument("--record-every", type=_whole("--record-every"), default=10,
                        metavar="K", help="record every K steps (default: 10)")


def _add_cluster_flags(parser: argparse.ArgumentParser) -> None:
    """--workers and --scheduler: where a study's drops run."""
    parser.add_argument("--workers", type=_whole("--workers"), metavar="N",
                        help="local worker processes (default: every core)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run on an existing Dask cluster, e.g. tcp://HOST:8786")


def _add_run_flags(parser: argparse.ArgumentParser, controls_list: bool = False) -> None:
    if controls_list:
        parser.add_argument("--control", default="velocity", metavar="C1,C2",
                            help="AMB control strategies, comma-separated, from "
                                 + ", ".join(CONTROLS) + " (default: velocity)")
    else:
        parser.add_argument("--control", default="velocity", choices=CONTROLS,
                            help="AMB control strategy (default: velocity)")
    parser.add_argument("--force", type=_float("--force"), default=40.0, metavar="N",
                        help="AMB force magnitude fm in N (default: 40)")
    parser.add_argument("--then", metavar="LAW", help="a second control law (" + ", ".join(
        CONTROLS) + "), in force from --switch-at on")
    parser.add_argument("--switch-at", metavar="S|auto", help="time of the switch to --then "
                        "in s, or auto: once the journal has stayed in the lower half of the "
                        "bearing for switch_hold_s (default 0.05 s) with the AMB on")
    _add_step_flags(parser)
    _add_solver_flags(parser)
    _add_rotor_flags(parser)
    if controls_list:
        parser.add_argument("--rrd", metavar="DIR", help="folder of the cases' Rerun "
                            "recordings (default: OUT/rrd)")
    else:
        parser.add_argument("--rrd", metavar="PATH", help="Rerun recording to write "
                            "(default: NAME.rrd)")
    parser.add_argument("--no-rrd", action="store_true", help="write no Rerun recording")
    parser.add_argument("--name", metavar="NAME", help="name of the run")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="rotordrop", description="Drop of a magnetic-bearing rotor onto its "
                     "touch-down bearings (Zhang & Xu 2024), verified and reported.")
    parser.add_argument("--version", action="version", version=f"rotordrop {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, required=True,
                                metavar="{simulate,sweep,sensitivity,recontrol,discrepancy,report,"
                                        "params,"
                                        "rotors,rotor,bearing,modes,compile}")
    sim = sub.add_parser("simulate", help="simulate one drop")
    _add_run_flags(sim)
    sim.add_argument("--json", metavar="PATH", help="write the metrics as JSON")
    sim.add_argument("--save", metavar="PATH", help="write the whole result (.npz)")
    sim.add_argument("--until-stop", action="store_true", help="run until the spin falls below "
                     "--stop-speed (checked every 10 ms), --duration being the time limit")
    sim.add_argument("--stop-speed", type=_float("--stop-speed"), default=1.0,
                     metavar="RAD_S", help="--until-stop: the spin at which the run ends "
                     "(default: 1 rad/s)")
    sim.add_argument("--max-evaluations", type=_whole("--max-evaluations"), metavar="N",
                     help="adaptive: the budget of right-hand-side evaluations; a run that "
                          "spends it ends with status evaluations_exhausted and exit 3 "
                          "(default: 7e7 a simulated second of --duration, plus 1e6)")
    sw = sub.add_parser("sweep", help="run a grid of drops (all local cores, or a Dask "
                        "cluster)")
    _add_run_flags(sw, controls_list=True)
    sw.add_argument("--grid", action="append", default=[], metavar="KEY=SPEC",
                    help="grid axis: force or a parameter key, =START:STOP:STEP, "
                         "=START:STOP:logN or =V1,V2,... (repeatable)")
    sw.add_argument("--out", default="runs/sweep", metavar="DIR",
                    help="output folder; an existing one is resumed (default: runs/sweep)")
    _add_cluster_flags(sw)
    sw.add_argument("--rrd-interval", type=_float("--rrd-interval"), default=1e-3,
                    metavar="S", help="simulated time between recorded rows (default: 1e-3)")
    sw.add_argument("--threshold-resolution", type=_float("--threshold-resolution"),
                    default=0.25, metavar="N", help="bisection resolution of the "
                    "backward-whirl threshold force (default: 0.25)")
    sw.add_argument("--no-threshold", action="store_true", help="skip the threshold search")
    sw.add_argument("--samples", type=_whole("--samples"), metavar="N",
                    help="run each grid point N times with the --vary parameters drawn at "
                         "random; writes probability.csv and design_force.json")
    sw.add_argument("--seed", type=_whole("--seed", 0), default=0, metavar="S",
                    help="seed of the draws (default: 0)")
    sw.add_argument("--vary", action="append", default=[], metavar="KEY=DIST",
                    help="a parameter drawn from uniform:LOW:HIGH, normal:MEAN:SD or "
                         "lognormal:MEDIAN:SIGMA (repeatable; needs --samples)")
    se = sub.add_parser("sensitivity", help="which varied parameter decides whirl, the forces "
                        "and the heat: Sobol' or Morris indices (SALib) over drops")
    se.add_argument("--control", default="velocity", choices=CONTROLS,
                    help="AMB control strategy (default: velocity)")
    se.add_argument("--force", type=_float("--force"), default=40.0, metavar="N",
                    help="AMB force magnitude fm in N unless fm is a factor (default: 40)")
    se.add_argument("--vary", action="append", default=[], metavar="KEY=DIST",
                    help="a factor: a parameter (or fm, the AMB force) from uniform:LOW:HIGH, "
                         "normal:MEAN:SD or lognormal:MEDIAN:SIGMA (two or more)")
    se.add_argument("--samples", type=_whole("--samples"), required=True, metavar="N",
                    help="sobol: N, a power of 2 (N (2D + 2) drops); morris: trajectories "
                         "(N (D + 1) drops)")
    se.add_argument("--method", default="sobol", choices=("sobol", "morris"),
                    help="sobol (Saltelli's sampling, second order included; default) or "
                         "morris (screening)")
    se.add_argument("--seed", type=_whole("--seed", 0), default=0, metavar="S",
                    help="seed of the samples and the bootstrap (default: 0)")
    _add_step_flags(se)
    _add_solver_flags(se)
    _add_rotor_flags(se)
    se.add_argument("--out", default="runs/sensitivity", metavar="DIR",
                    help="output folder; an existing one is resumed (default: "
                         "runs/sensitivity)")
    _add_cluster_flags(se)
    rc = sub.add_parser("recontrol", help="recontrol maps: re-levitation over AMB capacity, "
                        "outage and unbalance")
    rc.add_argument("--out", default="runs/recontrol", metavar="DIR",
                    help="output folder; an existing one is resumed (default: runs/recontrol)")
    rc.add_argument("--strategies", default="pd,velocity-pd,whirl-pd", metavar="S1,S2",
                    help="from pd, velocity-pd, whirl-pd (default: all three)")
    rc.add_argument("--capacities", metavar="N1,N2", help="AMB capacities F_sat in N "
                    "(default: 50,60,72,85,100,115,130,150,175,200,250,300)")
    rc.add_argument("--outages", metavar="S1,S2", help="outages in s (default: "
                    "0,0.05,0.1,0.15,0.2,0.3,0.4,0.5)")
    rc.add_argument("--unbalances", metavar="M1,M2", help="disk eccentricities ed in m "
                    "(default: 0,5e-6,...,3e-5)")
    rc.add_argument("--unbalance-outage", type=_float("--unbalance-outage"), default=0.5,
                    metavar="S", help="outage of the unbalance map in s (default: 0.5)")
    rc.add_argument("--duration", type=_float("--duration"), default=1.0, metavar="S",
                    help="simulated time of each drop in s (default: 1)")
    rc.add_argument("--dt", type=_float("--dt"), default=1e-6, metavar="S",
                    help="RK4 step in s (default: 1e-6)")
    rc.add_argument("--damping-force", type=_float("--damping-force"), metavar="N",
                    help="force the damping laws ask for (default: the capacity)")
    rc.add_argument("--resolution", type=_float("--resolution"), default=2.0, metavar="N",
                    help="bisection resolution of the smallest capacity (default: 2)")
    _add_solver_flags(rc)
    _add_rotor_flags(rc)
    _add_cluster_flags(rc)
    dc = sub.add_parser("discrepancy", help="which single change of Table 1 gives the paper's "
                        "six numbers")
    dc.add_argument("--out", default="runs/discrepancy", metavar="DIR",
                    help="output folder; an existing one is resumed (default: runs/discrepancy)")
    dc.add_argument("--keys", metavar="K1,K2", help="keys to scale (default: every Table 1 key)")
    dc.add_argument("--factors", metavar="F1,F2", help="factors (default: 0.01,0.1,10,100)")
    dc.add_argument("--duration", type=_float("--duration"), default=5.0, metavar="S",
                    help="simulated time of each case in s (default: 5)")
    dc.add_argument("--refine", type=_whole("--refine", 0), default=3, metavar="N",
                    help="root search on the factor of the N best changes (default: 3)")
    _add_solver_flags(dc)
    _add_cluster_flags(dc)
    rep = sub.add_parser("report", help="run what is missing and render the HTML report")
    rep.add_argument("--out", default="reports/site", metavar="DIR",
                     help="output folder (default: reports/site)")
    rep.add_argument("--verification", default="verification/results.json", metavar="PATH",
                     help="verification results to show (default: verification/results.json;"
                          " the quick checks are run when it is missing)")
    rep.add_argument("--workers", type=_whole("--workers"), metavar="N",
                     help="local worker processes (default: every core)")
    rep.add_argument("--quick", action="store_true",
                     help="short runs, for testing the report itself")
    rep.add_argument("--rotor", action="append", default=[], metavar="FILE|NAME",
                     help="a rotor of one's own for the report's section 'Your rotors' "
                          "(repeatable; the shipped rotors are always in 'Two planes')")
    sub.add_parser("params", help="list the parameter keys, defaults and units")
    sub.add_parser("rotors", help="list the shipped rotors")
    rot = sub.add_parser("rotor", help="rotor files: show one, or convert a ROSS rotor")
    rot_sub = rot.add_subparsers(dest="rotor_command", parser_class=_Parser, required=True,
                                 metavar="{show,from-ross}")
    fr = rot_sub.add_parser("from-ross", help="convert a ROSS rotor into a rotor file (needs "
                            "pip install 'rotordrop[ross]')")
    fr.add_argument("model", metavar="MODEL", help="a file that ross.Rotor.load reads, or "
                    "ross:NAME for one of ROSS's examples (ross:rotor_example)")
    fr.add_argument("--tdb", required=True, type=_nodes("--tdb"), metavar="NODE,NODE",
                    help="the touch-down bearings' nodes (stations A, B, ...)")
    fr.add_argument("--amb", type=_nodes("--amb"), default=[], metavar="NODE,NODE",
                    help="the AMBs' nodes: the ROSS bearings there are removed (the failed "
                         "AMBs); without it every ROSS bearing stays as a linear station")
    fr.add_argument("--out", required=True, metavar="FILE",
                    help="the rotor file (FILE.toml, with FILE.npz beside it)")
    fr.add_argument("--max-frequency", type=_positive("--max-frequency"), default=3000.0,
                    metavar="HZ", help="keep the flexible modes up to this frequency (default "
                    "3000 Hz; inf keeps every mode)")
    fr.add_argument("--speed", type=_positive("--speed"), metavar="W",
                    help="the drop's spin omega0 in rad/s (default: ROSS's rated_w, else the "
                         "run's)")
    fr.add_argument("--unbalance", action="append", default=[], type=_unbalance,
                    metavar="NODE,ME,PHASE", help="an unbalance me (kg m) at NODE, phase in "
                    "rad (repeatable)")
    show = rot_sub.add_parser("show", help="print a rotor with units and its stations' keys")
    show.add_argument("rotor", metavar="FILE|NAME", help="a rotor file or " + ", ".join(SHIPPED))
    show.add_argument("--params", metavar="FILE", help="TOML file of parameter keys (the "
                      "stations' defaults)")
    show.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                      help="override one parameter or rotor key (repeatable)")
    brg = sub.add_parser("bearing", help="touch-down bearings as ball sets: show one")
    brg_sub = brg.add_subparsers(dest="bearing_command", parser_class=_Parser, required=True,
                                 metavar="{show}")
    bs = brg_sub.add_parser("show", help="a ball set's geometry, Hertz constants, load ratings "
                            "and deflection under a radial load")
    bs.add_argument("bearing", metavar="NAME|FILE", help="a bearing file (.toml) or one of "
                    "rotordrop's catalogue: " + ", ".join(bearing_names()))
    bs.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override one ball-set key (repeatable): Z, Dw, dm, alpha0, fi, fo, "
                         "Pd, d, D, B, E_contact, nu_contact; Rs, a journal radius (m) that "
                         "the bore must fit")
    bs.add_argument("--load", type=_positive("--load"), metavar="N",
                    help="a radial load (N): the deflection, stiffness and largest ball load "
                         "under it, a ball on the load line")
    bs.add_argument("--json", metavar="PATH", help="write what is shown as JSON")
    md = sub.add_parser("modes", help="the levitated rotor's closed-loop modes against speed "
                        "(Campbell diagram)")
    md.add_argument("--speeds", default="0:2000:21", metavar="START:STOP:N",
                    help="N spin speeds from START to STOP in rad/s, or W1,W2,... "
                         "(default: 0:2000:21)")
    md.add_argument("--actuator", choices=("ideal", "magnetic"),
                    help="the AMBs' actuator (default: each station's own)")
    md.add_argument("--out", default="runs/modes", metavar="DIR",
                    help="folder of campbell.csv and campbell.svg (default: runs/modes)")
    _add_rotor_flags(md)
    cp = sub.add_parser("compile", help="compile every kernel for this machine ahead of any "
                        "run (images, CI, clusters) and print each kernel's time")
    cp.add_argument("--jobs", type=_whole("--jobs"), default=os.cpu_count() or 1, metavar="N",
                    help="processes that compile side by side (default: every core)")
    return parser


def params_from_args(args) -> tuple[Params, Rotor]:
    """The run's parameters (``--params FILE`` then each ``--set KEY=VALUE``) and rotor
    (``--rotor``, with each ``--set`` of a dotted key), validated together."""
    from .run_plan import resolve
    rotor = Rotor.load(getattr(args, "rotor", None) or "paper")
    if getattr(args, "base", None):
        rotor = base_motion.with_pulses(rotor, base_motion.load(args.base))
    params = load_toml(args.params) if args.params else Params()
    changes, dotted = {}, {}
    for text in args.set:
        key = text.split("=", 1)[0].strip()
        if "." in key:
            dotted[key] = text.split("=", 1)[1].strip()
        else:
            changes.update([parse_assignment(text)])
    params = params.replace(**changes) if changes else params
    params, rotor = resolve(params, rotor.replace(dotted) if dotted else rotor)
    for warning in rotor.warnings():
        print(f"rotordrop: warning: {warning}", file=sys.stderr)
    return params, rotor


# the summary's name of each source of friction heat (JSON friction_heat_J)
HEAT_SOURCE_NAMES = {"sliding": "sliding", "rolling": "rolling", "ring_rotation": "ring damping",
                     "face": "face"}


def _heat_sources(heat: dict) -> str:
    """Every source of a station's friction heat (J), the first in the summary's column."""
    parts = [f"{value:{10 if i == 0 else 0}.1f} J {HEAT_SOURCE_NAMES.get(key, key)}"
             for i, (key, value) in enumerate(heat.items())]
    return ", ".join(parts) if parts else "none"


def _life_line(metrics: dict) -> str:
    """The worst station's life: a ring's or a ball set's L10 used and static safety, or a
    bushing's wear and how many such drops it allows."""
    if metrics.get("wear_depth_m") is not None:
        depth, fraction = metrics["wear_depth_m"], metrics["wear_fraction"]
        drops = metrics["drops_to_wear_limit"]
        return (f"  life (bushing wear)    {depth * 1e6:10.4g} um of the bore, "
                f"{fraction:.3g} of its wear limit"
                + (f" ({drops:.3g} such drops)" if drops else " (nothing slid)")
                + f"; {metrics['wear_volume_m3'] * 1e9:.3g} mm^3 worn")
    return (f"  life                   {metrics['l10_fraction']:10.3g} of L10 used"
            + (f" ({metrics['drops_to_l10']:.3g} such drops); " if metrics["drops_to_l10"]
               else "; ")
            + (f"static safety C0 / max N = {metrics['static_safety']:.2f}"
               if metrics["static_safety"] else "no load"))


def _face_lines(metrics: dict) -> list[str]:
    """A rotor with faces: the largest axial displacement, and a row for each station with a
    face, as the radial table has one for each station."""
    faces = metrics.get("face_stations")
    if not faces:
        return []
    reach = max(abs(metrics["min_axial_displacement_m"]), abs(metrics["max_axial_displacement_m"]))
    lines = [f"  max axial displacement {reach * 1e6:10.2f} um   (Zc from "
             f"{metrics['min_axial_displacement_m'] * 1e6:.2f} to "
             f"{metrics['max_axial_displacement_m'] * 1e6:.2f} um)",
             "  face          max Na (N)  mean Na (N)  first contact   contact fraction  "
             "face heat"]
    for name in faces:
        st = metrics["stations"][name]
        lines.append(_station_row(name, st["max_axial_force_N"], st["mean_axial_force_N"],
                                  st["first_axial_contact_s"],
                                  f"{st['axial_contact_fraction']:16.3f}  "
                                  f"{st['friction_heat_J'].get('face', 0.0):.1f} J", 11))
    return lines


def _station_row(name: str, peak: float, mean: float, first: float | None, rest: str,
                 mean_width: int = 10) -> str:
    """One station's row of the summary's tables: its peak and mean force (N), its first
    contact (s; shown in ms), then ``rest``."""
    return (f"    {name:<10} {peak:10.1f}  {mean:{mean_width}.2f}  "
            + (f"{first * 1e3:10.3f} ms" if first is not None else "      none   ")
            + f"  {rest}")


def _summary(metrics: dict) -> str:
    first = metrics["first_contact_s"]
    if metrics.get("solver") == "adaptive":
        how = (f"adaptive, rtol = {metrics['rtol']:g}, atol = {metrics['atol']:g} m: "
               f"{metrics['steps']} steps ({metrics['rejected_steps']} rejected) of "
               + (f"{metrics['min_step_s']:.3g} to {metrics['max_step_s']:.3g} s"
                  if metrics["min_step_s"] is not None else "-")
               + f", {metrics['rhs_evaluations']} evaluations")
    else:
        how = f"at dt = {metrics['dt_s']:g} s, {metrics['steps']} steps"
    lines = [
        f"rotordrop {metrics['version']}: {metrics['name']}  ({metrics['control']}, "
        f"fm = {metrics['force_N']:g} N, {metrics['duration_s']:g} s {how} in "
        f"{metrics['wall_s']:.2f} s)",
        f"  status                 {metrics['status_message']}",
        f"  max radial force       {metrics['max_radial_force_N']:10.1f} N   at t = "
        f"{metrics['max_radial_force_time_s']:.6f} s",
        f"  mean radial force      {metrics['mean_radial_force_N']:10.2f} N",
        f"  max penetration        {metrics['max_penetration_m'] * 1e6:10.3f} um",
        "  first contact          " + (f"{first * 1e3:10.3f} ms" if first is not None
                                       else "      none"),
        f"  contact fraction       {metrics['contact_fraction']:10.3f}",
        f"  whirl revolutions      {metrics['backward_whirl_revolutions']:6.0f} backward, "
        f"{metrics['forward_whirl_revolutions']:.0f} forward",
        f"  response form          {metrics['response_form']}   (backward whirl for "
        f"{metrics['backward_whirl_s']:.2f} s; bouncing stops at "
        f"{metrics['bouncing_stops_s']:.2f} s)",
        f"  final disk spin        {metrics['final_spin_rad_s']:10.1f} rad/s"
        + (f"   (stopped at {metrics['stopped_at_s']:.3f} s)"
           if metrics.get("stopped_at_s") is not None else
           ("   (time limit reached before the stop speed)" if metrics.get("until_stop")
            else "")),
        f"  energy residual        {metrics['energy']['relative_residual']:10.2e} of "
        f"{metrics['energy']['flow_J']:.4g} J that flowed",
    ]
    if metrics.get("max_flash_temperature_K") is not None:
        lines += [
            "  friction heat          " + _heat_sources(metrics["friction_heat_J"]),
            f"  flash temperature      {metrics['max_flash_temperature_K']:10.1f} K   at t = "
            f"{metrics['max_flash_temperature_time_s']:.6f} s",
            f"  bulk temperatures      {metrics['max_journal_temperature_K']:10.1f} K journal, "
            f"{metrics['max_ring_temperature_K']:.1f} K inner ring (max)",
            f"  clearance, preload     {metrics['min_clearance_m'] * 1e6:10.2f} um least, "
            f"{metrics['max_preload_N']:.2f} N most"
            + ("  (fed back: thermal = on)" if metrics["params"]["thermal"] == "on" else ""),
            _life_line(metrics)]
        lines += [f"  depends on recording   {note}"
                  for note in metrics.get("heat_recording_dependent", [])]
    if metrics.get("actuator") == "magnetic" or "pd" in (metrics["control"], metrics.get("then")):
        relev = metrics["relevitation_time_s"]
        switch = metrics.get("switch_time_s")
        lines += [
            f"  laws                   {metrics['control']}"
            + (f" then {metrics['then']} (switched at "
               + (f"{switch:.4f} s)" if switch is not None else "never)")
               if metrics.get("then") else "")
            + f", {metrics['actuator']} actuator, AMB on from "
            f"{metrics['params']['amb_off_s']:g} s",
            "  relevitated            " + (f"yes, from t = {relev:.4f} s" if relev is not None
                                           else "no"),
            f"  max AMB force          {metrics['max_amb_force_N']:10.1f} N   (max current "
            f"{metrics['max_control_current_A']:.3f} A, command clipped in "
            f"{100 * metrics['amb_saturated_fraction']:.1f} % of steps)"]
    stations = metrics.get("stations") or {}
    if metrics.get("engine") == "structure":
        tilt = metrics.get("max_tilt_rad")
        lines.insert(1, f"  rotor                  {metrics['rotor']}; "
                        f"top-level figures are the worst station's, {metrics['worst_station']}")
        lines.append("  station       max N (N)   mean N (N)  first contact   backward whirl  "
                     "form")
        for name, st in stations.items():
            lines.append(_station_row(name, st["max_radial_force_N"], st["mean_radial_force_N"],
                                      st["first_contact_s"],
                                      f"{st['backward_whirl_revolutions']:5.0f} rev "
                                      f"{st['backward_whirl_s']:5.2f} s  {st['response_form']}"))
        if tilt is not None:
            lines.append(f"  max tilt               {tilt * 1e3:10.4f} mrad")
        lines += _face_lines(metrics)
    lines += _base_lines(metrics)
    gaps = metrics.get("gaps") or {}
    if gaps:
        lines.append("  clearances watched     " + "; ".join(
            f"{name} {g['min_clearance_m'] * 1e6:.1f} um least"
            + (f" (passed at {g['first_rub_s']:.6g} s)" if g["first_rub_s"] is not None
               else "") for name, g in gaps.items()))
    for warning in metrics.get("warnings", []):
        lines.append(f"  warning                {warning}")
    if metrics.get("rrd"):
        from .recording import layout_name
        layout = layout_name(metrics.get("engine", "paper") == "paper", metrics.get("rotor"))
        lines.append(f"  recording              {metrics['rrd']}   (open with: rerun "
                     f"{metrics['rrd']} {layout})")
    return "\n".join(lines)


def _base_lines(metrics: dict) -> list[str]:
    """The base's motion and what came of it: whether the rotor touched, where and when, and
    whether it was levitated again."""
    base = metrics.get("base")
    if not base:
        return []
    pulses = base["pulses"]
    touched = {name: st["first_contact_s"] for name, st in (metrics.get("stations") or {}).items()
               if st.get("first_contact_s") is not None}
    if not touched and metrics.get("first_contact_s") is not None:
        touched = {"A": metrics["first_contact_s"]}
    peak = base["max_accel_m_s2"]
    lines = [f"  base motion            {len(pulses)} pulse{'s' if len(pulses) != 1 else ''}, "
             f"peak |a_B| {peak:.4g} m/s^2 ({peak / base_motion.G_STANDARD:.3g} g)"]
    if touched:
        name = min(touched, key=touched.get)
        lines.append(f"  touched                yes, tdb.{name} first at t = {touched[name]:.6f} s"
                     + ("; recovered (relevitated from t = "
                        f"{metrics['relevitation_time_s']:.4f} s)" if metrics.get("relevitated")
                        else "; not recovered by the run's end"))
    else:
        lines.append("  touched                no: the rotor stayed off its touch-down bearings")
    return lines


def _rrd_target(args):
    """False for --no-rrd, the --rrd path, or True (NAME.rrd in the current folder)."""
    if args.no_rrd:
        if args.rrd:
            raise ParameterError(f"--rrd={args.rrd!r} is not allowed together with --no-rrd")
        return False
    return args.rrd or True


def cmd_simulate(args) -> int:
    from .result import write_failed
    from .simulation import simulate
    from .solvers import ENDED_EARLY
    params, rotor = params_from_args(args)
    for flag, path in (("--json", args.json), ("--save", args.save)):
        if path:
            check_file(path, flag)
    result = simulate(params, control=args.control, force=args.force,
                      duration=args.duration, dt=args.dt, record_every=args.record_every,
                      name=args.name, rrd=_rrd_target(args), progress=sys.stderr.isatty(),
                      then=args.then, switch_at=args.switch_at, rotor=rotor,
                      until_stop=args.until_stop, stop_speed=args.stop_speed,
                      max_evaluations=args.max_evaluations, **solver_from_args(args))
    failures = list(result.metrics.get("write_errors", []))
    if args.save:
        try:
            result.save(args.save)
        except OutputError as exc:
            failures.append(str(exc))
            write_failed(result, [str(exc)])
    if args.json:
        try:
            write_json_atomic(args.json, result.to_json())
        except OutputError as exc:
            failures.append(str(exc))
    print(_summary(result.metrics))
    for failure in failures:
        sys.stderr.write(f"rotordrop: error: {failure}\n")
    if failures:
        return EXIT_WRITE_FAILED
    if result.status in ENDED_EARLY:
        return EXIT_DIVERGED
    if result.status == "interrupted":
        return EXIT_INTERRUPTED
    return EXIT_OK


def cmd_sweep(args) -> int:
    from .studies.sweeps import parse_grid, sweep
    params, rotor = params_from_args(args)
    grid = [parse_grid(text) for text in args.grid]
    controls = [c.strip() for c in args.control.split(",") if c.strip()]
    rrd = _rrd_target(args)
    result = sweep(controls=controls, force=args.force, grid=grid, params=params,
                   duration=args.duration, dt=args.dt, record_every=args.record_every,
                   out=args.out, rrd=rrd, name=args.name or "sweep",
                   rrd_interval_s=args.rrd_interval, workers=args.workers,
                   scheduler=args.scheduler, threshold=not args.no_threshold,
                   threshold_resolution=args.threshold_resolution,
                   progress=sys.stderr.isatty(), then=args.then, switch_at=args.switch_at,
                   samples=args.samples, seed=args.seed, vary=args.vary, rotor=rotor,
                   **solver_from_args(args))
    print(f"rotordrop sweep: {result['cases']} cases ({result['cases_run']} run now) in "
          f"{result['wall_s']:.1f} s; tables in {result['out']}/results.csv and results.jsonl")
    for ended in result["ended_early"]:
        print(f"  case {ended['case']} ended early: {ended['status_message']}")
    for entry in result["thresholds"] or []:
        others = {k: v for k, v in entry.items() if k not in (
            "control", "grid_forces_N", "grid_backward_whirl", "threshold_N", "bracket_N",
            "refined_bracket_N", "resolution_N", "bisection", "note", "non_monotonic")}
        where = "".join(f", {k}={v:g}" for k, v in others.items())
        if entry.get("threshold_N") is None:
            print(f"  {entry['control']}{where}: {entry['note']}")
        else:
            print(f"  {entry['control']}{where}: no sustained backward whirl from "
                  f"{entry['threshold_N']:g} N (threshold in {_bracket(entry)} N)")
    for control, entry in (result["design_force"] or {}).items():
        below = {k: v for k, v in entry.items() if k.startswith("force_N_p_high_below")}
        text = ", ".join(f"p_high < {k.rsplit('_', 1)[1].replace('pct', ' %')} from "
                         + (f"{v:g} N" if v is not None else "no grid force")
                         for k, v in below.items())
        print(f"  {control}: backward whirl over {entry['samples']} samples: {text}; "
              f"probability.csv in {result['out']}")
    return EXIT_OK


def cmd_sensitivity(args) -> int:
    from .studies.sensitivity import sensitivity
    params, rotor = params_from_args(args)
    result = sensitivity(control=args.control, force=args.force, vary=args.vary,
                         samples=args.samples, method=args.method, seed=args.seed,
                         params=params, duration=args.duration, dt=args.dt,
                         record_every=args.record_every, rotor=rotor, out=args.out,
                         workers=args.workers, scheduler=args.scheduler,
                         progress=sys.stderr.isatty(), **solver_from_args(args))
    print(f"rotordrop sensitivity: {result['runs']} samples, {result['drops']} distinct drops "
          f"({result['drops_run']} run now) in "
          f"{result['wall_s']:.1f} s; {args.method} indices in {result['out']}/indices.csv")
    first = "ST" if args.method == "sobol" else "mu_star"
    names = [text.split("=", 1)[0] for text in result["factors"]]
    for output, indices in result["indices"].items():
        ranked = sorted(zip(indices[first], indices[first + "_conf"], names), reverse=True)
        text = ", ".join(f"{name} {value:.3g} +- {conf:.2g}" for value, conf, name in ranked[:3])
        print(f"  {output}: {first} {text}")
    for output, reason in result["skipped"].items():
        print(f"  {output}: no indices, {reason}")
    return EXIT_OK


def _bracket(entry: dict) -> str:
    """``[lo, hi]`` of a search: the bisection's bracket where there was one, else the grid's."""
    lo, hi = entry.get("refined_bracket_N", entry["bracket_N"])
    return f"[{lo if lo is not None else '-'}, {hi}]"


def _numbers(flag: str, text: str | None):
    """A comma-separated list of numbers from ``flag``, or None when the flag is not given."""
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"{flag}={text!r} is not allowed: give numbers separated by "
                             "commas") from None


def cmd_recontrol(args) -> int:
    from .studies.recontrol_maps import CAPACITIES_N, OUTAGES_S, UNBALANCES_M, recontrol
    params, rotor = params_from_args(args)
    result = recontrol(
        out=args.out, strategies=[s.strip() for s in args.strategies.split(",") if s.strip()],
        capacities=_numbers("--capacities", args.capacities) or CAPACITIES_N,
        outages=_numbers("--outages", args.outages) or OUTAGES_S,
        unbalances=_numbers("--unbalances", args.unbalances) or UNBALANCES_M,
        unbalance_outage_s=args.unbalance_outage, duration=args.duration, dt=args.dt,
        damping_force=args.damping_force, params=params, resolution=args.resolution,
        workers=args.workers, scheduler=args.scheduler, progress=sys.stderr.isatty(),
        rotor=rotor, **solver_from_args(args))
    print(f"rotordrop recontrol: {result['cells']} cells ({result['cases']} drops) in "
          f"{result['wall_s']:.1f} s; table in {result['out']}/recontrol.csv")
    for entry in result["smallest_capacity"]:
        if entry["smallest_capacity_N"] is None:
            print(f"  {entry['strategy']}: {entry['note']} after {entry['amb_off_s']:g} s")
        else:
            print(f"  {entry['strategy']}: re-levitates after a {entry['amb_off_s']:g} s outage "
                  f"from {entry['smallest_capacity_N']:g} N (in {_bracket(entry)} N)")
    for answer in result["answers"]:
        verdict = "yes" if answer["relevitated"] else "no"
        print(f"  {answer['question']}: {verdict}")
    return EXIT_OK


def cmd_discrepancy(args) -> int:
    from .studies.fidelity import FACTORS, discrepancy
    from .params import TABLE1_KEYS
    keys = [k.strip() for k in args.keys.split(",") if k.strip()] if args.keys else TABLE1_KEYS
    result = discrepancy(out=args.out, keys=keys,
                         factors=_numbers("--factors", args.factors) or FACTORS,
                         duration=args.duration, refine=args.refine, workers=args.workers,
                         scheduler=args.scheduler, progress=sys.stderr.isatty(),
                         **solver_from_args(args))
    print(f"rotordrop discrepancy: {result['changes']} changes ({result['cases']} runs) in "
          f"{result['wall_s']:.1f} s; table in {result['out']}/candidates.csv")
    for row in result["rows"][:10]:
        value = f"{row['score']:.3f}" if row["score"] is not None else row["status"]
        print(f"  {value:>8}  {row['change']}")
    print(f"  {result['conclusion']}")
    return EXIT_OK


def cmd_report(args) -> int:
    from .reporting.page import build_report
    check_folder(args.out, "--out")
    for rotor in args.rotor:
        Rotor.load(rotor)  # a bad rotor is refused before any work
    path = build_report(out=args.out, verification=args.verification, quick=args.quick,
                        workers=args.workers, rotors=args.rotor)
    print(f"rotordrop report: {path}")
    return EXIT_OK


def cmd_rotors(args) -> int:
    for name in SHIPPED:
        rotor = Rotor.load(name)
        print(f"{name:<16} {rotor.kind:<6} {rotor.description}")
    return EXIT_OK


def cmd_rotor(args) -> int:
    if args.rotor_command == "from-ross":
        return cmd_from_ross(args)
    from .rotors.description import describe_rotor
    params, rotor = params_from_args(args)
    print("\n".join(describe_rotor(rotor, params)))
    return EXIT_OK


def cmd_from_ross(args) -> int:
    out = Path(args.out)
    out = out if out.suffix == ".toml" else out.with_suffix(".toml")
    check_file(out, "--out")
    check_file(out.with_suffix(".npz"), "--out")
    rotor = Rotor.from_ross(args.model, tdb_nodes=args.tdb, amb_nodes=args.amb,
                            max_frequency=args.max_frequency, speed=args.speed,
                            unbalances=args.unbalance, name=out.stem)
    path = rotor.save(out)
    p = rotor.provenance
    mm = rotor.matrices
    print(f"rotordrop rotor from-ross: {path} and {path.with_suffix('.npz').name}: "
          f"{p['nodes']} nodes, {mm.n} coordinates ({p['flexible_modes_kept']} of "
          f"{p['flexible_modes_of_the_model']} flexible modes a plane up to "
          f"{p['max_frequency_hz']:g} Hz, {p['static_corrections']} static corrections), "
          f"mass {p['mass_kg']:.4g} kg, Jp {p['Jp_kg_m2']:.4g} kg m^2; tdb at nodes "
          f"{', '.join(str(e['node']) for e in rotor.tdb.values())}; AMBs at "
          f"{', '.join(str(e['node']) for e in rotor.amb.values()) or 'none'}; linear "
          f"stations {', '.join(rotor.linear) or 'none'}")
    return EXIT_OK


def cmd_bearing(args) -> int:
    from .bearings.catalogue import bearing_show, describe
    values = {}
    for text in args.set:
        key, sep, value = text.partition("=")
        if not sep:
            raise ParameterError(f"--set {text!r} is not allowed: give KEY=VALUE")
        values[key.strip()] = value.strip()
    if args.json:
        check_file(args.json, "--json")
    shown = bearing_show(args.bearing, set=values, load=args.load)
    print("\n".join(describe(shown)))
    if args.json:
        try:
            write_json_atomic(args.json, shown)
        except OutputError as exc:
            sys.stderr.write(f"rotordrop: error: {exc}\n")
            return EXIT_WRITE_FAILED
    return EXIT_OK


def cmd_modes(args) -> int:
    from .closed_loop import modes, parse_speeds
    speeds = parse_speeds(args.speeds)
    params, rotor = params_from_args(args)
    check_folder(args.out, "--out")
    result = modes(rotor, speeds, params, out=args.out, actuator=args.actuator)
    rows = result["rows"]
    print(f"rotordrop modes: rotor {result['rotor']}, {len(speeds)} speeds from "
          f"{speeds[0]:g} to {speeds[-1]:g} rad/s; {result['out']}/campbell.csv and "
          "campbell.svg")
    for speed in (speeds[0], speeds[-1]):
        at = [r for r in rows if r["speed_rad_s"] == speed]
        text = ", ".join(f"{r['frequency_hz']:.2f} Hz {r['whirl']} {r['kind']} "
                         f"(zeta {r['damping_ratio']:.3f})" for r in at)
        print(f"  {speed:g} rad/s: {text}")
    return EXIT_OK


def cmd_compile(args) -> int:
    from .compiled import compile_all
    from .kernel_cache import cache_dir
    from numba.core.registry import cpu_target
    cpu = cpu_target.target_context.codegen().magic_tuple()[1]
    print(f"rotordrop compile: kernels for this machine (CPU {cpu}) in {cache_dir()}")
    start = time.perf_counter()
    rows = compile_all(jobs=args.jobs)
    wall = time.perf_counter() - start
    for r in rows:
        print(f"  {r['path']:<20} {r['kernel']:<30} {r['seconds']:7.2f} s  "
              f"{'compiled' if r['compiled'] else 'loaded from the cache'}")
    compiled = sum(r["seconds"] for r in rows if r["compiled"])
    loaded = sum(r["seconds"] for r in rows if not r["compiled"])
    # a kernel that two paths share is a row of each (compiled in one, loaded in the other)
    distinct = len({r["kernel"] for r in rows})
    print(f"  {distinct} kernels in {len(rows)} entries of {len({r['path'] for r in rows})} "
          f"paths: {compiled:.1f} s compiling, {loaded:.1f} s loading; {wall:.1f} s wall")
    return EXIT_OK


def cmd_params(args) -> int:
    for row in describe():
        choices = f" one of {', '.join(row['choices'])}" if row["choices"] else ""
        print(f"{row['key']:<16} {str(row['default']):>10}  {row['unit']:<10} "
              f"{row['meaning']}{choices}")
    return EXIT_OK


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "simulate":
            return cmd_simulate(args)
        if args.command == "sweep":
            return cmd_sweep(args)
        if args.command == "sensitivity":
            return cmd_sensitivity(args)
        if args.command == "report":
            return cmd_report(args)
        if args.command == "recontrol":
            return cmd_recontrol(args)
        if args.command == "discrepancy":
            return cmd_discrepancy(args)
        if args.command == "rotors":
            return cmd_rotors(args)
        if args.command == "rotor":
            return cmd_rotor(args)
        if args.command == "bearing":
            return cmd_bearing(args)
        if args.command == "modes":
            return cmd_modes(args)
        if args.command == "compile":
            return cmd_compile(args)
        return cmd_params(args)
    except ParameterError as exc:
        sys.stderr.write(f"rotordrop: error: {exc}\n")
        return EXIT_BAD_INPUT
    except OutputError as exc:
        sys.stderr.write(f"rotordrop: error: {exc}\n")
        return EXIT_WRITE_FAILED
    except KeyboardInterrupt:
        sys.stderr.write("rotordrop: interrupted\n")
        return EXIT_INTERRUPTED
