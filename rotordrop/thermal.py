"""The touch-down bearing's heat and life (docs/model.md, "Heat and life"): where friction's heat
goes, the flash temperature at the contact, the bulk temperatures of a lumped thermal network,
the thermal growth of journal and ring, and the life one drop uses.

The contact's heat physics is written once, in the kernels (:mod:`rotordrop.kernels.thermal`):
the Hertz half-width of the journal (convex, radius Rs) in the ring's bore (concave, Rb) over
the bearing's width, each surface's flash rise under a uniform rectangular source moving over a
half-space (between the stationary and the high-Peclet limits) and Blok's partition of the
sliding heat (``surface_rises``). Every integration step folds its flash rises and its heat by
body into the station's accumulators (``fold_heat``), the right-hand side carries the rate of
Miner's sum, which the solver integrates with the motion (``miner_rate``), and the recorded
rows pass through the row-by-row form (:func:`contact_heat`, compiled in ``station_rows``) only
for the series at the rows, for ``thermal = on``'s feedback, and for the scipy reference path,
which keeps no per-step accumulators. This module prepares their constants, gives three of
them in arrays (:func:`hertz_half_width`, :func:`blok_share`, :func:`flash_temperature`, through
the kernels' functions), and holds what follows from the heat:

- :class:`ThermalNetwork`: the journal's surface, the inner ring, the outer ring with its housing
  and the ambient, stepped exactly for a heat input constant over each step; :func:`station_heat`
  runs it over the per-window heat (:class:`Folded`);
- :func:`grown_geometry`: the clearance and preload that the temperatures give;
- :class:`GrowthLoop`: ``thermal = on``, the network advanced with the mechanics block by
  block and the geometry it gives;
- :func:`l10_fraction`: Miner's sum of the inner ring's revolutions over the basic rating life
  L10 = (C / P)^3 10^6 revolutions (ISO 281, ball bearing).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import kernels as K
from .materials import contact_modulus
from .stations.face import PAIR_Y0
from .kernels.layout import (HC_HERTZ, HC_K, HC_KAPPA, HC_RATING, HC_RB, HC_RS, HC_SHARE,
                             HC_WIDTH, HEAT_SERIES, NHC)
from .kernels.thermal import (blok_share as _blok_share, network_steps, stationary_unit_rise,
                              station_rows, unit_flash_rise)
from .stations import bushing


def hertz_constant(rs: float, rb: float, width: float, modulus: float, poisson: float) -> float:
    """The constant h (m^2/N) of the Hertz line contact of a cylinder of radius ``rs`` (m)
    inside a bore of radius ``rb`` > rs (m) over ``width`` (m), both of Young's modulus
    ``modulus`` (Pa) and Poisson's ratio ``poisson``: its half-width is b = sqrt(h N),
    h = 4 R' / (pi w E*), 1 / R' = 1 / rs - 1 / rb (the station row's ``Q_HEAT_HERTZ``)."""
    return 4.0 * (rs * rb / (rb - rs)) / (math.pi * width * contact_modulus(modulus, poisson))


def hertz_half_width(load, rs: float, rb: float, width: float, modulus: float,
                     poisson: float):
    """The half-width b (m) of the Hertz line contact under ``load`` (N, >= 0; none below):
    b = sqrt(4 N R' / (pi w E*)) (:func:`hertz_constant`), as the kernels take it."""
    return np.sqrt(hertz_constant(rs, rb, width, modulus, poisson) * np.maximum(load, 0.0))


def blok_share(rise_journal, rise_ring):
    """The share of the sliding heat that enters the journal, Blok's partition: the split that
    gives both surfaces the same flash temperature. ``rise_*``: each body's flash rise (K) per
    unit flux (W/m^2) at its own sweep speed (:func:`flash_temperature` of flux 1), so the
    share is rise_ring / (rise_journal + rise_ring); one half where neither is heated (the
    kernels' :func:`~rotordrop.kernels.thermal.blok_share`, element by element)."""
    return _blok_vectorized(rise_journal, rise_ring)


_blok_vectorized = np.vectorize(_blok_share, otypes=[float])


@functools.partial(np.vectorize, otypes=[float])
def _unit_flash(half_width, width, speed, conductivity, diffusivity):
    return unit_flash_rise(stationary_unit_rise(half_width, width, conductivity), half_width,
                           speed, conductivity, diffusivity)


def flash_temperature(flux, half_width, width, speed, conductivity, diffusivity):
    """The flash temperature rise (K) of a surface under a uniform rectangular heat source
    (flux W/m^2, 2 b along the motion by ``width`` across) moving at ``speed`` (m/s) over a
    half-space (W/(m K), m^2/s): the kernels' rise per unit flux
    (:func:`rotordrop.kernels.thermal.unit_flash_rise`, the stationary and the high-Peclet
    limits joined as (theta_0^-2 + theta_inf^-2)^(-1/2)) times the flux, element by element;
    0 where b = 0."""
    return np.asarray(flux, dtype=float) * _unit_flash(half_width, width, speed, conductivity,
                                                       diffusivity)


@dataclass(frozen=True)
class ThermalNetwork:
    """The lumped thermal network of one touch-down bearing: three bodies of heat capacities
    ``capacities`` (J/K: the journal's surface, the inner ring, the outer ring with its
    housing) joined by conductances (W/K): journal to the rest of the shaft (taken as the
    ambient), inner to outer ring through the balls, the housing to the ambient at
    ``ambient`` (K).

    C T' = -G (T - T_a) + P with P the heat into each body (W); :meth:`step` is exact for P
    constant over the step (the matrix exponential of -C^-1 G once a step length)."""

    capacities: tuple
    g_journal: float
    g_rings: float
    g_housing: float
    ambient: float

    @property
    def G(self) -> np.ndarray:
        g = np.zeros((3, 3))
        g[0, 0] = self.g_journal
        g[1, 1] = g[2, 2] = self.g_rings
        g[1, 2] = g[2, 1] = -self.g_rings
        g[2, 2] += self.g_housing
        return g

    def propagators(self, h: float):
        """For a step of ``h`` (s), A = -C^-1 G: E = exp(A h), S = int_0^h exp(A s) ds and
        S2 = int_0^h (h - s) exp(A s) ds, from one block exponential (Van Loan); kept for
        the step lengths met before (the growth loop asks for the same few every block)."""
        return _propagators(self, float(h))

    def _propagators(self, h: float):
        a = -np.diag(1.0 / np.asarray(self.capacities)) @ self.G
        block = np.zeros((9, 9))
        block[:3, :3] = a * h
        block[:3, 3:6] = np.eye(3) * h
        block[3:6, 6:] = np.eye(3) * h
        e = scipy.linalg.expm(block)
        return e[:3, :3], e[:3, 3:6], e[:3, 6:]

    def run(self, heat: np.ndarray, h: float, start=None) -> dict:
        """Temperatures (K) at every step end for the heat (J) put into each body over each
        step of ``h`` s (``heat`` shape (steps, 3)), from ``start`` (default the ambient): the
        temperatures (steps + 1, 3), and the heat (J) that left to the ambient, integrated
        on its own (int (T - T_a) dt over each step, exactly) for the network's balance.

        The recurrence x_{k+1} = E x_k + S f_k (x the rise above the ambient, f the heat
        rate over the capacities) runs in :func:`rotordrop.kernels.thermal.network_steps`."""
        heat = np.ascontiguousarray(heat, dtype=float).reshape(-1, 3)
        e, s, s2 = self.propagators(h)
        rise = np.empty((len(heat) + 1, 3))
        rise[0] = (np.full(3, self.ambient) if start is None else np.asarray(start)) \
            - self.ambient
        scale = 1.0 / (np.asarray(self.capacities) * h)
        network_steps(e, s, heat, scale, rise)
        to_ambient = np.array([self.g_journal, 0.0, self.g_housing])
        lost = float(to_ambient @ (s @ rise[:-1].sum(axis=0) + s2 @ (scale * heat.sum(axis=0))))
        rise += self.ambient
        return {"temperatures": rise, "lost_J": lost}


@functools.lru_cache(maxsize=64)
def _propagators(net: ThermalNetwork, h: float):
    return net._propagators(h)


def grown_geometry(rs: float, rb: float, n0: float, stiffness: float, alpha: float,
                   rise_journal, rise_inner, rise_outer, rm: float):
    """The clearance (m) and the preload (N) that the temperature rises (K) above assembly
    give: the journal grows by alpha Rs dT_j, the ring's bore by alpha Rb dT_i, so the
    clearance is (Rb - Rs) + alpha (Rb dT_i - Rs dT_j); the inner ring grows against the
    outer by alpha Rm (dT_i - dT_o), pressed through the balls' stiffness Kb: the preload is
    N0 + Kb max(0, alpha Rm (dT_i - dT_o))."""
    clearance = (rb - rs) + alpha * (rb * np.asarray(rise_inner) - rs * np.asarray(rise_journal))
    squeeze = alpha * rm * (np.asarray(rise_inner) - np.asarray(rise_outer))
    return clearance, n0 + stiffness * np.maximum(0.0, squeeze)


def l10_fraction(revolutions, load, rating: float) -> float:
    """Miner's sum over a drop: sum of each interval's inner-ring revolutions over L10 at its
    load, L10 = (C / P)^3 10^6 revolutions (ISO 281, ball bearing), P the radial load (N)."""
    load = np.maximum(np.asarray(load, dtype=float), 0.0)
    return float(np.sum(np.abs(revolutions) * (load / rating) ** 3) / 1e6)


# --- one run's heat and life ---------------------------------------------------------------------
HEAT_KEYS = ("friction_heat_J", "max_flash_temperature_K", "max_flash_temperature_time_s",
             "max_journal_temperature_K", "max_ring_temperature_K", "min_clearance_m",
             "max_preload_N", "l10_fraction", "drops_to_l10", "static_safety", "heat_balance")


def network_of(p) -> ThermalNetwork:
    """The thermal network of a touch-down bearing of parameters ``p``: the journal's sleeve
    (rho c 2 pi Rs w depth), the inner ring (Mb c), the outer ring with its housing (Mh c)."""
    sleeve = p.rho_steel * p.c_steel * 2 * math.pi * p.Rs * p.bearing_width * p.sleeve_depth
    return ThermalNetwork((sleeve, p.Mb * p.c_steel, p.Mh * p.c_steel), p.G_journal, p.G_rings,
                          p.G_housing, p.T_ambient)


@dataclass(frozen=True)
class StationSeries:
    """Where one touch-down bearing's series are in a run's rows, for
    :func:`rotordrop.kernels.thermal.station_rows`: ``records`` (rows, width) holds N (N),
    F_mu (N), the slip (m/s), the journal's spin W (rad/s), the ring's psi_b (rad) and psi_b'
    (rad/s) and the cumulative heat (J) of the sliding friction, the rolling friction and the
    ring's rotational damping at ``columns`` (in that order, :data:`SERIES`); ``motion``
    (rows, m) the journal's X, Y (m) and X', Y' (m/s) at ``motion_columns``, for its whirl
    rate. Both arrays C-ordered (a block of rows of a run's records is)."""

    records: np.ndarray
    columns: tuple
    motion: np.ndarray
    motion_columns: tuple

    def __len__(self) -> int:
        return len(self.records)

    def column(self, name: str) -> np.ndarray:
        """One of :data:`SERIES` over the rows."""
        return self.records[:, self.columns[SERIES.index(name)]]


SERIES = tuple(slot.name for slot in HEAT_SERIES)


def heat_constants(p) -> np.ndarray:
    """The constants of :func:`rotordrop.kernels.thermal.station_rows` for a touch-down
    bearing of parameters ``p``, shape (NHC,)."""
    c = np.empty(NHC)
    c[HC_RS], c[HC_RB], c[HC_WIDTH] = p.Rs, p.Rb, p.bearing_width
    c[HC_HERTZ] = hertz_constant(p.Rs, p.Rb, p.bearing_width, p.E_contact, p.nu_contact)
    c[HC_K] = p.k_thermal
    c[HC_KAPPA] = p.k_thermal / (p.rho_steel * p.c_steel)
    c[HC_SHARE] = p.journal_heat_share if p.heat_partition == "fixed" else -1.0
    c[HC_RATING] = p.bearing_C
    return c


def contact_heat(p, series: StationSeries) -> tuple:
    """The heat (J, shape (rows - 1, 3)) into (journal, inner ring, outer ring) over each
    interval between ``series``' rows, the flash rise (K, shape (rows, 2)) of the journal's and
    the ring's surface above its bulk at each row, and Miner's sum of L10 over the rows: one
    pass of :func:`rotordrop.kernels.thermal.station_rows`, the row-by-row form of what every
    step folds (the tests hold it to the kernels' flash rises composed row by row and to
    :func:`l10_fraction`)."""
    rows = len(series)
    heat = np.empty((max(rows - 1, 0), 3))
    flash_rise = np.empty((rows, 2))
    fraction = station_rows(np.ascontiguousarray(series.records, dtype=float),
                            np.asarray(series.columns, dtype=np.int64),
                            np.ascontiguousarray(series.motion, dtype=float),
                            np.asarray(series.motion_columns, dtype=np.int64),
                            heat_constants(p), heat, flash_rise)
    return heat, flash_rise, fraction


def network_run(net: ThermalNetwork, t, heat, start=None) -> tuple:
    """The temperatures (K, shape (rows, 3)) at the rows at times ``t`` from ``start`` (default
    the ambient) and the heat (J) lost to the ambient, for ``heat`` (J, (rows - 1, 3)) put in
    at a constant rate over each interval: one :meth:`ThermalNetwork.run` on a uniform grid,
    interval by interval where the grid is not (a run's last row, between two of the grid)."""
    t = np.asarray(t, dtype=float)
    first = np.full(3, net.ambient) if start is None else np.asarray(start, dtype=float)
    temperatures = np.empty((len(t), 3))
    temperatures[0] = first
    lost = 0.0
    if len(t) < 2:
        return temperatures, lost
    steps = np.diff(t)
    h = float(np.median(steps))
    uniform = np.abs(steps - h) <= 1e-6 * h
    end = len(steps) if uniform.all() else int(np.argmin(uniform))
    if end == len(steps):
        out = net.run(heat, h, start=first)
        return out["temperatures"], out["lost_J"]
    if end:
        out = net.run(heat[:end], h, start=first)
        temperatures[:end + 1], lost = out["temperatures"], out["lost_J"]
    for k in range(end, len(steps)):
        out = net.run(heat[k:k + 1], float(steps[k]), start=temperatures[k])
        temperatures[k + 1] = out["temperatures"][-1]
        lost += out["lost_J"]
    return temperatures, lost


class GrowthLoop:
    """``thermal = on``: the temperatures of each touch-down bearing advanced with the
    mechanics, and the clearance and preload they give, for the caller to feed back.

    The thermal network's time constants are seconds, the contact's microseconds: the
    mechanics runs a block (at most 1 ms) with the geometry held, the network then takes the
    block's recorded heat exactly (:func:`network_run`, the same rows and arithmetic as the
    run's heat and life afterwards), and the geometry for the next block follows from the
    temperatures at its end (docs/model.md, D20)."""

    def __init__(self, params: dict):
        self.params = dict(params)
        self.networks = {name: network_of(p) for name, p in self.params.items()}
        self.temperatures = {name: np.full(3, p.T_ambient) for name, p in self.params.items()}
        self.row = 0       # the last row folded in

    def advance(self, t, series: dict) -> dict:
        """Fold in the rows from :attr:`row` (``t`` and each station's :class:`StationSeries`
        over them, the first being the row last folded in); the clearance (m) and preload (N)
        of each station at the last row, by station name."""
        out = {}
        for name, p in self.params.items():
            heat = contact_heat(p, series[name])[0]
            temperatures, _ = network_run(self.networks[name], t, heat,
                                          start=self.temperatures[name])
            self.temperatures[name] = temperatures[-1]
            rise = temperatures[-1] - p.T_ambient
            clearance, preload = grown_geometry(p.Rs, p.Rb, *bushing.preload(p),
                                                p.alpha_thermal, rise[0], rise[1], rise[2],
                                                p.Rm)
            out[name] = (float(clearance), float(preload))
        self.row += len(t) - 1
        return out


@dataclass(frozen=True)
class Folded:
    """What every integration step of a run folded into one touch-down bearing's accumulators
    (:func:`rotordrop.kernels.thermal.fold_heat`): its per-window rows ``windows`` (shape
    (n_windows, NWIN): the largest flash rises and their times, the heat by body), the windows'
    length ``window_s`` (s), the run's end ``t_end`` (s) and the totals integrated with the
    motion at the end (``miner``: the ring's revolutions times (P / C)^3; ``sliding``,
    ``rolling``, ``ring_rotation``: the friction heat, J), None where they are not known (a
    result loaded from a file)."""

    windows: np.ndarray
    window_s: float
    t_end: float
    totals: dict | None = None

    def grid(self) -> np.ndarray:
        """The windows' ends from 0 to ``t_end`` (s), the last window cut at the run's end."""
        count = max(1, math.ceil(self.t_end / self.window_s - 1e-9))
        return np.minimum(np.arange(count + 1) * self.window_s, self.t_end)

    def heat(self) -> np.ndarray:
        """The heat (J) into (journal, inner ring, outer ring) over each window of
        :meth:`grid`: the sliding heat by the journal's share at each step, half the rolling
        and ring-rotation heat to each ring."""
        w = self.windows[:len(self.grid()) - 1]
        journal = w[:, K.WIN_HEAT_JOURNAL]
        between = w[:, K.WIN_HEAT_BETWEEN]
        return np.column_stack([journal, w[:, K.WIN_HEAT_SLIDING] - journal + between,
                                between])


def _peak_flash(folded: Folded, grid, temperatures) -> tuple[float, float]:
    """The largest flash temperature (K) and its time (s) over every step: in each window the
    largest rise of the journal's and of the ring's surface over its bulk at that time (the
    network's temperature interpolated between the windows' ends), or the hotter bulk."""
    w = folded.windows[:len(grid) - 1]
    best, at = -np.inf, 0.0
    for body, (rise, when) in enumerate(((K.WIN_FLASH_J, K.WIN_TFLASH_J),
                                         (K.WIN_FLASH_B, K.WIN_TFLASH_B))):
        hot = w[:, rise] > 0
        if hot.any():
            flash = np.interp(w[hot, when], grid, temperatures[:, body]) + w[hot, rise]
            k = int(np.argmax(flash))
            if flash[k] > best:
                best, at = float(flash[k]), float(w[hot, when][k])
        k = int(np.argmax(temperatures[:, body]))
        if temperatures[k, body] > best:
            best, at = float(temperatures[k, body]), float(grid[k])
    return best, at


def static_equivalent_load(radial: float, axial: float = 0.0) -> float:
    """The static equivalent load P0 (N) of the run's largest radial load ``radial`` (N) and
    largest face force ``axial`` (N): the radial load alone on a bearing without faces, and
    ISO 76's Fr + 0.52 Fa for the angular-contact pair of a face station (docs/model.md,
    D22), the two maxima taken together (a bound: they need not coincide)."""
    return radial + PAIR_Y0 * axial


def station_heat(p, t, series: StationSeries, static_load: float,
                 folded: Folded | None = None) -> dict:
    """The heat and life of one touch-down bearing over a run. ``static_load``: the run's
    largest static equivalent load P0 (N, :func:`static_equivalent_load`), for the static
    safety C0 / P0. Temperatures in K.

    With ``folded`` (:class:`Folded`, what every step folded in), the network takes each
    window's heat and the flash temperature and Miner's sum are those of every step; the rows
    (``series`` at times ``t``, :class:`StationSeries`) give only the series at the rows
    (temperatures interpolated between the windows' ends, the flash at each row). Without
    it (the scipy reference path keeps no windows), everything comes from the rows."""
    t = np.asarray(t, dtype=float)
    heat, flash_rise, fraction = contact_heat(p, series)
    net = network_of(p)
    if folded is None:
        temperatures, lost = network_run(net, t, heat)
        grid_t, grid_temperatures, heat_in = t, temperatures, float(heat.sum())
    else:
        grid_t = folded.grid()
        window_heat = folded.heat()
        grid_temperatures, lost = network_run(net, grid_t, window_heat)
        temperatures = np.column_stack([np.interp(t, grid_t, grid_temperatures[:, i])
                                        for i in range(3)]) if len(t) else np.empty((0, 3))
        heat_in = float(window_heat.sum())
        if folded.totals is not None:
            fraction = folded.totals["miner"] / 1e6
    rise = temperatures - p.T_ambient
    grid_rise = grid_temperatures - p.T_ambient
    clearance, preload = grown_geometry(p.Rs, p.Rb, *bushing.preload(p), p.alpha_thermal,
                                        rise[:, 0], rise[:, 1], rise[:, 2], p.Rm)
    grid_clearance, grid_preload = grown_geometry(
        p.Rs, p.Rb, *bushing.preload(p), p.alpha_thermal, grid_rise[:, 0], grid_rise[:, 1],
        grid_rise[:, 2], p.Rm)
    # off contact the flash rises are zero: the hotter bulk of journal and ring
    flash = np.maximum(temperatures[:, 0] + flash_rise[:, 0],
                       temperatures[:, 1] + flash_rise[:, 1])
    if folded is None:
        k_flash = int(np.argmax(flash))
        peak, peak_t = float(flash[k_flash]), float(t[k_flash])
    else:
        peak, peak_t = _peak_flash(folded, grid_t, grid_temperatures)
    stored = float(np.asarray(net.capacities) @ grid_rise[-1])
    if folded is not None and folded.totals is not None:
        friction = {key: folded.totals[key] for key in ("sliding", "rolling", "ring_rotation")}
    else:
        friction = {"sliding": float(series.column("E_sliding_friction")[-1]),
                    "rolling": float(series.column("E_rolling_friction")[-1]),
                    "ring_rotation": float(series.column("E_ring_rotation_damping")[-1])}
    return {
        "friction_heat_J": friction,
        "max_flash_temperature_K": peak,
        "max_flash_temperature_time_s": peak_t,
        "max_journal_temperature_K": float(grid_temperatures[:, 0].max()),
        "max_ring_temperature_K": float(grid_temperatures[:, 1].max()),
        "min_clearance_m": float(np.min(grid_clearance)),
        "max_preload_N": float(np.max(grid_preload)),
        "l10_fraction": fraction,
        "drops_to_l10": (1.0 / fraction) if fraction > 0 else None,
        "static_safety": (p.bearing_C0 / static_load) if static_load > 0 else None,
        "heat_balance": {"into_network_J": heat_in, "stored_J": stored, "lost_J": lost,
                         "residual_J": heat_in - stored - lost},
        "series": {"temperatures_K": temperatures, "flash_K": flash, "clearance_m": clearance,
                   "preload_N": preload},
    }
