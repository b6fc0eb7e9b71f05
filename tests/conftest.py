"""Shared test set-up: hypothesis profiles and the paper's three 5 s drops, run once a session."""

import os
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

import rotordrop as rd

# numba compiles on first call, so no deadline; CI runs derandomised for reproducible failures
settings.register_profile("ci", deadline=None, derandomize=True, max_examples=30,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", deadline=None, max_examples=30,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("deep", deadline=None, max_examples=500,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))



def pytest_ignore_collect(collection_path, config):
    """tests/against_ross compares with ROSS itself (the extra rotordrop[ross]): ``nox -s ross`` runs it
    (ROTORDROP_ROSS_TESTS=1); the suite without ROSS does not collect it."""
    if collection_path.name == "against_ross" and collection_path.parent == Path(__file__).parent:
        return os.environ.get("ROTORDROP_ROSS_TESTS") != "1"
    return None


# The suite runs on every core (``nox -s tests``: pytest-xdist, ``--dist loadgroup``). A file's
# tests stay on one worker, so that its fixtures run once. The kernels are compiled before the
# suite starts (``rotordrop compile`` in the nox session, into the machine's cache) and every
# worker loads them, so no file needs to share a worker with another for its compilation.


# The files go out in the order of ``items`` (``nox -s tests`` passes --no-loadscope-reorder):
# the mutation test's first, since the first time on a machine its fixture compiles the
# mutant's kernels (about 2 min of one core), then, as pytest-xdist's own reordering would,
# the files with the most tests first. Handed out by size alone, the mutant's two tests went
# near the end, and the other worker stood idle while it compiled.
FIRST = ("test_mutation.py",)


def _group(item) -> str:
    marker = item.get_closest_marker("xdist_group")
    return marker.kwargs.get("name", marker.args[0] if marker.args else "default")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.path.name))
    size = Counter(_group(item) for item in items)
    # stable: the tests of a file keep their order
    items.sort(key=lambda item: (item.path.name not in FIRST, -size[_group(item)]))




@pytest.fixture(autouse=True)
def _run_in_tmp_path(tmp_path, monkeypatch):
    """Runs write NAME.rrd into the current folder by default: keep it out of the tree."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture(scope="session")
def paper_runs(tmp_path_factory):
    """The three paper cases with Table 1, 5 s at 1 us, fm = 40 N: {control: Result}."""
    folder = tmp_path_factory.mktemp("paper")
    return {control: rd.simulate(control=control, force=40.0, duration=5.0, dt=1e-6,
                                 record_every=1000, rrd=folder / f"{control}.rrd")
            for control in ("none", "velocity", "whirl")}
