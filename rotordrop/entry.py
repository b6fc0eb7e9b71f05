"""The ``rotordrop`` command's entry point: it imports the command (numpy, numba, scipy: about
a second) with Ctrl-C handled, so that an interrupt at any moment exits with 130 and one line,
never a traceback."""

import signal
import sys

EXIT_INTERRUPTED = 130


def _import_command():
    """The command's ``main``, imported with Ctrl-C noted: an interrupt that lands inside a
    C extension's own import (numpy's of ``datetime``) can come out of it as an ImportError,
    not a KeyboardInterrupt, so any failure of the import after a SIGINT is the interrupt."""
    interrupted = []

    def on_interrupt(signum, frame):
        interrupted.append(signum)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, on_interrupt)
    try:
        from .cli import main as command
    except Exception:
        if interrupted:
            raise KeyboardInterrupt from None
        raise
    finally:
        signal.signal(signal.SIGINT, previous)
    return command


def main() -> None:
    """Console-script and ``python -m rotordrop`` entry point."""
    try:
        command = _import_command()
        code = command()
    except KeyboardInterrupt:
        sys.stderr.write("rotordrop: interrupted\n")
        code = EXIT_INTERRUPTED
    sys.exit(code)
