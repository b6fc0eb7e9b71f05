"""The heat and life physics against closed forms and an independent computation
(rotordrop.thermal; docs/model.md, "Heat and life")."""

import math

import numpy as np
import pytest
from rotordrop.checks.heat_checks import moving_rectangle_max
from rotordrop.thermal import (ThermalNetwork, blok_share, flash_temperature, grown_geometry,
                               hertz_half_width, l10_fraction, moving_band,
                               stationary_rectangle)

STEEL_K = 46.0               # W/(m K)
STEEL_KAPPA = 46.0 / 3.6e6   # m^2/s


def test_hertz_half_width_is_its_formula_and_grows_as_the_root_of_the_load():
    b = hertz_half_width(1000.0, 0.0148, 0.015, 0.013, 2.08e11, 0.3)
    r_eff = 0.0148 * 0.015 / 0.0002
    e_star = 2.08e11 / (2 * (1 - 0.09))
    assert b == pytest.approx(math.sqrt(4 * 1000.0 * r_eff / (math.pi * 0.013 * e_star)),
                              rel=1e-14)
    assert hertz_half_width(4000.0, 0.0148, 0.015, 0.013, 2.08e11, 0.3) == pytest.approx(2 * b)
    assert hertz_half_width(-5.0, 0.0148, 0.015, 0.013, 2.08e11, 0.3) == 0.0


def test_blok_s_partition_gives_equal_flash_temperatures():
    q, b, w = 1e8, 5e-4, 0.013
    for vj, vb in ((14.8, 3.0), (14.8, 0.0), (0.01, 0.002)):
        rise = [flash_temperature(1.0, b, w, v, STEEL_K, STEEL_KAPPA) for v in (vj, vb)]
        share = float(blok_share(*rise))
        tj = flash_temperature(share * q, b, w, vj, STEEL_K, STEEL_KAPPA)
        tb = flash_temperature((1 - share) * q, b, w, vb, STEEL_K, STEEL_KAPPA)
        assert tj == pytest.approx(tb, rel=1e-12)
        assert 0.0 < share < 1.0
    # the high-Peclet limit: sqrt(V_j) / (sqrt(V_j) + sqrt(V_b))
    vj, vb = 14.8, 3.0
    rise = [moving_band(1.0, b, v, STEEL_K, STEEL_KAPPA) for v in (vj, vb)]
    assert float(blok_share(*rise)) == pytest.approx(
        math.sqrt(vj) / (math.sqrt(vj) + math.sqrt(vb)), rel=1e-12)
    assert float(blok_share(0.0, 0.0)) == 0.5


def test_the_flash_temperature_s_limits_are_the_exact_solutions():
    q, b, w = 2e7, 1e-3, 0.013
    # stationary: the rectangle's centre, exact; at Pe = 1e-4 the blend is within 0.1 %
    exact0 = moving_rectangle_max(q, b, w, 0.0, STEEL_K, STEEL_KAPPA)
    assert stationary_rectangle(q, b, w, STEEL_K) == pytest.approx(exact0, rel=1e-5)
    slow = 1e-4 * 2 * STEEL_KAPPA / b
    assert flash_temperature(q, b, w, slow, STEEL_K, STEEL_KAPPA) == pytest.approx(
        exact0, rel=1e-3)
    # a square at rest: 1.1222 q l / k (the classical value, l the half side)
    assert stationary_rectangle(q, b, 2 * b, STEEL_K) == pytest.approx(
        4 * math.log(1 + math.sqrt(2)) / math.pi * q * b / STEEL_K, rel=1e-12)
    # fast: the one-dimensional limit; at Pe = 1000 the blend and the integral within 3 %
    fast = 1000 * 2 * STEEL_KAPPA / b
    exact_fast = moving_rectangle_max(q, b, w, fast, STEEL_K, STEEL_KAPPA)
    assert flash_temperature(q, b, w, fast, STEEL_K, STEEL_KAPPA) == pytest.approx(
        exact_fast, rel=3e-2)


