"""``python -m drake_landing.estimate``: the command is :mod:`drake_landing.cli.estimate`."""

import sys

from drake_landing.cli.estimate import main

if __name__ == "__main__":
    sys.exit(main())
