# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The board-presence test's corner response in one compiled pass over a grey frame
(:func:`drake_landing.cues.board_presence.saddle_corners`, its one implementation): at
each point between four 2 x 2 quadrants of pixels, half of
``|TL + BR - TR - BL| - |TL - BR| - |TR - BL|`` (quadrant means, grey levels), about the
black-white contrast across a checkerboard corner and nothing across an edge, an L-shaped
corner or a T-junction; the same of four 2 x 2 blocks 2 px above, below, left and right of
the point (``|N + S - E - W| - |N - S| - |E - W|``), which sees a corner turned by 45 deg
that the quadrants straddle; the larger of the two; then the 5 x 5 local maxima above a
contrast.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`).
"""

import cython
import numpy as np

HALF = cython.declare(cython.int, 2)  # corner_detection.SADDLE_HALF_PX
REACH = cython.declare(cython.int, 2)  # the local maximum's 5 x 5 neighbourhood


@cython.cfunc
@cython.inline
@cython.exceptval(check=False)
def _saddle(p: cython.int, q: cython.int, s: cython.int, t: cython.int) -> cython.int:
    """|p + q - s - t| - |p - q| - |s - t|: opposite blocks (p, q) and (s, t) that agree
    within each pair and differ between them."""
    a: cython.int = (p + q) - (s + t)
    b: cython.int = p - q
    c: cython.int = s - t
    return (a if a >= 0 else -a) - (b if b >= 0 else -b) - (c if c >= 0 else -c)


@cython.cfunc
@cython.exceptval(check=False)
def _response_row(sums: cython.short[:, ::1], response: cython.float[:, ::1],
                  y: cython.Py_ssize_t, rw: cython.Py_ssize_t, turned: cython.bint,
                  threshold: cython.int) -> cython.void:
    """One row of the response map: the quadrants' saddle, and (turned: the row's blocks
    above and below lie in the frame) the turned blocks' wherever theirs do too; without
    a branch in the inner loop, which the compiler turns into vector instructions."""
    x: cython.Py_ssize_t
    v: cython.int
    d: cython.int
    first: cython.Py_ssize_t = 1 if turned else rw
    last: cython.Py_ssize_t = rw - 2 if turned else rw
    for x in range(min(first, rw)):
        v = _saddle(sums[y, x], sums[y + HALF, x + HALF], sums[y, x + HALF],
                    sums[y + HALF, x])
        response[y, x] = 0.125 * v if v > threshold else 0.0
    for x in range(first, last):
        v = _saddle(sums[y, x], sums[y + HALF, x + HALF], sums[y, x + HALF],
                    sums[y + HALF, x])
        d = _saddle(sums[y - 1, x + 1], sums[y + 3, x + 1], sums[y + 1, x - 1],
                    sums[y + 1, x + 3])
        v = d if d > v else v
        response[y, x] = 0.125 * v if v > threshold else 0.0
    for x in range(max(last, first), rw):
        v = _saddle(sums[y, x], sums[y + HALF, x + HALF], sums[y, x + HALF],
                    sums[y + HALF, x])
        response[y, x] = 0.125 * v if v > threshold else 0.0


def saddle_peaks(grey: cython.const[cython.uchar][:, ::1], min_contrast: cython.float,
                 max_peaks: cython.int, turned: cython.bint = True) -> tuple:
    """(xs, ys, responses) of the local maxima (ties kept) of the response above
    min_contrast (turned: the larger of the quadrants' and the turned blocks'), at most
    max_peaks of them (the first found, row by row: the caller keeps the strongest of a
    frame with more); (x, y) index the response map, whose point is (x + 1.5, y + 1.5) px
    in the frame."""
    h: cython.Py_ssize_t = grey.shape[0]
    w: cython.Py_ssize_t = grey.shape[1]
    rh: cython.Py_ssize_t = h - HALF - 1
    rw: cython.Py_ssize_t = w - HALF - 1
    if rh <= 0 or rw <= 0:
        return np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros(0, np.float32)
    response_np = np.empty((rh, rw), np.float32)  # every value written below
    response: cython.float[:, ::1] = response_np
    # The 2 x 2 sums (0..1020) of every pixel's block, then the response from four of them
    # in integers: 8 times the contrast (a sum is 4 times a quadrant's mean, the response
    # half of the difference).
    sums_np = np.zeros((h - 1, w - 1), np.int16)  # (0..1020)
    sums: cython.short[:, ::1] = sums_np
    y: cython.Py_ssize_t
    x: cython.Py_ssize_t
    for y in range(h - 1):
        for x in range(w - 1):
            sums[y, x] = grey[y, x] + grey[y, x + 1] + grey[y + 1, x] + grey[y + 1, x + 1]
    threshold: cython.int = cython.cast(cython.int, 8.0 * min_contrast)
    r: cython.float
    for y in range(rh):
        _response_row(sums, response, y, rw, turned and 1 <= y < rh - 2, threshold)
    xs_np = np.zeros(max_peaks, np.intp)
    ys_np = np.zeros(max_peaks, np.intp)
    rs_np = np.zeros(max_peaks, np.float32)
    xs: cython.Py_ssize_t[::1] = xs_np
    ys: cython.Py_ssize_t[::1] = ys_np
    rs: cython.float[::1] = rs_np
    n: cython.int = 0
    j: cython.Py_ssize_t
    i: cython.Py_ssize_t
    peak: cython.bint
    for y in range(rh):
        for x in range(rw):
            r = response[y, x]
            if r <= 0:
                continue
            peak = True
            for j in range(max(y - REACH, 0), min(y + REACH + 1, rh)):
                for i in range(max(x - REACH, 0), min(x + REACH + 1, rw)):
                    if response[j, i] > r:
                        peak = False
                        break
                if not peak:
                    break
            if peak:
                if n >= max_peaks:
                    return xs_np[:n], ys_np[:n], rs_np[:n]
                xs[n] = x
                ys[n] = y
                rs[n] = r
                n += 1
    return xs_np[:n], ys_np[:n], rs_np[:n]
