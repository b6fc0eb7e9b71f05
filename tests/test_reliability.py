"""Reliability: fuzzed command lines and TOML files never produce a traceback; every output is
written atomically; Ctrl-C during a sweep keeps the finished cases."""

import json
import os
import signal
import string
import subprocess
import sys
import time
import weakref

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from rotordrop import cli
from rotordrop.io import write_json_atomic
from rotordrop.params import FIELDS, ParameterError, load_toml

KEYS = list(FIELDS)
GARBAGE = st.text(string.printable, max_size=12)
NUMBERS = st.sampled_from(["0", "-1", "nan", "inf", "-inf", "1e308", "1e-320", "3", "0.5",
                           "1e9", "true", ""])


def values_for(flag):
    """A random value for ``flag``: garbage, an edge number, or a small valid one."""
    small = {"--duration": st.sampled_from(["0.001", "0.002", "1e-3"]),
             "--dt": st.sampled_from(["1e-6", "5e-7", "2e-6", "1e-4"]),
             "--record-every": st.sampled_from(["1", "10", "7", "100000"]),
             "--force": st.sampled_from(["0", "40", "72", "-3"]),
             "--control": st.sampled_from(["none", "velocity", "whirl", "pid"])}
    return st.one_of(GARBAGE, NUMBERS, small.get(flag, NUMBERS))


@st.composite
def command_lines(draw):
    """argv for ``rotordrop simulate``: random flags with random values, always short runs."""
    argv = ["simulate", "--no-rrd"]
    for _ in range(draw(st.integers(0, 5))):
        flag = draw(st.sampled_from(["--control", "--force", "--dt", "--record-every",
                                     "--set", "--name", "--bogus", "--duration"]))
        if flag == "--set":
            key = draw(st.one_of(st.sampled_from(KEYS), GARBAGE))
            argv += ["--set", f"{key}={draw(st.one_of(NUMBERS, GARBAGE))}"]
        else:
            argv += [flag, draw(values_for(flag))]
    return argv + ["--duration", draw(st.sampled_from(["0.001", "0", "-1", "x", "nan"]))]


@given(command_lines())
@example(argv=["simulate", "--no-rrd", "--dt", "1E-320", "--duration", "0.001"])
@example(argv=["simulate", "--no-rrd", "--dt", "1E-310", "--duration", "0.001"])
def test_fuzzed_command_line_never_tracebacks(tmp_path_factory, argv):
    os.chdir(tmp_path_factory.mktemp("cli"))
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse's own errors, one line, code 2
        code = exc.code
    assert code in (0, 2, 3)


@given(st.text(max_size=200), st.lists(st.tuples(st.sampled_from(KEYS + ["Kx", "[t]"]),
                                                 st.one_of(NUMBERS, GARBAGE)), max_size=6))
def test_fuzzed_toml_files_give_params_or_one_clear_error(tmp_path_factory, noise, pairs):
    path = tmp_path_factory.mktemp("toml") / "p.toml"
    lines = [f"{k} = {v}" for k, v in pairs] + [noise]
    path.write_text("\n".join(lines), encoding="utf-8")
    try:
        load_toml(path)
    except ParameterError as exc:
        assert "\n" not in str(exc)


def test_atomic_write_leaves_no_half_file(tmp_path):
    path = tmp_path / "out.json"
    write_json_atomic(path, {"a": 1})

    class Boom:
        def tolist(self):
            raise RuntimeError("crash while writing")

    with pytest.raises(RuntimeError):
        write_json_atomic(path, {"a": Boom()})
    assert json.loads(path.read_text()) == {"a": 1}
    assert not list(tmp_path.glob("*.tmp"))


