"""Every Numba-compiled kernel of rotordrop, in one module.

The kernels take plain float64 arrays and write into arrays that the caller owns; they hold no
state between calls and read no globals but the integer layout constants below, so a run is a
deterministic function of its inputs. Validation and preparation happen in Python
(:mod:`rotordrop.params`, :mod:`rotordrop.simulation`). Keeping every kernel here matters for
Numba's ``cache=True``, which does not notice edits in other modules.

Layouts
-------
State ``y`` (``NY`` = 38 floats): the 11 coordinates of the model (SI: m and rad), their 11
velocities (m/s, rad/s), the two AMB control currents (A; they carry no mechanical energy), then
``NQ`` = 14 quadrature states that RK4 integrates with the motion: the energy each dissipative
element has taken out, the work each external source has put in (J), and the integral of the
radial force (N s).

Prepared parameters ``q`` (``NQP`` floats): Table 1 values, derived constants (inverse masses,
clearance), the model switches as numbers and the control law; built by
:func:`rotordrop.params.prepare`.

Auxiliary ``aux`` (``NAUX`` floats): what one right-hand-side evaluation knows that the state does
not: radial force N, friction force F_mu, slip speed u, penetration delta, contact normal (nx, ny),
delivered AMB force (fx, fy), elastic part of N, penetration rate, the force the control law
commands (fx, fy), the current commands (ix, iy), whether a current command was clipped, and the
control law in force.

Control laws
------------
``law`` codes: ``LAW_OFF`` (the AMB fails: no force, currents held), ``CONTROL_NONE``,
``CONTROL_VELOCITY``, ``CONTROL_WHIRL``, ``CONTROL_PD``. The law in force is a function of time
(:func:`law_at`): off before the outage ends, then the first law until the switch time, then the
second. With the ``ideal`` actuator the journal gets the commanded force; with the ``magnetic``
one it gets what the magnet pair of each axis gives at that position and current
(:func:`magnet_pair_force`), the current following its clipped command
(:func:`current_command`) through a first-order amplifier.
"""

import math

import numpy as np
from numba import njit

# --- state layout -------------------------------------------------------------------------------
XD, YD, PD, XS, YS, PS, XB, YB, PB, XH, YH = range(11)
NDOF = 11
VXD, VYD, WD, VXS, VYS, WS, VXB, VYB, WB, VXH, VYH = range(11, 22)
IX, IY = 22, 23  # AMB control currents of the X and Y magnet pairs (A)
NMOTION = 2 * NDOF + 2  # the states that the right-hand side reads
# quadrature states: dissipated energies (>= 0), external works (signed), integral of N
(E_SHAFT, E_DISK, E_SHAFT_TORSION, E_DISK_TORSION, E_RING, E_RING_ROTATION, E_HOUSING,
 E_CONTACT, E_SLIDING, E_ROLLING, W_UNBALANCE, W_LOAD, W_AMB, INT_N) = range(NMOTION, NMOTION + 14)
NY = NMOTION + 14
NQ = NY - NMOTION
FIRST_DISSIPATION = E_SHAFT
LAST_DISSIPATION = E_ROLLING
FIRST_WORK = W_UNBALANCE
LAST_WORK = W_AMB

# --- prepared-parameter layout ------------------------------------------------------------------
(Q_MD, Q_MS, Q_MB, Q_MH, Q_JD, Q_JS, Q_JB, Q_KS, Q_KB, Q_KC, Q_KHX, Q_KHY, Q_KSPSI, Q_CSPSI,
 Q_CDPSI, Q_CBPSI, Q_CS, Q_CB, Q_CC, Q_CD, Q_CHX, Q_CHY, Q_ED, Q_RS, Q_RB, Q_RM, Q_G, Q_TD, Q_N0,
 Q_MUD, Q_MUS, Q_MUPSI, Q_VEPS, Q_WEPS, Q_VSTRIBECK, Q_KCHC, Q_ALPHAHC, Q_CLEARANCE, Q_RHOEPS,
 Q_IMD, Q_IMS, Q_IMB, Q_IMH, Q_IJD, Q_IJS, Q_IJB,
 Q_CLIP, Q_LOADCONST, Q_COUPLED, Q_FRICTION, Q_CONTACTLAW, Q_MGS, Q_RINGGRAVITY,
 Q_CONTROL, Q_FM, Q_SLIP_MOBILITY,
 # the actuator: switch, one magnet's saturated pull F_sat (N), air gap s0 (m), bias current i0
 # (A), magnet constant k = F_sat s0^2 / (4 i0^2) (N m^2/A^2), k_i (N/A), k_s (N/m), 2 pi B (1/s)
 Q_ACTUATOR, Q_AMB_FSAT, Q_AMB_GAP, Q_AMB_I0, Q_AMB_K, Q_AMB_KI, Q_AMB_KS, Q_AMB_RATE,
 # PD gains (N/m, N s/m), the weight it carries (N), the outage (s), the second law, whether the
 # switch is automatic, and how long the journal must stay in the lower half first (s)
 Q_PD_P, Q_PD_D, Q_WEIGHT, Q_AMB_OFF, Q_THEN, Q_SWITCH_AUTO, Q_SWITCH_HOLD,
 # the adaptive solver's stick relaxation time tau (s; 0: the friction law as it is)
 Q_STICK_TAU) = range(72)
NQP = 72

FRICTION_COULOMB, FRICTION_STRIBECK = 0, 1
CONTACT_LINEAR, CONTACT_HUNT_CROSSLEY = 0, 1
LAW_OFF, CONTROL_NONE, CONTROL_VELOCITY, CONTROL_WHIRL, CONTROL_PD = -1, 0, 1, 2, 3
ACTUATOR_IDEAL, ACTUATOR_MAGNETIC = 0, 1

# --- auxiliary layout ---------------------------------------------------------------------------
(A_N, A_FMU, A_SLIP, A_DELTA, A_NX, A_NY, A_FX, A_FY, A_NEL, A_DDOT, A_FCX, A_FCY, A_ICX, A_ICY,
 A_CLIPPED, A_LAW) = range(16)
NAUX = 16

# --- recording layout: one row a recorded sample --------------------------------------------------
REC_T = 0
REC_Y = 1
REC_AUX = 1 + NY
NREC = 1 + NY + NAUX

# --- metric accumulator layout (float64 array carried across chunks) -----------------------------
(M_MAXN, M_TMAXN, M_MAXDELTA, M_TFIRST, M_CONTACT_STEPS, M_ONSETS, M_PREV_CONTACT, M_NX_PREV,
 M_NY_PREV, M_THETA, M_THETA_REF, M_BACK_REVS, M_FWD_REVS, M_DELTA_PREV, M_EP_T0, M_EP_PEAK,
 M_EP_TPEAK, M_IMPACTS, M_MINN, M_FRICTION_EXCESS, M_MIN_FRICTION_POWER, M_MAXN_FREE,
 M_SAMPLES, M_TMAXDELTA, M_SIN_PD, M_COS_PD, M_CHATTER_STEPS,
 # the AMB: largest |f|^2 (N^2) and |i| (A), steps with a clipped current command, the switch time
 # (s; inf until it happens), since when the journal is in the lower half (s; -1: it is not),
 # since when the rotor is levitated (s; -1: it is not)
 M_MAX_AMB_F, M_MAX_I, M_CLIPPED_STEPS, M_SWITCH_T, M_LOWER_SINCE, M_LEVITATED_SINCE) = range(33)
NM = 33
# RK4's stability radius on the negative real axis (2.785), rounded down
RK4_STABILITY_RADIUS = 2.78
# sin and cos of the disk angle are carried from step to step by the angle-addition formula and
# recomputed exactly at every step index that is a multiple of SINCOS_RESYNC
SINCOS_RESYNC = 1024

# --- per-window response statistics --------------------------------------------------------------
# WIN_MINDELTA: the most negative penetration (largest gap, as -gap) of the window, 0 if none
WIN_CONTACT_STEPS, WIN_ONSETS, WIN_ANGLE, WIN_NSUM, WIN_NMAX, WIN_STEPS, WIN_MINDELTA = range(7)
NWIN = 7

# --- impact episodes: one row a contact episode ---------------------------------------------------
IMP_T_ONSET, IMP_T_PEAK, IMP_PEAK, IMP_T_END = range(4)
NIMP = 4

STATUS_OK, STATUS_NONFINITE, STATUS_PENETRATION, STATUS_STEP_UNDERFLOW = 0, 1, 2, 3
NWORK = 7  # rows of integrate_chunk's scratch array

TWO_PI = 2.0 * math.pi

