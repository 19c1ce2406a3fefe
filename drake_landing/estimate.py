"""``python -m drake_landing.estimate``: the command is :mod:`drake_landing.cli.estimate`.

What else this module held before the package had subpackages still imports from here,
with a DeprecationWarning naming its new home (:mod:`drake_landing._compat`).
"""

import sys

from drake_landing._compat import module_getattr
from drake_landing.cli.estimate import main

__getattr__ = module_getattr("estimate")

if __name__ == "__main__":
    sys.exit(main())
