"""The kernels' array layouts and compilation flags: every integer index that a kernel reads.

The kernels take plain float64 arrays and write into arrays that the caller owns; they hold no
state between calls and read no globals but these integer layout constants, so a run is a
deterministic function of its inputs.

Station rows
------------
``qs`` holds one row of ``NQP`` floats a station: each touch-down bearing, each AMB station,
then the run's own row. :func:`rotordrop.params.prepare` builds a row from a station's
parameters: the Table 1 values that a station reads, derived constants (inverse masses, the
clearance), the model switches as numbers and the control law, so that one contact law and one
actuator serve every rotor.

Auxiliary ``aux`` (``NAUX`` floats a station): what one right-hand-side evaluation knows that the
state does not: radial force N, friction force F_mu, slip speed u, penetration delta, contact
normal (nx, ny), delivered AMB force (fx, fy), elastic part of N, penetration rate, the force the
control law commands (fx, fy), the current commands (ix, iy), whether a current command was
clipped, and the control law in force.

Control laws
------------
``law`` codes: ``LAW_OFF`` (the AMB fails: no force, currents held), ``CONTROL_NONE``,
``CONTROL_VELOCITY``, ``CONTROL_WHIRL``, ``CONTROL_PD``.
"""

import math
from typing import NamedTuple

import numpy as np


class Slot(NamedTuple):
    """One slot of a layout declared as data: ``const`` its index's constant (after the
    layout's prefix), ``name`` its name in the records (and, past its ``E_`` or ``W_``, in the
    energy audit, unless ``key`` says otherwise), ``unit``, ``meaning``, ``owner`` (a station
    kind or the run), ``role`` (a quadrature: ``dissipation``, ``work`` or ``integral``, which
    is no energy) and ``label`` (its series in the recording)."""

    const: str
    name: str
    unit: str
    meaning: str
    owner: str
    role: str = ""
    label: str = ""
    key: str = ""

    @property
    def audit_key(self) -> str:
        """Its key in the energy audit (``dissipated_J``, ``external_work_J``), with ``_J``."""
        return (self.key or self.name[2:]) + "_J"


class Layout(NamedTuple):
    """A declared layout: its constants' ``prefix``, the constant of its ``count``, ``what``
    array it lays out, and its ``slots``."""

    prefix: str
    count: str
    what: str
    slots: tuple


# every declared layout by its prefix, in the order of declaration (the developer docs' tables
# and tests/test_layout.py read it)
LAYOUTS: dict = {}


def declare(prefix: str, count: str, what: str, slots: tuple) -> tuple:
    """Make the layout ``slots`` the module's constants: ``PREFIX + const`` the index of each
    slot, ``count`` their number; files it in :data:`LAYOUTS` and returns the slots."""
    names = [prefix + s.const for s in slots]
    if (len(set(names)) != len(names) or len({s.name for s in slots}) != len(slots)
            or prefix in LAYOUTS):
        raise ValueError(f"layout {prefix}*: a constant or a name declared twice")
    globals().update({name: i for i, name in enumerate(names)}, **{count: len(slots)})
    LAYOUTS[prefix] = Layout(prefix, count, what, slots)
    return slots

