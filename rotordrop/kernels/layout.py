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

import numpy as np

# --- prepared-parameter layout ------------------------------------------------------------------
(Q_MB, Q_MH, Q_JB, Q_KB, Q_KC, Q_KHX, Q_KHY, Q_CBPSI, Q_CB, Q_CC, Q_CHX, Q_CHY, Q_RS, Q_RB,
 Q_RM, Q_G, Q_TD, Q_N0, Q_MUD, Q_MUS, Q_MUPSI, Q_VEPS, Q_WEPS, Q_VSTRIBECK, Q_KCHC, Q_ALPHAHC,
 Q_CLEARANCE, Q_RHOEPS, Q_IMB, Q_IMH, Q_IJB, Q_CLIP, Q_LOADCONST, Q_COUPLED, Q_FRICTION,
 Q_CONTACTLAW, Q_RINGGRAVITY, Q_CONTROL, Q_FM,
 # a tdb station's slip: 1 / effective mass (1/kg) at its largest over the contact angle
 # (rotordrop.rotors.structure.slip_mobility), for the chatter count
 Q_SLIP_MOBILITY,
 # the actuator: switch, one magnet's saturated pull F_sat (N), air gap s0 (m), bias current i0
 # (A), magnet constant k = F_sat s0^2 / (4 i0^2) (N m^2/A^2), k_i (N/A), k_s (N/m), 2 pi B (1/s)
 Q_ACTUATOR, Q_AMB_FSAT, Q_AMB_GAP, Q_AMB_I0, Q_AMB_K, Q_AMB_KI, Q_AMB_KS, Q_AMB_RATE,
 # PD gains (N/m, N s/m), the weight it carries (N), the outage (s), the second law, whether the
 # switch is automatic, and how long the journal must stay in the lower half first (s)
 Q_PD_P, Q_PD_D, Q_WEIGHT, Q_AMB_OFF, Q_THEN, Q_SWITCH_AUTO, Q_SWITCH_HOLD,
 # the adaptive solver's stick relaxation time tau (s; 0: the friction law as it is)
 Q_STICK_TAU,
 # the heat folded at every step (kernels.thermal.fold_heat): the Hertz half-width's factor
 # 4 R' / (pi w E*) (m/N, b = sqrt(factor N)), the bearing's width w (m), the conductivity
 # (W/(m K)) and diffusivity (m^2/s), the journal's fixed heat share (negative: Blok's
 # partition) and 1 / C, the inverse dynamic load rating (1/N)
 Q_HEAT_HERTZ, Q_HEAT_WIDTH, Q_HEAT_K, Q_HEAT_KAPPA, Q_HEAT_SHARE, Q_HEAT_INV_C,
 # the ball set between inner ring and housing (kernels.ballset; bearing_model = balls): Z (0:
 # the lumped ring on Kb), K_n (N/m^1.5), Pd / 2 (m), the cage's turn per turn of the ring
 # (1 - gamma) / 2, the cage's angle at the drop (rad), and the cos and sin of the balls'
 # spacing 2 pi / Z
 Q_BALLS, Q_BALL_KN, Q_BALL_HALF_PD, Q_BALL_CAGE, Q_BALL_THETA0, Q_BALL_COS,
 Q_BALL_SIN) = range(69)
NQP = 69

FRICTION_COULOMB, FRICTION_STRIBECK = 0, 1
CONTACT_LINEAR, CONTACT_HUNT_CROSSLEY = 0, 1
LAW_OFF, CONTROL_NONE, CONTROL_VELOCITY, CONTROL_WHIRL, CONTROL_PD = -1, 0, 1, 2, 3
ACTUATOR_IDEAL, ACTUATOR_MAGNETIC = 0, 1

# --- auxiliary layout ---------------------------------------------------------------------------
(A_N, A_FMU, A_SLIP, A_DELTA, A_NX, A_NY, A_FX, A_FY, A_NEL, A_DDOT, A_FCX, A_FCY, A_ICX, A_ICY,
 A_CLIPPED, A_LAW) = range(16)
NAUX = 16

# --- recording layout: one row a recorded sample (time, then the state, then each station's
# auxiliary row: SI_NY and NAUX a station) ---------------------------------------------------------
REC_T = 0