@pytest.mark.parametrize("peclet", [0.1, 1.0, 3.0, 30.0])
def test_between_the_limits_the_blend_is_within_5_percent_of_the_moving_source(peclet):
    """Measured: -0.9, +1.9, +2.1 and +0.8 % for a bearing's contact (w / b = 13)."""
    q, b, w = 2e7, 1e-3, 0.013
    v = peclet * 2 * STEEL_KAPPA / b
    exact = moving_rectangle_max(q, b, w, v, STEEL_K, STEEL_KAPPA)
    assert flash_temperature(q, b, w, v, STEEL_K, STEEL_KAPPA) == pytest.approx(exact,
                                                                               rel=0.05)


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


def test_unit_rises_scale_to_the_flash_temperature_of_any_flux():
    """The flash rise is proportional to the flux (both limits and their blend are): the
    unit-flux rises that give Blok's share also give the flash temperatures, and are zero
    off contact."""
    from rotordrop.params import Params
    from rotordrop.thermal import unit_rises
    p = Params()
    kappa = p.k_thermal / (p.rho_steel * p.c_steel)
    rng = np.random.default_rng(7)
    b = np.where(rng.random(200) < 0.3, 0.0, rng.uniform(1e-6, 1e-3, 200))
    vj, vb = rng.uniform(0.0, 30.0, 200), rng.uniform(0.0, 5.0, 200)
    flux = rng.uniform(0.0, 1e9, 200)
    rj, rb = unit_rises(p, b, vj, vb)
    for rise, speed in ((rj, vj), (rb, vb)):
        direct = flash_temperature(flux, b, p.bearing_width, speed, p.k_thermal, kappa)
        assert np.allclose(flux * rise, direct, rtol=1e-12, atol=0.0)
        assert np.all(rise[b == 0] == 0.0) and np.all(rise[b > 0] > 0.0)


@pytest.mark.parametrize("partition", ["blok", "fixed"])
def test_the_row_kernel_is_the_array_functions_composed(partition):
    """contact_heat (one compiled pass over the rows) against the array functions it is the
    row-by-row form of: the whirl rate, the Hertz half-width, the unit flash rises, the
    journal's share, the heat into each body, the flash rises and Miner's sum, on rows with
    and without contact, at the centre and off it, with a fixed share and Blok's."""
    from rotordrop.forms import whirl_rate
    from rotordrop.params import Params
    from rotordrop.thermal import (SERIES, StationSeries, body_heat, contact_heat,
                                   journal_share, unit_rises)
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
    # the columns in another order than SERIES, amid others, as in a run's records
    order = rng.permutation(len(SERIES) + 3)
    records = rng.normal(size=(rows, len(SERIES) + 3))
    for k, key in enumerate(SERIES):
        records[:, order[k]] = data[key]
    series = StationSeries(records, tuple(int(order[k]) for k in range(len(SERIES))),
                           motion[:, ::-1].copy(), (3, 2, 1, 0))
    heat, flash_rise, miner = contact_heat(p, series)

    whirl = whirl_rate(*motion.T)
    b = hertz_half_width(data["N"], p.Rs, p.Rb, p.bearing_width, p.E_contact, p.nu_contact)
    rises = unit_rises(p, b, p.Rs * np.abs(data["W"] - whirl),
                       p.Rb * np.abs(data["psi_b_dot"] - whirl))
    share = journal_share(p, rises)
    expected = body_heat(*(np.diff(data[key]) for key in SERIES[6:]), share[1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        flux = np.where(b > 0, np.abs(data["F_mu"] * data["slip"]) / (2 * b * p.bearing_width),
                        0.0)
    n = np.maximum(data["N"], 0.0)
    assert np.allclose(heat, expected, rtol=1e-12, atol=1e-18)
    assert np.allclose(flash_rise[:, 0], share * flux * rises[0], rtol=1e-12, atol=0.0)
    assert np.allclose(flash_rise[:, 1], (1 - share) * flux * rises[1], rtol=1e-12, atol=0.0)
    assert np.all(flash_rise[n == 0] == 0.0) and np.all(flash_rise[n > 0] > 0.0)
    assert miner == pytest.approx(l10_fraction(np.diff(data["psi_b"]) / (2 * math.pi),
                                               0.5 * (n[1:] + n[:-1]), p.bearing_C), rel=1e-12)
