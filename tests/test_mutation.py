"""Mutation test: a deliberate fault in the model must make the verification fail.

The package is copied, one sign is flipped in the copy's engine (the friction torque on the
journal's spin, -F_mu Rs becomes +F_mu Rs), and the quick subset of ``verification/run.py``, the
program behind ``nox -s verify``, is run on the copy. It must exit non-zero with the energy
balance failed, while the unmutated copy passes the same checks.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import rotordrop

ROOT = Path(__file__).resolve().parents[1]
RUNNER = ROOT / "verification" / "run.py"
FRICTION_TORQUE = "] -= f_mu * qs[s, Q_RS]"


def start_copy(tmp_path: Path, mutate: bool):
    """Copy the package (flipping the sign in the copy when ``mutate``) and start the quick
    checks on it; the running process and where its results go."""
    package = tmp_path / "rotordrop"
    shutil.copytree(Path(rotordrop.__file__).parent, package,
                    ignore=shutil.ignore_patterns("__pycache__"))
    kernels = package / "kernels" / "structure.py"
    source = kernels.read_text()
    assert source.count(FRICTION_TORQUE) == 1
    if mutate:
        kernels.write_text(source.replace(FRICTION_TORQUE, "] += f_mu * qs[s, Q_RS]"))
    out = tmp_path / "results.json"
    # the machine's kernel cache (rotordrop/kernel_cache.py): the unmutated copy has the
    # package's sources and loads its kernels; the mutant's sources have a key of their own, so
    # it compiles the first time on a machine, never loads the unmutated kernels, and loads its
    # own afterwards
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    # its output to a file: a pipe that nobody reads while the other copy runs could fill
    with open(tmp_path / "log.txt", "w") as log:
        proc = subprocess.Popen([sys.executable, str(RUNNER), "--quick", "--no-rrd", "--out",
                                 str(out)], env=env, cwd=tmp_path, stdout=log,
                                stderr=subprocess.STDOUT)
    return proc, out, package


@pytest.fixture(scope="module")
def copies(tmp_path_factory):
    """The mutant and the unmutated copy, verified at once (side by side they take one core
    each; the mutant's first run on a machine compiles its kernels, most of its minute)."""
    if not RUNNER.exists():
        pytest.skip("verification/run.py is not beside the tests")
    started = {label: start_copy(tmp_path_factory.mktemp(label), mutate=label == "mutant")
               for label in ("mutant", "original")}
    done = {}
    for label, (proc, out, package) in started.items():
        proc.wait(timeout=900)
        assert out.exists(), (out.parent / "log.txt").read_text()
        results = json.loads(out.read_text())
        assert Path(results["provenance"]["package_path"]) == package.resolve()  # the copy ran
        done[label] = (proc.returncode, results)
    return done


def test_flipped_friction_torque_fails_verification(copies):
    code, results = copies["mutant"]
    assert code != 0
    verdicts = {c["id"]: c["passed"] for c in results["checks"]}
    assert not verdicts["energy_balance"]


def test_unmutated_copy_passes_the_same_checks(copies):
    code, results = copies["original"]
    assert code == 0, [c for c in results["checks"] if not c["passed"]]
