"""Output merging: shaded fragments into colour targets.

- `write_visible`: fragments of opaque draws, one per pixel (they come from the visibility buffer),
  written in parallel (no two fragments share a pixel).
Both take the outputs and the targets of a draw as tuples (multiple render targets in one pass).
- `blend_ordered`: fragments of blended draws, merged tile by tile in submission order (a tile's
  fragments are contiguous and owned by one thread): replace, alpha blending (SRC_ALPHA,
  ONE_MINUS_SRC_ALPHA on all four channels, as glBlendFunc) or additive (ONE, ONE).
Only channels whose mask entry is set are written (glColorMask); `keep[i] == 0` discards fragment i.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from .jit import kernel, refcount_free
from .raster import PARALLEL_FROM_TILES, busy_tiles, heaviest_first
from .work_order import ROWS_PER_CALL

BLEND_NONE, BLEND_ALPHA, BLEND_ADD = 0, 1, 2


@kernel(parallel=True)
def write_visible(fx, fy, srcs, keep, targets, mask):
    """srcs[k][i] into targets[k] at fragment i's pixel, for every bound target k (a tuple each)."""
    n = fx.shape[0]
    for r in prange((n + ROWS_PER_CALL - 1) // ROWS_PER_CALL):
        _write_run(r * ROWS_PER_CALL, min(n, (r + 1) * ROWS_PER_CALL), fx, fy, srcs, keep, targets, mask)


@refcount_free
def _write_run(lo, hi, fx, fy, srcs, keep, targets, mask):
    """write_visible's fragments lo .. hi - 1 (taking a target out of its tuple counts no references here)."""
    for j in range(lo, hi):
        # Fragment and pixel indices are never negative: unsigned ones spare numba's wraparound
        # test on every access.
        i = np.uint64(j)
        if keep[i] == 0:
            continue
        x = np.uint64(fx[i])
        y = np.uint64(fy[i])
        for k in range(len(srcs)):
            src = srcs[k]
            target = targets[k]
            for c in range(4):
                if mask[c]:
                    target[y, x, c] = src[i, c]


@refcount_free
def _blend_tile(t, tile_frag_offsets, fx, fy, srcs, keep, targets, mask, mode):
    """Tile t's fragments in order into every bound target."""
    one = np.float32(1.0)
    for j in range(tile_frag_offsets[t], tile_frag_offsets[t + 1]):
        i = np.uint64(j)   # (unsigned indices, as in _write_run)
        if keep[i] == 0:
            continue
        x = np.uint64(fx[i])
        y = np.uint64(fy[i])
        for k in range(len(srcs)):
            src = srcs[k]
            target = targets[k]
            a = src[i, 3]
            for c in range(4):
                if not mask[c]:
                    continue
                s = src[i, c]
                if mode == BLEND_ALPHA:
                    target[y, x, c] = s * a + target[y, x, c] * (one - a)
                elif mode == BLEND_ADD:
                    target[y, x, c] = s + target[y, x, c]
                else:
                    target[y, x, c] = s


@kernel(parallel=True)
def blend_ordered(tile_frag_offsets, fx, fy, srcs, keep, targets, mask, mode, threads):
    """Each tile's fragments in order into every bound target (srcs[k] into targets[k]); in
    parallel from raster.PARALLEL_FROM_TILES tiles with fragments on, the tiles dealt to `threads`
    lanes, most fragments first (raster.heaviest_first; a tile's pixels are its own: the same
    bytes either way)."""
    tiles = tile_frag_offsets.shape[0] - 1
    if busy_tiles(tile_frag_offsets) >= PARALLEL_FROM_TILES:
        load = np.empty(tiles, np.int64)
        for t in range(tiles):
            n = tile_frag_offsets[t + 1] - tile_frag_offsets[t]
            load[t] = n if n > 0 else -1
        order = heaviest_first(load)
        lanes = max(threads, 1)
        for lane in prange(lanes):
            for k in range(lane, order.shape[0], lanes):
                _blend_tile(order[k], tile_frag_offsets, fx, fy, srcs, keep, targets, mask, mode)
    else:
        for t in range(tiles):
            _blend_tile(t, tile_frag_offsets, fx, fy, srcs, keep, targets, mask, mode)
