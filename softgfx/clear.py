"""Clearing render targets (and marking what draws wrote since): row-parallel fills (numpy's broadcast assignment of an RGBA value runs
on one core at a fraction of the memory bandwidth)."""
from __future__ import annotations

from numba import prange

from .jit import kernel


@kernel(parallel=True)
def fill_color(target, rgba):
    """target (H, W, 4) f32 = rgba (4,) f32 at every pixel (each row as one flat run: a loop of
    vector stores, where indexing [y, x, c] kept them scalar)."""
    w = target.shape[1]
    r, g, b, a = rgba[0], rgba[1], rgba[2], rgba[3]
    for y in prange(target.shape[0]):
        row = target[y].reshape(4 * w)
        for x in range(w):
            row[4 * x] = r
            row[4 * x + 1] = g
            row[4 * x + 2] = b
            row[4 * x + 3] = a


@kernel(parallel=True)
def copy_rows(source, target):
    """target[...] = source[...] for two arrays of one shape (rows copied in parallel)."""
    for y in prange(target.shape[0]):
        target[y] = source[y]


@kernel(parallel=True)
def copy_blocks(source, target, blocks, shift, cols):
    """target = source on the 2^shift x 2^shift pixel blocks whose entry in `blocks` (row-major,
    `cols` per row) is non-zero."""
    h, w = target.shape[0], target.shape[1]
    size = 1 << shift
    rows = (h + size - 1) >> shift
    for by in prange(rows):
        for bx in range(cols):
            if blocks[by * cols + bx] == 0.0:
                continue
            for y in range(by << shift, min((by + 1) << shift, h)):
                for x in range(bx << shift, min((bx + 1) << shift, w)):
                    for c in range(4):
                        target[y, x, c] = source[y, x, c]


@kernel(parallel=True)
def fill_depth(target, value):
    """target (H, W) f32 = value."""
    for y in prange(target.shape[0]):
        for x in range(target.shape[1]):
            target[y, x] = value


@kernel(parallel=False)
def mark_blocks(boxes, shift, cols, masks, offsets):
    """masks[k][offsets[k] + by * cols + bx] = 1 for every 2^shift x 2^shift block a box (x0, y0,
    x1, y1; inside the target) overlaps, in every mask k (a tuple of float64 arrays: the block masks
    of the targets a draw wrote)."""
    for i in range(boxes.shape[0]):
        x0, y0, x1, y1 = boxes[i, 0], boxes[i, 1], boxes[i, 2], boxes[i, 3]
        if x1 <= x0 or y1 <= y0:
            continue
        for by in range(y0 >> shift, ((y1 - 1) >> shift) + 1):
            for bx in range(x0 >> shift, ((x1 - 1) >> shift) + 1):
                for k in range(len(masks)):
                    masks[k][offsets[k] + by * cols + bx] = 1.0


@kernel(parallel=True)
def fill_blocks(target, value, blocks, shift):
    """target[y, x, ...] = value (one float32 per channel: (C,)) on the 2^shift x 2^shift pixel
    blocks marked in `blocks` (block rows x block columns, uint8); target is (H, W, C)."""
    h, w, nc = target.shape[0], target.shape[1], target.shape[2]
    v0 = value[0]
    for by in prange(blocks.shape[0]):
        for bx in range(blocks.shape[1]):
            if blocks[by, bx] == 0:
                continue
            for y in range(by << shift, min((by + 1) << shift, h)):
                if nc == 1:   # (a depth target: one value a pixel, a loop the compiler vectorises)
                    for x in range(bx << shift, min((bx + 1) << shift, w)):
                        target[y, x, 0] = v0
                else:
                    for x in range(bx << shift, min((bx + 1) << shift, w)):
                        for c in range(nc):
                            target[y, x, c] = value[c]
