"""Reproducible Gaussian noise inside the kernels: MRG32k3a (L'Ecuyer 1999) in float64.

Every product of the generator is an integer below 2^53, so float64 arithmetic is exact: the
same seed gives the same numbers compiled or not (``NUMBA_DISABLE_JIT=1``), in any thread, on
any CPU. A stream's state is 6 floats plus 2 for the spare normal of the polar method, kept in
the sensor state array (``RNG_WIDTH`` entries); each sensor has its own stream and seed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["RNG_WIDTH", "normal", "seed_stream", "uniform"]

RNG_WIDTH = 8
"""Entries of one stream: the generator's 6 state words, then (has spare, spare normal)."""

_M1 = 4294967087.0
_M2 = 4294944443.0
_A12 = 1403580.0
_A13N = 810728.0
_A21 = 527612.0
_A23N = 1370589.0
_NORM = 1.0 / (_M1 + 1.0)


def seed_stream(seed: int, out: np.ndarray) -> None:
    """Fill ``out`` (RNG_WIDTH,) with a stream's initial state drawn from ``seed`` (numpy's
    SeedSequence, so near seeds give unrelated streams)."""
    words = np.random.SeedSequence(int(seed)).generate_state(6, dtype=np.uint32).astype(float)
    words[0:3] = np.mod(words[0:3], _M1 - 1.0) + 1.0  # in [1, m1 - 1]: never the all-zero state
    words[3:6] = np.mod(words[3:6], _M2 - 1.0) + 1.0
    out[0:6] = words
    out[6] = 0.0
    out[7] = 0.0


@njit(cache=True, error_model="numpy")
def uniform(s: np.ndarray, o: int) -> float:
    """The next uniform in (0, 1) of the stream at s[o : o + RNG_WIDTH]."""
    p1 = _A12 * s[o + 1] - _A13N * s[o]
    p1 -= math.trunc(p1 / _M1) * _M1
    if p1 < 0.0:
        p1 += _M1
    s[o] = s[o + 1]
    s[o + 1] = s[o + 2]
    s[o + 2] = p1
    p2 = _A21 * s[o + 5] - _A23N * s[o + 3]
    p2 -= math.trunc(p2 / _M2) * _M2
    if p2 < 0.0:
        p2 += _M2
    s[o + 3] = s[o + 4]
    s[o + 4] = s[o + 5]
    s[o + 5] = p2
    d = p1 - p2
    if d <= 0.0:
        d += _M1
    return d * _NORM


@njit(cache=True, error_model="numpy")
def normal(s: np.ndarray, o: int) -> float:
    """The next standard normal of the stream at s[o : o + RNG_WIDTH] (Marsaglia's polar
    method; the second normal of each pair is kept as the spare)."""
    if s[o + 6] != 0.0:
        s[o + 6] = 0.0
        return s[o + 7]
    while True:
        v1 = 2.0 * uniform(s, o) - 1.0
        v2 = 2.0 * uniform(s, o) - 1.0
        r2 = v1 * v1 + v2 * v2
        if 0.0 < r2 < 1.0:
            break
    f = math.sqrt(-2.0 * math.log(r2) / r2)
    s[o + 6] = 1.0
    s[o + 7] = v2 * f
    return v1 * f
