"""nox sessions of rotordrop: `nox -s tests` (the default), `nox -s verify`, `nox -s docs`,
`nox -s ross`, `nox -s bench`.

Each session installs the package into its own virtual environment and first runs
`rotordrop compile`: the kernels live in the machine's one cache, keyed by the content of their
sources (rotordrop/kernel_cache.py), so the first session on a machine compiles them and every
later session, test worker and process loads them (NUMBA_CACHE_DIR, where set, is that cache).
"""

import os
import shutil
from pathlib import Path

import nox

nox.options.sessions = ["tests"]
nox.options.reuse_existing_virtualenvs = False
# uv, where it is installed beside nox (`pip install 'nox[uv]'`, as .ci/run does), builds each
# session's environment from its cache: the ROSS extra's 71 packages in 4-10 s against pip's
# 74 s (2026-12-24, the same versions); with only `pip install nox`, virtualenv and pip
nox.options.default_venv_backend = "uv|virtualenv"

PYPROJECT = nox.project.load_toml("pyproject.toml")
TEST_DEPS = nox.project.dependency_groups(PYPROJECT, "test")
VERIFY_DEPS = nox.project.dependency_groups(PYPROJECT, "verify")
DOCS_DEPS = nox.project.dependency_groups(PYPROJECT, "docs")


def _compile(session) -> dict:
    """Compile every kernel into the machine's cache, or load them where they are there (each
    kernel's time is printed); returns the environment of the session's commands."""
    session.run("rotordrop", "compile")
    # OpenBLAS (numpy's and scipy's each) spins threads on every core for a while after each
    # call, on matrices far too small to share out, and so takes the cores from the test and
    # sweep workers: the whole suite on two workers took 184 s with one BLAS thread against
    # 210 s without (one run each, 2026-12-22)
    return {"OPENBLAS_NUM_THREADS": "1"}


@nox.session
def tests(session):
    """Run the test suite."""
    session.install(".[dask]", *TEST_DEPS)
    env = _compile(session)
    if os.environ.get("CI"):
        env["HYPOTHESIS_PROFILE"] = "ci"
    # on every core; tests/conftest.py keeps each file on one worker. The Ctrl-C and kill
    # tests of test_reliability.py hunt races in the timing of a sweep's start-up: in the full
    # run they run afterwards, alone, with the timing they were written for. Arguments (``nox -s tests -- -k sweep``) select from the whole suite.
    # --no-loadscope-reorder: the files go out in tests/conftest.py's order (the mutation
    # test's first), not by their number of tests alone
    parallel = ("pytest", "--numprocesses", "auto", "--dist", "loadgroup",
                "--no-loadscope-reorder")
    if session.posargs:
        session.run(*parallel, *session.posargs, env=env)
        return
    # the slowest tests listed at the end (docs/develop.md, "The test suite", keeps them)
    session.run(*parallel, "--durations", "15", "--ignore", "tests/test_reliability.py", env=env)
    session.run("pytest", "tests/test_reliability.py", env=env)


@nox.session
def verify(session):
    """Run the verification checks, build the HTML report, check it, its embedded viewer and a
    recording in the viewer that rerun-sdk serves."""
    # ROSS (the extra rotordrop[ross]) for the checks that compare a converted rotor with it
    session.install(".[ross]", *VERIFY_DEPS)
    env = _compile(session)
    # a failed check still gets its report; check_report.py fails the session afterwards
    session.run("python", "verification/run.py", env=env, success_codes=[0, 1])
    session.run("rotordrop", "report", "--out", "reports/site", "--verification",
                "verification/results.json", *session.posargs, env=env)
    session.run("python", "verification/check_viewer.py", "reports/site/runs/paper-velocity.rrd")
    session.run("python", "verification/check_report.py", "reports/site/index.html",
                "--results", "verification/results.json")


@nox.session
def docs(session):
    """Build the documentation (user guide with every example executed, model, command-line and
    API reference) into reports/site/docs with warnings as errors, then check it in headless
    Chromium. They are published under the report (reports/site/docs), which `nox -s verify`
    builds before or after them (.ci/run runs the two side by side)."""
    session.install(".[dask]", *DOCS_DEPS)
    env = _compile(session)
    env["ROTORDROP_DOCS_SCRATCH"] = str(Path(session.create_tmp()).resolve() / "docs-scratch")
    # built in docs/_build (MyST-NB keeps its executed notebooks beside the output folder),
    # then published under the report
    # -E: read every page again, so that every example runs on every build
    # -j auto: MyST-NB executes the pages' notebooks on every core (149 s of examples, one
    # after the other, in the rehearsal of 2026-12-24)
    session.run("sphinx-build", "-W", "--keep-going", "-E", "-j", "auto", "-b", "html", "-d",
                "docs/_build/doctrees", "docs", "docs/_build/html", *session.posargs, env=env)
    shutil.rmtree("reports/site/docs", ignore_errors=True)
    shutil.copytree("docs/_build/html", "reports/site/docs")
    session.run("python", "verification/check_docs.py", "reports/site/docs")


@nox.session
def ross(session):
    """Install the extra rotordrop[ross] (ROSS, heavy) and run the converter's tests against
    ROSS itself: modes, Campbell diagram, static deflection, unbalance response, the full and
    the stiffened model, the shipped ross-example and the command line."""
    session.install(".[ross]", *TEST_DEPS)
    env = _compile(session)
    env["ROTORDROP_ROSS_TESTS"] = "1"
    if os.environ.get("CI"):
        env["HYPOTHESIS_PROFILE"] = "ci"
    session.run("pytest", "tests/against_ross", *session.posargs, env=env)


@nox.session
def bench(session):
    """Time the RK4 kernel against scipy's LSODA on the same right-hand side, the recording,
    the actuator, the adaptive solver against RK4, the engine on every rotor against the plain
    transcription, and the sweep on every core."""
    session.install(".")
    session.run("python", "verification/bench.py", *session.posargs,
                env=_compile(session))
