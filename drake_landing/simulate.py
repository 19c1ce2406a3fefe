"""``python -m drake_landing.simulate``: the command is :mod:`drake_landing.cli.simulate`."""

import sys

from drake_landing.cli.simulate import main

if __name__ == "__main__":
    sys.exit(main())
