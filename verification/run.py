"""Run rotordrop's verification checks (``nox -s verify``): see rotordrop/verification.py."""

import sys

from rotordrop.checks.verification import main

if __name__ == "__main__":
    sys.exit(main())