# Compilation flags of every kernel. error_model="numpy": no zero-division checks (a division
# by zero gives inf, and the state check catches what follows). fastmath contract and arcp
# only: fused multiply-adds and reciprocals (x / y as x * (1 / y)), about 18 % of a step; no
# flag that assumes finite values, so NaN and infinity are still seen. Results stay
# deterministic for one machine and build, not bit-equal to unfused IEEE arithmetic.
# _nrt=False (on the kernels that allocate nothing) removes the reference counting of arrays
# passed between kernels; inline="always" puts the stages into the RK4 loop.
KERNEL = dict(cache=True, error_model="numpy", fastmath={"contract", "arcp"})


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
    return m


@njit(**KERNEL, _nrt=False)
def as_tuple(q):
    """The prepared parameters, shape (NQP,), as a tuple: the compiler then keeps them in
    registers instead of reloading them after every store to the state arrays (NQP = 72)."""
    return (q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], q[9], q[10], q[11], q[12], q[13],
            q[14], q[15], q[16], q[17], q[18], q[19], q[20], q[21], q[22], q[23], q[24], q[25],
            q[26], q[27], q[28], q[29], q[30], q[31], q[32], q[33], q[34], q[35], q[36], q[37],
            q[38], q[39], q[40], q[41], q[42], q[43], q[44], q[45], q[46], q[47], q[48], q[49],
            q[50], q[51], q[52], q[53], q[54], q[55], q[56], q[57], q[58], q[59], q[60], q[61],
            q[62], q[63], q[64], q[65], q[66], q[67], q[68], q[69], q[70], q[71])


@njit(**KERNEL, _nrt=False, inline="always")
def _sign(x, eps):
    """Regularised sign x / sqrt(x^2 + eps^2): odd, continuous, |result| < 1 (D6)."""
    return x / math.sqrt(x * x + eps * eps)


@njit(**KERNEL, _nrt=False, inline="always")
def _spin_sign(x, eps):
    """The regularised sign x / sqrt(x^2 + eps^2) (D6); for |x| > 100 eps by its series in
    (eps/x)^2, which is exact to rounding there and needs no square root."""
    if abs(x) > 100.0 * eps:
        r = eps * eps / (x * x)
        return math.copysign(1.0 - r * (0.5 - r * (0.375 - r * 0.3125)), x)
    return x / math.sqrt(x * x + eps * eps)


@njit(**KERNEL, _nrt=False, inline="always")
def friction_coefficient(u, q):
    """Friction coefficient mu(u) for slip speed u (m/s); odd in u, |mu| <= mu_s (D3).

    ``coulomb``: a linear ramp to mu_s at |u| = v_eps, then mu_d + (mu_s - mu_d) v_eps/|u|.
    ``stribeck``: sign_eps(u) (mu_d + (mu_s - mu_d) exp(-(u/v_stribeck)^2)).
    Both have the slope mu_s/v_eps at zero slip.
    """
    veps = q[Q_VEPS]
    mus = q[Q_MUS]
    mud = q[Q_MUD]
    if q[Q_FRICTION] == FRICTION_STRIBECK:
        x = u / q[Q_VSTRIBECK]
        return _sign(u, veps) * (mud + (mus - mud) * math.exp(-x * x))
    au = abs(u)
    if au <= veps:
        return mus * u / veps
    mag = mud + (mus - mud) * veps / au
    return mag if u > 0.0 else -mag


@njit(**KERNEL, _nrt=False, inline="always")
def friction_slope(u, q):
    """d mu / d u (s/m) of :func:`friction_coefficient` at slip speed u (m/s): mu_s / v_eps on
    the ramp of ``coulomb``, the derivative of the Stribeck curve otherwise."""
    veps = q[Q_VEPS]
    mus = q[Q_MUS]
    mud = q[Q_MUD]
    if q[Q_FRICTION] == FRICTION_STRIBECK:
        x = u / q[Q_VSTRIBECK]
        e = math.exp(-x * x)
        root = math.sqrt(u * u + veps * veps)
        return (veps * veps / (root * root * root) * (mud + (mus - mud) * e)
                - u / root * (mus - mud) * e * 2.0 * x / q[Q_VSTRIBECK])
    au = abs(u)
    if au <= veps:
        return mus / veps
    return -(mus - mud) * veps / (au * au)


@njit(**KERNEL, _nrt=False, inline="always")
def _rotate(s0, c0, d):
    """sin and cos of (psi + d) from s0 = sin psi, c0 = cos psi, by series for small d."""
    if abs(d) > 0.3:
        sd = math.sin(d)
        cd = math.cos(d)
    else:
        d2 = d * d
        sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))))
        cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)))
    return s0 * cd + c0 * sd, c0 * cd - s0 * sd


@njit(**KERNEL, _nrt=False, inline="always")
def law_at(t, q, switch_t):
    """The control law in force at time ``t`` (s): LAW_OFF during the outage (t < amb_off_s),
    then the first law until ``switch_t`` (s; inf for none), then the second."""
    if t < q[Q_AMB_OFF]:
        return LAW_OFF
    if t >= switch_t:
        return int(q[Q_THEN])
    return int(q[Q_CONTROL])


@njit(**KERNEL, _nrt=False, inline="always")
def law_force(law, xs, ys, vxs, vys, q):
    """The force (N) that control law ``law`` asks for on the journal at position (xs, ys) (m)
    and velocity (vxs, vys) (m/s), as (fx, fy).

    ``velocity``: magnitude fm against the velocity; ``whirl``: magnitude fm against the whirl,
    tangential; both with the regularised signs and unit vectors of D6. ``pd``:
    -P x - D v - (W, 0), W the weight (Md + Ms) g that the AMB must carry to levitate (D12).
    """
    fx = 0.0
    fy = 0.0
    veps2 = q[Q_VEPS] * q[Q_VEPS]
    if law == CONTROL_VELOCITY:
        scale = q[Q_FM] / math.sqrt(vxs * vxs + vys * vys + veps2)
        fx = -vxs * scale
        fy = -vys * scale
    elif law == CONTROL_WHIRL:
        # regularised radius rho, and the sign of the whirl speed W = (x vy - y vx)/rho
        rho2 = xs * xs + ys * ys + q[Q_RHOEPS] * q[Q_RHOEPS]
        rho = math.sqrt(rho2)
        cross = xs * vys - ys * vxs
        scale = q[Q_FM] * cross / (rho * math.sqrt(cross * cross + veps2 * rho2))
        fx = scale * ys
        fy = -scale * xs
    elif law == CONTROL_PD:
        fx = -q[Q_PD_P] * xs - q[Q_PD_D] * vxs - q[Q_WEIGHT]
        fy = -q[Q_PD_P] * ys - q[Q_PD_D] * vys
    return fx, fy


@njit(**KERNEL, _nrt=False, inline="always")
def magnet_pair_force(x, i, q):
    """Force (N) of one axis's pair of opposed electromagnets on the journal (eq. 14 with flux
    saturation), towards +axis.

    ``x`` (m) is the journal's displacement from the stator centre along the axis, ``i`` (A) the
    control current: the magnet on the + side carries i0 + i across the gap s0 - x, the one on
    the - side i0 - i across s0 + x; each pulls k (current / gap)^2, capped at F_sat.
    """
    s0 = q[Q_AMB_GAP]
    i0 = q[Q_AMB_I0]
    k = q[Q_AMB_K]
    fsat = q[Q_AMB_FSAT]
    gp = s0 - x
    gm = s0 + x
    ip = i0 + i
    im = i0 - i
    f_plus = min(k * ip * ip / (gp * gp), fsat)
    f_minus = min(k * im * im / (gm * gm), fsat)
    return f_plus - f_minus


@njit(**KERNEL, _nrt=False, inline="always")
def current_command(f_cmd, x, q):
    """The control current (A) that asks one magnet pair for ``f_cmd`` (N) at displacement ``x``
    (m), from the linearised force f = k_i i + k_s x (eq. 17 inverted), clipped to |i| <= i0;
    returns (command, 1.0 if it was clipped else 0.0)."""
    i0 = q[Q_AMB_I0]
    i_cmd = (f_cmd - q[Q_AMB_KS] * x) / q[Q_AMB_KI]
    if i_cmd > i0:
        return i0, 1.0
    if i_cmd < -i0:
        return -i0, 1.0
    return i_cmd, 0.0


