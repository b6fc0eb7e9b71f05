"""Rerun recordings: read each .rrd back with RrdReader (strict mode) and check what it holds."""

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import rerun as rr
from rerun.chunk import RrdReader

import rotordrop as rd
from rotordrop import kernels as K
from rotordrop.recording import ENTITIES, MAGNETIC_ENTITIES

rr.set_strict_mode(True)


def column(path, entity, component="Scalars:scalars"):
    """(times in s, values) of a temporal component of ``entity``, in time order."""
    times, values = [], []
    stream = RrdReader(path).stream().filter(content=entity, is_static=False,
                                             components=component)
    for chunk in stream:
        batch = chunk.to_record_batch()
        times.append(batch.column("sim_time").cast("int64").to_numpy() * 1e-9)
        values.extend(batch.column(component).to_pylist())
    t = np.concatenate(times) if times else np.zeros(0)
    order = np.argsort(t, kind="stable")
    return t[order], [values[i] for i in order]


def properties(path, entity):
    out = {}
    for chunk in RrdReader(path).stream().filter(content=f"/__properties/{entity}"):
        batch = chunk.to_record_batch()
        for name in batch.schema.names:
            if name != "rerun.controls.RowId":
                value = batch.column(name).to_pylist()[0]
                out[name] = value[0] if isinstance(value, list) and len(value) == 1 else value
    return out


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "short.rrd"
    result = rd.simulate(control="velocity", force=40.0, duration=0.06, record_every=10,
                         name="short velocity drop", rrd=path, rrd_interval_s=1e-4)
    return str(path), result


def test_one_recording_with_the_run_name(recorded):
    path, result = recorded
    recordings = RrdReader(path).recordings()
    assert len(recordings) == 1
    assert recordings[0].application_id == "rotordrop"
    assert properties(path, "")["RecordingInfo:name"] == "short velocity drop"


def test_every_entity_is_there(recorded):
    path, _ = recorded
    store = RrdReader(path).store()  # needs the footer: the file was closed properly
    assert store is not None
    entities = {chunk.entity_path for chunk in RrdReader(path).stream().to_chunks()}
    for entity in ENTITIES + ("/force/impacts", "/forms", "/orbit/clearance"):
        assert entity in entities, entity


def test_a_recontrol_recording_has_currents_forces_laws_and_the_air_gap(tmp_path):
    path = tmp_path / "recontrol.rrd"
    params = rd.Params(actuator="magnetic", amb_capacity=150.0, amb_off_s=0.01)
    result = rd.simulate(params, control="velocity", force=150.0, then="pd", switch_at=0.03,
                         duration=0.05, record_every=10, rrd=path, rrd_interval_s=1e-4)
    entities = {chunk.entity_path for chunk in RrdReader(str(path)).stream().to_chunks()}
    for entity in ENTITIES + MAGNETIC_ENTITIES + ("/orbit/air_gap", "/forms/laws"):
        assert entity in entities, entity
    stride = 10
    _, currents = column(str(path), "/amb/current")
    currents = np.array(currents)
    assert np.array_equal(currents[:, 0], result["i_x"][::stride])
    assert np.array_equal(currents[:, 2], result["ix_cmd"][::stride])
    _, forces = column(str(path), "/force/amb")
    forces = np.array(forces)
    assert np.array_equal(forces[:, 0], result["fx"][::stride])
    assert np.array_equal(forces[:, 2], result["fx_cmd"][::stride])
    t, law = column(str(path), "/amb/law")
    law = np.array([v[0] for v in law])
    t = np.array(t)
    assert set(law[t < 0.01]) == {K.LAW_OFF}
    assert set(law[(t >= 0.01) & (t < 0.03)]) == {K.CONTROL_VELOCITY}
    assert set(law[t >= 0.03]) == {K.CONTROL_PD}
    t, text = column(str(path), "/forms/laws", "TextLog:text")
    text = [v[0] if isinstance(v, list) else v for v in text]
    assert text == ["law in force: off", "law in force: velocity", "law in force: pd"]
    assert np.allclose(t, [0.0, 0.01, 0.03], atol=1e-9)
    metrics = properties(str(path), "metrics")
    assert metrics["switch_time_s"] == 0.03
    assert metrics["max_amb_force_N"] == result.metrics["max_amb_force_N"]