# --- metric accumulator layout (float64 array carried across chunks) -----------------------------
(M_MAXN, M_TMAXN, M_MAXDELTA, M_TFIRST, M_CONTACT_STEPS, M_ONSETS, M_PREV_CONTACT, M_NX_PREV,
 M_NY_PREV, M_THETA, M_THETA_REF, M_BACK_REVS, M_FWD_REVS, M_DELTA_PREV, M_EP_T0, M_EP_PEAK,
 M_EP_TPEAK, M_IMPACTS, M_MINN, M_FRICTION_EXCESS, M_MIN_FRICTION_POWER, M_MAXN_FREE,
 M_SAMPLES, M_TMAXDELTA, M_CHATTER_STEPS,
 # the AMB: largest |f|^2 (N^2) and |i| (A), steps with a clipped current command, the switch time
 # (s; inf until it happens), since when the journal is in the lower half (s; -1: it is not),
 # since when the rotor is levitated (s; -1: it is not)
 M_MAX_AMB_F, M_MAX_I, M_CLIPPED_STEPS, M_SWITCH_T, M_LOWER_SINCE, M_LEVITATED_SINCE,
 # a rotor with tilt: the largest tilt |(a, b)|^2 (rad^2)
 M_MAX_TILT2,
 # the heat folded at every step (kernels.thermal.fold_heat): the previous sample's window
 # (-1: none yet), cumulative sliding heat (J), half its cumulative rolling and ring-rotation
 # heat (J), the journal's heat share (-1: out of contact)
 M_HEAT_WINDOW, M_HEAT_SLIDING, M_HEAT_BETWEEN, M_HEAT_SHARE,
 # a clearance watched without contact (an AMB's air gap, a seal's gap: kernels.metrics.fold_gap):
 # the point's largest |r - centre|^2 (m^2), the first time it passed the clearance (s; -1: never)
 M_GAP_MAX_R2, M_GAP_FIRST_RUB,
 # a tdb station's faces (the axial direction): the largest face force N_a (N) and when (s),
 # the first axial contact (s; -1: none; interpolated within its step), the steps in axial
 # contact, the previous sample's face penetration (m); the run's least and largest Zc (m)
 M_AX_MAXN, M_AX_TMAXN, M_AX_TFIRST, M_AX_STEPS, M_AX_DELTA_PREV, M_AX_ZMIN, M_AX_ZMAX,
 M_AX_T_PREV,
 # a face station's cumulative face heat at the previous sample (J; kernels.thermal)
 M_HEAT_FACE) = range(47)
NM = 47
# RK4's stability radius on the negative real axis (2.785), rounded down
RK4_STABILITY_RADIUS = 2.78
# sin and cos of the disk angle are carried from step to step by the angle-addition formula and
# recomputed exactly at every step index that is a multiple of SINCOS_RESYNC
SINCOS_RESYNC = 1024

# --- per-window response statistics --------------------------------------------------------------
# WIN_MINDELTA: the most negative penetration (largest gap, as -gap) of the window, 0 if none.
# The heat of the window's steps (kernels.thermal.fold_heat): the largest flash rise (K) of the
# journal's and of the ring's surface above its bulk and when (s); the sliding heat (J), the
# journal's share of it (J), and half the rolling friction's and the ring's rotational
# damping's heat (J, what each ring takes)
(WIN_CONTACT_STEPS, WIN_ONSETS, WIN_ANGLE, WIN_NSUM, WIN_NMAX, WIN_STEPS, WIN_MINDELTA,
 WIN_FLASH_J, WIN_TFLASH_J, WIN_FLASH_B, WIN_TFLASH_B, WIN_HEAT_SLIDING, WIN_HEAT_JOURNAL,
 WIN_HEAT_BETWEEN) = range(14)
NWIN = 14

