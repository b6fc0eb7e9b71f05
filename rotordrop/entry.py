"""The ``rotordrop`` command's entry point: it imports the command (numpy, numba, scipy: about
a second) with Ctrl-C handled, so that an interrupt at any moment exits with 130 and one line,
never a traceback."""

import sys

EXIT_INTERRUPTED = 130


def main() -> None:
    """Console-script and ``python -m rotordrop`` entry point."""
    try:
        from .cli import main as command
        code = command()
    except KeyboardInterrupt:
        sys.stderr.write("rotordrop: interrupted\n")
        code = EXIT_INTERRUPTED
    sys.exit(code)
