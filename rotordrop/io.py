"""Files in and out. In: every TOML file a user gives (parameters, a rotor, a bearing) is read
by :func:`read_toml`, which says in one line which file could not be read or parsed, and why.
Out: every file rotordrop writes appears whole or not at all; outputs are checked before any
work; a write that fails says which file and why; an output folder is locked while a sweep uses
it.

:class:`OutputError` is what a failed write raises (the message names the file and the reason;
the command exits with 4). :func:`check_file` and :func:`check_folder` probe an output before
any work by creating a temporary file beside it, and raise
:class:`~rotordrop.params.ParameterError` (exit 2). :func:`folder_lock` holds an ``flock`` on
``FOLDER/.rotordrop.lock``, which the kernel releases when the process ends however it ends.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import sys
import tempfile
import tomllib
from pathlib import Path

from .errors import OutputError, ParameterError


def parse_toml(text: str, what: str) -> dict:
    """The tables of TOML ``text``; ParameterError naming ``what`` (the flag or the kind of
    file and its name) where it is not valid TOML."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{what} is not valid TOML: {exc}") from None


def read_toml(path, what: str) -> dict:
    """The tables of the TOML file ``path``; ParameterError naming ``what`` and the path where
    it cannot be read, is not UTF-8 text or is not valid TOML."""
    where = f"{what} {str(path)!r}"
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"{where} cannot be read: {_reason(exc)}") from None
    except UnicodeDecodeError:
        raise ParameterError(f"{where} is not UTF-8 text") from None
    return parse_toml(text, where)


def _reason(exc: BaseException) -> str:
    return exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)


def _probe(folder: Path) -> None:
    fd, tmp = tempfile.mkstemp(prefix=".rotordrop-probe.", suffix=".tmp", dir=folder)
    os.close(fd)
    os.unlink(tmp)


def check_file(path, flag: str) -> Path:
    """Check before any work that ``path`` can be written (its folder created if need be);
    raise ParameterError naming ``flag`` otherwise. Returns the path."""
    path = Path(path)
    try:
        if path.is_dir():
            raise ParameterError(f"{flag} {str(path)!r} cannot be written: it is a folder")
        if path.exists():
            if not os.access(path, os.W_OK):
                raise ParameterError(f"{flag} {str(path)!r} cannot be written: permission "
                                     "denied")
            if not path.is_file():
                return path  # a device such as /dev/null: writable, nothing to probe
        path.parent.mkdir(parents=True, exist_ok=True)
        _probe(path.parent)
    except OSError as exc:
        raise ParameterError(f"{flag} {str(path)!r} cannot be written: {_reason(exc)}") from None
    return path


def check_folder(path, flag: str) -> Path:
    """Check before any work that the folder ``path`` can be created and written; raise
    ParameterError naming ``flag`` otherwise. Returns the path."""
    path = Path(path)
    try:
        if path.exists() and not path.is_dir():
            raise ParameterError(f"{flag} {str(path)!r} cannot be used: it is a file, not a "
                                 "folder")
        path.mkdir(parents=True, exist_ok=True)
        _probe(path)
    except OSError as exc:
        raise ParameterError(f"{flag} {str(path)!r} cannot be written: {_reason(exc)}") from None
    return path


_held: dict[str, int] = {}


@contextlib.contextmanager
def folder_lock(folder, flag: str = "--out"):
    """Hold the folder's lock inside the block (re-entrant in one process); raise
    ParameterError naming the folder and the process that holds it when another does."""
    import fcntl
    folder = Path(folder)
    key = str(folder.resolve())
    if key in _held:
        yield
        return
    folder.mkdir(parents=True, exist_ok=True)
    lock = folder / ".rotordrop.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        holder = os.pread(fd, 4096, 0).decode(errors="replace").strip() or "another process"
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise ParameterError(f"{flag} {str(folder)!r} is in use by a running sweep "
                                 f"({holder}): wait for it to end, or give another folder"
                                 ) from None
        raise
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"pid {os.getpid()}: {' '.join(sys.argv)}".encode(), 0)
    _held[key] = fd
    try:
        yield
    finally:
        del _held[key]
        os.close(fd)  # releases the lock; a killed process's lock is released by the kernel


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _replace_atomic(path: Path, write) -> None:
    if path.exists() and not path.is_file():
        # a device or a pipe (/dev/null, /dev/full): write into it; a rename would replace it
        try:
            with open(path, "wb") as handle:
                write(handle)
                handle.flush()
        except OSError as exc:
            raise OutputError(f"{path} cannot be written: {_reason(exc)}") from exc
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"{path} cannot be written: {_reason(exc)}") from exc
    os.chmod(tmp, 0o666 & ~_umask())  # as open() would create it, not mkstemp's 0600
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise OutputError(f"{path} cannot be written: {_reason(exc)}") from exc
        raise


def remove_stale_temporaries(folder) -> list[Path]:
    """Delete the temporary files that an atomic write killed before its rename (SIGKILL, power
    loss) left in ``folder``; return them. Only for a folder one process writes at a time."""
    stale = [p for p in Path(folder).glob(".*.tmp") if p.is_file()]
    for path in stale:
        path.unlink(missing_ok=True)
    return stale


def write_bytes_atomic(path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    _replace_atomic(Path(path), lambda handle: handle.write(data))


def write_text_atomic(path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_csv_atomic(path, rows, fieldnames) -> None:
    """Write ``rows`` (dicts) as CSV with the columns ``fieldnames`` (other keys ignored) to
    ``path`` atomically."""
    import csv
    import io
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(fieldnames), extrasaction="ignore",
                            lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow(row)
    write_text_atomic(path, buffer.getvalue())


def write_svg_atomic(path, fig) -> None:
    """Write a matplotlib figure as SVG to ``path`` atomically, and close it."""
    import io
    import matplotlib.pyplot as plt
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg")
    plt.close(fig)
    write_text_atomic(path, buffer.getvalue())


def write_json_atomic(path, obj) -> None:
    """Write ``obj`` as indented JSON to ``path`` atomically (non-finite floats as null)."""
    write_text_atomic(path, json.dumps(json_safe(obj), indent=2) + "\n")


def json_safe(obj):
    """``obj`` with NaN and infinities replaced by None and numpy scalars and arrays made plain,
    recursively (JSON has no such numbers)."""
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):
        obj = obj.tolist()
    if isinstance(obj, float):
        return obj if obj == obj and obj not in (float("inf"), float("-inf")) else None
    if isinstance(obj, dict):
        return {key: json_safe(value) for key, value in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(value) for value in obj]
    return obj


def write_with(path, write) -> None:
    """Call ``write(handle)`` on a binary temporary file, then rename it to ``path``."""
    _replace_atomic(Path(path), write)
