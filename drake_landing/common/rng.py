"""Per-frame random streams: ``np.random.default_rng(entropy)``'s generator, draw for draw,
without NumPy's 40 us of seeding a call (the seeded systems draw one per frame and tick).

A :class:`StreamRng` re-seeds a PCG64 of its own in place, one per thread (a Dask worker
flies several landings at once in threads): the generator that :meth:`~StreamRng.seeded`
returns is valid until that thread's next call, so draw from it at once.
"""

from __future__ import annotations

import threading

import numpy as np

from drake_landing.common import compiled

_kernel = compiled.load("drake_landing.common.rng_kernel")


class StreamRng(threading.local):
    """A reusable generator that ``seeded(entropy)`` puts where
    ``np.random.default_rng(entropy)`` starts (the same draws), one per thread."""

    def __init__(self):
        self._bits = np.random.PCG64(0)
        self._generator = np.random.Generator(self._bits)

    def seeded(self, entropy) -> np.random.Generator:
        """The generator, seeded from entropy (a sequence of ints in [0, 2**64))."""
        state, inc = _kernel.pcg64_state(entropy)
        self._bits.state = {"bit_generator": "PCG64", "state": {"state": state, "inc": inc},
                            "has_uint32": 0, "uinteger": 0}
        return self._generator
