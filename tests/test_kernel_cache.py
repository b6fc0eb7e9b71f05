"""The compiled kernels' cache (rotordrop/kernel_cache.py): one folder per machine keyed by the
content of the kernels' sources. Two installs of the same sources share it; an edit of an
inlined callee in another module (which Numba's own file stamp misses) compiles afresh and
gives the edited answer; a run that has to compile says so first."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import rotordrop

PACKAGE = Path(rotordrop.__file__).resolve().parent

# structure_energy_terms (kernels/structure.py) inlines contact_energy (stations/ring.py,
# another package): the contact's strain energy of the paper's journal 10 um into the ring,
# Kc delta^2 / 2, and whether the kernel came from the cache
PROBE = """
import json
from rotordrop import kernels as K
from rotordrop.params import Params
from rotordrop.rotors.structure import initial_state, paper_structure, prepare, state_names
p = Params()
s = paper_structure(p)
y = initial_state(s)
y[state_names(s)[0].index("Xs")] = p.clearance + 1e-5
out = __import__("numpy").zeros(K.NSE)
K.structure_energy_terms(y, *prepare(s, "velocity", 40.0), out)
print(json.dumps({"contact_J": out[K.SE_CONTACT], "Kc": p.Kc,
                  "cache_hits": sum(K.structure_energy_terms.stats.cache_hits.values())}))
"""


def _install_copy(folder: Path) -> Path:
    shutil.copytree(PACKAGE, folder / "rotordrop",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return folder


def _probe(copy: Path, cache: Path) -> dict:
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(copy), "NUMBA_CACHE_DIR": str(cache)}
    done = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                          text=True, timeout=300, cwd=copy)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_two_installs_share_the_cache_and_an_edit_of_an_inlined_callee_recompiles(tmp_path):
    cache = tmp_path / "cache"
    first = _probe(_install_copy(tmp_path / "a"), cache)
    second = _probe(_install_copy(tmp_path / "b"), cache)
    edited = _install_copy(tmp_path / "c")
    contact = edited / "rotordrop" / "stations" / "ring.py"
    text = contact.read_text()
    assert text.count("return 0.5 * q[Q_KC] * delta * delta") == 1
    contact.write_text(text.replace("return 0.5 * q[Q_KC] * delta * delta",
                                    "return 1.5 * q[Q_KC] * delta * delta"))
    third = _probe(edited, cache)
    expected = 0.5 * first["Kc"] * 1e-5 ** 2
    assert first["contact_J"] == pytest.approx(expected, rel=1e-9)
    assert first["cache_hits"] == 0                   # compiled into the empty cache
    assert second["cache_hits"] == 1                  # another install: loaded, not compiled
    assert second["contact_J"] == first["contact_J"]
    assert third["cache_hits"] == 0                   # the callee's edit: compiled afresh ...
    assert third["contact_J"] == pytest.approx(3 * expected, rel=1e-9)   # ... and in force
    assert len([d for d in cache.iterdir() if d.is_dir()]) == 2   # one folder per source key


def test_a_run_that_compiles_announces_it_first_and_a_run_that_loads_does_not(
        tmp_path, monkeypatch, capsys):
    from rotordrop import compiled
    calls = []
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(compiled, "_done", set())
    monkeypatch.setattr(compiled, "_steps", lambda path: [(f"{path}-kernel",
                                                            lambda: calls.append(path))])
    compiled.compile_kernels(adaptive=True)
    first = capsys.readouterr().err
    expected = round(compiled.TYPICAL_COMPILE_S["simulate"]
                     + compiled.TYPICAL_COMPILE_S["adaptive"])
    assert first.splitlines()[0] == ("compiling rotordrop's kernels for this machine, once: "
                                     f"about {expected} s")
    monkeypatch.setattr(compiled, "_done", set())      # a new process on the same machine
    compiled.compile_kernels(adaptive=True)
    assert capsys.readouterr().err == ""
    assert calls == ["simulate", "adaptive"] * 2
    marker = json.loads(compiled.compiled_marker("adaptive").read_text())
    assert list(marker["seconds"]) == ["adaptive-kernel"]