# --- prepared-parameter layout: one row of NQP floats a station (its Q_* slots; the owner says
# which rows read a slot: a tdb station's, an AMB station's, or the run's own row) -------------
STATION_ROW = declare(
    "Q_", "NQP",
    "a station's prepared parameters (qs: one row of NQP a station)",
    (
    Slot("MB", "Mb", "kg", "the inner ring's mass", "ring"),
    Slot("MH", "Mh", "kg", "the housing's mass", "housing"),
    Slot("JB", "Jb", "kg m^2", "the inner ring's inertia (infinite on a bushing)", "ring"),
    Slot("KB", "Kb", "N/m", "the ring's radial support stiffness (0 on a ball set)", "ring"),
    Slot("KC", "Kc", "N/m", "the contact's stiffness (linear law)", "contact"),
    Slot("KHX", "Khx", "N/m", "the housing's support stiffness along X", "housing"),
    Slot("KHY", "Khy", "N/m", "the housing's support stiffness along Y", "housing"),
    Slot("CBPSI", "Cb_psi", "N m s/rad", "the ring's rotational damping (0 on a bushing)",
         "ring"),
    Slot("CB", "Cb", "N s/m", "the ring's radial support damping", "ring"),
    Slot("CC", "Cc", "N s/m", "the contact's damping", "contact"),
    Slot("CHX", "Chx", "N s/m", "the housing's support damping along X", "housing"),
    Slot("CHY", "Chy", "N s/m", "the housing's support damping along Y", "housing"),
    Slot("RS", "Rs", "m", "the journal's radius", "contact"),
    Slot("RB", "Rb", "m", "the ring's bore radius", "contact"),
    Slot("RM", "Rm", "m", "the ring's raceway radius (its drag's arm)", "ring"),
    Slot("G", "g", "m/s^2", "gravity", "run"),
    Slot("TD", "Td", "N m", "the load torque on the disk", "run"),
    Slot("N0", "N0", "N", "the ring's preload in its drag (0 on a bushing)", "ring"),
    Slot("MUD", "mu_d", "1", "the dynamic friction coefficient", "contact"),
    Slot("MUS", "mu_s", "1", "the static friction coefficient", "contact"),
    Slot("MUPSI", "mu_psi", "1", "the ring's drag coefficient (0 on a bushing)", "ring"),
    Slot("VEPS", "v_eps", "m/s", "the friction law's regularisation speed", "contact"),
    Slot("WEPS", "w_eps", "rad/s", "the spins' regularisation rate", "ring"),
    Slot("VSTRIBECK", "v_stribeck", "m/s", "the Stribeck speed", "contact"),
    Slot("KCHC", "Kc_hc", "N/m^1.5", "the Hunt-Crossley contact's stiffness", "contact"),
    Slot("ALPHAHC", "alpha_hc", "s/m", "the Hunt-Crossley contact's damping factor",
         "contact"),
    Slot("CLEARANCE", "clearance", "m", "the radial clearance Rb - Rs", "contact"),
    Slot("RHOEPS", "rho_eps", "m", "the whirl law's regularisation (1e-3 of the clearance)",
         "amb"),
    Slot("IMB", "inv_Mb", "1/kg", "1 / Mb", "ring"),
    Slot("IMH", "inv_Mh", "1/kg", "1 / Mh", "housing"),
    Slot("IJB", "inv_Jb", "1/(kg m^2)", "1 / Jb (0 on a bushing: the ring held still)", "ring"),
    Slot("CLIP", "contact_force", "1", "1: the contact force clipped at 0 (D2), 0: literal",
         "contact"),
    Slot("LOADCONST", "load_torque", "1", "1: the paper's constant load torque (D4)", "run"),
    Slot("COUPLED", "unbalance", "1", "1: the fully coupled unbalance (D8)", "run"),
    Slot("FRICTION", "friction_law", "1", "the friction law (FRICTION_*)", "contact"),
    Slot("CONTACTLAW", "contact_law", "1", "the contact law (CONTACT_*)", "contact"),
    Slot("RINGGRAVITY", "ring_gravity", "1", "1: gravity on the rings and housings (D7)", "run"),
    Slot("CONTROL", "control", "1", "the first control law (CONTROL_*)", "amb"),
    Slot("FM", "fm", "N", "the velocity and whirl laws' force", "amb"),
    Slot("SLIP_MOBILITY", "slip_mobility", "1/kg", "the slip's 1 / effective mass at its "
         "largest over the contact angle (the chatter count)", "contact"),
    Slot("ACTUATOR", "actuator", "1", "the actuator (ACTUATOR_*)", "amb"),
    Slot("AMB_FSAT", "amb_capacity", "N", "one magnet's saturated pull F_sat", "amb"),
    Slot("AMB_GAP", "amb_gap", "m", "the air gap s0", "amb"),
    Slot("AMB_I0", "amb_i0", "A", "the bias current i0", "amb"),
    Slot("AMB_K", "amb_k", "N m^2/A^2", "the magnet constant F_sat s0^2 / (4 i0^2)", "amb"),
    Slot("AMB_KI", "amb_ki", "N/A", "the force-current factor k_i", "amb"),
    Slot("AMB_KS", "amb_ks", "N/m", "the negative stiffness k_s", "amb"),
    Slot("AMB_RATE", "amb_rate", "1/s", "the current loop's 2 pi B", "amb"),
    Slot("PD_P", "pd_P", "N/m", "the PD law's stiffness", "amb"),
    Slot("PD_D", "pd_D", "N s/m", "the PD law's damping", "amb"),
    Slot("WEIGHT", "weight", "N", "the weight the PD law carries", "amb"),
    Slot("AMB_OFF", "amb_off_s", "s", "the AMB's outage", "run"),
    Slot("THEN", "then", "1", "the second control law (CONTROL_*)", "run"),
    Slot("SWITCH_AUTO", "switch_auto", "1", "1: the switch to the second law is automatic",
         "run"),
    Slot("SWITCH_HOLD", "switch_hold_s", "s", "how long the journal must stay in the lower "
         "half before an automatic switch", "run"),
    Slot("STICK_TAU", "stick_tau", "s", "the adaptive solver's stick relaxation time (0: the "
         "friction law as it is)", "run"),
    Slot("HEAT_HERTZ", "heat_hertz", "m/N", "the Hertz half-width's factor 4 R' / (pi w E*) "
         "(b = sqrt(factor N); kernels.thermal.fold_heat)", "heat"),
    Slot("HEAT_WIDTH", "bearing_width", "m", "the bearing's width w", "heat"),
    Slot("HEAT_K", "k_thermal", "W/(m K)", "the conductivity", "heat"),
    Slot("HEAT_KAPPA", "kappa", "m^2/s", "the diffusivity", "heat"),
    Slot("HEAT_SHARE", "journal_heat_share", "1", "the journal's fixed heat share (negative: "
         "Blok's partition)", "heat"),
    Slot("HEAT_INV_C", "inv_bearing_C", "1/N", "1 / C, the inverse dynamic load rating",
         "heat"),
    Slot("BALLS", "Z", "1", "the ball set's balls (0: the lumped ring on Kb)", "ball set"),
    Slot("BALL_KN", "K_n", "N/m^1.5", "a ball's Hertz constant", "ball set"),
    Slot("BALL_HALF_PD", "half_Pd", "m", "half the diametral clearance", "ball set"),
    Slot("BALL_CAGE", "cage_ratio", "1", "the cage's turn per turn of the ring, "
         "(1 - gamma) / 2", "ball set"),
    Slot("BALL_THETA0", "theta_c0", "rad", "the cage's angle at the drop", "ball set"),
    Slot("BALL_COS", "cos_spacing", "1", "cos of the balls' spacing 2 pi / Z", "ball set"),
    Slot("BALL_SIN", "sin_spacing", "1", "sin of the balls' spacing 2 pi / Z", "ball set"),
))

FRICTION_COULOMB, FRICTION_STRIBECK = 0, 1
CONTACT_LINEAR, CONTACT_HUNT_CROSSLEY = 0, 1
LAW_OFF, CONTROL_NONE, CONTROL_VELOCITY, CONTROL_WHIRL, CONTROL_PD = -1, 0, 1, 2, 3
ACTUATOR_IDEAL, ACTUATOR_MAGNETIC = 0, 1

# --- auxiliary layout: what one right-hand-side evaluation knows of a station that the state
# does not (A_*, NAUX a station; recorded after the state as tdb.NAME.N, amb.NAME.fx, ...) -----
AUXILIARY = declare(
    "A_", "NAUX",
    "what one right-hand-side evaluation knows of a station (aux: NAUX a station; recorded "
    "after the state)",
    (
    Slot("N", "N", "N", "the radial contact force", "contact"),
    Slot("FMU", "F_mu", "N", "the friction force", "contact"),
    Slot("SLIP", "slip", "m/s", "the slip speed u", "contact"),
    Slot("DELTA", "delta", "m", "the penetration (negative: the gap)", "contact"),
    Slot("NX", "nx", "1", "the contact normal's X", "contact"),
    Slot("NY", "ny", "1", "the contact normal's Y", "contact"),
    Slot("FX", "fx", "N", "the delivered AMB force along X", "amb"),
    Slot("FY", "fy", "N", "the delivered AMB force along Y", "amb"),
    Slot("NEL", "N_elastic", "N", "the elastic part of N", "contact"),
    Slot("DDOT", "delta_dot", "m/s", "the penetration rate", "contact"),
    Slot("FCX", "fx_cmd", "N", "the force the control law commands along X", "amb"),
    Slot("FCY", "fy_cmd", "N", "the force the control law commands along Y", "amb"),
    Slot("ICX", "ix_cmd", "A", "the current command along X", "amb"),
    Slot("ICY", "iy_cmd", "A", "the current command along Y", "amb"),
    Slot("CLIPPED", "current_clipped", "1", "1: a current command was clipped", "amb"),
    Slot("LAW", "law", "1", "the control law in force (LAW_OFF or CONTROL_*)", "amb"),
))