def test_sample_counts_and_values_match_the_result(recorded):
    path, result = recorded
    stride = 10  # 1e-4 s / (1e-6 s * 10)
    expected_t = result.time[::stride]
    t, values = column(path, "/force/contact")
    assert len(t) == len(expected_t)
    assert np.allclose(t, expected_t, rtol=0, atol=1e-9)
    values = np.array(values)
    assert np.array_equal(values[:, 0], result["N"][::stride])
    assert np.array_equal(values[:, 1], result["F_mu"][::stride])
    t, spins = column(path, "/spin/rates")
    assert np.array_equal(np.array(spins)[:, 0], result["psi_d_dot"][::stride])
    t, orbit = column(path, "/orbit/journal", "Points2D:positions")
    orbit = np.array([p[0] for p in orbit])
    assert np.allclose(orbit[:, 1], (result["Xs"] - result["Xb"])[::stride] * 1e6, rtol=1e-6)
    assert np.allclose(orbit[:, 0], (result["Ys"] - result["Yb"])[::stride] * 1e6, rtol=1e-6,
                       atol=1e-9)


def test_marker_at_the_true_maximum(recorded):
    path, result = recorded
    t, peaks = column(path, "/force/impacts")
    peaks = np.array([p[0] for p in peaks])
    assert len(peaks) == result.metrics["impacts"]
    i = int(np.argmax(peaks))
    assert peaks[i] == result.metrics["max_radial_force_N"]
    assert t[i] == pytest.approx(result.metrics["max_radial_force_time_s"], abs=1e-9)
    # the decimated trace misses the peak; the marker does not
    _, contact = column(path, "/force/contact")
    assert max(v[0] for v in contact) < peaks[i]


def test_properties_hold_params_control_and_metrics(recorded):
    path, result = recorded
    params = properties(path, "params")
    assert params["Kc"] == result.params.Kc and params["friction_law"] == "coulomb"
    run = properties(path, "run")
    assert run["control"] == "velocity" and run["force_N"] == 40.0
    metrics = properties(path, "metrics")
    assert metrics["max_radial_force_N"] == result.metrics["max_radial_force_N"]
    assert metrics["response_form"] == result.metrics["response_form"]


def test_energy_residual_trace_is_small(recorded):
    path, result = recorded
    _, residual = column(path, "/energy/residual")
    assert max(abs(v[0]) for v in residual) < 1e-6 * result.metrics["energy"]["flow_J"]


def test_interrupted_run_closes_its_recording(tmp_path):
    path = tmp_path / "cut.rrd"
    calls = []

    def stop(result, first, end):
        calls.append(end)
        if len(calls) == 3:
            raise KeyboardInterrupt

    result = rd.simulate(control="none", duration=0.1, chunk_steps=10_000, on_chunk=stop,
                         rrd=path)
    assert result.status == "interrupted"
    assert RrdReader(str(path)).store() is not None
    t, _ = column(str(path), "/force/contact")
    assert t[-1] == pytest.approx(result.time[-1], abs=1e-4)
    assert properties(str(path), "metrics")["status"] == "interrupted"


