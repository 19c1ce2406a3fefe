"""``python -m drake_landing.simulate``: the command is :mod:`drake_landing.cli.simulate`.

What else this module held before the package had subpackages still imports from here,
with a DeprecationWarning naming its new home (:mod:`drake_landing._compat`).
"""

import sys

from drake_landing._compat import module_getattr
from drake_landing.cli.simulate import main

__getattr__ = module_getattr("simulate")

if __name__ == "__main__":
    sys.exit(main())