# --- recording layout: one row a recorded sample (time, then the state, then each station's
# auxiliary row: SI_NY and NAUX a station) ---------------------------------------------------------
REC_T = 0

# --- metric accumulator layout: one row of NM floats a station, carried across chunks (M_*;
# its owner says which rows fold a slot: a tdb station's, an AMB station's or a gap's, a face
# station's, or the run's) ---------------------------------------------------------------------
METRICS = declare(
    "M_", "NM",
    "what every step folds in (one row of NM a station, carried across chunks)",
    (
    Slot("MAXN", "max_N", "N", "the largest radial force", "contact"),
    Slot("TMAXN", "max_N_time", "s", "when", "contact"),
    Slot("MAXDELTA", "max_delta", "m", "the largest penetration", "contact"),
    Slot("TFIRST", "first_contact", "s", "the first contact (-1: none)", "contact"),
    Slot("CONTACT_STEPS", "contact_steps", "1", "the samples in contact (weighted by the step)",
         "contact"),
    Slot("ONSETS", "onsets", "1", "the contact onsets", "contact"),
    Slot("PREV_CONTACT", "previous_contact", "1", "1: the previous sample was in contact",
         "contact"),
    Slot("NX_PREV", "previous_nx", "1", "the previous contact normal's X", "contact"),
    Slot("NY_PREV", "previous_ny", "1", "the previous contact normal's Y", "contact"),
    Slot("THETA", "contact_angle", "rad", "the contact angle, unwrapped", "contact"),
    Slot("THETA_REF", "contact_angle_reference", "rad", "where the current whirl revolution "
         "started", "contact"),
    Slot("BACK_REVS", "backward_revolutions", "1", "the backward whirl revolutions", "contact"),
    Slot("FWD_REVS", "forward_revolutions", "1", "the forward whirl revolutions", "contact"),
    Slot("DELTA_PREV", "previous_delta", "m", "the previous sample's penetration", "contact"),
    Slot("EP_T0", "episode_start", "s", "the open contact episode's start", "contact"),
    Slot("EP_PEAK", "episode_peak", "N", "its peak force", "contact"),
    Slot("EP_TPEAK", "episode_peak_time", "s", "when", "contact"),
    Slot("IMPACTS", "impacts", "1", "the contact episodes", "contact"),
    Slot("MINN", "min_N_in_contact", "N", "the least force in contact", "contact"),
    Slot("FRICTION_EXCESS", "friction_excess", "N", "the largest |F_mu| - mu_s N", "contact"),
    Slot("MIN_FRICTION_POWER", "min_friction_power", "W", "the least friction power",
         "contact"),
    Slot("MAXN_FREE", "max_N_out_of_contact", "N", "the largest force out of contact",
         "contact"),
    Slot("SAMPLES", "samples", "1", "the samples (weighted by the step)", "contact"),
    Slot("TMAXDELTA", "max_delta_time", "s", "when the penetration was largest", "contact"),
    Slot("CHATTER_STEPS", "chatter_steps", "1", "the steps beyond RK4's stability of the "
         "friction law", "contact"),
    Slot("MAX_AMB_F", "max_amb_force_squared", "N^2", "the largest |f|^2", "amb"),
    Slot("MAX_I", "max_current", "A", "the largest |i|", "amb"),
    Slot("CLIPPED_STEPS", "clipped_steps", "1", "the steps with a clipped current command",
         "amb"),
    Slot("SWITCH_T", "switch_time", "s", "the switch to the second law (inf until it "
         "happens)", "run"),
    Slot("LOWER_SINCE", "lower_half_since", "s", "since when the journal is in the lower half "
         "(-1: it is not)", "run"),
    Slot("LEVITATED_SINCE", "levitated_since", "s", "since when the rotor is levitated (-1: it "
         "is not)", "run"),
    Slot("MAX_TILT2", "max_tilt_squared", "rad^2", "the largest tilt |(a, b)|^2", "run"),
    Slot("HEAT_WINDOW", "heat_window", "1", "the previous sample's window (-1: none yet; "
         "kernels.thermal.fold_heat)", "heat"),
    Slot("HEAT_SLIDING", "heat_sliding", "J", "the cumulative sliding heat", "heat"),
    Slot("HEAT_BETWEEN", "heat_between", "J", "half the cumulative rolling and ring-rotation "
         "heat", "heat"),
    Slot("HEAT_SHARE", "heat_share", "1", "the journal's heat share (-1: out of contact)",
         "heat"),
    Slot("GAP_MAX_R2", "gap_max_r_squared", "m^2", "a watched point's largest |r - centre|^2 "
         "(stations.gap.fold_gap)", "gap"),
    Slot("GAP_FIRST_RUB", "gap_first_rub", "s", "the first time it passed the clearance (-1: "
         "never)", "gap"),
    Slot("AX_MAXN", "max_N_axial", "N", "the largest face force N_a", "face"),
    Slot("AX_TMAXN", "max_N_axial_time", "s", "when", "face"),
    Slot("AX_TFIRST", "first_axial_contact", "s", "the first axial contact (-1: none; "
         "interpolated within its step)", "face"),
    Slot("AX_STEPS", "axial_contact_steps", "1", "the samples in axial contact", "face"),
    Slot("AX_DELTA_PREV", "previous_axial_delta", "m", "the previous sample's face "
         "penetration", "face"),
    Slot("AX_ZMIN", "min_Zc", "m", "the run's least Zc", "run"),
    Slot("AX_ZMAX", "max_Zc", "m", "the run's largest Zc", "run"),
    Slot("AX_T_PREV", "previous_axial_time", "s", "the previous axial sample's time", "face"),
    Slot("HEAT_FACE", "heat_face", "J", "a face station's cumulative face heat at the previous "
         "sample (kernels.thermal)", "face"),
))
# RK4's stability radius on the negative real axis (2.785), rounded down
RK4_STABILITY_RADIUS = 2.78
# sin and cos of the disk angle are carried from step to step by the angle-addition formula and
# recomputed exactly at every step index that is a multiple of SINCOS_RESYNC
SINCOS_RESYNC = 1024