# --- impact episodes: one row a contact episode ---------------------------------------------------
IMP_T_ONSET, IMP_T_PEAK, IMP_PEAK, IMP_T_END = range(4)
NIMP = 4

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
(SI_N, SI_M, SI_NT, SI_NA, SI_NU, SI_MAIN, SI_LOAD, SI_GYRO, SI_NE, SI_NES, SI_NPOS, SI_RING,
 SI_CUR, SI_NMOTION, SI_QUAD, SI_NY, SI_TILT, SI_NSCRATCH,
 # where the spin index of each tdb station, then of each unbalance, starts in qi
 SI_SPINS,
 # dense blocks in qf: M^-1 f_g (n), J^-1 (m x m), the unbalances (nu x NUNB), the stations'
 # extras (nt + na x NEXTRA); for the energy: M, K (n x n), f_g (n), J (m x m)
 SI_F_AGRAV, SI_F_JINV, SI_F_UNB, SI_F_EXTRA, SI_F_MASS, SI_F_STIFF, SI_F_FG, SI_F_SPIN_J,
 # the torsion springs Kp as terms c (b . p) on angle differences (b of entries 1, -1 and 0: the
 # spins' angles grow without bound, their differences do not): in qf one record (c, b) a term
 # (m + 1 floats), in qi how many
 SI_F_TRS, SI_NTRS,
 # dense matrices in qf, row-major: LAT the lateral accelerations, -M^-1 [K C] then M^-1 B^T
 # (the forcing points) then, when G != 0, -M^-1 G twice (on W q' and W' q), acting on
 # z = [q, q', f, W q', W' q] (shape (n, SI_NZ)); PTS the rows B of every point (2 per point,
 # n columns); GYE G
 SI_NZ, SI_F_LAT, SI_F_PTS, SI_F_GYE,
 # the damping elements as sums of rank-one terms c (b . v)^2, lateral (their eigendecompositions)
 # and spin (on rate differences, as the torsion springs): in qf one record (c, b) a term,
 # lateral (n + 1 floats) then spin (m + 1); in qi how many, and from SI_DMP_ELEM and
 # SI_SDM_ELEM the element of each term
 SI_F_DMP, SI_NDMP, SI_DMP_ELEM, SI_F_SDM, SI_NSDM, SI_SDM_ELEM,
 # where the scratch array holds z, the forcing points' forces (inside z), the torques on the
 # spins, the spins' accelerations, each tdb station's r
 SI_S_Z, SI_S_FORCES, SI_S_TORQUE, SI_S_PDD, SI_S_R,
 # the linear stations: how many, how many tabulated speeds, where the speeds (rad/s, rising)
 # start in qf, and where their coefficients start (one NLIN record a station and a speed,
 # station-major)
 SI_NL, SI_NLS, SI_F_LSPD, SI_F_LIN,
 # the gaps watched without contact (``[[gap]]``: a seal, an impeller): how many, and where their
 # records (GP_*) start in qf; their points follow the tilt's
 SI_NG, SI_F_GAPS,
 # the axial direction (a rotor with faces only: SI_NF > 0): how many tdb stations have faces,
 # where the run's axial record (AX_*) and the faces' records (FC_*, one a face station) start
 # in qf, the index of Zc among the positions (each face station's ring Zb follows), the first
 # axial quadrature (FQ_* a face station, then AQ_*) and the faces' scratch (FS_* each)
 SI_NF, SI_F_AXIAL, SI_F_FACES, SI_AXIAL, SI_AXQ, SI_S_FACE,
 # the rotor's sparsity pattern when straight-line code is compiled for it (PATTERN_*), else 0
 SI_PATTERN,
 # the tdb stations' slip mobilities, one SL_* record a pair of stations (i, j), row-major
 # (nt x nt): where they start in qf; and the scratch of the stick treatment's solve (one
 # station index, right-hand side and row of nt floats each, per sticking station)
 SI_F_SLIP, SI_S_STICK) = range(59)
