"""Atomic file output: every file rotordrop writes appears whole or not at all."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _replace_atomic(path: Path, write) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.chmod(tmp, 0o666 & ~_umask())  # as open() would create it, not mkstemp's 0600
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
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