# --- per-window response statistics (WIN_*, NWIN a station and a window: the form and heat
# windows of docs/model.md; the ring's fold writes the contact's, kernels.thermal.fold_heat the
# heat of the window's steps) ------------------------------------------------------------------
WINDOW = declare(
    "WIN_", "NWIN",
    "the response statistics of each form and heat window (one row of NWIN a station and a "
    "window)",
    (
    Slot("CONTACT_STEPS", "contact_steps", "1", "the window's samples in contact (weighted by "
         "the step)", "contact"),
    Slot("ONSETS", "onsets", "1", "the window's contact onsets", "contact"),
    Slot("ANGLE", "contact_angle_change", "rad", "the contact angle's change over the window",
         "contact"),
    Slot("NSUM", "force_sum", "N", "the sum of N over the window's samples (weighted by the "
         "step)", "contact"),
    Slot("NMAX", "max_N", "N", "the window's largest radial force", "contact"),
    Slot("STEPS", "samples", "1", "the window's samples (weighted by the step)", "contact"),
    Slot("MINDELTA", "min_delta", "m", "the most negative penetration (the largest gap, as "
         "-gap; 0 if none)", "contact"),
    Slot("FLASH_J", "flash_journal_K", "K", "the largest flash rise of the journal's surface "
         "above its bulk", "heat"),
    Slot("TFLASH_J", "flash_journal_time", "s", "when", "heat"),
    Slot("FLASH_B", "flash_ring_K", "K", "the largest flash rise of the ring's surface above "
         "its bulk", "heat"),
    Slot("TFLASH_B", "flash_ring_time", "s", "when", "heat"),
    Slot("HEAT_SLIDING", "heat_sliding_J", "J", "the sliding heat", "heat"),
    Slot("HEAT_JOURNAL", "heat_journal_J", "J", "the journal's share of it", "heat"),
    Slot("HEAT_BETWEEN", "heat_between_J", "J", "half the rolling friction's and the ring's "
         "rotational damping's heat (what each ring takes)", "heat"),
))

# --- a touch-down bearing's heat over a run's rows (kernels.thermal.station_rows): its
# constants (HC_*) and the series it reads (HS_*, by index into its ``columns``) -------------------
HEAT_CONSTANTS = declare("HC_", "NHC", "a touch-down bearing's constants for its heat over a "
                         "run's rows (kernels.thermal.station_rows)", (
    Slot("RS", "Rs", "m", "the journal's radius", "heat"),
    Slot("RB", "Rb", "m", "the bore's radius", "heat"),
    Slot("WIDTH", "bearing_width", "m", "the contact's width", "heat"),
    Slot("HERTZ", "hertz_constant", "m^2/N", "h of the Hertz half-width b = sqrt(h N) "
         "(rotordrop.thermal.hertz_constant, as Q_HEAT_HERTZ)", "heat"),
    Slot("K", "k_thermal", "W/(m K)", "the conductivity", "heat"),
    Slot("KAPPA", "diffusivity", "m^2/s", "the diffusivity", "heat"),
    Slot("SHARE", "journal_heat_share", "1", "the journal's fixed share of the sliding heat "
         "(negative: Blok's partition)", "heat"),
    Slot("RATING", "bearing_C", "N", "the bearing's dynamic rating C", "heat"),
))
HEAT_SERIES = declare("HS_", "NHS", "the series that a touch-down bearing's heat over a run's "
                      "rows reads (their columns, in this order)", (
    Slot("N", "N", "N", "the radial contact force", "heat"),
    Slot("F_MU", "F_mu", "N", "the friction force", "heat"),
    Slot("SLIP", "slip", "m/s", "the slip speed", "heat"),
    Slot("SPIN", "W", "rad/s", "the journal's spin", "heat"),
    Slot("PSI_B", "psi_b", "rad", "the ring's angle", "heat"),
    Slot("PSI_B_DOT", "psi_b_dot", "rad/s", "the ring's rate", "heat"),
    Slot("SLIDING", "E_sliding_friction", "J", "the cumulative sliding heat", "heat"),
    Slot("ROLLING", "E_rolling_friction", "J", "the cumulative rolling friction's heat", "heat"),
    Slot("RING", "E_ring_rotation_damping", "J", "the cumulative ring-rotation damping's heat",
         "heat"),
))

# --- a pulse of the base's acceleration (BP_*, NBP a pulse; docs/model.md, "Base motion, shocks
# and sudden loads"): s = t - start, 0 before it; half-sine A sin(pi s / tau), haversine
# A sin^2(pi s / tau), sawtooth A s / tau (terminal peak), each 0 after tau; sine
# A sin(2 pi s / tau) from start on ----------------------------------------------------------------
BASE_PULSE = declare("BP_", "NBP", "a pulse of the base's acceleration in qf (NBP a pulse)", (
    Slot("AXIS", "axis", "index", "the base's axis it acts along (0 X, 1 Y, 2 Z)", "base"),
    Slot("SHAPE", "shape", "1", "its shape (PULSE_*)", "base"),
    Slot("PEAK", "peak", "m/s^2", "its peak A", "base"),
    Slot("DURATION", "duration", "s", "its duration tau (a sine's period)", "base"),
    Slot("START", "start", "s", "when it starts", "base"),
    Slot("RATE", "rate", "1/s", "its shape's rate: pi / tau (half-sine, haversine), 2 pi / tau "
         "(sine), 1 / tau (sawtooth)", "base"),
))
PULSE_HALF_SINE, PULSE_HAVERSINE, PULSE_SAWTOOTH, PULSE_SINE = 0, 1, 2, 3

# --- impact episodes: one row a contact episode (IMP_*, NIMP) ------------------------------------
IMPACT = declare("IMP_", "NIMP", "the contact episodes (one row of NIMP an episode)", (
    Slot("T_ONSET", "onset", "s", "the episode's first sample in contact", "contact"),
    Slot("T_PEAK", "peak_time", "s", "when its force peaked", "contact"),
    Slot("PEAK", "peak_N", "N", "its peak radial force", "contact"),
    Slot("T_END", "end", "s", "its last sample in contact", "contact"),
))

