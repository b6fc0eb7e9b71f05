"""The two kinds of failure that rotordrop reports in one line: bad input and outputs that cannot
be written.

:class:`ParameterError` is bad input (the command exits with 2, before any work);
:class:`OutputError` a file that could not be written while or after a run (exit 4). Both carry
a message of one line that names the parameter or the file, the value and what is allowed.
"""


class ParameterError(ValueError):
    """Bad input: the message is one line naming the parameter, the value and what is allowed."""


class OutputError(OSError):
    """An output that could not be written: the message names the file and the reason."""
