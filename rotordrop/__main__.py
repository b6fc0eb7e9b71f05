"""``python -m rotordrop``: the same command as ``rotordrop``."""

from .cli import entry_point

entry_point()
