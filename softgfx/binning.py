"""Binning: which screen triangles touch which screen tile, in submission order.

A triangle goes into every tile its pixel bounding box overlaps, unless one of its edges rejects the
whole tile (the edge function is negative at the tile's most-inside pixel centre). Tile lists keep the
submission order, so executing each tile's list front to back gives the same result as drawing the
triangles one by one, whatever the number of threads.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .jit import inlined, kernel, zero_fill

from .setup import HALF_PIXEL, SUBPIXEL


@inlined
def _tile_rejected(tx, ty, tbias, s, px0, py0, px1, py1):
    """True if an edge of triangle s excludes every pixel centre of [px0, px1) x [py0, py1)."""
    cx0 = px0 * SUBPIXEL + HALF_PIXEL
    cy0 = py0 * SUBPIXEL + HALF_PIXEL
    cx1 = (px1 - 1) * SUBPIXEL + HALF_PIXEL
    cy1 = (py1 - 1) * SUBPIXEL + HALF_PIXEL
    for k in range(3):
        x1 = tx[s, (k + 1) % 3]
        y1 = ty[s, (k + 1) % 3]
        dx = tx[s, (k + 2) % 3] - x1
        dy = ty[s, (k + 2) % 3] - y1
        # E(p) = dx * (py - y1) - dy * (px - x1) is largest at the corner chosen by the signs.
        px = cx0 if dy > 0 else cx1
        py = cy1 if dx > 0 else cy0
        if dx * (py - y1) - dy * (px - x1) + tbias[s, k] < 0:
            return True
    return False


@njit(cache=True, error_model="numpy")
def _bin(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height, counts, lists, fill):
    n = tbox.shape[0]
    shift = -1   # a power-of-two tile (the default): shifts instead of divisions (boxes are >= 0)
    for k in range(31):
        if tile == 1 << k:
            shift = k
    for s in range(n):
        if shift >= 0:
            t0x = tbox[s, 0] >> shift
            t0y = tbox[s, 1] >> shift
            t1x = (tbox[s, 2] - 1) >> shift
            t1y = (tbox[s, 3] - 1) >> shift
        else:
            t0x = tbox[s, 0] // tile
            t0y = tbox[s, 1] // tile
            t1x = (tbox[s, 2] - 1) // tile
            t1y = (tbox[s, 3] - 1) // tile
        single = t0x == t1x and t0y == t1y
        for ty_ in range(t0y, t1y + 1):
            for tx_ in range(t0x, t1x + 1):
                if not single:
                    px0 = max(tx_ * tile, tbox[s, 0])
                    py0 = max(ty_ * tile, tbox[s, 1])
                    px1 = min(tx_ * tile + tile, tbox[s, 2])
                    py1 = min(ty_ * tile + tile, tbox[s, 3])
                    if _tile_rejected(tx, ty, tbias, s, px0, py0, px1, py1):
                        continue
                t = np.uint64(ty_ * tiles_x + tx_)   # (unsigned: numba adds no wraparound test)
                if fill:
                    lists[np.uint64(counts[t])] = s
                counts[t] += 1


@kernel()
def _bin_all(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height):
    """Count, prefix-sum and fill in one call: (offsets int64[tiles + 1], lists int32[...])."""
    return bin_lists(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height)


@njit(cache=True, error_model="numpy")
def bin_lists(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height):
    """`_bin_all` inside a kernel (raster.raster_fragments bins its draw itself)."""
    tiles = tiles_x * tiles_y
    counts = np.empty(tiles, np.int64)
    zero_fill(counts)
    empty = np.empty(0, np.int32)
    _bin(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height, counts, empty, False)
    offsets = np.empty(tiles + 1, np.int64)
    offsets[0] = 0
    for t in range(tiles):
        offsets[t + 1] = offsets[t] + counts[t]
    lists = np.empty(offsets[tiles], np.int32)
    cursor = offsets[:-1].copy()
    _bin(tx, ty, tbias, tbox, tile, tiles_x, tiles_y, width, height, cursor, lists, True)
    return offsets, lists


def bin_triangles(tris, tile: int, width: int, height: int):
    """Per-tile triangle lists: (offsets int64[tiles + 1], triangle indices int32[...], tiles_x, tiles_y)."""
    tiles_x = -(-width // tile)
    tiles_y = -(-height // tile)
    if not tris.count:
        return np.zeros(tiles_x * tiles_y + 1, np.int64), np.empty(0, np.int32), tiles_x, tiles_y
    offsets, lists = _bin_all(tris.x, tris.y, tris.bias, tris.box, tile, tiles_x, tiles_y, width, height)
    return offsets, lists, tiles_x, tiles_y
