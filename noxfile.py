"""nox sessions of rotordrop: `nox -s tests` (the default), `nox -s verify`, `nox -s bench`.

Each session installs the package into its own virtual environment and compiles the Numba
kernels into a fresh cache directory inside it (Numba's cache does not notice every edit).
"""

import os
from pathlib import Path

import nox

nox.options.sessions = ["tests"]
nox.options.reuse_existing_virtualenvs = False

PYPROJECT = nox.project.load_toml("pyproject.toml")
TEST_DEPS = nox.project.dependency_groups(PYPROJECT, "test")


def _fresh_numba_cache(session) -> dict:
    cache = Path(session.create_tmp()) / "numba-cache"
    if cache.exists():
        for item in sorted(cache.rglob("*"), reverse=True):
            item.unlink() if item.is_file() else item.rmdir()
    return {"NUMBA_CACHE_DIR": str(cache)}


@nox.session
def tests(session):
    """Run the test suite."""
    session.install(".[dask]", *TEST_DEPS)
    env = _fresh_numba_cache(session)
    if os.environ.get("CI"):
        env["HYPOTHESIS_PROFILE"] = "ci"
    session.run("pytest", *session.posargs, env=env)


@nox.session
def verify(session):
    """Run the verification checks and write verification/results.json (fails on a failed check)."""
    session.install(".")
    session.run("python", "verification/run.py", *session.posargs,
                env=_fresh_numba_cache(session))


@nox.session
def bench(session):
    """Time one 5 s drop at 1 us against scipy's LSODA on the same right-hand side."""
    session.install(".")
    session.run("python", "verification/bench.py", *session.posargs,
                env=_fresh_numba_cache(session))
