"""Where the compiled kernels are kept: one folder per machine, keyed by the kernels' sources.

Numba's own ``cache=True`` stamps each function with the content of its own source file only,
and files it under a folder named after that file's absolute path. Both are wrong for
rotordrop's kernels: they inline functions and read layout constants from the other modules of
:mod:`rotordrop.kernels` and of :mod:`rotordrop.stations` (an edit there left a stale kernel in
the cache), and every install
(a virtual environment per nox session, per test copy) compiled everything again.

:class:`SourceKeyedLocator`, installed ahead of Numba's locators when :mod:`rotordrop.kernels`
is imported, files every kernel of those packages under ``ROOT/KEY``:

- ``ROOT`` is ``NUMBA_CACHE_DIR`` where it is set, else the user's cache folder
  (``~/.cache/rotordrop/numba`` on Linux), shared by every process, test worker, nox session
  and virtual environment of the user on the machine;
- ``KEY`` is the SHA-256 of the content of every source file of :mod:`rotordrop.kernels` and of
  :mod:`rotordrop.stations`, and of the versions of Python, NumPy, Numba and llvmlite. An edit
  anywhere in those sources gives a new key, hence a new folder and a compilation; nothing else
  does (two installs of the same commit share one folder wherever they are installed). Inside a
  folder Numba keys each entry further by signature and by the target CPU's name and features,
  so a host build and a ``NUMBA_CPU_NAME=generic`` build sit side by side.

A folder that cannot be written falls back to Numba's own locators. :func:`compiled_marker`
and :func:`compile_lock` serve :mod:`rotordrop.compiled`, which announces a first compilation
and lets only one process at a time compile.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
from functools import lru_cache
from pathlib import Path

# the folders whose sources are the kernels: the engine and its integrators, and the station
# kinds' kernel leaves
KERNEL_DIRS = tuple(Path(__file__).resolve().parent / name for name in ("kernels", "stations"))


@lru_cache(maxsize=None)
def source_key() -> str:
    """The hex SHA-256 of the kernels' sources (every ``*.py`` of :mod:`rotordrop.kernels` and of
    :mod:`rotordrop.stations`, by folder, name and content) and of the Python, NumPy, Numba and
    llvmlite versions."""
    import llvmlite
    import numba
    import numpy

    digest = hashlib.sha256()
    for part in (sys.version, numpy.__version__, numba.__version__, llvmlite.__version__):
        digest.update(part.encode() + b"\0")
    for folder in KERNEL_DIRS:
        for path in sorted(folder.glob("*.py")):
            digest.update(f"{folder.name}/{path.name}".encode() + b"\0" + path.read_bytes()
                          + b"\0")
    return digest.hexdigest()


def cache_root() -> Path:
    """``NUMBA_CACHE_DIR`` where it is set, else the user's cache folder for rotordrop."""
    configured = os.environ.get("NUMBA_CACHE_DIR")
    if configured:
        return Path(configured)
    from numba.misc.appdirs import AppDirs
    return Path(AppDirs(appname="rotordrop", appauthor=False).user_cache_dir) / "numba"


def cache_dir() -> Path:
    """The folder of this source key's compiled kernels (``ROOT/KEY``, 16 hex digits)."""
    return cache_root() / source_key()[:16]


def _target_tag() -> str:
    """A short hash of the CPU target that Numba compiles for (its name and features)."""
    from numba.core.registry import cpu_target
    magic = cpu_target.target_context.codegen().magic_tuple()
    return hashlib.sha256(repr(magic).encode()).hexdigest()[:12]


def compiled_marker(path: str) -> Path:
    """The file that says the kernels of ``path`` (``simulate``, ``adaptive``, ...) were
    compiled into :func:`cache_dir` for this CPU target; it holds each kernel's time (s)."""
    return cache_dir() / "compiled" / f"{path}-{_target_tag()}.json"


def write_marker(path: str, timings: dict[str, float]) -> None:
    """Record that ``path`` is compiled, with its kernels' compile times (s); silently nothing
    where the folder cannot be written (the kernels then compile again next time)."""
    marker = compiled_marker(path)
    try:
        marker.parent.mkdir(parents=True, exist_ok=True)
        tmp = marker.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"seconds": timings}, indent=1))
        os.replace(tmp, marker)
    except OSError:
        pass


@contextlib.contextmanager
def compile_lock(path: str):
    """Hold an exclusive lock (``fcntl.flock``) on compiling the kernels of ``path``, so that of
    several processes starting at once (test workers, sweep workers) one compiles them and the
    others wait and then load them; different paths compile side by side. A no-op where
    locking is unavailable."""
    try:
        import fcntl
        folder = cache_dir() / "compiled"
        folder.mkdir(parents=True, exist_ok=True)
        handle = open(folder / f"{path}.lock", "a")
    except (ImportError, OSError):
        yield
        return
    try:
        fcntl.flock(handle, fcntl.LOCK_EX)
        yield
    finally:
        with contextlib.suppress(OSError):
            fcntl.flock(handle, fcntl.LOCK_UN)
        handle.close()


from numba.core.caching import _CacheLocator  # noqa: E402  (Numba's locator interface)


class SourceKeyedLocator(_CacheLocator):
    """Numba's cache locator for the functions of :mod:`rotordrop.kernels` and
    :mod:`rotordrop.stations`: the folder
    ``ROOT/KEY`` and the source stamp ``KEY`` (see this module's docstring)."""

    def __init__(self, py_func, py_file):
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(cache_dir())

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return source_key()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            if Path(py_file).resolve().parent not in KERNEL_DIRS:
                return None
            self = cls(py_func, py_file)
            self.ensure_cache_path()
        except OSError:
            return None
        return self


def install() -> None:
    """Put :class:`SourceKeyedLocator` first among Numba's cache locators (once); unless the
    user chose locators of their own through ``NUMBA_CACHE_LOCATOR_CLASSES``."""
    from numba.core import caching, config
    if getattr(config, "CACHE_LOCATOR_CLASSES", None):
        return
    # CacheImpl since Numba 0.61, _CacheImpl before
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    locators = impl._locator_classes
    if SourceKeyedLocator not in locators:
        locators.insert(0, SourceKeyedLocator)
