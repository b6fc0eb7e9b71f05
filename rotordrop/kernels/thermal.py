"""The touch-down bearing's heat: what every integration step folds in (:func:`fold_heat`: the
flash rises at the step and the heat of the step by body), the rate of Miner's sum that the
right-hand sides integrate (:func:`miner_rate`), the same physics over a
run's rows (:func:`station_rows`, for the recording's series and ``thermal = on``), and the
thermal network's exact recurrence under a heat input held constant over each step
(:func:`network_steps`). The contact's heat physics is here once (:func:`surface_rises`, which
both :func:`fold_heat` and :func:`station_rows` take); :mod:`rotordrop.thermal` prepares the
constants and propagators and reads the results."""

import math

from numba import njit

from .layout import (HC_HERTZ, HC_K, HC_KAPPA, HC_RATING, HC_RB, HC_RS, HC_SHARE, HC_WIDTH, HS_F_MU,
                     HS_N, HS_PSI_B, HS_PSI_B_DOT, HS_RING, HS_ROLLING, HS_SLIDING, HS_SLIP,
                     HS_SPIN, KERNEL, M_HEAT_BETWEEN, M_HEAT_FACE, M_HEAT_SHARE, M_HEAT_SLIDING,
                     M_HEAT_WINDOW, Q_HEAT_HERTZ, Q_HEAT_INV_C, Q_HEAT_K, Q_HEAT_KAPPA,
                     Q_HEAT_SHARE, Q_HEAT_WIDTH, Q_RB, Q_RS, STRUCTURE_KERNEL, WIN_FLASH_B,
                     WIN_FLASH_J, WIN_HEAT_BETWEEN, WIN_HEAT_JOURNAL, WIN_HEAT_SLIDING,
                     WIN_TFLASH_B, WIN_TFLASH_J)


@njit(**KERNEL, _nrt=False, nogil=True)
def network_steps(e, s, heat, scale, rise):
    """``rise[k + 1] = e @ rise[k] + s @ (scale * heat[k])`` for every row k of ``heat``.

    Parameters
    ----------
    e, s : ndarray, shape (3, 3)
        The step's propagators exp(A h) and int_0^h exp(A s) ds (1).
    heat : ndarray, shape (steps, 3)
        The heat (J) into each body over each step.
    scale : ndarray, shape (3,)
        1 / (C h) of each body (K/(J s)): the heat over the step's capacity and length is the
        rate of rise it forces (K/s).
    rise : ndarray, shape (steps + 1, 3)
        In: ``rise[0]``, the rise above the ambient at the start (K). Out: every row.
    """
    for k in range(heat.shape[0]):
        for i in range(3):
            total = 0.0
            for j in range(3):
                total += e[i, j] * rise[k, j] + s[i, j] * (scale[j] * heat[k, j])
            rise[k + 1, i] = total




@njit(**KERNEL, _nrt=False, nogil=True)
def stationary_unit_rise(half_width, width, conductivity):
    """The centre rise (K) per unit flux (W/m^2) under a rectangle 2 ``half_width`` x ``width``
    (m) at rest on a half-space of ``conductivity`` (W/(m K)), 0 where there is no contact:
    (a asinh(c / a) + c asinh(a / c)) / (pi k), a = 2 b, c = w (Carslaw and Jaeger)."""
    if half_width <= 0.0:
        return 0.0
    a = 2.0 * half_width
    return (a * math.asinh(width / a) + width * math.asinh(a / width)) / (math.pi * conductivity)


