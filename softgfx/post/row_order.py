"""The order in which the row kernels visit the rows of an image.

Work clusters in a frame (edges, glow, the blocks that changed), and numba hands each thread a
contiguous share of a `prange`'s steps: in image order, one thread can get most of the work. The
FXAA and composite kernels therefore visit row `(i * row_stride(h)) % h` at step `i`, which
spreads each thread's share over the whole image. Rows are independent in those kernels (each is
written by one step only), so the order never changes the bytes.
"""
from __future__ import annotations

import math
from functools import lru_cache


@lru_cache(maxsize=64)
def row_stride(h: int) -> int:
    """A stride coprime to `h` near 0.618 h (1 for h <= 2), so that i -> (i * stride) % h visits
    every row once."""
    h = int(h)
    if h < 1:
        raise ValueError(f"row_stride needs a positive height, got {h}")
    s = max(1, int(round(0.6180339887 * h)))
    while math.gcd(s, h) != 1:
        s += 1
    return s