SI_HEAD = 59
# the patterns of kernels/pattern.py (written by verification/write_pattern.py)
PATTERN_GENERAL, PATTERN_PAPER = 0, 1
# every index the engine reads from qi is masked with this (all are >= 0): the compiler then
# knows them non-negative and drops the negative-index wraparound from every array access
INDEX_MASK = 0x7FFFFFFFFFFFFFFF
# per station, beside its q row: the housing seat (m) and its z (m)
EX_OFFX, EX_OFFY, EX_Z = range(3)
NEXTRA = 3
# a pair (i, j) of tdb stations: the cross mobility B_i M^-1 B_j^T of their points (1/kg: xx,
# xy, yx, yy; i = j the point's own) and (J^-1) between their spins (1/(kg m^2)). Two stations
# on one rigid body or one spin push on each other's slip: the stick treatment solves for
# their friction forces together
SL_PXX, SL_PXY, SL_PYX, SL_PYY, SL_SPIN = range(5)
NSLIP = 5
# the rotor's axial direction (docs/model.md, "The axial direction"): gravity along -z (m/s^2;
# 0 for a horizontal rotor), the constant axial load (N, along +z), the axial damping to ground
# (N s/m), the rotor's mass M and 1 / M, the thrust AMB's gains P_z (N/m), D_z (N s/m) and its
# capacity (N)
AX_GZ, AX_LOAD, AX_CD, AX_MASS, AX_IMASS, AX_PZ, AX_DZ, AX_CAPZ = range(8)
NAX = 8
# a tdb station's faces: its index among the tdb stations, whether a face stops it downward
# (toward -z) and upward (1.0 or 0.0), the face clearance each way (m), the face contact's
# stiffness (N/m) and damping (N s/m), the face's mean radius (m), the inner ring's axial
# support stiffness (N/m) and damping (N s/m) and 1 / Mb (1/kg)
FC_STATION, FC_DOWN, FC_UP, FC_C, FC_KC, FC_CC, FC_R, FC_KB, FC_CB, FC_IMB = range(10)
NFC = 10
# per face station, its quadratures: the face contact's damping, the face's sliding friction,
# the ring's axial damping (J), the face force's impulse (N s), the integral of N_a |v_f| (N m,
# a bushing's face wear); then the run's: the axial damping to ground (J), the thrust AMB's
# work and the axial load's (J)
FQ_E_CONTACT, FQ_E_SLIDING, FQ_E_RING, FQ_INT_NA, FQ_INT_SLIP = range(5)
NFQ = 5
AQ_E_DAMPING, AQ_W_THRUST, AQ_W_LOAD = range(3)
NAQ = 3
# per face station, its scratch: the face force N_a (N), its sign on the rotor (+1: a down face
# pushes the rotor up), the face's friction force (N) and slip (m/s), the penetration (m)
FS_NA, FS_SIGMA, FS_FF, FS_VF, FS_DELTA, FS_DDOT = range(6)
NFS = 6
# a gap watched without contact: its centre (m, X and Y: the levitated rotor's point there) and
# its radial clearance (m)
GP_OFFX, GP_OFFY, GP_CLEARANCE = range(3)
NGP = 3
# an unbalance: me (kg m), cos and sin of its phase
UN_ME, UN_COS, UN_SIN = range(3)
NUNB = 3
# one tdb station's ring states (from SI_RING + NRING s; the velocities NPOS later)
RG_XB, RG_YB, RG_PB, RG_XH, RG_YH = range(5)
NRING = 5
# quadratures, after one per lateral and one per spin damping element: the works of the
# unbalances (the paper's one-way form, D8), the load torque, the AMBs, the spin-rate term
# -W' G q (it exchanges energy with the spin, which does not feel it) and the linear stations
# (their springs are speed-dependent and may be cross-coupled, so their whole force is booked
# as work), then per tdb station
SQ_W_UNBALANCE, SQ_W_LOAD, SQ_W_AMB, SQ_W_SPIN_RATE, SQ_W_LINEAR = range(5)
NSQ = 5
# one linear station's coefficients at one tabulated speed: K (N/m) and C (N s/m) on (X, Y),
# row-major; the force on the rotor is -(K d + C v) at the station's point
LN_KXX, LN_KXY, LN_KYX, LN_KYY, LN_CXX, LN_CXY, LN_CYX, LN_CYY = range(8)
NLIN = 8
# (J, J, J, J, J, J, N s, 1, N m): the ring's, its rotation's, the housing's and the contact's
# damping, the sliding and the rolling friction, the radial force's impulse, Miner's sum (times
# 2 pi) and the integral of N |u| (a bushing's wear, stations.bushing)
(ST_E_RING, ST_E_RING_ROTATION, ST_E_HOUSING, ST_E_CONTACT, ST_E_SLIDING, ST_E_ROLLING,
 ST_INT_N, ST_INT_MINER, ST_INT_SLIP) = range(9)
NSTQ = 9
# the engine's mechanical energy by term
(SE_KIN_ROTOR, SE_KIN_SPIN, SE_KIN_RING, SE_KIN_HOUSING, SE_STRAIN, SE_TORSION, SE_RING,
 SE_HOUSING, SE_CONTACT, SE_GRAVITY) = range(10)
NSE = 10
# scratch of the engine's right-hand side (SI_NSCRATCH floats): per point (tdb, AMB, unbalance,
# tilt) X, Y, VX, VY; then z = [q, q', each forcing point's (tdb, AMB, unbalance) fx and fy,
# W q', W' q] (SI_NZ, what LAT multiplies); then the torques on the spins and their
# accelerations (m each); then the journal-ring distance r of each tdb station; then (with
# faces) the faces' FS_* records; then the stick treatment's nt (nt + 2) floats
PT_X, PT_Y, PT_VX, PT_VY = range(4)
NPT = 4

# every layout constant and flag, for ``from .layout import *`` in the package's namespace
__all__ = [name for name in dir() if name.isupper() and not name.startswith("_")] + [
    "initial_metrics"]
