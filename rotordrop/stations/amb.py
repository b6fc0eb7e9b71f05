"""The magnetic bearing at one station, a station kind of the engine: the control laws (what
force they ask for, and which law is in force when), one axis's pair of opposed electromagnets
(eq. 14 with saturation), the current command that asks them for a force (eq. 17 inverted,
clipped), and the thrust AMB of the axial direction (:func:`thrust_force`). The engine calls
:func:`amb_forces` once a radial AMB station.

The law in force is a function of time (:func:`law_at`): off before the outage ends, then the
first law until the switch time, then the second. With the ``ideal`` actuator the journal gets
the commanded force; with the ``magnetic`` one it gets what the magnet pair of each axis gives
at that position and current (:func:`magnet_pair_force`), the current following its clipped
command (:func:`current_command`) through a first-order amplifier.
"""

import math

from numba import njit

from ..kernels.layout import (ACTUATOR_MAGNETIC, A_CLIPPED, A_FCX, A_FCY, A_FX, A_FY, A_ICX, A_ICY,
                              A_LAW, CONTROL_NONE, CONTROL_PD, CONTROL_VELOCITY, CONTROL_WHIRL,
                              LAW_OFF, M_CLIPPED_STEPS, M_MAX_AMB_F, M_MAX_I, Q_ACTUATOR,
                              Q_AMB_FSAT, Q_AMB_GAP, Q_AMB_I0, Q_AMB_K, Q_AMB_KI, Q_AMB_KS,
                              Q_AMB_OFF, Q_AMB_RATE, Q_CONTROL, Q_FM, Q_PD_D, Q_PD_P, Q_RHOEPS,
                              Q_THEN, Q_VEPS, Q_WEIGHT, STRUCTURE_KERNEL)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def law_at(t, q, switch_t):
    """The control law in force at time ``t`` (s): LAW_OFF during the outage (t < amb_off_s),
    then the first law until ``switch_t`` (s; inf for none), then the second."""
    if t < q[Q_AMB_OFF]:
        return LAW_OFF
    if t >= switch_t:
        return int(q[Q_THEN])
    return int(q[Q_CONTROL])


@njit(**STRUCTURE_KERNEL, _nrt=False)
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


@njit(**STRUCTURE_KERNEL, _nrt=False)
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


@njit(**STRUCTURE_KERNEL, _nrt=False)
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


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def amb_station(law, x, y, vx, vy, ix, iy, q):
    """One AMB station: the force that control law ``law`` commands at the journal's position
    (x, y) (m, from the stator centre) and velocity (vx, vy) (m/s), and what the AMB delivers:
    exactly that with the ``ideal`` actuator, the magnet pairs' force at the control currents
    (ix, iy) (A) with the ``magnetic`` one, whose currents follow their clipped commands
    through the first-order amplifier. No force while the law is off or ``none``.

    Returns (fx, fy, fcx, fcy, icx, icy, clipped, dix, diy): delivered and commanded force (N),
    current commands (A), 1.0 if a command was clipped, and the currents' rates (A/s).
    """
    fcx, fcy = law_force(law, x, y, vx, vy, q)
    fx = 0.0
    fy = 0.0
    icx = 0.0
    icy = 0.0
    clipped = 0.0
    dix = 0.0
    diy = 0.0
    if law > CONTROL_NONE:
        if q[Q_ACTUATOR] == ACTUATOR_MAGNETIC:
            fx = magnet_pair_force(x, ix, q)
            fy = magnet_pair_force(y, iy, q)
            icx, clip_x = current_command(fcx, x, q)
            icy, clip_y = current_command(fcy, y, q)
            clipped = max(clip_x, clip_y)
            dix = q[Q_AMB_RATE] * (icx - ix)
            diy = q[Q_AMB_RATE] * (icy - iy)
        else:
            fx = fcx
            fy = fcy
    return fx, fy, fcx, fcy, icx, icy, clipped, dix, diy


@njit(**STRUCTURE_KERNEL, _nrt=False)
def thrust_force(law, zc, vzc, weight_z, load, pz, dz, capacity):
    """The thrust AMB's force (N, along +z) on the rotor at Zc (m) moving at Zc' (m/s): while
    pd is in force, clip(M g_z - axial_load - P_z Zc - D_z Zc', -capacity, capacity); it fails
    with the radial AMBs and comes back only where the run re-levitates (pd)."""
    if law != CONTROL_PD:
        return 0.0
    f = weight_z - load - pz * zc - dz * vzc
    return min(capacity, max(-capacity, f))


@njit(**STRUCTURE_KERNEL, _nrt=False, inline="always")
def amb_forces(law, x, y, vx, vy, ix, iy, q, row):
    """One AMB station's force on the rotor (N) at its point (x, y) (m) moving at (vx, vy)
    (m/s), with its currents (ix, iy) (A), under the law ``law`` (:func:`amb_station`), its
    auxiliary row into ``row`` (A_* layout). Returns (fx, fy, dix, diy): the force and the
    currents' rates (A/s)."""
    fx, fy, fcx, fcy, icx, icy, clipped, dix, diy = amb_station(law, x, y, vx, vy, ix, iy, q)
    row[A_FX] = fx
    row[A_FY] = fy
    row[A_FCX] = fcx
    row[A_FCY] = fcy
    row[A_ICX] = icx
    row[A_ICY] = icy
    row[A_CLIPPED] = clipped
    row[A_LAW] = law
    return fx, fy, dix, diy


@njit(**STRUCTURE_KERNEL, _nrt=False)
def fold_amb(fx, fy, ix, iy, magnetic, clipped, m, counted, wt):
    """Fold one AMB station's sample into ``m``: the largest delivered force |f|^2 (N^2; the
    root is taken at the end) and, with the ``magnetic`` actuator, current |i| (A), and (when
    ``counted``) the steps with a clipped current command, weighed by ``wt`` as in
    :func:`rotordrop.stations.ring.fold_contact`."""
    f2 = fx * fx + fy * fy
    if f2 > m[M_MAX_AMB_F]:
        m[M_MAX_AMB_F] = f2
    if magnetic:  # with the ideal actuator the currents stay 0
        i = max(abs(ix), abs(iy))
        if i > m[M_MAX_I]:
            m[M_MAX_I] = i
    if counted:
        m[M_CLIPPED_STEPS] += wt * clipped
