"""Mutation test: a deliberate fault in the model must make the verification fail.

The package is copied, one sign is flipped in the copy's kernel (the friction torque on the
journal, -F_mu Rs becomes +F_mu Rs), and the quick subset of ``verification/run.py``, the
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
FRICTION_TORQUE = "- f_mu * q[Q_RS]) * q[Q_IJS]"


def verify_copy(tmp_path: Path, mutate: bool) -> tuple[int, dict]:
    package = tmp_path / "rotordrop"
    shutil.copytree(Path(rotordrop.__file__).parent, package,
                    ignore=shutil.ignore_patterns("__pycache__"))
    kernels = package / "kernels" / "paper.py"
    source = kernels.read_text()
    assert source.count(FRICTION_TORQUE) == 1
    if mutate:
        kernels.write_text(source.replace(FRICTION_TORQUE, "+ f_mu * q[Q_RS]) * q[Q_IJS]"))
    out = tmp_path / "results.json"
    env = dict(os.environ, PYTHONPATH=str(tmp_path), NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    proc = subprocess.run([sys.executable, str(RUNNER), "--quick", "--no-rrd", "--out", str(out)],
                          env=env, cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert out.exists(), proc.stderr
    results = json.loads(out.read_text())
    assert Path(results["provenance"]["package_path"]) == package.resolve()  # the copy ran
    return proc.returncode, results


@pytest.mark.skipif(not RUNNER.exists(), reason="verification/run.py is not beside the tests")
def test_flipped_friction_torque_fails_verification(tmp_path):
    code, results = verify_copy(tmp_path / "mutant", mutate=True)
    assert code != 0
    verdicts = {c["id"]: c["passed"] for c in results["checks"]}
    assert not verdicts["energy_balance"]


@pytest.mark.skipif(not RUNNER.exists(), reason="verification/run.py is not beside the tests")
def test_unmutated_copy_passes_the_same_checks(tmp_path):
    code, results = verify_copy(tmp_path / "original", mutate=False)
    assert code == 0, [c for c in results["checks"] if not c["passed"]]