def test_sigint_during_a_sweep_keeps_finished_cases_and_resumes(tmp_path):
    out = tmp_path / "s"
    args = [sys.executable, "-m", "rotordrop", "sweep", "--control", "velocity",
            "--grid", "force=0:30:5", "--duration", "1.0", "--record-every", "100",
            "--no-rrd", "--no-threshold", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not list(out.glob("cases/*.json")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C reaches the command and its workers
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    kept = list(out.glob("cases/*.json"))
    assert 1 <= len(kept) < 7
    for path in kept:
        assert json.loads(path.read_text())["status"] == "ok"
    done = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0
    assert f"({7 - len(kept)} run now)" in done.stdout


def test_ctrl_c_while_numba_compiles_ends_the_run_cleanly(tmp_path):
    # A cache that lacks four small kernels of the paper's RK4 path (the machine's, copied,
    # without the energy terms and series, the face series, the thermal rows and the path's
    # marker): the run announces the compilation, and a SIGINT half a second later lands in
    # it, while the path's kernels load or compile (about 4 s; the whole path compiled into an
    # empty cache took two minutes of the suite). The interrupt is held until
    # the kernels are compiled (and cached whole), then ends the run before its first step:
    # exit 130, the JSON says so, the recording is closed.
    import shutil

    from rerun.chunk import RrdReader

    from rotordrop import compiled
    from rotordrop.kernel_cache import cache_dir
    compiled.compile_kernels()            # the machine's cache holds the path
    key = cache_dir().name
    cache = tmp_path / "cache"
    shutil.copytree(cache_dir(), cache / key)
    removed = {"structure_energy_terms", "structure_energy_series", "structure_face_series",
               "station_rows"}
    for path in (cache / key).iterdir():
        if path.suffix in (".nbi", ".nbc") and \
                path.name.split(".")[1].rsplit("-", 1)[0] in removed:
            path.unlink()
    for marker in (cache / key / "compiled").glob("pattern-simulate-*.json"):
        marker.unlink()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    proc = subprocess.Popen([sys.executable, "-m", "rotordrop", "simulate", "--duration",
                             "0.01", "--json", "run.json", "--rrd", "run.rrd"], cwd=tmp_path,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()
    assert first.startswith("compiling rotordrop's kernels for this machine, once"), first
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    data = json.loads((tmp_path / "run.json").read_text())
    assert data["status"] == "interrupted" and data["steps"] == 0
    assert RrdReader(str(tmp_path / "run.rrd")).store() is not None
    # index files are named like structure.structure_energy_terms-801.py311.nbi
    indexes = {p.name.split(".")[1].rsplit("-", 1)[0] for p in (cache / key).glob("*.nbi")}
    assert removed <= indexes
    assert list((cache / key / "compiled").glob("pattern-simulate-*.json"))


def test_sigint_inside_a_callback_from_c_is_held_and_delivered_after():
    # What happened in CI, reduced: a KeyboardInterrupt raised inside a Python function that C
    # calls back (LLVM's cache notification; here libc's qsort comparator) cannot propagate, so
    # Python printed "Exception ignored" and the interrupt was lost.
    import ctypes
    import ctypes.util

    from rotordrop.compiled import interrupts_deferred
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    compare_type = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_int),
                                    ctypes.POINTER(ctypes.c_int))
    calls = []

    def compare(a, b):
        if not calls:
            signal.raise_signal(signal.SIGINT)  # Ctrl-C while C is calling back
        calls.append(1)
        return a[0] - b[0]

    values = (ctypes.c_int * 5)(5, 1, 4, 2, 3)
    unraisable = []
    old_hook, sys.unraisablehook = sys.unraisablehook, unraisable.append
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts_deferred():
                libc.qsort(values, len(values), ctypes.sizeof(ctypes.c_int),
                           compare_type(compare))
    finally:
        sys.unraisablehook = old_hook
    assert not unraisable  # nothing was swallowed
    assert list(values) == [1, 2, 3, 4, 5] and len(calls) >= 4  # the C call ran to its end
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _interrupt_sweep_at(tmp_path, delay_s, cache):
    """Start a 2-worker sweep, send SIGINT to its process group ``delay_s`` after it entered
    sweep(), and return (exit code, stderr, seconds it took to stop, output folder)."""
    out = tmp_path / f"s{delay_s:g}"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    args = [sys.executable, "-m", "rotordrop", "sweep", "--control", "velocity",
            "--grid", "force=0:10:5", "--duration", "0.1", "--record-every", "100",
            "--no-rrd", "--no-threshold", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (out / "cases").exists():
        time.sleep(0.001)  # the command is inside sweep(): its imports are done
    time.sleep(delay_s)
    os.killpg(proc.pid, signal.SIGINT)
    sent = time.monotonic()
    _, stderr = proc.communicate(timeout=120)
    return proc.returncode, stderr, time.monotonic() - sent, out


def test_sigint_while_sweep_workers_start(tmp_path):
    # CI caught the parent interrupted halfway through sending a new worker its start-up data:
    # the worker printed "EOFError: Ran out of input" (3 times in 15 before the fix).
    for delay_s in np.linspace(0.0, 0.05, 11):
        code, stderr, took, out = _interrupt_sweep_at(tmp_path, delay_s, tmp_path / "cache")
        assert code == 130, stderr
        assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
        assert not list(out.rglob("*.tmp"))


def test_a_ctrl_c_inside_a_callback_still_stops_a_sweep():
    # 1 of 4 parallel suite runs: the SIGINT landed in an import lock's callback in the parent
    # ("Exception ignored in: _get_module_lock.<locals>.cb"), Python dropped the
    # KeyboardInterrupt there, and the sweep ran to its end and exited 0. A weak reference's
    # callback is such a place, on demand.
    from rotordrop.studies.sweeps import CaseExecutor

    class Thing:
        pass

    thing = Thing()
    ref = weakref.ref(thing, lambda r: signal.raise_signal(signal.SIGINT))
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with CaseExecutor(workers=2):
            del thing  # the callback runs here and raises SIGINT inside it
    assert ref() is None
    assert signal.getsignal(signal.SIGINT) is before


def test_sigint_while_sweep_workers_compile(tmp_path):
    # a fresh cache: the workers compile for ~15 s and are stopped within the grace period
    code, stderr, took, out = _interrupt_sweep_at(tmp_path, 3.0, tmp_path / "cache")
    assert code == 130, stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    assert took < 30, f"the workers took {took:.1f} s to stop"
    assert not list(out.rglob("*.tmp"))


INTERRUPT_DURING_IMPORTS = """
import os, signal, sys, threading
sys.argv = ["rotordrop", "simulate", "--no-rrd", "--duration", "0.001"]
from rotordrop.entry import main  # light: the command itself is imported by main()
assert "numba" not in sys.modules
threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()
main()  # importing numpy, numba and scipy takes 0.5 s or more: the SIGINT lands there
"""


def test_ctrl_c_while_the_command_imports_its_libraries(tmp_path):
    proc = subprocess.run([sys.executable, "-c", INTERRUPT_DURING_IMPORTS], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == "rotordrop: interrupted\n"