@njit(**KERNEL, _nrt=False, inline="always")
def stick_correction(y, slip, f_mu, slope, tau, n_force, nx, ny, ddot, r, fx, fy, sign_wb, q):
    """The adaptive solver's semi-implicit treatment of sticking: the change (N) of the
    friction force that a linearly implicit Euler step of ``tau`` (s) gives the slip.

    With slope k = N mu'(u) > 0 (N s/m) and m* the slip's effective mass, the friction law
    relaxes the slip at the rate lambda = k / m*, beyond the explicit step's stability when
    lambda h > 3.3. The force is taken at the slip the implicit step predicts,
    F + k (u_pred - u) with u_pred - u = tau du/dt / (1 + tau lambda): the quasi-steady slip,
    where du/dt = 0, and so the force on the slow motion, are those of the law itself, while
    the fast relaxation slows from lambda to lambda / (1 + tau lambda) < 1/tau.
    du/dt is the slip's acceleration under every force, the friction ``f_mu`` included, and
    the turning of the contact normal; ``fx``, ``fy`` is the AMB force on the journal (N).
    """
    xs, ys, ps = y[XS], y[YS], y[PS]
    xd, yd, pd = y[XD], y[YD], y[PD]
    xb, yb = y[XB], y[YB]
    xh, yh = y[XH], y[YH]
    vxs, vys, ws = y[VXS], y[VYS], y[WS]
    vxb, vyb, wb = y[VXB], y[VYB], y[WB]
    g = q[Q_G]
    # accelerations of journal and ring under the forces other than friction
    axs = (-q[Q_CS] * (vxs - y[VXD]) - q[Q_KS] * (xs - xd) + q[Q_MGS] * g - n_force * nx
           + fx) * q[Q_IMS]
    ays = (-q[Q_CS] * (vys - y[VYD]) - q[Q_KS] * (ys - yd) - n_force * ny + fy) * q[Q_IMS]
    aws = (-q[Q_CSPSI] * (ws - y[WD]) - q[Q_KSPSI] * (ps - pd)) * q[Q_IJS]
    axb = (-q[Q_CB] * (vxb - y[VXH]) - q[Q_KB] * (xb - xh) + n_force * nx
           + q[Q_MB] * q[Q_RINGGRAVITY] * g) * q[Q_IMB]
    ayb = (-q[Q_CB] * (vyb - y[VYH]) - q[Q_KB] * (yb - yh) + n_force * ny) * q[Q_IMB]
    awb = (-q[Q_CBPSI] * wb - q[Q_MUPSI] * (q[Q_N0] + n_force) * q[Q_RM] * sign_wb) * q[Q_IJB]
    dvx = vxs - vxb
    dvy = vys - vyb
    tangential = -dvx * ny + dvy * nx
    udot = (-(axs - axb) * ny + (ays - ayb) * nx + q[Q_RS] * aws - q[Q_RB] * awb
            - ddot * tangential / r - q[Q_SLIP_MOBILITY] * f_mu)
    lam = slope * q[Q_SLIP_MOBILITY]
    return slope * tau * udot / (1.0 + tau * lam)


@njit(**KERNEL, _nrt=False, inline="always")
def normal_force(delta, ddot, q):
    """Radial contact force (N) at penetration ``delta`` > 0 (m) and penetration rate ``ddot``
    (m/s), and its elastic part (N): Kc delta + Cc ddot, or Hunt-Crossley
    Kc_hc delta^1.5 (1 + 1.5 alpha ddot); clipped at 0 when ``clip`` is on."""
    if q[Q_CONTACTLAW] == CONTACT_HUNT_CROSSLEY:
        n_elastic = q[Q_KCHC] * delta * math.sqrt(delta)
        n_force = n_elastic * (1.0 + 1.5 * q[Q_ALPHAHC] * ddot)
    else:
        n_elastic = q[Q_KC] * delta
        n_force = n_elastic + q[Q_CC] * ddot
    if q[Q_CLIP] != 0.0 and n_force < 0.0:
        n_force = 0.0
    return n_force, n_elastic


@njit(**KERNEL, _nrt=False, inline="always")
def rhs(y, sin_pd, cos_pd, q, law, dy, aux):
    """Right-hand side of the 11 equations of docs/model.md plus the energy quadratures.

    Parameters
    ----------
    y : ndarray, shape (NY,)
        State (m, rad, m/s, rad/s, J, N s).
    sin_pd, cos_pd : float
        sin and cos of the disk angle y[PD] (passed in so that RK4 can avoid recomputing them).
    q : ndarray, shape (NQP,)
        Prepared parameters.
    law : int
        The control law in force (``LAW_OFF``, ``CONTROL_*``; see :func:`law_at`).
    dy : ndarray, shape (NY,)
        Output: time derivative of ``y``.
    aux : ndarray, shape (NAUX,)
        Output: contact and control quantities at this state.
    """
    xd, yd, pd = y[XD], y[YD], y[PD]
    xs, ys, ps = y[XS], y[YS], y[PS]
    xb, yb = y[XB], y[YB]
    xh, yh = y[XH], y[YH]
    vxd, vyd, wd = y[VXD], y[VYD], y[WD]
    vxs, vys, ws = y[VXS], y[VYS], y[WS]
    vxb, vyb, wb = y[VXB], y[VYB], y[WB]
    vxh, vyh = y[VXH], y[VYH]

    g = q[Q_G]
    md = q[Q_MD]
    ed = q[Q_ED]

    ex = xs - xb
    ey = ys - yb
    r = math.sqrt(ex * ex + ey * ey)
    inv_r = 1.0 / r
    sign_wd = _spin_sign(wd, q[Q_WEPS])
    sign_wb = _spin_sign(wb, q[Q_WEPS])

    # magnetic bearing force on the journal: what the law commands, then what the AMB delivers
    fcx, fcy = law_force(law, xs, ys, vxs, vys, q)
    fx = 0.0
    fy = 0.0
    icx = 0.0
    icy = 0.0
    clipped = 0.0
    dy[IX] = 0.0
    dy[IY] = 0.0
    if law > CONTROL_NONE:
        if q[Q_ACTUATOR] == ACTUATOR_MAGNETIC:
            ix = y[IX]
            iy = y[IY]
            fx = magnet_pair_force(xs, ix, q)
            fy = magnet_pair_force(ys, iy, q)
            icx, clip_x = current_command(fcx, xs, q)
            icy, clip_y = current_command(fcy, ys, q)
            clipped = max(clip_x, clip_y)
            dy[IX] = q[Q_AMB_RATE] * (icx - ix)
            dy[IY] = q[Q_AMB_RATE] * (icy - iy)
        else:
            fx = fcx
            fy = fcy

    # contact between journal and inner ring
    delta = r - q[Q_CLEARANCE]
    n_force = 0.0
    n_elastic = 0.0
    f_mu = 0.0
    slip = 0.0
    ddot = 0.0
    nx = 1.0
    ny = 0.0
    if delta > 0.0:
        nx = ex * inv_r
        ny = ey * inv_r
        dvx = vxs - vxb
        dvy = vys - vyb
        ddot = dvx * nx + dvy * ny
        n_force, n_elastic = normal_force(delta, ddot, q)
        slip = -dvx * ny + dvy * nx + q[Q_RS] * ws - q[Q_RB] * wb
        f_mu = friction_coefficient(slip, q) * n_force
        tau = q[Q_STICK_TAU]
        if tau > 0.0:
            slope = friction_slope(slip, q) * n_force
            if slope > 0.0:
                f_mu += stick_correction(y, slip, f_mu, slope, tau, n_force, nx, ny, ddot, r,
                                         fx, fy, sign_wb, q)
                # a predicted slip beyond the ramp slides: no more than the law's largest force
                limit = q[Q_MUS] * n_force
                f_mu = min(limit, max(-limit, f_mu))
    # contact force on the journal: -N n - F_mu t, with t = (-ny, nx)
    fjx = -n_force * nx + f_mu * ny
    fjy = -n_force * ny - f_mu * nx

    # disk: rotation first, its acceleration enters the translation
    if q[Q_LOADCONST] != 0.0:
        t_load = q[Q_TD]
    else:
        t_load = q[Q_TD] * sign_wd
    cs = q[Q_CS]
    cd_ = q[Q_CD]
    ks = q[Q_KS]
    cspsi = q[Q_CSPSI]
    kspsi = q[Q_KSPSI]
    torque_d = (-(cspsi + q[Q_CDPSI]) * wd + cspsi * ws - kspsi * (pd - ps) - t_load
                - md * g * ed * sin_pd)
    wd2 = wd * wd
    fxd = -(cs + cd_) * vxd + cs * vxs - ks * (xd - xs) + md * g + md * ed * wd2 * cos_pd
    fyd = -(cs + cd_) * vyd + cs * vys - ks * (yd - ys) + md * ed * wd2 * sin_pd
    if q[Q_COUPLED] != 0.0:
        ad = (torque_d + ed * (sin_pd * fxd - cos_pd * fyd)) * q[Q_IJD]
    else:
        ad = torque_d * q[Q_IJD]
    dy[WD] = ad
    dy[VXD] = (fxd + md * ed * ad * sin_pd) * q[Q_IMD]
    dy[VYD] = (fyd - md * ed * ad * cos_pd) * q[Q_IMD]

    # journal
    dy[VXS] = (-cs * (vxs - vxd) - ks * (xs - xd) + q[Q_MGS] * g + fjx + fx) * q[Q_IMS]
    dy[VYS] = (-cs * (vys - vyd) - ks * (ys - yd) + fjy + fy) * q[Q_IMS]
    dy[WS] = (-cspsi * (ws - wd) - kspsi * (ps - pd) - f_mu * q[Q_RS]) * q[Q_IJS]

    # inner ring
    cb = q[Q_CB]
    kb = q[Q_KB]
    ring_g = q[Q_RINGGRAVITY] * g
    dy[VXB] = (-cb * (vxb - vxh) - kb * (xb - xh) - fjx + q[Q_MB] * ring_g) * q[Q_IMB]
    dy[VYB] = (-cb * (vyb - vyh) - kb * (yb - yh) - fjy) * q[Q_IMB]
    t_roll = q[Q_MUPSI] * (q[Q_N0] + n_force) * q[Q_RM] * sign_wb
    dy[WB] = (-q[Q_CBPSI] * wb + f_mu * q[Q_RB] - t_roll) * q[Q_IJB]

    # outer ring / housing
    dy[VXH] = (-(q[Q_CHX] + cb) * vxh + cb * vxb - (kb + q[Q_KHX]) * xh + kb * xb
               + q[Q_MH] * ring_g) * q[Q_IMH]
    dy[VYH] = (-(q[Q_CHY] + cb) * vyh + cb * vyb - (kb + q[Q_KHY]) * yh + kb * yb) * q[Q_IMH]

    # kinematics
    for i in range(NDOF):
        dy[i] = y[NDOF + i]

    # energy quadratures
    dvsx = vxs - vxd
    dvsy = vys - vyd
    dvbx = vxb - vxh
    dvby = vyb - vyh
    dws = ws - wd
    dy[E_SHAFT] = cs * (dvsx * dvsx + dvsy * dvsy)
    dy[E_DISK] = cd_ * (vxd * vxd + vyd * vyd)
    dy[E_SHAFT_TORSION] = cspsi * dws * dws
    dy[E_DISK_TORSION] = q[Q_CDPSI] * wd2
    dy[E_RING] = cb * (dvbx * dvbx + dvby * dvby)
    dy[E_RING_ROTATION] = q[Q_CBPSI] * wb * wb
    dy[E_HOUSING] = q[Q_CHX] * vxh * vxh + q[Q_CHY] * vyh * vyh
    dy[E_CONTACT] = (n_force - n_elastic) * ddot
    dy[E_SLIDING] = f_mu * slip
    dy[E_ROLLING] = t_roll * wb
    if q[Q_COUPLED] != 0.0:
        dy[W_UNBALANCE] = 0.0
    else:
        dy[W_UNBALANCE] = md * ed * ((wd2 * cos_pd + ad * sin_pd) * vxd
                                     + (wd2 * sin_pd - ad * cos_pd) * vyd)
    dy[W_LOAD] = -t_load * wd
    dy[W_AMB] = fx * vxs + fy * vys
    dy[INT_N] = n_force

    aux[A_N] = n_force
    aux[A_FMU] = f_mu
    aux[A_SLIP] = slip
    aux[A_DELTA] = delta
    aux[A_NX] = nx
    aux[A_NY] = ny
    aux[A_FX] = fx
    aux[A_FY] = fy
    aux[A_NEL] = n_elastic
    aux[A_DDOT] = ddot
    aux[A_FCX] = fcx
    aux[A_FCY] = fcy
    aux[A_ICX] = icx
    aux[A_ICY] = icy
    aux[A_CLIPPED] = clipped
    aux[A_LAW] = law