@njit(**KERNEL, _nrt=False, nogil=True)
def unit_flash_rise(stationary, half_width, speed, conductivity, diffusivity):
    """The flash rise (K) per unit flux (W/m^2) of a surface swept at ``speed`` (m/s) by the
    rectangle whose rise at rest is ``stationary`` (:func:`stationary_unit_rise`): the two
    limits joined as (theta_0^-2 + theta_inf^-2)^(-1/2), theta_inf the band source's rise in the
    high-Peclet limit, 0 where there is no contact. Between the limits it is a blend, not a
    solution: the tests give its error against the moving point source integrated over the
    rectangle."""
    if stationary <= 0.0:
        return 0.0
    # the band source's rise theta_inf = 2 b / (k sqrt(pi Pe)), Pe = V b / (2 kappa), enters
    # only as 1 / theta_inf^2 = k^2 pi V / (8 kappa b): one root for the blend (every step
    # of a contact evaluates this)
    inverse_moving2 = (conductivity * conductivity * math.pi * abs(speed)
                       / (8.0 * diffusivity * half_width))
    return 1.0 / math.sqrt(1.0 / (stationary * stationary) + inverse_moving2)


@njit(**STRUCTURE_KERNEL, _nrt=False)
def whirl_rate(x, y, vx, vy):
    """The whirl rate (x vy - y vx) / (x^2 + y^2) (rad/s) of the journal's point (x, y) (m)
    moving at (vx, vy) (m/s), 0 at the centre."""
    rho2 = x * x + y * y
    return (x * vy - y * vx) / rho2 if rho2 > 0.0 else 0.0


@njit(**STRUCTURE_KERNEL, _nrt=False)
def blok_share(rise_journal, rise_ring):
    """The share of the sliding heat that enters the journal, Blok's partition: the split that
    gives both surfaces the same flash temperature, rise_ring / (rise_journal + rise_ring),
    from each body's flash rise (K) per unit flux (W/m^2) at its own sweep speed; one half
    where neither rises (or the sum is not finite)."""
    total = rise_journal + rise_ring
    return rise_ring / total if total > 0.0 and total < math.inf else 0.5


@njit(**STRUCTURE_KERNEL, _nrt=False)
def surface_rises(load, f_mu, slip, w_journal, w_ring, whirl, rs, rb, hertz, width,
                  conductivity, diffusivity, fixed):
    """The flash rises (K) of the journal's and of the ring's surface above its bulk, and the
    journal's share of the sliding heat, at one instant: the Hertz half-width b =
    sqrt(``hertz`` N) of the load ``load`` (N, >= 0), each surface's sweep speed Rs |W - whirl|
    and Rb |psi_b' - whirl| (m/s; ``w_journal``, ``w_ring``, ``whirl`` in rad/s), the flux
    |F_mu u| / (2 b w) (W/m^2) and Blok's partition where ``fixed`` < 0 (else the fixed share;
    0.5 where neither surface rises). The one form of :func:`flash_rises` (every step) and
    :func:`station_rows` (every row)."""
    b = math.sqrt(hertz * load)
    at_rest = stationary_unit_rise(b, width, conductivity)
    rise_j = unit_flash_rise(at_rest, b, rs * abs(w_journal - whirl), conductivity,
                             diffusivity)
    rise_b = unit_flash_rise(at_rest, b, rb * abs(w_ring - whirl), conductivity, diffusivity)
    share = fixed if fixed >= 0.0 else blok_share(rise_j, rise_b)
    flux = abs(f_mu * slip) / (2.0 * b * width) if b > 0.0 else 0.0
    return share * flux * rise_j, (1.0 - share) * flux * rise_b, share