# what a run's kernel returns: it went on to its end (OK), its state was not finite, a contact
# went beyond the clearance, the adaptive solver's step fell below its floor, or the adaptive
# solver spent its budget of right-hand-side evaluations
(STATUS_OK, STATUS_NONFINITE, STATUS_PENETRATION, STATUS_STEP_UNDERFLOW,
 STATUS_EVALUATIONS) = range(5)

TWO_PI = 2.0 * math.pi

# Compilation flags. error_model="numpy": no zero-division checks (a division by zero gives
# inf, and the state check catches what follows). fastmath arcp: reciprocals (x / y as
# x * (1 / y)); no flag that assumes finite values, so NaN and infinity are still seen.
# Results stay deterministic for one machine and build, not bit-equal to IEEE arithmetic.
# _nrt=False (on the kernels that allocate nothing) removes the reference counting of arrays
# passed between kernels.
# Inlining: Numba's inline="always" (in Numba's IR) is kept for the functions that take the
# layout header or loop over stations and coordinates, which LLVM leaves as calls or optimises
# worse once inlined (their exploded array and header arguments); the leaf physics (contact
# law, friction, actuator, faces, ball set, metrics, heat) is compiled once and LLVM inlines
# it. Each inlining by Numba costs compilation in proportion to the function it lands in
# (docs/develop.md, "The compiled kernels").
# KERNEL, for the thermal network's recurrences outside the engine, also fuses multiply-adds.
KERNEL = dict(cache=True, error_model="numpy", fastmath={"contract", "arcp"})
# The engine's kernels (any rotor, and the leaves they call) fuse no multiply-add: each
# product is rounded before it is summed, so that the contributions of mirror-image stations
# (z and -z) cancel exactly and a symmetric rotor stays symmetric to the last bit. A fused
# a * b + c keeps the product's rounding error, and a chaotic whirl amplifies that seed
# (6.5e-7 rad of tilt in 1 s on the symmetric rigid rotor with them).
STRUCTURE_KERNEL = dict(cache=True, error_model="numpy", fastmath={"arcp"})


def initial_metrics():
    """A fresh metric accumulator, shape (NM,), for a run that has not started."""
    m = np.zeros(NM)
    m[M_MAXN] = -np.inf
    m[M_MAXDELTA] = -np.inf
    m[M_TFIRST] = -1.0
    m[M_MINN] = np.inf
    m[M_FRICTION_EXCESS] = -np.inf
    m[M_MIN_FRICTION_POWER] = np.inf
    m[M_DELTA_PREV] = -np.inf
    m[M_SWITCH_T] = np.inf
    m[M_LOWER_SINCE] = -1.0
    m[M_LEVITATED_SINCE] = -1.0
    m[M_HEAT_WINDOW] = -1.0
    m[M_GAP_FIRST_RUB] = -1.0
    m[M_AX_TFIRST] = -1.0
    m[M_AX_DELTA_PREV] = -np.inf
    m[M_AX_ZMIN] = np.inf
    m[M_AX_ZMAX] = -np.inf
    return m