@njit(**KERNEL, _nrt=False)
def rhs_called(y, sin_pd, cos_pd, q, law, dy, aux):
    """:func:`rhs` as a called function (``q`` the array), for call sites that run seldom:
    each inlined copy of the right-hand side costs seconds of compilation."""
    rhs(y, sin_pd, cos_pd, q, law, dy, aux)


@njit(**KERNEL)
def rhs_ode(t, y, q, law):
    """``fun(t, y)`` for scipy's ``solve_ivp`` under control law ``law``: the same right-hand
    side, shape (NY,) -> (NY,)."""
    dy = np.empty(NY)
    aux = np.empty(NAUX)
    rhs(y, math.sin(y[PD]), math.cos(y[PD]), q, law, dy, aux)
    return dy


@njit(**KERNEL)
def auxiliary(y, q, law, aux):
    """Fill ``aux`` (shape (NAUX,)) for state ``y`` under law ``law``; returns nothing."""
    dy = np.empty(NY)
    rhs(y, math.sin(y[PD]), math.cos(y[PD]), q, law, dy, aux)


@njit(**KERNEL)
def auxiliary_series(ts, ys, q, switch_t, out):
    """The auxiliary values of :func:`rhs` at each column of ``ys`` (shape (NY, n)), at times
    ``ts`` (shape (n,), s; the law in force from :func:`law_at` with ``switch_t``), into ``out``
    (shape (n, NAUX)): the reference path's forces at the solver's steps."""
    y = np.empty(NY)
    aux = np.empty(NAUX)
    for j in range(ys.shape[1]):
        for i in range(NY):
            y[i] = ys[i, j]
        auxiliary(y, q, law_at(ts[j], q, switch_t), aux)
        for i in range(NAUX):
            out[j, i] = aux[i]


@njit(**KERNEL, _nrt=False, inline="always")
def _sample_amb(t, dt, y, aux, q, m, counted, wt):
    """Fold the AMB's part of the sample at time ``t`` into ``m``: the largest delivered force
    and current, the clipped steps, the automatic switch and the levitation.

    The automatic switch (``Q_SWITCH_AUTO``) happens once the journal has stayed in the lower
    half of the bearing (Xs > 0) for ``Q_SWITCH_HOLD`` s with the AMB on: a backward whirl
    would have carried it over the top. The first step of the second law is the next one, so
    the switch time is ``t + dt``. The rotor is levitated at a step when N = 0 and the journal
    lies within half the clearance of the centre. ``wt`` weighs the clipped-step count as in
    :func:`_sample`.
    """
    f2 = aux[A_FX] * aux[A_FX] + aux[A_FY] * aux[A_FY]  # |f|^2: the root is taken at the end
    if f2 > m[M_MAX_AMB_F]:
        m[M_MAX_AMB_F] = f2
    if q[Q_ACTUATOR] == ACTUATOR_MAGNETIC:  # with the ideal actuator the currents stay 0
        i = max(abs(y[IX]), abs(y[IY]))
        if i > m[M_MAX_I]:
            m[M_MAX_I] = i
    xs = y[XS]
    ys = y[YS]
    if aux[A_N] == 0.0 and xs * xs + ys * ys <= 0.25 * q[Q_CLEARANCE] * q[Q_CLEARANCE]:
        if m[M_LEVITATED_SINCE] < 0.0:
            m[M_LEVITATED_SINCE] = t
    else:
        m[M_LEVITATED_SINCE] = -1.0
    if not counted:
        return
    m[M_CLIPPED_STEPS] += wt * aux[A_CLIPPED]
    if q[Q_SWITCH_AUTO] != 0.0 and m[M_SWITCH_T] == np.inf and t >= q[Q_AMB_OFF]:
        if xs > 0.0:
            if m[M_LOWER_SINCE] < 0.0:
                m[M_LOWER_SINCE] = t
            elif t - m[M_LOWER_SINCE] >= q[Q_SWITCH_HOLD]:
                m[M_SWITCH_T] = t + dt
        else:
            m[M_LOWER_SINCE] = -1.0