@njit(**KERNEL, _nrt=False, nogil=True)
def station_rows(records, columns, motion, motion_columns, c, heat, flash_rise):
    """One touch-down bearing's heat over a run's rows, in one pass (the row-by-row form of
    what :func:`fold_heat` folds every step, through the same :func:`surface_rises`, and of
    :func:`~rotordrop.thermal.l10_fraction`): the Hertz half-width, each surface's sweep speed
    and unit flash rise, the journal's share of the sliding heat, the heat into each body
    between rows and the flash rise of each surface above its bulk.

    Parameters
    ----------
    records : ndarray, shape (rows, width)
        The rows; ``columns`` (shape (NHS,), HS_* order) says where N (N), F_mu (N), the slip
        (m/s), the journal's spin W (rad/s), the ring's psi_b (rad) and psi_b' (rad/s) and the
        cumulative sliding, rolling and ring-rotation heat (J) are.
    motion : ndarray, shape (rows, m)
        The journal's X, Y (m), X', Y' (m/s) at ``motion_columns`` (shape (4,)), for the whirl
        rate (X Y' - Y X') / (X^2 + Y^2), 0 at the centre.
    c : ndarray, shape (NHC,)
        Rs, Rb (m), the width (m), the Hertz constant h (m^2/N, b = sqrt(h N)), the
        conductivity (W/(m K)), the diffusivity (m^2/s), the journal's fixed share (negative:
        Blok's partition) and the bearing's dynamic rating C (N), in HC_* order.
    heat : ndarray, shape (rows - 1, 3)
        Out: the heat (J) into the journal, the inner ring and the outer ring over each
        interval (the sliding heat by the share at the interval's end, the rolling friction
        and the ring's rotational damping half to each ring).
    flash_rise : ndarray, shape (rows, 2)
        Out: the flash rise (K) of the journal's and of the ring's surface above its bulk.

    Returns
    -------
    float
        Miner's sum of the inner ring's revolutions over L10 = (C / P)^3 10^6 revolutions
        at each interval's mean load P.
    """
    rs, rb, width, hertz = c[HC_RS], c[HC_RB], c[HC_WIDTH], c[HC_HERTZ]
    conductivity, diffusivity, fixed = c[HC_K], c[HC_KAPPA], c[HC_SHARE]
    jn, jf, js, jw = columns[HS_N], columns[HS_F_MU], columns[HS_SLIP], columns[HS_SPIN]
    jp, jpd = columns[HS_PSI_B], columns[HS_PSI_B_DOT]
    jsl, jro, jri = columns[HS_SLIDING], columns[HS_ROLLING], columns[HS_RING]
    mx, my, mvx, mvy = motion_columns[0], motion_columns[1], motion_columns[2], motion_columns[3]
    miner = 0.0
    for i in range(records.shape[0]):
        whirl = whirl_rate(motion[i, mx], motion[i, my], motion[i, mvx], motion[i, mvy])
        load = max(records[i, jn], 0.0)
        flash_rise[i, 0], flash_rise[i, 1], share = surface_rises(
            load, records[i, jf], records[i, js], records[i, jw], records[i, jpd], whirl, rs, rb,
            hertz, width, conductivity, diffusivity, fixed)
        if i > 0:
            slide = records[i, jsl] - records[i - 1, jsl]
            between = 0.5 * ((records[i, jro] - records[i - 1, jro])
                             + (records[i, jri] - records[i - 1, jri]))
            heat[i - 1, 0] = share * slide
            heat[i - 1, 1] = (1.0 - share) * slide + between
            heat[i - 1, 2] = between
            mean_load = 0.5 * (load + max(records[i - 1, jn], 0.0)) / c[HC_RATING]
            miner += abs(records[i, jp] - records[i - 1, jp]) / (2.0 * math.pi) * (
                mean_load * mean_load * mean_load)
    return miner / 1e6


@njit(**STRUCTURE_KERNEL, _nrt=False)
def flash_rises(n_force, f_mu, slip, w_journal, w_ring, x, y, vx, vy, q):
    """The flash rises (K) of the journal's and of the ring's surface above its bulk at one
    instant of a touch-down bearing's contact, and the journal's share of the sliding heat
    (-1 out of contact): the Hertz half-width of the load ``n_force`` (N), each surface's
    sweep speed Rs |W - whirl| and Rb |psi_b' - whirl| (m/s; ``w_journal``, ``w_ring`` in
    rad/s; the whirl rate (x vy - y vx) / (x^2 + y^2) from the journal's point (x, y) (m) and
    velocity (vx, vy) (m/s)), the flux |F_mu u| / (2 b w) (W/m^2) and Blok's partition (or the
    fixed share; :func:`surface_rises`), as :func:`station_rows` does row by row. ``q`` the
    station's parameter row."""
    if not n_force > 0.0:
        return 0.0, 0.0, -1.0
    return surface_rises(n_force, f_mu, slip, w_journal, w_ring, whirl_rate(x, y, vx, vy),
                         q[Q_RS], q[Q_RB], q[Q_HEAT_HERTZ], q[Q_HEAT_WIDTH], q[Q_HEAT_K],
                         q[Q_HEAT_KAPPA], q[Q_HEAT_SHARE])