# --- the engine: a linear rotor structure joined to stations -------------------------------------
# (docs/model.md, "Rotors beyond one plane"; prepared by rotordrop.rotors.structure.prepare)
# Three arrays: ``qf`` (float64) the coefficients, ``qi`` (int64) the layout and the sparse
# matrices' indices, ``qs`` (float64, shape (nt + na + 1, NQP): the tdb stations' rows, then
# the AMB stations', then the run's own row: its law, outage, switch, load torque, gravity,
# stick). n lateral coordinates, m spins, nt tdb and na AMB stations, nu
# unbalances, nl linear stations (a bearing or seal of speed-dependent stiffness and damping).
# The points whose (X, Y) the rows B give are, in order, the tdb stations, the AMB stations, the
# unbalances, the linear stations, the tilt (a, b) (a rotor with tilt rows only) and the gaps.
HEADER = declare(
    "SI_", "SI_HEAD",
    "the layout header: the first SI_HEAD entries of qi, counts and where blocks start",
    (
    # counts and the state's layout
    Slot("N", "lateral_coordinates", "1", "n, the structure's lateral coordinates", "run"),
    Slot("M", "spins", "1", "m, the spins", "run"),
    Slot("NT", "tdb_stations", "1", "nt, the touch-down bearing stations", "run"),
    Slot("NA", "amb_stations", "1", "na, the AMB stations", "run"),
    Slot("NU", "unbalances", "1", "nu, the unbalances", "run"),
    Slot("MAIN", "main_spin", "index", "the spin W, whose speed sets the load torque and "
         "the gyroscopic terms W G", "run"),
    Slot("LOAD", "load_spin", "index", "the spin the load torque acts on", "run"),
    Slot("GYRO", "gyroscopic", "1", "1: the structure has gyroscopic terms (G != 0)", "run"),
    Slot("NE", "lateral_damping_elements", "1", "the lateral damping elements (one "
         "quadrature each)", "run"),
    Slot("NES", "spin_damping_elements", "1", "the spin damping elements (one quadrature "
         "each)", "run"),
    Slot("NPOS", "positions", "1", "the state's positions (the velocities follow)", "run"),
    Slot("RING", "ring_states", "index", "where the rings' RG_* records start in the state",
         "ring"),
    Slot("CUR", "currents", "index", "where the magnetic actuators' currents start in the "
         "state", "amb"),
    Slot("NMOTION", "motion_entries", "1", "the state's entries of motion and currents "
         "(before the quadratures)", "run"),
    Slot("QUAD", "quadratures", "index", "where the quadratures start in the state", "run"),
    Slot("NY", "state_entries", "1", "the state's length", "run"),
    Slot("TILT", "tilt", "1", "1: the rotor has tilt rows (a, b), whose point follows the "
         "linear stations'", "run"),
    Slot("NSCRATCH", "scratch_entries", "1", "the scratch array's length", "run"),
    Slot("SPINS", "station_spins", "index", "where the spin index of each tdb station, then "
         "of each unbalance, starts in qi", "run"),
    # dense blocks in qf
    Slot("F_AGRAV", "gravity_accelerations", "index", "M^-1 f_g (n) in qf", "run"),
    Slot("F_JINV", "inverse_spin_inertia", "index", "J^-1 (m x m) in qf", "run"),
    Slot("F_UNB", "unbalance_records", "index", "the unbalances' UN_* records (nu) in qf",
         "run"),
    Slot("F_EXTRA", "station_extras", "index", "the stations' EX_* records (nt + na) in qf",
         "run"),
    Slot("F_MASS", "mass_matrix", "index", "M (n x n, for the energy) in qf", "run"),
    Slot("F_STIFF", "stiffness_matrix", "index", "K (n x n, for the energy) in qf", "run"),
    Slot("F_FG", "gravity_forces", "index", "f_g (n, for the energy) in qf", "run"),
    Slot("F_SPIN_J", "spin_inertia", "index", "J (m x m, for the energy) in qf", "run"),
    # the torsion springs Kp as terms c (b . p) on angle differences (b of entries 1, -1 and
    # 0: the spins' angles grow without bound, their differences do not)
    Slot("F_TRS", "torsion_terms", "index", "the torsion springs' records (c, b), m + 1 floats "
         "a term, in qf", "run"),
    Slot("NTRS", "torsion_term_count", "1", "how many torsion terms", "run"),
    # LAT: the lateral accelerations -M^-1 [K C], then M^-1 B^T (the forcing points), then,
    # when G != 0, -M^-1 G twice (on W q' and W' q), acting on z = [q, q', f, W q', W' q]
    Slot("NZ", "lat_columns", "1", "the columns of LAT (the length of z)", "run"),
    Slot("F_LAT", "lateral_matrix", "index", "LAT (n x SI_NZ, row-major) in qf", "run"),
    Slot("F_PTS", "point_rows", "index", "the rows B of every point (2 a point, n columns) in "
         "qf", "run"),
    Slot("F_GYE", "gyroscopic_matrix", "index", "G (n x n, for the energy) in qf", "run"),
    # the damping elements as sums of rank-one terms c (b . v)^2: lateral (their
    # eigendecompositions) and spin (on rate differences, as the torsion springs)
    Slot("F_DMP", "lateral_damping_terms", "index", "the lateral damping's records (c, b), "
         "n + 1 floats a term, in qf", "run"),
    Slot("NDMP", "lateral_damping_count", "1", "how many lateral damping terms", "run"),
    Slot("DMP_ELEM", "lateral_damping_element_list", "index", "where each lateral term's element "
         "(its quadrature) is listed in qi", "run"),
    Slot("F_SDM", "spin_damping_terms", "index", "the spin damping's records (c, b), m + 1 "
         "floats a term, in qf", "run"),
    Slot("NSDM", "spin_damping_count", "1", "how many spin damping terms", "run"),
    Slot("SDM_ELEM", "spin_damping_element_list", "index", "where each spin term's element is "
         "listed in qi", "run"),
    # the scratch array
    Slot("S_Z", "scratch_z", "index", "where z starts in the scratch", "run"),
    Slot("S_FORCES", "scratch_forces", "index", "where the forcing points' forces (inside z) "
         "start", "run"),
    Slot("S_TORQUE", "scratch_torques", "index", "where the torques on the spins start", "run"),
    Slot("S_PDD", "scratch_spin_accelerations", "index", "where the spins' accelerations "
         "start", "run"),
    Slot("S_R", "scratch_distances", "index", "where each tdb station's journal-ring distance "
         "r starts", "contact"),
    # the linear stations
    Slot("NL", "linear_stations", "1", "how many linear stations", "linear station"),
    Slot("NLS", "linear_speeds", "1", "how many tabulated speeds", "linear station"),
    Slot("F_LSPD", "linear_speed_table", "index", "where the speeds (rad/s, rising) start in "
         "qf", "linear station"),
    Slot("F_LIN", "linear_records", "index", "where their LN_* records start in qf (one a "
         "station and a speed, station-major)", "linear station"),
    # the gaps watched without contact ([[gap]]: a seal, an impeller); their points follow the
    # tilt's
    Slot("NG", "gaps", "1", "how many watched gaps", "gap"),
    Slot("F_GAPS", "gap_records", "index", "where their GP_* records start in qf", "gap"),
    # the axial direction (a rotor with faces only: SI_NF > 0)
    Slot("NF", "face_stations", "1", "how many tdb stations have faces", "face"),
    Slot("F_AXIAL", "axial_record", "index", "where the run's AX_* record starts in qf", "run"),
    Slot("F_FACES", "face_records", "index", "where the faces' FC_* records (one a face "
         "station) start in qf", "face"),
    Slot("AXIAL", "axial_position", "index", "the index of Zc among the positions (each face "
         "station's ring Zb follows)", "run"),
    Slot("AXQ", "axial_quadratures", "index", "the first axial quadrature (FQ_* a face "
         "station, then AQ_*)", "face"),
    Slot("S_FACE", "scratch_faces", "index", "where the faces' FS_* records start in the "
         "scratch", "face"),
    Slot("PATTERN", "pattern", "1", "the rotor's sparsity pattern when straight-line code is "
         "compiled for it (PATTERN_*), else 0", "run"),
    # the stick treatment
    Slot("F_SLIP", "slip_mobilities", "index", "where the tdb stations' SL_* records, one a "
         "pair (i, j), row-major (nt x nt), start in qf", "contact"),
    Slot("S_STICK", "scratch_stick", "index", "where the stick solve's scratch (one station "
         "index, right-hand side and row of nt floats each, per sticking station) starts",
         "contact"),
    # the base's motion (docs/model.md, "Base motion, shocks and sudden loads")
    Slot("NBASE", "base_pulses", "1", "how many pulses of the base's acceleration (0: the base "
         "stands still)", "base"),
    Slot("F_BASE", "base_pulse_records", "index", "where their BP_* records start in qf",
         "base"),
    Slot("F_BASE_T", "base_translation_rows", "index", "where the rigid translation's "
         "coordinates T (2 x n: along X, along Y) and then M T (2 x n) start in qf", "base"),
    Slot("S_BASE", "scratch_base", "index", "where the base's acceleration a_B (X, Y, Z) at the "
         "evaluated time sits in the scratch", "base"),
))
# the patterns of kernels/pattern.py (written by verification/write_pattern.py)
PATTERN_GENERAL, PATTERN_PAPER = 0, 1
# every index the engine reads from qi is masked with this (all are >= 0): the compiler then
# knows them non-negative and drops the negative-index wraparound from every array access
INDEX_MASK = 0x7FFFFFFFFFFFFFFF
# per station, beside its q row (EX_*, NEXTRA)
STATION_EXTRA = declare("EX_", "NEXTRA", "a station's extras in qf (NEXTRA a station)", (
    Slot("OFFX", "seat_x", "m", "the housing's seat along X", "housing"),
    Slot("OFFY", "seat_y", "m", "the housing's seat along Y", "housing"),
    Slot("Z", "z", "m", "the station's axial position", "run"),
))
# a pair (i, j) of tdb stations: the cross mobility B_i M^-1 B_j^T of their points (1/kg: xx,
# xy, yx, yy; i = j the point's own) and (J^-1) between their spins (1/(kg m^2)). Two stations
# on one rigid body or one spin push on each other's slip: the stick treatment solves for
# their friction forces together
SLIP_PAIR = declare(
    "SL_", "NSLIP",
    "the slip mobilities of a pair of tdb stations in qf (NSLIP a pair)",
    (
    Slot("PXX", "mobility_xx", "1/kg", "B_i M^-1 B_j^T, xx", "contact"),
    Slot("PXY", "mobility_xy", "1/kg", "B_i M^-1 B_j^T, xy", "contact"),
    Slot("PYX", "mobility_yx", "1/kg", "B_i M^-1 B_j^T, yx", "contact"),
    Slot("PYY", "mobility_yy", "1/kg", "B_i M^-1 B_j^T, yy", "contact"),
    Slot("SPIN", "spin_mobility", "1/(kg m^2)", "J^-1 between the stations' spins", "contact"),
))
# the rotor's axial direction (docs/model.md, "The axial direction"; AX_*, NAX)
AXIAL = declare("AX_", "NAX", "the run's axial record in qf", (
    Slot("GZ", "g_z", "m/s^2", "gravity along -z (0 for a horizontal rotor)", "run"),
    Slot("LOAD", "axial_load", "N", "the constant axial load, along +z", "run"),
    Slot("CD", "Cd_axial", "N s/m", "the axial damping to ground", "run"),
    Slot("MASS", "mass", "kg", "the rotor's mass M", "run"),
    Slot("IMASS", "inverse_mass", "1/kg", "1 / M", "run"),
    Slot("PZ", "P_z", "N/m", "the thrust AMB's proportional gain", "amb"),
    Slot("DZ", "D_z", "N s/m", "the thrust AMB's derivative gain", "amb"),
    Slot("CAPZ", "capacity_z", "N", "the thrust AMB's capacity", "amb"),
))
# a tdb station's faces (FC_*, NFC a face station)
FACE = declare("FC_", "NFC", "a face station's record in qf (NFC a face station)", (
    Slot("STATION", "station", "index", "its index among the tdb stations", "face"),
    Slot("DOWN", "down", "1", "1.0: a face stops it downward (toward -z)", "face"),
    Slot("UP", "up", "1", "1.0: a face stops it upward", "face"),
    Slot("C", "c_axial", "m", "the face clearance each way", "face"),
    Slot("KC", "Kc_axial", "N/m", "the face contact's stiffness", "face"),
    Slot("CC", "Cc_axial", "N s/m", "the face contact's damping", "face"),
    Slot("R", "R_face", "m", "the face's mean radius", "face"),
    Slot("KB", "Kb_axial", "N/m", "the inner ring's axial support stiffness", "face"),
    Slot("CB", "Cb_axial", "N s/m", "the inner ring's axial support damping", "face"),
    Slot("IMB", "inverse_Mb", "1/kg", "1 / Mb", "face"),
))
# per face station, its quadratures (FQ_*, NFQ); then the run's axial ones (AQ_*, NAQ)
FACE_QUADRATURES = declare("FQ_", "NFQ", "each face station's quadratures", (
    Slot("E_CONTACT", "E_face_contact_damping", "J", "the face contact's damping", "face",
         "dissipation", "face contact damping"),
    Slot("E_SLIDING", "E_face_sliding_friction", "J", "the face's sliding friction", "face",
         "dissipation", "face sliding friction"),
    Slot("E_RING", "E_ring_axial_damping", "J", "the inner ring's axial damping", "face",
         "dissipation", "ring axial damping"),
    Slot("INT_NA", "axial_impulse_N", "N s", "the face force's impulse", "face", "integral"),
    Slot("INT_SLIP", "face_slip_work_N_m", "N m", "the integral of N_a |v_f| (a bushing's "
         "face wear, stations.bushing)", "face", "integral"),
))
AXIAL_QUADRATURES = declare("AQ_", "NAQ", "the run's axial quadratures", (
    Slot("E_DAMPING", "E_axial_damping", "J", "the axial damping to ground", "run",
         "dissipation", "axial damping"),
    Slot("W_THRUST", "W_thrust", "J", "the thrust AMB's work", "run", "work",
         "work: thrust AMB"),
    Slot("W_LOAD", "W_axial_load", "J", "the axial load's work", "run", "work",
         "work: axial load"),
))
# per face station, its scratch (FS_*, NFS)
FACE_SCRATCH = declare("FS_", "NFS", "a face station's scratch (NFS a face station)", (
    Slot("NA", "N_axial", "N", "the face force N_a", "face"),
    Slot("SIGMA", "sign", "1", "its sign on the rotor (+1: a down face pushes the rotor up)",
         "face"),
    Slot("FF", "F_face", "N", "the face's friction force", "face"),
    Slot("VF", "face_slip", "m/s", "the face's slip", "face"),
    Slot("DELTA", "delta_axial", "m", "the face's penetration", "face"),
    Slot("DDOT", "delta_axial_dot", "m/s", "its rate", "face"),
))
# a gap watched without contact (GP_*, NGP a gap)
GAP = declare("GP_", "NGP", "a watched gap's record in qf (NGP a gap)", (
    Slot("OFFX", "centre_x", "m", "its centre along X (the levitated rotor's point there)",
         "gap"),
    Slot("OFFY", "centre_y", "m", "its centre along Y", "gap"),
    Slot("CLEARANCE", "clearance", "m", "its radial clearance", "gap"),
))
# an unbalance (UN_*, NUNB)
UNBALANCE = declare("UN_", "NUNB", "an unbalance's record in qf (NUNB an unbalance)", (
    Slot("ME", "me", "kg m", "its mass times eccentricity", "run"),
    Slot("COS", "cos_phase", "1", "cos of its phase", "run"),
    Slot("SIN", "sin_phase", "1", "sin of its phase", "run"),
))
# one tdb station's ring states (RG_*, NRING from SI_RING + NRING s; the velocities NPOS later)
RING_STATE = declare(
    "RG_", "NRING",
    "a tdb station's ring states in the state (NRING a station; the velocities NPOS later)",
    (
    Slot("XB", "Xb", "m", "the inner ring's X", "ring"),
    Slot("YB", "Yb", "m", "the inner ring's Y", "ring"),
    Slot("PB", "psi_b", "rad", "the inner ring's angle", "ring"),
    Slot("XH", "Xh", "m", "the housing's X", "housing"),
    Slot("YH", "Yh", "m", "the housing's Y", "housing"),
))
# quadratures, after one per lateral and one per spin damping element: the run's works
# (SQ_*, NSQ), then per tdb station its own (ST_*, NSTQ). The spin-rate term -W' G q exchanges
# energy with the spin, which does not feel it; the linear stations' springs are speed-dependent
# and may be cross-coupled, so their whole force is booked as work
RUN_WORKS = declare("SQ_", "NSQ", "the run's works among the state's quadratures", (
    Slot("W_UNBALANCE", "W_unbalance", "J", "the unbalances' work (the paper's one-way form, "
         "D8)", "run", "work", "work: unbalance"),
    Slot("W_LOAD", "W_load_torque", "J", "the load torque's work", "run", "work",
         "work: load torque"),
    Slot("W_AMB", "W_amb", "J", "the AMBs' work", "run", "work", "work: AMB"),
    Slot("W_SPIN_RATE", "W_spin_rate", "J", "the spin-rate term -W' G q's work", "run", "work",
         "work: spin rate"),
    Slot("W_LINEAR", "W_linear", "J", "the linear stations' work", "linear station", "work",
         "work: linear stations", "linear_stations"),
    Slot("W_BASE", "W_base", "J", "the work of the inertial forces of the base's motion "
         "(-m a_B on every body, in the base's frame)", "base", "work", "work: base motion"),
))
# one linear station's coefficients at one tabulated speed (LN_*, NLIN): K and C on (X, Y),
# row-major; the force on the rotor is -(K d + C v) at the station's point
LINEAR = declare(
    "LN_", "NLIN",
    "a linear station's coefficients at one tabulated speed in qf (NLIN a station and a "
    "speed)",
    tuple(
    Slot(k.upper(), k, unit, f"{k[0].upper()}, {k[1:]}", "linear station")
    for k, unit in (("kxx", "N/m"), ("kxy", "N/m"), ("kyx", "N/m"), ("kyy", "N/m"),
                    ("cxx", "N s/m"), ("cxy", "N s/m"), ("cyx", "N s/m"), ("cyy", "N s/m"))))