@njit(**KERNEL, _nrt=False, inline="always")
def _sample(n, t, dt, aux, q, m, windows, w, impacts, counted, wt):
    """Fold the sample at step ``n`` (time ``t``, step ``dt`` s) into the metric accumulators.

    ``w`` is the index of the window that holds step ``n``. ``counted`` is False for the closing
    sample at the end of the run: it enters the maxima and closes an open contact episode, but
    not the per-step counts (which cover [0, T)). ``wt`` is the step's weight in those counts:
    1 for RK4's equal steps, the step's length in RK4 steps for the adaptive solver, so that
    every count is a time in units of the nominal step and every fraction a time fraction.
    """
    n_force = aux[A_N]
    delta = aux[A_DELTA]
    if n_force > m[M_MAXN]:
        m[M_MAXN] = n_force
        m[M_TMAXN] = t
    if delta > m[M_MAXDELTA]:
        m[M_MAXDELTA] = delta
        m[M_TMAXDELTA] = t
    contact = delta > 0.0
    prev_contact = m[M_PREV_CONTACT] != 0.0
    if counted:
        m[M_SAMPLES] += wt
        windows[w, WIN_STEPS] += wt
        if delta < windows[w, WIN_MINDELTA]:
            windows[w, WIN_MINDELTA] = delta
    if contact:
        nx = aux[A_NX]
        ny = aux[A_NY]
        if counted:
            m[M_CONTACT_STEPS] += wt
            windows[w, WIN_CONTACT_STEPS] += wt
            windows[w, WIN_NSUM] += wt * n_force
            if n_force > windows[w, WIN_NMAX]:
                windows[w, WIN_NMAX] = n_force
        if not prev_contact:
            if counted:
                m[M_ONSETS] += 1.0
                windows[w, WIN_ONSETS] += 1.0
            if m[M_TFIRST] < 0.0:
                dprev = m[M_DELTA_PREV]
                if n > 0 and dprev < 0.0:
                    m[M_TFIRST] = t - dt * delta / (delta - dprev)
                else:
                    m[M_TFIRST] = t
            m[M_EP_T0] = t
            m[M_EP_PEAK] = n_force
            m[M_EP_TPEAK] = t
        else:
            cr = m[M_NX_PREV] * ny - m[M_NY_PREV] * nx
            dot = m[M_NX_PREV] * nx + m[M_NY_PREV] * ny
            if dot > 0.99:
                c2 = cr * cr
                dtheta = cr * (1.0 + c2 * (1.0 / 6.0 + c2 * 0.075))
            else:
                dtheta = math.atan2(cr, dot)
            m[M_THETA] += dtheta
            if counted:
                windows[w, WIN_ANGLE] += dtheta
            while m[M_THETA] - m[M_THETA_REF] <= -TWO_PI:
                m[M_BACK_REVS] += 1.0
                m[M_THETA_REF] -= TWO_PI
            while m[M_THETA] - m[M_THETA_REF] >= TWO_PI:
                m[M_FWD_REVS] += 1.0
                m[M_THETA_REF] += TWO_PI
            if n_force > m[M_EP_PEAK]:
                m[M_EP_PEAK] = n_force
                m[M_EP_TPEAK] = t
        m[M_NX_PREV] = nx
        m[M_NY_PREV] = ny
        if n_force < m[M_MINN]:
            m[M_MINN] = n_force
        # a step in the stick region of the friction law, where its slope mu_s N / v_eps on
        # the slip's effective mass puts RK4 beyond its stability radius: friction chatters
        if (abs(aux[A_SLIP]) < q[Q_VEPS] and q[Q_MUS] * n_force * q[Q_SLIP_MOBILITY] * dt
                > RK4_STABILITY_RADIUS * q[Q_VEPS]):
            m[M_CHATTER_STEPS] += wt
        excess = abs(aux[A_FMU]) - q[Q_MUS] * abs(n_force)
        if excess > m[M_FRICTION_EXCESS]:
            m[M_FRICTION_EXCESS] = excess
        power = aux[A_FMU] * aux[A_SLIP]
        if power < m[M_MIN_FRICTION_POWER]:
            m[M_MIN_FRICTION_POWER] = power
    else:
        if abs(n_force) > m[M_MAXN_FREE]:
            m[M_MAXN_FREE] = abs(n_force)
    if (prev_contact and not contact) or (contact and not counted):
        k = int(m[M_IMPACTS])
        if k < impacts.shape[0]:
            impacts[k, IMP_T_ONSET] = m[M_EP_T0]
            impacts[k, IMP_T_PEAK] = m[M_EP_TPEAK]
            impacts[k, IMP_PEAK] = m[M_EP_PEAK]
            impacts[k, IMP_T_END] = t
        m[M_IMPACTS] += 1.0
    m[M_PREV_CONTACT] = 1.0 if contact else 0.0
    m[M_DELTA_PREV] = delta


@njit(**KERNEL, _nrt=False, inline="always")
def _record(rec, row, t, y, aux):
    rec[row, REC_T] = t
    for i in range(NY):
        rec[row, REC_Y + i] = y[i]
    for i in range(NAUX):
        rec[row, REC_AUX + i] = aux[i]


@njit(**KERNEL, _nrt=False, inline="always")
def _check(y, k, aux, clearance):
    total = 0.0
    for i in range(NMOTION):
        total += y[i] + k[i]
    if not math.isfinite(total):
        return STATUS_NONFINITE
    if aux[A_DELTA] > clearance:
        return STATUS_PENETRATION
    return STATUS_OK


@njit(**KERNEL, _nrt=False, nogil=True)
def integrate_chunk(y, q, dt, step0, n_steps, record_every, rec, m, windows, steps_per_window,
                    impacts, work):
    """Advance ``y`` by ``n_steps`` classical RK4 steps of ``dt`` from step index ``step0``.

    Every step's starting state is folded into the metric accumulators ``m`` (shape (NM,)),
    ``windows`` (shape (n_windows, NWIN)) and ``impacts`` (shape (capacity, NIMP)); every state
    whose step index is a multiple of ``record_every`` is written to row index/record_every of
    ``rec`` (shape (n_records, NREC)). ``work`` (shape (NWORK, NY)) is scratch space owned by the
    caller. Each step runs under the control law in force at its start (:func:`law_at`, with
    the switch time ``m[M_SWITCH_T]``). Time is step index times ``dt``, so splitting a run into
    chunks gives bit-identical results. The GIL is released, so that a recording can be written
    by another thread while the kernel runs.

    Returns
    -------
    status : int
        STATUS_OK, or STATUS_NONFINITE / STATUS_PENETRATION at the sample that failed.
    done : int
        Steps completed; ``y`` is the state at step ``step0 + done``.
    """
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    yt = work[4]
    aux = work[5, :NAUX]
    aux_stage = work[6, :NAUX]
    half = 0.5 * dt
    sixth = dt / 6.0
    clearance = q[Q_CLEARANCE]
    qt = as_tuple(q)
    # integer divisions are slow: advance the record and window counters instead
    next_record = -(-step0 // record_every) * record_every
    window = step0 // steps_per_window
    next_window = (window + 1) * steps_per_window
    s0 = m[M_SIN_PD]
    c0 = m[M_COS_PD]
    for i in range(n_steps):
        n = step0 + i
        t = n * dt
        p0 = y[PD]
        if n % SINCOS_RESYNC == 0:
            s0 = math.sin(p0)
            c0 = math.cos(p0)
        if n == next_window:
            window += 1
            next_window += steps_per_window
        law = law_at(t, qt, m[M_SWITCH_T])
        rhs(y, s0, c0, qt, law, k1, aux)
        _sample(n, t, dt, aux, qt, m, windows, window, impacts, True, 1.0)
        _sample_amb(t, dt, y, aux, qt, m, True, 1.0)
        if n == next_record:
            _record(rec, n // record_every, t, y, aux)
            next_record += record_every
        status = _check(y, k1, aux, clearance)
        if status != STATUS_OK:
            m[M_SIN_PD] = s0
            m[M_COS_PD] = c0
            return status, i
        for j in range(NMOTION):
            yt[j] = y[j] + half * k1[j]
        s, c = _rotate(s0, c0, yt[PD] - p0)
        rhs(yt, s, c, qt, law, k2, aux_stage)
        for j in range(NMOTION):
            yt[j] = y[j] + half * k2[j]
        s, c = _rotate(s0, c0, yt[PD] - p0)
        rhs(yt, s, c, qt, law, k3, aux_stage)
        for j in range(NMOTION):
            yt[j] = y[j] + dt * k3[j]
        s, c = _rotate(s0, c0, yt[PD] - p0)
        rhs(yt, s, c, qt, law, k4, aux_stage)
        for j in range(NY):
            y[j] += sixth * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j])
        s0, c0 = _rotate(s0, c0, y[PD] - p0)
    m[M_SIN_PD] = s0
    m[M_COS_PD] = c0
    return STATUS_OK, n_steps


