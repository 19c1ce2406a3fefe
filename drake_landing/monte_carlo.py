"""``python -m drake_landing.monte_carlo``: the command is :mod:`drake_landing.cli.monte_carlo`."""

import sys

from drake_landing.cli.monte_carlo import main

if __name__ == "__main__":
    sys.exit(main())
