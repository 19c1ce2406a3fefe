"""``python -m drake_landing.calibrate``: the command is :mod:`drake_landing.cli.calibrate`."""

import sys

from drake_landing.cli.calibrate import main

if __name__ == "__main__":
    sys.exit(main())
