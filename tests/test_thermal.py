"""The heat and life physics against closed forms and an independent computation
(rotordrop.thermal and the kernels' rotordrop.kernels.thermal, which the integrators run;
docs/model.md, "Heat and life")."""

import math

import numpy as np
import pytest
from rotordrop import kernels as K
from rotordrop.checks.heat_checks import moving_rectangle_max
from rotordrop.kernels.thermal import stationary_unit_rise, surface_rises, unit_flash_rise
from rotordrop.thermal import ThermalNetwork, grown_geometry, l10_fraction

STEEL_K = 46.0               # W/(m K)
STEEL_KAPPA = 46.0 / 3.6e6   # m^2/s


def flash(q, b, w, v, k=STEEL_K, kappa=STEEL_KAPPA):
    """The kernels' flash rise (K) under the flux ``q`` (W/m^2) on 2 ``b`` x ``w`` (m) swept at
    ``v`` (m/s): their rise per unit flux times the flux."""
    return q * unit_flash_rise(stationary_unit_rise(b, w, k), b, v, k, kappa)


def test_the_prepared_half_width_is_hertz_s_and_grows_as_the_root_of_the_load():
    """The station row's Hertz constant (b = sqrt(hertz N), what the kernels take) against
    b = sqrt(4 N R' / (pi w E*)), 1 / R' = 1 / Rs - 1 / Rb, E* = E / (2 (1 - nu^2))."""
    from rotordrop.params import Params, prepare
    p = Params()
    hertz = prepare(p)[K.Q_HEAT_HERTZ]
    r_eff = 0.0148 * 0.015 / 0.0002
    e_star = 2.08e11 / (2 * (1 - 0.09))
    b = math.sqrt(hertz * 1000.0)
    assert b == pytest.approx(math.sqrt(4 * 1000.0 * r_eff / (math.pi * 0.013 * e_star)),
                              rel=1e-13)
    assert math.sqrt(hertz * 4000.0) == pytest.approx(2 * b, rel=1e-15)


def test_blok_s_partition_gives_equal_flash_temperatures():
    """Blok's share (``fixed`` < 0) gives both surfaces the same flash rise; in the high-Peclet
    limit the share is sqrt(V_j) / (sqrt(V_j) + sqrt(V_b)); with neither surface heated, one
    half."""
    rs, rb, w, load = 0.0148, 0.015, 0.013, 500.0
    for b, vj, vb in ((5e-4, 14.8, 3.0), (5e-4, 14.8, 0.0), (5e-4, 0.01, 0.002),
                      (2e-3, 148.0, 30.0)):
        rise_j, rise_b, share = surface_rises(load, 80.0, 5.0, vj / rs, vb / rb, 0.0, rs, rb,
                                              b * b / load, w, STEEL_K, STEEL_KAPPA, -1.0)
        assert rise_j == pytest.approx(rise_b, rel=1e-12)
        assert 0.0 < share < 1.0
    # b = 2 mm at 148 and 30 m/s: Peclet numbers of 1.2e4 and 2.4e3, where the blend is the
    # band source's within 1e-3
    assert share == pytest.approx(math.sqrt(148.0) / (math.sqrt(148.0) + math.sqrt(30.0)),
                                  rel=1e-3)
    assert surface_rises(0.0, 0.0, 5.0, 1.0, 1.0, 0.0, rs, rb, 1e-9, w, STEEL_K, STEEL_KAPPA,
                         -1.0) == (0.0, 0.0, 0.5)


def test_the_flash_temperature_s_limits_are_the_exact_solutions():
    q, b, w = 2e7, 1e-3, 0.013
    # stationary: the rectangle's centre, exact; at Pe = 1e-4 the blend is within 0.1 %
    exact0 = moving_rectangle_max(q, b, w, 0.0, STEEL_K, STEEL_KAPPA)
    assert q * stationary_unit_rise(b, w, STEEL_K) == pytest.approx(exact0, rel=1e-5)
    slow = 1e-4 * 2 * STEEL_KAPPA / b
    assert flash(q, b, w, slow) == pytest.approx(exact0, rel=1e-3)
    # a square at rest: 1.1222 q l / k (the classical value, l the half side)
    assert q * stationary_unit_rise(b, 2 * b, STEEL_K) == pytest.approx(
        4 * math.log(1 + math.sqrt(2)) / math.pi * q * b / STEEL_K, rel=1e-12)
    # fast: the one-dimensional limit; at Pe = 1000 the blend and the integral within 3 %
    fast = 1000 * 2 * STEEL_KAPPA / b
    exact_fast = moving_rectangle_max(q, b, w, fast, STEEL_K, STEEL_KAPPA)
    assert flash(q, b, w, fast) == pytest.approx(exact_fast, rel=3e-2)
    # no contact, no rise
    assert flash(q, 0.0, w, fast) == 0.0


