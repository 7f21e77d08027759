"""The order in which parallel kernels visit the rows or tiles of an image.

Work clusters in a frame (the ship, the hologram, edges, the blocks that changed), and numba hands
each thread a contiguous share of a `prange`'s steps: in image order, one thread can get most of
the work. Handing the steps out one at a time instead (numba's parallel_chunksize) costs a
synchronisation per step and measured no better. So the visibility gather's rows, setup's chunks
of triangles, the FXAA luma's block rows and the FXAA and composite row kernels visit item
`(i * spread_stride(n)) % n` at step `i`, which spreads each thread's share over the whole image
(or the whole batch). The tile kernels (softgfx.raster, softgfx.merge), whose work sits in a few
tiles, know each tile's load (its triangles or fragments): they deal the busy tiles, heaviest
first, round-robin to the threads (`raster.heaviest_first`). Items are independent in those
kernels (each is written by one step only, and results are stored by item, not by step), so the
order never changes the bytes.

The bloom's passes keep image order: a vertical pass reads each row's eight neighbours, which the
rows just before it brought into the cache (in spread order its span passes measured 10-40%
slower). They balance the threads instead by splitting the rows into contiguous runs of about equal
work (softgfx.post.blur); the span scan, which reads one row per step, takes the spread order.
"""
from __future__ import annotations

import math
from functools import lru_cache

# Items (rows, fragments) a thread handles per call of a parallel loop's body when that body is a
# softgfx.jit.refcount_free function (softgfx.shader's generated loops, softgfx.merge): enough to
# make the call's cost vanish, few enough to spread a small batch over the threads.
ROWS_PER_CALL = 256


@lru_cache(maxsize=64)
def spread_stride(h: int) -> int:
    """A stride coprime to `h` near 0.618 h (1 for h <= 2), so that i -> (i * stride) % h visits
    each of 0 .. h - 1 once."""
    h = int(h)
    if h < 1:
        raise ValueError(f"spread_stride needs a positive count, got {h}")
    s = max(1, int(round(0.6180339887 * h)))
    while math.gcd(s, h) != 1:
        s += 1
    return s
