"""Behaviour of the integrator and its Result: chunking, determinism, round trips, invariants."""

import numpy as np
import pytest

import rotordrop as rd
from rotordrop import kernels as K

SHORT = dict(control="velocity", force=40.0, duration=0.05, dt=1e-6, record_every=7, rrd=False)


@pytest.fixture(scope="module")
def short_run():
    return rd.simulate(**SHORT)


def _comparable(metrics):
    return {k: v for k, v in metrics.items() if k not in ("wall_s", "ns_per_step")}


@pytest.mark.parametrize("chunk_steps", [1, 999, 12_345])
def test_chunked_run_is_bit_identical(short_run, chunk_steps):
    chunked = rd.simulate(**SHORT, chunk_steps=chunk_steps)
    assert np.array_equal(chunked.records, short_run.records)
    assert np.array_equal(chunked.impacts, short_run.impacts)
    assert np.array_equal(chunked.windows, short_run.windows)
    assert _comparable(chunked.metrics) == _comparable(short_run.metrics)


def test_same_inputs_same_bits(short_run):
    again = rd.simulate(**SHORT)
    assert np.array_equal(again.records, short_run.records)
    assert _comparable(again.metrics) == _comparable(short_run.metrics)


def test_records_are_every_kth_step(short_run):
    steps = round(SHORT["duration"] / SHORT["dt"])
    assert short_run.records.shape == (steps // 7 + 1, len(short_run.names))
    assert np.allclose(np.diff(short_run.time), 7 * SHORT["dt"], rtol=0, atol=1e-15)


def test_save_load_round_trip(tmp_path, short_run):
    path = tmp_path / "run.npz"
    short_run.save(path)
    back = rd.Result.load(path)
    assert np.array_equal(back.records, short_run.records)
    assert np.array_equal(back.impacts, short_run.impacts)
    assert np.array_equal(back.windows, short_run.windows)
    assert back.metrics == short_run.metrics
    assert back.params == short_run.params
    assert (back.control, back.force, back.duration, back.dt, back.record_every) == (
        short_run.control, short_run.force, short_run.duration, short_run.dt,
        short_run.record_every)


def test_populated_record_array_gives_the_same_run(tmp_path, short_run, monkeypatch):
    """Large recordings are mapped with MAP_POPULATE: the same bits, and they save and load."""
    from rotordrop import drivers
    monkeypatch.setattr(drivers, "POPULATE_MIN_BYTES", 0)
    mapped = rd.simulate(**SHORT)
    if hasattr(__import__("mmap"), "MAP_POPULATE"):
        assert not mapped.records.base.flags.owndata  # a view of the mapping, not np.zeros
    assert np.array_equal(mapped.records, short_run.records)
    assert _comparable(mapped.metrics) == _comparable(short_run.metrics)
    mapped.save(tmp_path / "mapped.npz")
    assert np.array_equal(rd.Result.load(tmp_path / "mapped.npz").records, short_run.records)


def test_max_force_is_over_every_step_not_the_records(short_run):
    """The kernel's maximum is at least the recorded maximum and falls on a step time."""
    m = short_run.metrics
    assert m["max_radial_force_N"] >= short_run["N"].max()
    steps = m["max_radial_force_time_s"] / SHORT["dt"]
    assert abs(steps - round(steps)) < 1e-6
    decimated = rd.simulate(**{**SHORT, "record_every": 1000})
    assert decimated.metrics["max_radial_force_N"] == m["max_radial_force_N"]
    assert decimated["N"].max() < m["max_radial_force_N"]


def test_impact_peaks_cover_the_maximum(short_run):
    peaks = short_run.impacts[:, K.IMP_PEAK]
    assert peaks.max() == short_run.metrics["max_radial_force_N"]
    assert np.all(short_run.impacts[:, K.IMP_T_ONSET] <= short_run.impacts[:, K.IMP_T_PEAK])
    assert np.all(short_run.impacts[:, K.IMP_T_PEAK] <= short_run.impacts[:, K.IMP_T_END])


def test_contact_invariants(short_run):
    inv = short_run.metrics["invariants"]
    mu_s = short_run.params.mu_s
    assert inv["min_N_in_contact_N"] >= 0.0
    assert inv["max_N_out_of_contact_N"] == 0.0
    assert inv["max_friction_excess_N"] <= 1e-12 * short_run.metrics["max_radial_force_N"] * mu_s
    assert inv["min_friction_power_W"] >= 0.0


def test_energy_balance_closes(short_run):
    energy = short_run.metrics["energy"]
    assert abs(energy["relative_residual"]) < 1e-6
    assert all(v >= 0 for v in energy["dissipated_J"].values())
    # the velocity damper only ever takes energy out
    assert energy["external_work_J"]["amb_J"] < 0


def test_the_paper_rotors_audit_answers_to_the_bare_names_too(short_run):
    """One touch-down bearing: its elements under the 11-DOF results' bare names as well
    (sliding_friction_J beside tdb.A.sliding_friction_J), listed in bare_names; the totals
    count each element once."""
    energy = short_run.metrics["energy"]
    dissipated, bare = energy["dissipated_J"], energy["bare_names"]
    assert bare["sliding_friction_J"] == "tdb.A.sliding_friction_J"
    for name, full in bare.items():
        assert dissipated[name] == dissipated[full]
    once = sum(v for k, v in dissipated.items() if k not in bare)
    assert energy["total_dissipated_J"] == pytest.approx(once, rel=1e-12)
    assert energy["total_dissipated_J"] < sum(dissipated.values())


def test_a_rotor_with_two_touch_down_bearings_has_no_bare_names():
    r = rd.simulate(rotor="flywheel", duration=0.002, rrd=False)
    assert "bare_names" not in r.metrics["energy"]
    assert "sliding_friction_J" not in r.metrics["energy"]["dissipated_J"]


def test_literal_contact_law_pulls():
    """D2 switch: the paper's literal Kc delta + Cc delta_dot goes negative on separation."""
    clipped = rd.simulate(control="none", duration=0.03)
    literal = rd.simulate(rd.Params(contact_force="literal"), control="none", duration=0.03)
    assert clipped.metrics["invariants"]["min_N_in_contact_N"] >= 0.0
    assert literal.metrics["invariants"]["min_N_in_contact_N"] < 0.0


def test_interrupt_keeps_what_was_computed():
    calls = []

    def stop_after_two(result, first, end):
        calls.append(end)
        if len(calls) == 2:
            raise KeyboardInterrupt

    result = rd.simulate(control="none", duration=0.05, chunk_steps=10_000,
                         on_chunk=stop_after_two)
    assert result.status == "interrupted"
    assert result.metrics["steps"] == 20_000
    assert result.records.shape[0] == 20_000 // 10 + 1
    assert result.time[-1] == pytest.approx(0.02)


def test_divergence_is_reported():
    """A contact too soft to hold the rotor lets it pass through the ring: status diverged."""
    p = rd.Params(Kc=1e3, Cc=0.0)
    result = rd.simulate(p, control="none", duration=0.2, record_every=100)
    assert result.status == "diverged"
    assert "penetration beyond the clearance" in result.metrics["status_message"]
    assert result.metrics["steps"] < 200_000