@pytest.mark.parametrize("peclet", [0.1, 1.0, 3.0, 30.0])
def test_between_the_limits_the_blend_is_within_5_percent_of_the_moving_source(peclet):
    """Measured: -0.9, +1.9, +2.1 and +0.8 % for a bearing's contact (w / b = 13)."""
    q, b, w = 2e7, 1e-3, 0.013
    v = peclet * 2 * STEEL_KAPPA / b
    exact = moving_rectangle_max(q, b, w, v, STEEL_K, STEEL_KAPPA)
    assert flash(q, b, w, v) == pytest.approx(exact, rel=0.05)


def test_an_insulated_lump_rises_by_its_heat_over_its_capacity():
    net = ThermalNetwork((10.0, 184.0, 460.0), 0.0, 0.0, 0.0, 293.15)
    heat = np.zeros((50, 3))
    heat[:, 1] = 2.0            # 100 J into the inner ring over 50 steps
    out = net.run(heat, 0.01)
    assert out["temperatures"][-1] == pytest.approx([293.15, 293.15 + 100.0 / 184.0, 293.15],
                                                    rel=1e-12)
    assert out["lost_J"] == 0.0


def test_one_lump_relaxes_with_its_time_constant_and_the_network_balances():
    c, g = 10.0, 2.0
    net = ThermalNetwork((c, 1.0, 1.0), g, 0.0, 0.0, 300.0)
    start = np.array([350.0, 300.0, 300.0])
    out = net.run(np.zeros((40, 3)), 0.25, start=start)
    t = 0.25 * np.arange(41)
    assert out["temperatures"][:, 0] == pytest.approx(300 + 50 * np.exp(-t * g / c), rel=1e-12)
    # what left is what the lump lost
    assert out["lost_J"] == pytest.approx(c * (350.0 - out["temperatures"][-1, 0]), rel=1e-12)
    # a heated network: heat in = stored + lost
    net = ThermalNetwork((8.7, 184.0, 460.0), 2.0, 0.5, 5.0, 293.15)
    rng = np.random.default_rng(1)
    heat = rng.uniform(0, 3, (200, 3))
    out = net.run(heat, 0.05)
    stored = float(np.array(net.capacities) @ (out["temperatures"][-1] - 293.15))
    assert heat.sum() == pytest.approx(stored + out["lost_J"], rel=1e-12)


def test_heating_the_journal_closes_the_clearance_and_the_inner_ring_preloads():
    c, n0 = grown_geometry(0.0148, 0.015, 2.0, 3e6, 1.2e-5, 50.0, 0.0, 0.0, 0.02175)
    assert c == pytest.approx(0.0002 - 1.2e-5 * 0.0148 * 50.0, rel=1e-12) and n0 == 2.0
    c, n0 = grown_geometry(0.0148, 0.015, 2.0, 3e6, 1.2e-5, 0.0, 40.0, 10.0, 0.02175)
    assert c > 0.0002
    assert n0 == pytest.approx(2.0 + 3e6 * 1.2e-5 * 0.02175 * 30.0, rel=1e-12)


def test_miner_s_sum_over_a_constant_load_is_revolutions_over_l10():
    c, p = 13.8e3, 900.0
    l10 = (c / p) ** 3 * 1e6
    revolutions = np.full(1000, 2.5)
    assert l10_fraction(revolutions, np.full(1000, p), c) == pytest.approx(2500.0 / l10,
                                                                           rel=1e-12)


def test_the_flash_rises_scale_with_the_friction_power_and_vanish_off_contact():
    """The flash rise is proportional to the flux |F_mu u| / (2 b w) at a given load and
    speeds (the share does not depend on it), and zero without load."""
    rs, rb, w = 0.0148, 0.015, 0.013
    rng = np.random.default_rng(7)
    for _ in range(200):
        load = 0.0 if rng.random() < 0.3 else rng.uniform(1.0, 3000.0)
        f_mu, slip = rng.uniform(-300.0, 300.0), rng.uniform(-20.0, 20.0)
        w_j, w_b, whirl = rng.uniform(-1000.0, 1000.0, 3)
        args = (w_j, w_b, whirl, rs, rb, 2.5e-10, w, STEEL_K, STEEL_KAPPA, -1.0)
        one = surface_rises(load, f_mu, slip, *args)
        three = surface_rises(load, 3.0 * f_mu, slip, *args)
        assert three[2] == one[2]
        assert three[0] == pytest.approx(3.0 * one[0], rel=1e-14)
        assert three[1] == pytest.approx(3.0 * one[1], rel=1e-14)
        if load == 0.0:
            assert one == (0.0, 0.0, 0.5)


