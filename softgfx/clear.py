"""Clearing render targets: row-parallel fills (numpy's broadcast assignment of an RGBA value runs
on one core at a fraction of the memory bandwidth)."""
from __future__ import annotations

from numba import prange

from .jit import kernel


@kernel(parallel=True)
def fill_color(target, rgba):
    """target (H, W, 4) f32 = rgba (4,) f32 at every pixel."""
    r, g, b, a = rgba[0], rgba[1], rgba[2], rgba[3]
    for y in prange(target.shape[0]):
        for x in range(target.shape[1]):
            target[y, x, 0] = r
            target[y, x, 1] = g
            target[y, x, 2] = b
            target[y, x, 3] = a


@kernel(parallel=True)
def fill_depth(target, value):
    """target (H, W) f32 = value."""
    for y in prange(target.shape[0]):
        for x in range(target.shape[1]):
            target[y, x] = value