STATION_QUADRATURES = declare("ST_", "NSTQ", "each touch-down bearing's quadratures", (
    Slot("E_RING", "E_ring_damping", "J", "the ring's damping to the housing", "ring",
         "dissipation", "ring damping"),
    Slot("E_RING_ROTATION", "E_ring_rotation_damping", "J", "the ring's rotational damping",
         "ring", "dissipation", "ring rotation damping"),
    Slot("E_HOUSING", "E_housing_damping", "J", "the housing's damping", "housing",
         "dissipation", "housing damping"),
    Slot("E_CONTACT", "E_contact_damping", "J", "the contact's damping", "contact",
         "dissipation", "contact damping"),
    Slot("E_SLIDING", "E_sliding_friction", "J", "the contact's sliding friction", "contact",
         "dissipation", "sliding friction"),
    Slot("E_ROLLING", "E_rolling_friction", "J", "the ring's rolling friction", "ring",
         "dissipation", "rolling friction"),
    Slot("INT_N", "impulse_N", "N s", "the radial force's impulse", "contact", "integral"),
    Slot("INT_MINER", "miner_rad", "rad", "Miner's sum times 2 pi (the ring's revolutions "
         "weighted by (P / C)^3)", "ring", "integral"),
    Slot("INT_SLIP", "slip_work_N_m", "N m", "the integral of N |u| (a bushing's wear, "
         "stations.bushing)", "contact", "integral"),
))
# the engine's mechanical energy by term (SE_*, NSE; the energy audit's initial_J and final_J)
ENERGY_TERMS = declare("SE_", "NSE", "the mechanical energy by term", (
    Slot("KIN_ROTOR", "kinetic_rotor", "J", "the structure's kinetic energy in its lateral "
         "coordinates", "run"),
    Slot("KIN_SPIN", "kinetic_spin", "J", "the spins' kinetic energy", "run"),
    Slot("KIN_RING", "kinetic_ring", "J", "the rings' kinetic energy", "ring"),
    Slot("KIN_HOUSING", "kinetic_housing", "J", "the housings' kinetic energy", "housing"),
    Slot("STRAIN", "spring_structure", "J", "the structure's strain energy", "run"),
    Slot("TORSION", "spring_torsion", "J", "the torsion springs' energy", "run"),
    Slot("RING", "spring_ring", "J", "the rings' supports' (or ball sets') energy", "ring"),
    Slot("HOUSING", "spring_housing", "J", "the housings' supports' energy", "housing"),
    Slot("CONTACT", "spring_contact", "J", "the contacts' elastic energy", "contact"),
    Slot("GRAVITY", "gravity", "J", "the potential of gravity", "run"),
))
# scratch of the engine's right-hand side (SI_NSCRATCH floats): per point (tdb, AMB, unbalance,
# tilt) X, Y, VX, VY; then z = [q, q', each forcing point's (tdb, AMB, unbalance) fx and fy,
# W q', W' q] (SI_NZ, what LAT multiplies); then the torques on the spins and their
# accelerations (m each); then the journal-ring distance r of each tdb station; then (with
# faces) the faces' FS_* records; then the stick treatment's nt (nt + 2) floats
POINT = declare("PT_", "NPT", "a point's kinematics in the scratch (NPT a point)", (
    Slot("X", "X", "m", "the point's X", "run"),
    Slot("Y", "Y", "m", "the point's Y", "run"),
    Slot("VX", "VX", "m/s", "its velocity along X", "run"),
    Slot("VY", "VY", "m/s", "its velocity along Y", "run"),
))

# every layout constant and flag, for ``from .layout import *`` in the package's namespace
__all__ = [name for name in dir() if name.isupper() and not name.startswith("_")] + [
    "initial_metrics"]