@pytest.mark.parametrize("partition", ["blok", "fixed"])
def test_the_row_kernel_books_each_interval_s_heat_and_life(partition):
    """contact_heat (one compiled pass over the rows) against the same physics composed row
    by row here: the whirl rate (X Y' - Y X') / (X^2 + Y^2), the kernels' flash rises and share
    at each row (:func:`surface_rises`), the sliding heat of each interval split by the share
    at its end, the rolling and ring-rotation heat half to each ring, and Miner's sum at each
    interval's mean load; on rows with and without contact, at the centre and off it, with a
    fixed share and Blok's, the columns in another order amid others."""
    from rotordrop.params import Params
    from rotordrop.thermal import SERIES, StationSeries, contact_heat
    p = Params(heat_partition=partition, journal_heat_share=0.3)
    rng = np.random.default_rng(11)
    rows = 300
    data = {"N": np.where(rng.random(rows) < 0.3, rng.uniform(-50.0, 0.0, rows),
                          rng.uniform(0.0, 3000.0, rows)),
            "F_mu": rng.uniform(-300.0, 300.0, rows), "slip": rng.uniform(-20.0, 20.0, rows),
            "W": rng.uniform(-1000.0, 1000.0, rows), "psi_b": np.cumsum(rng.uniform(0, 0.1, rows)),
            "psi_b_dot": rng.uniform(-500.0, 500.0, rows)}
    for key in SERIES[6:]:
        data[key] = np.cumsum(rng.uniform(0.0, 1e-3, rows))
    motion = rng.uniform(-2e-4, 2e-4, (rows, 4))
    motion[::17, :2] = 0.0            # at the centre: no whirl rate
    order = rng.permutation(len(SERIES) + 3)
    records = rng.normal(size=(rows, len(SERIES) + 3))
    for k, key in enumerate(SERIES):
        records[:, order[k]] = data[key]
    series = StationSeries(records, tuple(int(order[k]) for k in range(len(SERIES))),
                           motion[:, ::-1].copy(), (3, 2, 1, 0))
    heat, flash_rise, miner = contact_heat(p, series)

    x, y, vx, vy = motion.T
    rho2 = x * x + y * y
    whirl = np.where(rho2 > 0, (x * vy - y * vx) / np.where(rho2 > 0, rho2, 1.0), 0.0)
    e_star = p.E_contact / (2 * (1 - p.nu_contact ** 2))
    hertz = 4 * p.Rs * p.Rb / (p.Rb - p.Rs) / (math.pi * p.bearing_width * e_star)
    n = np.maximum(data["N"], 0.0)
    fixed = p.journal_heat_share if partition == "fixed" else -1.0
    expected = np.array([surface_rises(n[i], data["F_mu"][i], data["slip"][i], data["W"][i],
                                       data["psi_b_dot"][i], whirl[i], p.Rs, p.Rb, hertz,
                                       p.bearing_width, p.k_thermal,
                                       p.k_thermal / (p.rho_steel * p.c_steel), fixed)
                         for i in range(rows)])
    share = expected[1:, 2]
    sliding, rolling, ring = (np.diff(data[key]) for key in SERIES[6:])
    between = 0.5 * (rolling + ring)
    assert np.allclose(heat, np.column_stack([share * sliding, (1 - share) * sliding + between,
                                              between]), rtol=1e-12, atol=1e-18)
    assert np.allclose(flash_rise, expected[:, :2], rtol=1e-12, atol=0.0)
    assert np.all(flash_rise[n == 0] == 0.0) and np.all(flash_rise[n > 0] > 0.0)
    if partition == "fixed":
        assert np.all(share == 0.3)
    assert miner == pytest.approx(l10_fraction(np.diff(data["psi_b"]) / (2 * math.pi),
                                               0.5 * (n[1:] + n[:-1]), p.bearing_C), rel=1e-12)
