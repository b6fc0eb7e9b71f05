"""What every executed page of the user guide runs first, in a hidden cell: a scratch folder of
its own to work in (under ``ROTORDROP_DOCS_SCRATCH``, never the source tree) and the cell magic
``%%shell``, which runs a cell's commands in bash and prints their output at once (IPython's
``%%bash`` prints the chunks as they come, which breaks lines); a command that fails fails the
page, and so the build."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path


def shell(line, cell):
    """The ``%%shell`` cell magic: run ``cell`` in ``bash -eo pipefail``."""
    done = subprocess.run(["bash", "-eo", "pipefail", "-c", cell], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    print(done.stdout, end="")
    if done.returncode:
        raise RuntimeError(f"the command failed with exit code {done.returncode}")


def setup(page: str) -> Path:
    """Work in the page's scratch folder and register ``%%shell``; the folder."""
    from IPython import get_ipython
    scratch = Path(os.environ.get("ROTORDROP_DOCS_SCRATCH", "/tmp/rotordrop-docs")) / page
    scratch.mkdir(parents=True, exist_ok=True)
    os.chdir(scratch)
    get_ipython().register_magic_function(shell, magic_kind="cell")
    return scratch
