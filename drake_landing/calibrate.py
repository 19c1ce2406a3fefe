"""``python -m drake_landing.calibrate``: the command is :mod:`drake_landing.cli.calibrate`.

What else this module held before the package had subpackages still imports from here,
with a DeprecationWarning naming its new home (:mod:`drake_landing._compat`).
"""

import sys

from drake_landing._compat import module_getattr
from drake_landing.cli.calibrate import main

__getattr__ = module_getattr("calibrate")

if __name__ == "__main__":
    sys.exit(main())
