# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The state NumPy's ``default_rng(entropy)`` starts its PCG64 in, computed in one compiled
call: SeedSequence's hash of the entropy (NumPy's ``bit_generator.SeedSequence``, after
Melissa O'Neill's ``seed_seq``), four 64-bit words of its ``generate_state``, and PCG64's
seeding from them (``pcg64_set_seed``). NumPy does that in some 40 us a call, which the
per-frame noise of every seeded system paid; :mod:`drake_landing.common.rng` uses it.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`).
"""

import cython

M32 = cython.declare(cython.ulonglong, 0xFFFFFFFF)
INIT_A = cython.declare(cython.ulonglong, 0x43b0d7e5)
MULT_A = cython.declare(cython.ulonglong, 0x931e8875)
INIT_B = cython.declare(cython.ulonglong, 0x8b51f9dd)
MULT_B = cython.declare(cython.ulonglong, 0x58f38ded)
MIX_MULT_L = cython.declare(cython.ulonglong, 0xca01f9dd)
MIX_MULT_R = cython.declare(cython.ulonglong, 0x4973f715)
XSHIFT = cython.declare(cython.int, 16)
POOL = cython.declare(cython.int, 4)
MAX_WORDS = cython.declare(cython.int, 32)
# PCG64's 128-bit multiplier, as its high and low 64-bit halves.
PCG_MULT_HI = cython.declare(cython.ulonglong, 2549297995355413924)
PCG_MULT_LO = cython.declare(cython.ulonglong, 4865540595714422341)
M64 = cython.declare(cython.ulonglong, 0xFFFFFFFFFFFFFFFF)


@cython.cfunc
@cython.exceptval(check=False)
def _hashmix(value: cython.ulonglong, hash_const: cython.p_ulonglong) -> cython.ulonglong:
    value = (value ^ hash_const[0]) & M32
    hash_const[0] = (hash_const[0] * MULT_A) & M32
    value = (value * hash_const[0]) & M32
    value ^= value >> XSHIFT
    return value


@cython.cfunc
@cython.exceptval(check=False)
def _mix(x: cython.ulonglong, y: cython.ulonglong) -> cython.ulonglong:
    result: cython.ulonglong = (MIX_MULT_L * x - MIX_MULT_R * y) & M32
    result ^= result >> XSHIFT
    return result


@cython.cfunc
@cython.exceptval(check=False)
def _mul_hi(a: cython.ulonglong, b: cython.ulonglong) -> cython.ulonglong:
    """The high 64 bits of a * b (64 x 64 -> 128), by 32-bit halves."""
    a_lo: cython.ulonglong = a & M32
    a_hi: cython.ulonglong = a >> 32
    b_lo: cython.ulonglong = b & M32
    b_hi: cython.ulonglong = b >> 32
    lo_lo: cython.ulonglong = a_lo * b_lo
    hi_lo: cython.ulonglong = a_hi * b_lo
    lo_hi: cython.ulonglong = a_lo * b_hi
    hi_hi: cython.ulonglong = a_hi * b_hi
    cross: cython.ulonglong = (lo_lo >> 32) + (hi_lo & M32) + lo_hi
    return (hi_hi + (hi_lo >> 32) + (cross >> 32)) & M64


def pcg64_state(entropy) -> tuple:
    """(state, inc) as Python ints of the PCG64 that ``np.random.default_rng(entropy)``
    builds, for a sequence of non-negative ints below 2**64."""
    words = cython.declare(cython.ulonglong[32])
    n: cython.int = 0
    value: object
    for item in entropy:
        value = int(item)
        if value < 0 or value >= 2 ** 64:
            raise ValueError(f"entropy must be in [0, 2**64) (got {value})")
        v: cython.ulonglong = value
        if v == 0:
            if n >= MAX_WORDS:
                raise ValueError("too much entropy")
            words[n] = 0
            n += 1
        while v != 0:
            if n >= MAX_WORDS:
                raise ValueError("too much entropy")
            words[n] = v & M32
            n += 1
            v >>= 32
    pool = cython.declare(cython.ulonglong[4])
    hash_const = cython.declare(cython.ulonglong[1])
    hash_const[0] = INIT_A
    i: cython.int
    j: cython.int
    for i in range(POOL):
        pool[i] = _hashmix(words[i] if i < n else 0, hash_const)
    for i in range(POOL):
        for j in range(POOL):
            if i != j:
                pool[j] = _mix(pool[j], _hashmix(pool[i], hash_const))
    for i in range(POOL, n):
        for j in range(POOL):
            pool[j] = _mix(pool[j], _hashmix(words[i], hash_const))
    # generate_state(4, uint64): eight 32-bit words, paired little-endian.
    out = cython.declare(cython.ulonglong[8])
    h: cython.ulonglong = INIT_B
    d: cython.ulonglong
    for i in range(8):
        d = (pool[i % POOL] ^ h) & M32
        h = (h * MULT_B) & M32
        d = (d * h) & M32
        d ^= d >> XSHIFT
        out[i] = d
    seed_hi: cython.ulonglong = out[0] | (out[1] << 32)
    seed_lo: cython.ulonglong = out[2] | (out[3] << 32)
    seq_hi: cython.ulonglong = out[4] | (out[5] << 32)
    seq_lo: cython.ulonglong = out[6] | (out[7] << 32)
    # pcg64_srandom: inc = (initseq << 1) | 1; state = 0; step; state += initstate; step.
    inc_hi: cython.ulonglong = ((seq_hi << 1) | (seq_lo >> 63)) & M64
    inc_lo: cython.ulonglong = ((seq_lo << 1) | 1) & M64
    s_hi: cython.ulonglong = inc_hi
    s_lo: cython.ulonglong = inc_lo  # 0 * mult + inc
    lo: cython.ulonglong = (s_lo + seed_lo) & M64
    s_hi = (s_hi + seed_hi + (1 if lo < s_lo else 0)) & M64
    s_lo = lo
    # state = state * mult + inc (mod 2^128)
    hi: cython.ulonglong = (_mul_hi(s_lo, PCG_MULT_LO) + s_lo * PCG_MULT_HI
                            + s_hi * PCG_MULT_LO) & M64
    lo = (s_lo * PCG_MULT_LO) & M64
    s_lo = (lo + inc_lo) & M64
    s_hi = (hi + inc_hi + (1 if s_lo < lo else 0)) & M64
    return (int(s_hi) << 64) | int(s_lo), (int(inc_hi) << 64) | int(inc_lo)
