"""``python -m rotordrop``: the same command as ``rotordrop``."""

from .entry import main

main()
