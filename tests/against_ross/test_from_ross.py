"""The ROSS converter against ROSS itself (``nox -s ross``, which installs rotordrop[ross]):
the checks of rotordrop.checks.ross_checks, the shipped ross-example against a fresh
conversion, the command line, and a second ROSS model with speed-dependent bearings and seals."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rotordrop as rd
from rotordrop.checks import ross_checks as RC
from rotordrop.checks.verification import Check, Runner
from rotordrop.rotors import Rotor
from rotordrop.rotors.from_ross import import_ross
from rotordrop.rotors.structure import build


@pytest.fixture(scope="module")
def context():
    return RC.Context()


@pytest.mark.parametrize("check", [RC.check_ross_modes, RC.check_ross_campbell,
                                   RC.check_ross_static, RC.check_ross_unbalance])
def test_the_converted_rotor_agrees_with_ross(context, check):
    result = check(context, Check)
    assert result.passed, (result.figure, result.tolerance, result.details)


@pytest.mark.parametrize("check", [RC.check_flexible_full, RC.check_flexible_stiff])
def test_the_flexible_drop_against_the_full_model_and_the_rigid_rotor(context, check):
    result = check(context, Runner(None), Check)
    assert result.passed, (result.figure, result.tolerance, result.details)


def test_the_shipped_ross_example_is_what_its_script_makes(tmp_path):
    """verification/make_ross_example.py from ROSS's rotor_example() gives the shipped file:
    the same keys and stations, the same arrays (to rounding: BLAS may order sums otherwise)."""
    import importlib.util
    script = Path(__file__).resolve().parents[2] / "verification" / "make_ross_example.py"
    spec = importlib.util.spec_from_file_location("make_ross_example", script)
    make = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make)
    for name, maker in (("ross-example", make.make),
                        ("ross-example-bearings", make.make_levitated)):
        path = maker(tmp_path / f"{name}.toml")
        fresh, shipped = Rotor.load(path), Rotor.load(name)
        a, b = fresh.to_dict(), shipped.to_dict()
        for data in (a, b):
            data["rotor"].pop("matrices")
            data["rotor"].pop("matrices_sha256")
            data["provenance"].pop("ross_version")
        difference = _first_difference(a, b, where=name)
        assert difference is None, difference
        for key, array in fresh.matrices.arrays.items():
            other = shipped.matrices.arrays[key]
            scale = max(np.abs(other).max(), 1e-300)
            if key in ("node_rows", "node_slope_rows", "translation", "rotation",
                       "stress_rows", "gravity"):
                # each mode's sign is fixed only up to rounding: compare magnitudes
                array, other = np.abs(array), np.abs(other)
            if key in ("G", "C"):
                array, other = np.abs(array), np.abs(other)
            assert np.allclose(array, other, rtol=1e-7, atol=1e-9 * scale), (name, key)


def _first_difference(a, b, rtol=1e-9, where="file"):
    """Where nested dicts and lists first differ, floats compared to rtol (None if nowhere):
    provenance figures such as z_cm_m are sums whose last bit depends on the BLAS's order
    (0.75 against 0.7499999999999999)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return f"{where}: keys {sorted(a)} against {sorted(b)}"
        found = (_first_difference(a[k], b[k], rtol, f"{where}.{k}") for k in a)
        return next((f for f in found if f), None)
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} items against {len(b)}"
        found = (_first_difference(x, y, rtol, f"{where}[{i}]")
                 for i, (x, y) in enumerate(zip(a, b)))
        return next((f for f in found if f), None)
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (a, b))
    if numbers and (isinstance(a, float) or isinstance(b, float)):
        same = abs(a - b) <= rtol * max(abs(a), abs(b), 1e-300)
    else:
        same = a == b
    return None if same else f"{where}: {a!r} against {b!r}"


def _command(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotordrop", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=600)


def test_the_command_converts_and_modes_reads_it_without_ross(tmp_path):
    out = tmp_path / "mine.toml"
    done = _command("rotor", "from-ross", "ross:rotor_example", "--tdb", "1,5",
                    "--out", str(out), "--speed", "600")
    assert done.returncode == 0, done.stderr
    assert out.exists() and out.with_suffix(".npz").exists()
    assert "linear stations Bearing_0, Bearing_1" in done.stdout
    modes = _command("modes", "--rotor", str(out), "--speeds", "0,600", "--out",
                     str(tmp_path / "modes"))
    assert modes.returncode == 0, modes.stderr
    assert (tmp_path / "modes" / "campbell.csv").exists()
    bad = _command("rotor", "from-ross", "ross:rotor_example", "--tdb", "1,9", "--out",
                   str(tmp_path / "bad.toml"))
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "0..6" in bad.stderr
    missing = _command("rotor", "from-ross", str(tmp_path / "nothing.toml"), "--tdb", "1",
                       "--out", str(tmp_path / "bad.toml"))
    assert missing.returncode == 2 and "no such file" in missing.stderr
    assert not (tmp_path / "bad.toml").exists()


def test_a_saved_ross_rotor_file_converts_as_the_object_does(tmp_path):
    ross = import_ross()
    model = ross.rotor_example()
    model.save(tmp_path / "example.toml")
    a = Rotor.from_ross(model, tdb_nodes=(1, 5), amb_nodes=(0, 6))
    b = Rotor.from_ross(tmp_path / "example.toml", tdb_nodes=(1, 5), amb_nodes=(0, 6))
    assert np.allclose(np.abs(a.matrices.M), np.abs(b.matrices.M), atol=1e-9)
    assert np.allclose(np.abs(a.matrices.K), np.abs(b.matrices.K), rtol=1e-9)


def test_the_compressor_with_speed_dependent_bearings_and_seals_against_run_modal():
    """ROSS's compressor_example (56 nodes, oil bearings of 8 speeds, 12 seals): every lateral
    mode below 3 kHz at two speeds inside the bearings' tables within 0.5 %."""
    ross = import_ross()
    model = ross.compressor_example()
    rotor = Rotor.from_ross(model, tdb_nodes=(7, 48), name="compressor")
    s = build(rotor, rd.Params())
    assert len(s.linear) == 14 and rotor.matrices.n < 4 * 56
    for speed in (500.0, 1000.0):
        ross_modes = RC.ross_lateral_modes(model.run_modal(speed, num_modes=80))[:12]
        ours = RC._ours(s, speed)
        for m, o in RC._pair(ross_modes, ours):
            assert o["frequency_hz"] == pytest.approx(m["frequency_hz"], rel=5e-3)
            assert o["log_dec"] == pytest.approx(m["log_dec"], abs=0.02, rel=0.02)