def _as_from_a_terminal():
    """In the child before it runs: SIGINT at its default disposition and unblocked, as a
    shell in a terminal starts a command. A child inherits an ignored or blocked SIGINT (a test
    worker whose earlier tests left it so gave the command no Ctrl-C at all: it ran to its end
    and exited 0), and Python then installs no KeyboardInterrupt handler."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def test_sigint_to_the_command_keeps_json_and_rrd(tmp_path):
    rrd, out = tmp_path / "sig.rrd", tmp_path / "sig.json"
    proc = subprocess.Popen([sys.executable, "-m", "rotordrop", "simulate", "--control", "none",
                             "--duration", "60", "--record-every", "100", "--rrd", str(rrd),
                             "--json", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                            preexec_fn=_as_from_a_terminal)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not rrd.exists() or rrd.stat().st_size < 200_000):
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    data = json.loads(out.read_text())
    assert data["status"] == "interrupted"
    assert 0 < data["steps"] < 60_000_000
    assert RrdReader(str(rrd)).store() is not None
    t, _ = column(str(rrd), "/force/contact")
    assert t[-1] == pytest.approx(data["steps"] * 1e-6, abs=2e-4)


def test_no_rrd_writes_nothing(tmp_path):
    subprocess.run([sys.executable, "-m", "rotordrop", "simulate", "--duration", "0.01",
                    "--no-rrd"], check=True, capture_output=True, cwd=tmp_path)
    assert not list(tmp_path.glob("*.rrd"))


def test_default_rrd_name_derives_from_name(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "rotordrop", "simulate", "--duration", "0.01",
                           "--name", "my-drop"], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "my-drop.rrd").exists()
    assert (tmp_path / "rotordrop.rbl").exists()
    assert "my-drop.rrd" in proc.stdout


@pytest.fixture(scope="module")
def reference_recorded(tmp_path_factory):
    from rotordrop.reference import record_reference
    from rotordrop.reference import solve_reference
    ref = solve_reference(control="velocity", force=40.0, duration=0.03, method="DOP853",
                          rtol=1e-9, atol=1e-14, dense_output=True)
    path = tmp_path_factory.mktemp("ref") / "ref.rrd"
    record_reference(ref, path, "velocity DOP853", interval_s=1e-4)
    return str(path), ref


def test_reference_run_has_the_entities_and_the_solver_steps(reference_recorded):
    path, ref = reference_recorded
    assert RrdReader(path).store() is not None
    entities = {chunk.entity_path for chunk in RrdReader(path).stream().to_chunks()}
    for entity in ENTITIES + ("/force/impacts", "/orbit/clearance"):
        assert entity in entities, entity
    t, contact = column(path, "/force/contact")
    assert len(t) <= 0.03 / 1e-4 + 2 and t[0] == 0.0 and t[-1] == pytest.approx(0.03)
    assert np.unique(np.floor(t[:-1] / 1e-4)).size == len(t) - 1  # at most one per 0.1 ms
    steps = np.abs(ref.t[None, :] - t[:, None]).argmin(axis=1)  # sim_time is in whole ns
    assert np.allclose(ref.t[steps], t, rtol=0, atol=1e-9)  # the solver's own steps
    assert np.array_equal(np.array(contact)[:, 0], ref.radial_force(ref.y[:, steps]))
    run = properties(path, "run")
    assert run["method"] == "DOP853" and run["rtol"] == 1e-9 and run["control"] == "velocity"


def test_reference_markers_agree_with_rk4_at_the_first_impact(reference_recorded):
    path, ref = reference_recorded
    t, peaks = column(path, "/force/impacts")
    peaks = np.array([p[0] for p in peaks])
    assert peaks.max() >= ref.radial_force().max()  # refined between the solver's steps
    rk4 = rd.simulate(control="velocity", force=40.0, duration=0.03, rrd=False)
    first = rk4.impacts[0]
    assert t[0] == pytest.approx(first[1], abs=2e-5)  # time of the first peak
    assert peaks[0] == pytest.approx(first[2], rel=5e-3)  # the verification's 0.5 %
    _, residual = column(path, "/energy/residual")
    _, mechanical = column(path, "/energy/mechanical")
    assert max(abs(r[0]) for r in residual) < 1e-6 * max(sum(m) for m in mechanical)


def test_short_chunks_make_the_same_recording_not_a_bigger_one(tmp_path):
    """A run in 1 ms chunks (as thermal = on's blocks) records the same rows as one in the
    default 0.1 s chunks, in a file of about the same size: the rows are sent in batches, not a
    chunk at a time (each send costs the file a chunk's overhead an entity: 2.2x the size)."""
    sizes, series = {}, {}
    for label, chunk in (("default", 100_000), ("short", 1_000)):
        path = tmp_path / f"{label}.rrd"
        rd.simulate(control="velocity", duration=0.3, chunk_steps=chunk, rrd=path)
        sizes[label] = path.stat().st_size
        series[label] = column(str(path), "/force/contact")
    assert np.array_equal(series["short"][0], series["default"][0])
    assert np.array_equal(series["short"][1], series["default"][1])
    assert sizes["short"] < 1.1 * sizes["default"]


def test_the_heat_series_are_recorded_at_the_recording_rows(tmp_path):
    """The /heat series follow the recording's interval, as every other series does (at every
    record they made a recording 2.5x bigger)."""
    path = tmp_path / "heat.rrd"
    result = rd.simulate(control="velocity", duration=0.05, record_every=10,
                         rrd_interval_s=1e-4, rrd=path)
    t_heat, _ = column(str(path), "/heat/clearance/A")
    t_force, _ = column(str(path), "/force/contact")
    assert len(t_heat) == len(t_force) == round(0.05 / 1e-4) + 1
    assert len(result.time) == round(0.05 / 1e-5) + 1
