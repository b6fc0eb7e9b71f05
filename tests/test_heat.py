"""A drop's heat and life (docs/model.md, "Heat and life"): the heat that enters the thermal
network is the friction that the energy audit books, the growth's feedback is exact when the
growth is nil and conserves energy when it is not, and a coast-down ends at its stop speed."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from rotordrop import Params, simulate
from rotordrop.thermal import HEAT_KEYS

HEATING = ("sliding_friction_J", "rolling_friction_J", "ring_rotation_damping_J")


def _booked(result, prefix="tdb.A."):
    dissipated = result.metrics["energy"]["dissipated_J"]
    return sum(dissipated[prefix + key] for key in HEATING)


@pytest.fixture(scope="module")
def whirl_drop():
    return simulate(control="none", duration=0.15, dt=1e-6, record_every=10, rrd=False,
                    solver="adaptive")


def test_the_heat_into_the_network_is_the_friction_the_audit_books(whirl_drop):
    m = whirl_drop.metrics
    balance = m["heat_balance"]
    booked = _booked(whirl_drop)
    assert booked > 10.0                   # the drop heats: tens of joules in 0.15 s
    assert balance["into_network_J"] == pytest.approx(booked, rel=1e-9)
    # the network's own balance: what went in is stored or lost to the ambient
    assert abs(balance["residual_J"]) <= 1e-9 * balance["into_network_J"]
    heat = m["friction_heat_J"]
    assert heat["sliding"] + heat["rolling"] + heat["ring_rotation"] == pytest.approx(booked,
                                                                                   rel=1e-12)


def test_the_summary_s_heat_and_life_are_physical(whirl_drop):
    m = whirl_drop.metrics
    p = whirl_drop.params
    for key in HEAT_KEYS:
        assert key in m, key
    assert m["max_flash_temperature_K"] > m["max_journal_temperature_K"] > p.T_ambient
    assert m["max_ring_temperature_K"] > p.T_ambient
    assert 0.0 <= m["max_flash_temperature_time_s"] <= whirl_drop.duration
    # the journal heats more than the ring's bore grows: the clearance closes a little
    assert m["min_clearance_m"] < p.clearance
    assert m["static_safety"] == pytest.approx(p.bearing_C0 / m["max_radial_force_N"])
    assert m["drops_to_l10"] == pytest.approx(1.0 / m["l10_fraction"])


def test_each_station_of_a_two_plane_rotor_books_its_own_heat():
    r = simulate(rotor="flywheel", control="none", duration=0.05, dt=1e-6, record_every=10,
                 rrd=False, solver="adaptive")
    for name, station in r.metrics["stations"].items():
        booked = _booked(r, f"tdb.{name}.")
        assert station["heat_balance"]["into_network_J"] == pytest.approx(booked, rel=1e-9)
        assert station["max_journal_temperature_K"] >= r.params.T_ambient
    worst = r.metrics["worst_station"]
    assert r.metrics["l10_fraction"] == r.metrics["stations"][worst]["l10_fraction"]


def test_thermal_on_with_no_expansion_is_the_run_without_feedback():
    kwargs = dict(control="whirl", force=10.0, duration=0.03, dt=1e-6, record_every=10,
                  rrd=False)
    off = simulate(params=Params(alpha_thermal=0.0), **kwargs)
    on = simulate(params=Params(alpha_thermal=0.0, thermal="on"), **kwargs)
    assert np.array_equal(off.records, on.records)
    assert on.metrics["energy"]["external_work_J"]["thermal_growth_J"] == 0.0


def test_growth_fed_back_conserves_energy_and_changes_the_contact():
    # an expansion coefficient 40 times steel's makes the growth matter within 0.1 s (the
    # clearance closes by about a fifth)
    kwargs = dict(control="none", duration=0.1, dt=1e-6, record_every=10, rrd=False,
                  solver="adaptive")
    off = simulate(params=Params(alpha_thermal=5e-4), **kwargs)
    on = simulate(params=Params(alpha_thermal=5e-4, thermal="on"), **kwargs)
    energy = on.metrics["energy"]
    assert abs(energy["relative_residual"]) < 1e-6
    assert energy["external_work_J"]["thermal_growth_J"] != 0.0
    assert on.metrics["min_clearance_m"] < 0.9 * on.params.clearance
    assert on.metrics["max_radial_force_N"] != off.metrics["max_radial_force_N"]
    assert not any("blocks" in w for w in on.metrics["warnings"])


def test_fast_growth_shortens_the_blocks_and_still_conserves_energy():
    # 170 times steel's expansion: the clearance closes by 150 um in 0.1 s
    r = simulate(params=Params(alpha_thermal=2e-3, thermal="on"), control="none", duration=0.05,
                 dt=1e-6, record_every=10, rrd=False, solver="adaptive")
    assert r.metrics["shortest_growth_block_s"] < 1e-3
    assert abs(r.metrics["energy"]["relative_residual"]) < 1e-6


def test_until_stop_ends_at_the_stop_speed():
    p = Params(omega0=60.0)
    r = simulate(params=p, control="none", duration=2.0, dt=1e-6, record_every=100,
                 rrd=False, solver="adaptive", until_stop=True, stop_speed=50.0)
    m = r.metrics
    assert m["until_stop"] and m["stop_speed_rad_s"] == 50.0
    assert m["stopped_at_s"] is not None and m["stopped_at_s"] < 2.0
    assert abs(m["final_spin_rad_s"]) < 50.0
    # checked every 10 ms: the spin one check earlier was still above the stop speed
    t = r.time
    earlier = r["psi_d_dot"][t <= m["stopped_at_s"] - 0.0105]
    assert earlier.size and abs(earlier[-1]) >= 50.0


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_the_command_prints_and_writes_the_heat_keys(tmp_path):
    out = tmp_path / "run.json"
    proc = _cli("simulate", "--control", "none", "--duration", "0.02", "--solver", "adaptive",
                "--json", str(out), "--no-rrd", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert set(data["friction_heat_J"]) >= {"sliding", "rolling"}
    for key in ("max_flash_temperature_K", "max_journal_temperature_K", "max_ring_temperature_K",
                "min_clearance_m", "max_preload_N", "l10_fraction", "drops_to_l10",
                "static_safety"):
        assert key in data and key in data["stations"]["A"], key
    assert "flash temperature" in proc.stdout and "static safety" in proc.stdout


@pytest.mark.parametrize("args, words", [
    (("--until-stop", "--stop-speed", "0"), "--stop-speed 0.0"),
    (("--set", "thermal=warm"), "thermal"),
    (("--set", "journal_heat_share=1.5"), "journal_heat_share=1.5"),
])
def test_bad_heat_input_is_one_line(tmp_path, args, words):
    proc = _cli("simulate", "--duration", "0.001", "--no-rrd", *args, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


# --- every step, not the rows (issue: the flash temperature and Miner's sum moved with
# --record-every) ---------------------------------------------------------------------------
HEAT_FIGURES = ("max_flash_temperature_K", "l10_fraction", "max_journal_temperature_K",
                "max_ring_temperature_K")


@pytest.mark.parametrize("solver", ["rk4", "adaptive"])
def test_the_heat_and_life_do_not_move_with_the_recording(solver):
    """The same drop recorded every 1, 10, 100 and 1000 steps: the flash temperature within
    0.5 K, Miner's sum within 0.5 %, the bulk temperatures within 0.05 K, the heat identical
    (the trajectory does not depend on the recording, and every figure is folded per step)."""
    runs = [simulate(control="velocity", force=40.0, duration=0.1, dt=1e-6, record_every=k,
                     rrd=False, solver=solver).metrics for k in (1, 10, 100, 1000)]
    first = runs[0]
    assert first["max_flash_temperature_K"] > first["max_journal_temperature_K"] + 50.0
    for m in runs[1:]:
        assert m["friction_heat_J"] == first["friction_heat_J"]
        assert abs(m["max_flash_temperature_K"] - first["max_flash_temperature_K"]) <= 0.5
        assert m["l10_fraction"] == pytest.approx(first["l10_fraction"], rel=5e-3)
        for key in ("max_journal_temperature_K", "max_ring_temperature_K"):
            assert abs(m[key] - first[key]) <= 0.05
        assert m["heat_recording_dependent"] == []


def test_a_two_station_rotor_s_heat_does_not_move_with_the_recording():
    runs = [simulate(rotor="flywheel", control="velocity", force=40.0, duration=0.05,
                     dt=1e-6, record_every=k, rrd=False).metrics for k in (1, 1000)]
    for name in runs[0]["stations"]:
        a, b = (m["stations"][name] for m in runs)
        assert abs(a["max_flash_temperature_K"] - b["max_flash_temperature_K"]) <= 0.5
        assert a["l10_fraction"] == pytest.approx(b["l10_fraction"], rel=5e-3)


def test_the_step_wise_flash_rise_is_the_moving_source_s():
    """The kernel's per-step flash rise (:func:`rotordrop.kernels.thermal.flash_rises`) of a
    steady sliding contact, all the heat into the journal, within 5 % of the moving
    rectangular source integrated exactly, for Hertz's half-width of the load
    b = sqrt(4 N R' / (pi w E*)) and the flux of the friction power over 2 b w."""
    from rotordrop.checks.heat_checks import moving_rectangle_max
    from rotordrop.kernels.thermal import flash_rises
    from rotordrop.params import prepare
    p = Params(heat_partition="fixed", journal_heat_share=1.0)
    q = prepare(p)
    load = 800.0
    e_star = p.E_contact / (2 * (1 - p.nu_contact ** 2))
    b = math.sqrt(4 * load * p.Rs * p.Rb / (p.Rb - p.Rs) / (math.pi * p.bearing_width * e_star))
    kappa = p.k_thermal / (p.rho_steel * p.c_steel)
    for speed in (0.05, 1.0, 20.0):                       # m/s at the journal's surface
        f_mu, slip = 0.1 * load, 3.0                      # 240 W of sliding
        flux = f_mu * slip / (2 * b * p.bearing_width)
        rise_j, rise_b, share = flash_rises(load, f_mu, slip, speed / p.Rs, 0.0, 0.0, 0.0, 0.0,
                                            0.0, q)
        assert share == 1.0 and rise_b == 0.0
        exact = moving_rectangle_max(flux, b, p.bearing_width, speed, p.k_thermal, kappa)
        assert rise_j == pytest.approx(exact, rel=0.05)