@njit(**KERNEL)
def finish(y, q, dt, n_total, record_every, rec, m, windows, impacts):
    """Fold the final state (step ``n_total``) into the maxima, record it if it falls on the
    recording grid, and close a contact episode still open. Returns the status of that state."""
    k = np.empty(NY)
    aux = np.empty(NAUX)
    t = n_total * dt
    rhs(y, math.sin(y[PD]), math.cos(y[PD]), q, law_at(t, q, m[M_SWITCH_T]), k, aux)
    _sample(n_total, t, dt, aux, q, m, windows, 0, impacts, False, 1.0)
    _sample_amb(t, dt, y, aux, q, m, False, 1.0)
    if n_total % record_every == 0 and n_total // record_every < rec.shape[0]:
        _record(rec, n_total // record_every, t, y, aux)
    return _check(y, k, aux, q[Q_CLEARANCE])


# --- the adaptive solver: Dormand-Prince 5(4) -----------------------------------------------------
# The pair of Dormand & Prince (1980): nodes DP_C, stage matrix DP_A (row j: the weights of
# k_1 .. k_j in stage j+1), 5th-order weights DP_B (the 7th stage is f at the new state: first
# same as last), error weights DP_E = 5th minus 4th order (k_1 .. k_7), and the 4th-order dense
# output of Shampine (1986), y(t + theta h) = y + h sum_j k_j sum_p DP_P[j][p] theta^(p+1), as in
# Hairer, Norsett & Wanner (1993), II.6 and scipy's RK45.
DP_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
DP_A = ((1 / 5,),
        (3 / 40, 9 / 40),
        (44 / 45, -56 / 15, 32 / 9),
        (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
        (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
        (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
DP_B = DP_A[5] + (0.0,)
DP_E = (-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40)
DP_P = ((1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432),
        (0.0, 0.0, 0.0, 0.0),
        (0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799),
        (0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072),
        (0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632),
        (0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844),
        (0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423))
# the same numbers by name, as compile-time constants of the kernel
(A21,), (A31, A32), (A41, A42, A43), (A51, A52, A53, A54), (A61, A62, A63, A64, A65), \
    (A71, A72, A73, A74, A75, A76) = DP_A
E1, E2, E3, E4, E5, E6, E7 = DP_E
(P10, P11, P12, P13), _, (P30, P31, P32, P33), (P40, P41, P42, P43), (P50, P51, P52, P53), \
    (P60, P61, P62, P63), (P70, P71, P72, P73) = DP_P
# the order of the error estimate (4) plus one, and the PI controller of Hairer, Norsett and
# Wanner (DOPRI5): h_new = h err^-(1/5 - 0.75 beta) err_prev^beta / safety, within
# [h/DP_SHRINK_MAX, h * DP_GROW_MAX]
DP_BETA = 0.04
DP_ALPHA = 0.2 - 0.75 * DP_BETA
DP_SAFETY = 0.9
DP_GROW_MAX = 5.0
DP_SHRINK_MAX = 10.0
DP_STABILITY_RADIUS = 3.3  # on the negative real axis (3.31)
# gap (in clearances) beyond which a trial step that stays clear of the ring at its ends and its
# stages is not searched for a contact in between
DP_FAR = 0.02
# the adaptive solver gives up (STATUS_STEP_UNDERFLOW) when the error test rejects a step this
# short (s)
DP_MIN_STEP = 1e-13
# at most this many trial steps to land one contact entry or exit within its tolerance
DP_EVENT_TRIES = 12

# --- the adaptive solver's carried state (float64 array, caller-owned, across chunks) -----------
(S_T, S_H, S_ERR_PREV, S_STEPS, S_REJECTED, S_RHS, S_MIN_H, S_MAX_H, S_NEXT_ROW, S_WINDOW,
 S_EVENTS, S_EVENT_MISSES, S_EVENT_TRIES, S_MAX_EVENT_DELTA, S_LANDING_TOL, S_REJECTED_LAST,
 S_H_PREV, S_HAVE_K1) = range(18)
NSTATE = 18
# rows of integrate_adaptive's scratch array (NWORK_DP, NY): k1..k7, stage state, new state,
# dense state, and four rows of auxiliary values
NWORK_DP = 14
# tolerance array rows: absolute tolerance of each state, relative tolerance of each state
TOL_ABS, TOL_REL = 0, 1


def initial_solver_state(h0, landing_tol):
    """A fresh carried state of :func:`integrate_adaptive`: t = 0, first trial step ``h0`` (s),
    contact entries and exits landed within ``landing_tol`` (m) of delta = 0."""
    st = np.zeros(NSTATE)
    st[S_H] = h0
    st[S_ERR_PREV] = 1e-4
    st[S_MIN_H] = np.inf
    st[S_LANDING_TOL] = landing_tol
    st[S_H_PREV] = h0
    return st


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_weights(theta):
    """The weights b_j(theta) / 1 of k_1 .. k_7 in the dense output at theta in [0, 1]."""
    b1 = theta * (P10 + theta * (P11 + theta * (P12 + theta * P13)))
    t2 = theta * theta
    b3 = t2 * (P31 + theta * (P32 + theta * P33))
    b4 = t2 * (P41 + theta * (P42 + theta * P43))
    b5 = t2 * (P51 + theta * (P52 + theta * P53))
    b6 = t2 * (P61 + theta * (P62 + theta * P63))
    b7 = t2 * (P71 + theta * (P72 + theta * P73))
    return b1, b3, b4, b5, b6, b7


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_one(i, y, h, k, b1, b3, b4, b5, b6, b7):
    """State ``i`` of the dense output with the weights of :func:`_dense_weights`."""
    return y[i] + h * (b1 * k[0, i] + b3 * k[2, i] + b4 * k[3, i] + b5 * k[4, i]
                       + b6 * k[5, i] + b7 * k[6, i])


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_difference(i, j, y, h, k, w):
    """State ``i`` minus state ``j`` of the dense output with the weights ``w``."""
    b1, b3, b4, b5, b6, b7 = w
    return (_dense_one(i, y, h, k, b1, b3, b4, b5, b6, b7)
            - _dense_one(j, y, h, k, b1, b3, b4, b5, b6, b7))


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_contact(y, h, k, theta, q):
    """Penetration delta (m) and radial force N (N) on the dense output at ``theta``."""
    w = _dense_weights(theta)
    ex = _dense_difference(XS, XB, y, h, k, w)
    ey = _dense_difference(YS, YB, y, h, k, w)
    r = math.sqrt(ex * ex + ey * ey)
    delta = r - q[Q_CLEARANCE]
    if delta <= 0.0:
        return delta, 0.0
    dvx = _dense_difference(VXS, VXB, y, h, k, w)
    dvy = _dense_difference(VYS, VYB, y, h, k, w)
    n_force, _ = normal_force(delta, (dvx * ex + dvy * ey) / r, q)
    return delta, n_force


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_delta(y, h, k, theta, q):
    """Penetration delta (m) on the dense output at ``theta``."""
    w = _dense_weights(theta)
    ex = _dense_difference(XS, XB, y, h, k, w)
    ey = _dense_difference(YS, YB, y, h, k, w)
    return math.sqrt(ex * ex + ey * ey) - q[Q_CLEARANCE]


@njit(**KERNEL, _nrt=False, inline="always")
def _dense_root(y, h, k, lo, hi, target, q):
    """theta in [lo, hi] where the dense output's delta equals ``target`` (m), by the Illinois
    variant of regula falsi; delta - target must change sign between lo and hi."""
    f_lo = _dense_delta(y, h, k, lo, q) - target
    f_hi = _dense_delta(y, h, k, hi, q) - target
    side = 0
    x = hi
    for _ in range(60):
        if f_hi == f_lo:
            break
        x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        f = _dense_delta(y, h, k, x, q) - target
        if f == 0.0 or hi - lo < 1e-14:
            break
        if (f > 0.0) == (f_hi > 0.0):
            hi, f_hi = x, f
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            lo, f_lo = x, f
            if side == -1:
                f_hi *= 0.5
            side = -1
    return x


@njit(**KERNEL, _nrt=False, inline="always")
def _dp_step(y, h, s0, c0, q, law, k, yt, y_new, aux_stage, aux_new, tol):
    """One Dormand-Prince trial step of ``h`` (s) from ``y`` with k[0] = f(y) given.

    Writes the stages k[1] .. k[6] (k[6] = f(y_new), with its auxiliary values in ``aux_new``)
    and the new state ``y_new``. Returns the scaled RMS error of the motion states (accept at
    <= 1) and the largest penetration (m) met in the inner stages (2 to 6), which reveals a
    contact entered and left within the step.
    """
    p0 = y[PD]
    stage_delta = -np.inf
    # one call site of the inlined rhs for the six stages (each inlined copy costs seconds of
    # compilation), with each stage's sum written out (a loop over the tableau as an array
    # costs 10-15 % of the step)
    for i in range(1, 7):
        if i == 1:
            for j in range(NMOTION):
                yt[j] = y[j] + h * A21 * k[0, j]
        elif i == 2:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A31 * k[0, j] + A32 * k[1, j])
        elif i == 3:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A41 * k[0, j] + A42 * k[1, j] + A43 * k[2, j])
        elif i == 4:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A51 * k[0, j] + A52 * k[1, j] + A53 * k[2, j]
                                    + A54 * k[3, j])
        elif i == 5:
            for j in range(NMOTION):
                yt[j] = y[j] + h * (A61 * k[0, j] + A62 * k[1, j] + A63 * k[2, j]
                                    + A64 * k[3, j] + A65 * k[4, j])
        else:
            for j in range(NY):
                y_new[j] = y[j] + h * (A71 * k[0, j] + A73 * k[2, j] + A74 * k[3, j]
                                       + A75 * k[4, j] + A76 * k[5, j])
        state = yt if i < 6 else y_new
        out = aux_stage if i < 6 else aux_new
        s, c = _rotate(s0, c0, state[PD] - p0)
        rhs(state, s, c, q, law, k[i], out)
        if i < 6:
            stage_delta = max(stage_delta, out[A_DELTA])
    total = 0.0
    for j in range(NMOTION):
        e = h * (E1 * k[0, j] + E3 * k[2, j] + E4 * k[3, j] + E5 * k[4, j] + E6 * k[5, j]
                 + E7 * k[6, j])
        scale = tol[TOL_ABS, j] + tol[TOL_REL, j] * max(abs(y[j]), abs(y_new[j]))
        total += (e / scale) * (e / scale)
    return math.sqrt(total / NMOTION), stage_delta


@njit(**KERNEL, _nrt=False, inline="always")
def _refine_peak(y, h, k, t, n_ends, q, m):
    """Refine the largest radial force and penetration of an accepted contact step between its
    ends on the dense output: N at theta = 1/4, 1/2, 3/4, then a golden-section search around
    the largest when it exceeds both ends' ``n_ends`` (N) and beats a running maximum."""
    best_theta = 0.0
    best_n = -1.0
    for j in range(1, 4):
        theta = 0.25 * j
        delta, n_force = _dense_contact(y, h, k, theta, q)
        if n_force > best_n:
            best_n, best_theta = n_force, theta
        if delta > m[M_MAXDELTA]:
            m[M_MAXDELTA] = delta
            m[M_TMAXDELTA] = t + theta * h
    if best_n <= n_ends or (best_n <= m[M_EP_PEAK] and best_n <= m[M_MAXN]):
        return
    lo = best_theta - 0.25
    hi = best_theta + 0.25
    g = 0.6180339887498949
    x1 = hi - g * (hi - lo)
    x2 = lo + g * (hi - lo)
    f1 = _dense_contact(y, h, k, x1, q)[1]
    f2 = _dense_contact(y, h, k, x2, q)[1]
    for _ in range(24):
        if f1 > f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = _dense_contact(y, h, k, x1, q)[1]
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = _dense_contact(y, h, k, x2, q)[1]
    theta = 0.5 * (lo + hi)
    delta, n_force = _dense_contact(y, h, k, theta, q)
    if n_force < best_n:
        n_force, theta = best_n, best_theta
    if n_force > m[M_MAXN]:
        m[M_MAXN] = n_force
        m[M_TMAXN] = t + theta * h
    if n_force > m[M_EP_PEAK]:
        m[M_EP_PEAK] = n_force
        m[M_EP_TPEAK] = t + theta * h
    if delta > m[M_MAXDELTA]:
        m[M_MAXDELTA] = delta
        m[M_TMAXDELTA] = t + theta * h


@njit(**KERNEL, _nrt=False, nogil=True)
def integrate_adaptive(y, q, t_stop, t_end, tol, h_max, dt_nominal, record_dt, rec, m, windows,
                       window_s, impacts, work, st):
    """Advance ``y`` with error-controlled Dormand-Prince 5(4) steps until t >= ``t_stop``.

    The carried state ``st`` (shape (NSTATE,), from :func:`initial_solver_state`) holds the time,
    the next trial step, the controller's memory and the counters; calling again with a later
    ``t_stop`` continues exactly where the call stopped, so that chunking does not change a run.
    ``tol`` (shape (2, NMOTION)) holds the absolute and relative tolerance of each motion state;
    a step is accepted when the RMS of its error estimates scaled by
    atol_i + rtol_i max(|y_i|, |y_new_i|) is at most 1, and the next step follows from the PI
    controller. Steps never exceed ``h_max`` and end exactly on the form windows' boundaries
    (``window_s``), on the outage's end and on a fixed switch time, and at ``t_end``.

    Contact: a trial step whose end lies on the other side of delta = 0 than its start (or whose
    inner stages or dense output touch the ring) is not accepted until it ends past the crossing
    by at most ``st[S_LANDING_TOL]`` m (a contact entry lands with 0 < delta <= tol, an exit
    with -tol <= delta < 0): the crossing is found on the dense output, then by regula falsi on
    retaken steps. So no impact is stepped over, and every step sees a smooth right-hand side.

    Every accepted step's starting state is folded into ``m``, ``windows`` and ``impacts`` with
    the step's length in units of ``dt_nominal`` as its weight, the largest force and
    penetration are refined on the dense output, and the states on the recording grid
    (multiples of ``record_dt``) are written to ``rec`` from the dense output.

    Returns
    -------
    status : int
        STATUS_OK, or STATUS_NONFINITE / STATUS_PENETRATION at the state that failed, or
        STATUS_STEP_UNDERFLOW when the error test rejects steps shorter than DP_MIN_STEP.
    """
    k = work[0:7]
    yt = work[7]
    y_new = work[8]
    yd = work[9]
    aux = work[10, :NAUX]
    aux_stage = work[11, :NAUX]
    aux_new = work[12, :NAUX]
    aux_rec = work[13, :NAUX]
    qt = as_tuple(q)
    clearance = q[Q_CLEARANCE]
    land = st[S_LANDING_TOL]
    # a step whose ends and stages all keep this far from the ring cannot touch it in between
    # (the dense output's bulge between nodes at most 50 us apart under 1000 m/s^2 of relative
    # acceleration is 3e-7 m)
    far = DP_FAR * clearance
    t = st[S_T]
    h = st[S_H]
    err_prev = st[S_ERR_PREV]
    rejected_last = st[S_REJECTED_LAST] != 0.0
    window = int(st[S_WINDOW])
    next_window_t = (window + 1) * window_s
    row = int(st[S_NEXT_ROW])
    n_rows = rec.shape[0]
    law = law_at(t, qt, m[M_SWITCH_T])
    s0 = math.sin(y[PD])
    c0 = math.cos(y[PD])
    status = STATUS_OK
    if st[S_HAVE_K1] == 0.0:  # a continued run finds f(y) and its auxiliaries in ``work``
        rhs_called(y, s0, c0, q, law, k[0], aux)
        st[S_RHS] += 1.0
        st[S_HAVE_K1] = 1.0
        status = _check(y, k[0], aux, clearance)
        if status != STATUS_OK:
            return status
    while t < t_stop and t < t_end:
        # the next boundary that a step must land on: window, law change, end
        bound = min(next_window_t, t_end)
        if t < q[Q_AMB_OFF]:
            bound = min(bound, q[Q_AMB_OFF])
        elif t < m[M_SWITCH_T] and q[Q_SWITCH_AUTO] == 0.0:
            bound = min(bound, m[M_SWITCH_T])
        delta0 = aux[A_DELTA]
        inside = delta0 > 0.0
        target = -0.5 * land if inside else 0.5 * land
        h_try = min(h, h_max)
        cut = False
        if t + h_try >= bound:
            h_try = bound - t
            cut = True
        # crossing bookkeeping of this step: the longest step known to stay on this side (and
        # the delta it reached), the shortest known to cross
        lo = 0.0
        d_lo = delta0
        hi = np.inf
        d_hi = 0.0
        tries = 0
        side = 0
        while True:
            err, stage_delta = _dp_step(y, h_try, s0, c0, qt, law, k, yt, y_new, aux_stage,
                                        aux_new, tol)
            st[S_RHS] += 6.0
            if not math.isfinite(err):
                err = 1e10
            delta1 = aux_new[A_DELTA]
            crossed = (delta1 > 0.0) != inside
            hidden = False
            theta_b = 1.0
            if not crossed and not inside and max(delta0, delta1, stage_delta) > -far:
                # a contact entered and left inside the step: look on the dense output
                if stage_delta > 0.0:
                    hidden = True
                for j in range(1, 4):
                    if _dense_delta(y, h_try, k, 0.25 * j, qt) > 0.0:
                        hidden = True
                        theta_b = 0.25 * j
                        break
            landed = crossed and abs(delta1 - target) <= 0.5 * land
            if (crossed or hidden) and not landed and tries < DP_EVENT_TRIES:
                tries += 1
                st[S_EVENT_TRIES] += 1.0
                if crossed:
                    if h_try < hi:
                        hi, d_hi = h_try, delta1
                    if hi == h_try and side == 0:
                        # first estimate from this step's dense output
                        theta = _dense_root(y, h_try, k, 0.0, 1.0, target, qt)
                        h_next = theta * h_try
                    else:
                        h_next = lo + (target - d_lo) * (hi - lo) / (d_hi - d_lo)
                        if side == 1:  # Illinois: the same end twice, halve the other's weight
                            d_lo = target + 0.5 * (d_lo - target)
                    side = 1
                elif hidden:
                    if stage_delta > 0.0 and theta_b == 1.0:
                        h_next = 0.5 * h_try  # the dense output misses it: halve
                    else:
                        theta = _dense_root(y, h_try, k, 0.0, theta_b, target, qt)
                        h_next = theta * h_try
                        hi = h_try * theta_b
                        d_hi = _dense_delta(y, h_try, k, theta_b, qt)
                else:
                    lo, d_lo = h_try, delta1
                    if hi < np.inf:
                        h_next = lo + (target - d_lo) * (hi - lo) / (d_hi - d_lo)
                        if side == -1:
                            d_hi = target + 0.5 * (d_hi - target)
                    else:
                        h_next = 2.0 * h_try
                    side = -1
                if not (h_next > lo and h_next < hi):
                    h_next = 0.5 * (lo + min(hi, 2.0 * h_try))
                cut = False
                if t + h_next >= bound:
                    h_next = bound - t
                    cut = True
                h_try = h_next
                continue
            if err <= 1.0:
                if (crossed and not landed) or hidden:
                    st[S_EVENT_MISSES] += 1.0
                break
            if h_try < DP_MIN_STEP:
                status = STATUS_STEP_UNDERFLOW
                break
            # rejected: the controller shrinks the step (and forgets the crossing bookkeeping:
            # a shorter step starts the search again)
            st[S_REJECTED] += 1.0
            h_try = h_try / min(DP_SHRINK_MAX, err ** DP_ALPHA / DP_SAFETY)
            rejected_last = True
            cut = False
            lo = 0.0
            d_lo = delta0
            hi = np.inf
            tries = 0
            side = 0
        if status != STATUS_OK:
            break
        # accepted: the sample at the step's start, weighted by its length
        if crossed:
            st[S_EVENTS] += 1.0
            if abs(delta1) > st[S_MAX_EVENT_DELTA]:
                st[S_MAX_EVENT_DELTA] = abs(delta1)
        wt = h_try / dt_nominal
        n = int(st[S_STEPS])
        _sample(n, t, st[S_H_PREV], aux, qt, m, windows, window, impacts, True, wt)
        _sample_amb(t, h_try, y, aux, qt, m, True, wt)
        if inside or delta1 > 0.0:
            _refine_peak(y, h_try, k, t, max(aux[A_N], aux_new[A_N]), qt, m)
        t_new = bound if cut else t + h_try
        while row < n_rows and row * record_dt < t_new:
            theta = (row * record_dt - t) / h_try
            b1, b3, b4, b5, b6, b7 = _dense_weights(theta)
            for j in range(NY):
                yd[j] = _dense_one(j, y, h_try, k, b1, b3, b4, b5, b6, b7)
            s, c = _rotate(s0, c0, yd[PD] - y[PD])
            rhs_called(yd, s, c, q, law, yt, aux_rec)
            st[S_RHS] += 1.0
            _record(rec, row, row * record_dt, yd, aux_rec)
            row += 1
        st[S_STEPS] += 1.0
        st[S_H_PREV] = h_try
        if not cut and tries == 0:
            if h_try < st[S_MIN_H]:
                st[S_MIN_H] = h_try
            if h_try > st[S_MAX_H]:
                st[S_MAX_H] = h_try
        # the next trial step from the PI controller
        e = max(err, 1e-10)
        fac = e ** DP_ALPHA / err_prev ** DP_BETA / DP_SAFETY
        fac = max(1.0 / DP_GROW_MAX, min(DP_SHRINK_MAX, fac))
        h_next = h_try / fac
        if rejected_last:
            h_next = min(h_next, h_try)
        if cut or tries > 0:  # a step shortened to land somewhere says little of the next
            h_next = max(h_next, h)
        h = h_next
        err_prev = max(err, 1e-4)
        rejected_last = False
        for j in range(NY):
            y[j] = y_new[j]
        t = t_new
        if cut and t == next_window_t:
            window += 1
            next_window_t = (window + 1) * window_s
        s0 = math.sin(y[PD])
        c0 = math.cos(y[PD])
        new_law = law_at(t, qt, m[M_SWITCH_T])
        if new_law != law:
            law = new_law
            rhs_called(y, s0, c0, q, law, k[0], aux)
            st[S_RHS] += 1.0
        else:
            for j in range(NY):
                k[0, j] = k[6, j]
            for j in range(NAUX):
                aux[j] = aux_new[j]
        status = _check(y, k[0], aux, clearance)
        if status != STATUS_OK:
            break
    st[S_T] = t
    st[S_H] = h
    st[S_ERR_PREV] = err_prev
    st[S_REJECTED_LAST] = 1.0 if rejected_last else 0.0
    st[S_WINDOW] = window
    st[S_NEXT_ROW] = row
    return status


@njit(**KERNEL)
def finish_adaptive(y, q, t, dt_nominal, record_dt, rec, m, windows, impacts, st):
    """The adaptive run's :func:`finish`: fold the state at time ``t`` (s) into the maxima,
    close a contact episode still open, and record it if ``t`` is the next time on the
    recording grid. Returns the status of that state."""
    k = np.empty(NY)
    aux = np.empty(NAUX)
    rhs_called(y, math.sin(y[PD]), math.cos(y[PD]), q, law_at(t, q, m[M_SWITCH_T]), k, aux)
    st[S_RHS] += 1.0
    _sample(int(st[S_STEPS]), t, st[S_H_PREV], aux, q, m, windows, 0, impacts, False, 1.0)
    _sample_amb(t, st[S_H_PREV], y, aux, q, m, False, 1.0)
    row = int(st[S_NEXT_ROW])
    if row < rec.shape[0] and row * record_dt <= t * (1.0 + 1e-12):
        _record(rec, row, t, y, aux)
        st[S_NEXT_ROW] = row + 1
    return _check(y, k, aux, q[Q_CLEARANCE])


# --- energy -------------------------------------------------------------------------------------
(EN_KIN_DISK, EN_KIN_JOURNAL, EN_KIN_RING, EN_KIN_HOUSING, EN_SHAFT, EN_TORSION, EN_RING,
 EN_HOUSING, EN_CONTACT, EN_GRAVITY) = range(10)
NEN = 10


@njit(**KERNEL, _nrt=False)
def energy_terms(y, q, out):
    """Mechanical energy of state ``y`` by term (J), written to ``out`` (shape (NEN,)).

    Kinetic energy of disk (its mass centre in the coupled unbalance form, its geometric centre
    in the paper's form), journal, inner ring, housing; spring energy of shaft, torsion,
    ring-to-housing, housing support and contact; gravity (reference: the bearing centre).
    """
    ed = q[Q_ED]
    md = q[Q_MD]
    g = q[Q_G]
    pd = y[PD]
    vxd = y[VXD]
    vyd = y[VYD]
    wd = y[WD]
    if q[Q_COUPLED] != 0.0:
        vcx = vxd - ed * wd * math.sin(pd)
        vcy = vyd + ed * wd * math.cos(pd)
    else:
        vcx = vxd
        vcy = vyd
    out[EN_KIN_DISK] = 0.5 * md * (vcx * vcx + vcy * vcy) + 0.5 * q[Q_JD] * wd * wd
    out[EN_KIN_JOURNAL] = (0.5 * q[Q_MS] * (y[VXS] ** 2 + y[VYS] ** 2)
                           + 0.5 * q[Q_JS] * y[WS] ** 2)
    out[EN_KIN_RING] = (0.5 * q[Q_MB] * (y[VXB] ** 2 + y[VYB] ** 2)
                        + 0.5 * q[Q_JB] * y[WB] ** 2)
    out[EN_KIN_HOUSING] = 0.5 * q[Q_MH] * (y[VXH] ** 2 + y[VYH] ** 2)
    out[EN_SHAFT] = 0.5 * q[Q_KS] * ((y[XD] - y[XS]) ** 2 + (y[YD] - y[YS]) ** 2)
    out[EN_TORSION] = 0.5 * q[Q_KSPSI] * (y[PD] - y[PS]) ** 2
    out[EN_RING] = 0.5 * q[Q_KB] * ((y[XB] - y[XH]) ** 2 + (y[YB] - y[YH]) ** 2)
    out[EN_HOUSING] = 0.5 * (q[Q_KHX] * y[XH] ** 2 + q[Q_KHY] * y[YH] ** 2)
    delta = math.sqrt((y[XS] - y[XB]) ** 2 + (y[YS] - y[YB]) ** 2) - q[Q_CLEARANCE]
    if delta > 0.0:
        if q[Q_CONTACTLAW] == CONTACT_HUNT_CROSSLEY:
            out[EN_CONTACT] = 0.4 * q[Q_KCHC] * delta * delta * math.sqrt(delta)
        else:
            out[EN_CONTACT] = 0.5 * q[Q_KC] * delta * delta
    else:
        out[EN_CONTACT] = 0.0
    ring_g = q[Q_RINGGRAVITY] * g
    out[EN_GRAVITY] = (-md * g * (y[XD] + ed * math.cos(pd)) - q[Q_MGS] * g * y[XS]
                       - ring_g * (q[Q_MB] * y[XB] + q[Q_MH] * y[XH]))


@njit(**KERNEL)
def energy_series(rec, q, out):
    """``energy_terms`` of every row of ``rec`` (shape (n, NREC)) into ``out`` (shape (n, NEN))."""
    y = np.empty(NY)
    for row in range(rec.shape[0]):
        for i in range(NY):
            y[i] = rec[row, REC_Y + i]
        energy_terms(y, q, out[row])