@njit(**STRUCTURE_KERNEL, _nrt=False)
def fold_face_heat(counted, face, m, windows):
    """Fold a face station's face heat into the window of the step that ended here, before
    :func:`fold_heat` moves on: the change of the cumulative ``face`` (J, the face's sliding
    friction) since the previous sample joins the window's sliding heat, half of it the
    journal's (the rotor's face) and half the inner ring's (two like steel faces; D22)."""
    previous = int(m[M_HEAT_WINDOW])
    if previous >= 0:
        heat = face - m[M_HEAT_FACE]
        windows[previous, WIN_HEAT_SLIDING] += heat
        windows[previous, WIN_HEAT_JOURNAL] += 0.5 * heat
    if counted:
        m[M_HEAT_FACE] = face


@njit(**STRUCTURE_KERNEL, _nrt=False)
def fold_heat(t, w, counted, n_force, f_mu, slip, w_journal, w_ring, x, y, vx, vy, sliding,
              rolling, ring_rotation, q, m, windows):
    """Fold one touch-down bearing's sample at time ``t`` (s), the start of a step of window
    ``w``, into its heat accumulators: the flash rises (:func:`flash_rises`) into the window's
    largest (``WIN_FLASH_*``, with their times), and the step that ended here into its own
    window: its sliding heat (the change of the cumulative ``sliding``, J, since the previous
    sample) with the journal's share at the step's start (at its end where the step began out
    of contact) and half its rolling and ring-rotation heat (the changes of ``rolling`` and
    ``ring_rotation``). Miner's sum is a quadrature of the right-hand side
    (:func:`miner_rate`), not a fold.

    ``counted`` is False for the closing sample at the run's end: it closes the last step and
    starts none. The journal's point (x, y) (m) and velocity (vx, vy) (m/s) give the whirl
    rate. ``m`` is the station's metric accumulator (NM), ``windows`` its per-window array
    (n_windows, NWIN)."""
    rise_j, rise_b, share = flash_rises(n_force, f_mu, slip, w_journal, w_ring, x, y, vx, vy,
                                        q)
    between = 0.5 * (rolling + ring_rotation)
    previous = int(m[M_HEAT_WINDOW])
    if previous >= 0:
        heat = sliding - m[M_HEAT_SLIDING]
        held = m[M_HEAT_SHARE]
        if held < 0.0:
            held = share if share >= 0.0 else 0.5
        windows[previous, WIN_HEAT_SLIDING] += heat
        windows[previous, WIN_HEAT_JOURNAL] += held * heat
        windows[previous, WIN_HEAT_BETWEEN] += between - m[M_HEAT_BETWEEN]
    if not counted:
        m[M_HEAT_WINDOW] = -1.0
        return
    if rise_j > windows[w, WIN_FLASH_J]:
        windows[w, WIN_FLASH_J] = rise_j
        windows[w, WIN_TFLASH_J] = t
    if rise_b > windows[w, WIN_FLASH_B]:
        windows[w, WIN_FLASH_B] = rise_b
        windows[w, WIN_TFLASH_B] = t
    m[M_HEAT_WINDOW] = w
    m[M_HEAT_SLIDING] = sliding
    m[M_HEAT_BETWEEN] = between
    m[M_HEAT_SHARE] = share


@njit(**STRUCTURE_KERNEL, _nrt=False)
def miner_rate(n_force, w_ring, q):
    """The rate (rad/s) of Miner's integrand int |psi_b'| (P / C)^3 dt at one instant: the
    inner ring's spin times the radial load over the dynamic rating C, cubed (ISO 281, ball
    bearing; L10 = 10^6 revolutions at P = C). Divided by 2 pi 10^6 it is the share of L10
    used."""
    load = max(n_force, 0.0) * q[Q_HEAT_INV_C]
    return abs(w_ring) * (load * load * load)
