"""3x3 percentage-closer filtering of a depth texture, and the texel blocks that lookup reads.

`pcf3x3` counts the taps at whole-texel offsets (up to TAP_RADIUS each way) around the texel
holding (u, v) whose depth is nearer than a reference; `pcf3x3_blocks` gives the blocks
(softgfx.blocks) of texels those taps can read, for a shade cache's footprint (see
FragmentStages.footprint). Both are stated here, next to each other, so that they cannot drift
apart. Shaders call these and never decode a texture's info vector themselves.
"""
from __future__ import annotations

import numpy as np

from .blocks import BLOCK_SHIFT
from .jit import inlined, refcount_free
from .shading import F0, F1, dot3
from .texture import (INFO_BORDER, INFO_CHANNELS, INFO_CLEAN_COLS, INFO_CLEAN_MASK, INFO_CLEAN_SHIFT,
                      INFO_CLEAN_VALUE, INFO_HEADER, INFO_SCALE, INFO_WRAP_S, INFO_WRAP_T, WRAP_MODES,
                      texel_fetch)

TAP_RADIUS = 1                       # taps at offsets -1, 0, 1 on each axis: 3 x 3
TAPS = (2 * TAP_RADIUS + 1) ** 2
NINTH = np.float32(1.0 / TAPS)       # the weight of one tap
FOOTPRINT_MARGIN = 1                 # pcf3x3_blocks reaches one texel beyond the taps, for safety
NO_LOOKUP = np.float32(-np.inf)      # a reference nothing is nearer than: lit, without a lookup
WRAP_BORDER = float(WRAP_MODES["clamp_to_border"])


@inlined
def _looks_up(u, v, ref):
    """Whether pcf3x3 reads the texture: not for a NO_LOOKUP reference, nor for a coordinate that
    is NaN or too far out to turn into a texel index (it answers 0 then)."""
    return ref != NO_LOOKUP and abs(u) < np.float32(1e6) and abs(v) < np.float32(1e6)


@refcount_free
def pcf3x3(texels, info, u, v, ref):
    """Fraction of the TAPS taps (whole-texel offsets around the texel holding (u, v)) of a
    one-channel texture (texels, info) nearer than `ref` (0 = none). Outside the texture the taps
    read as its wrap modes say (a clamp-to-border depth map: its border depth)."""
    if not _looks_up(u, v, ref):
        return F0
    size_x = np.float32(info[INFO_HEADER])
    size_y = np.float32(info[INFO_HEADER + 1])
    ix = np.int64(np.floor(u * size_x))
    iy = np.int64(np.floor(v * size_y))
    w = np.int64(size_x)
    h = np.int64(size_y)
    occluded = F0
    if TAP_RADIUS <= ix < w - TAP_RADIUS and TAP_RADIUS <= iy < h - TAP_RADIUS \
            and np.int64(info[INFO_CHANNELS]) == 1 and info[INFO_SCALE] == 1.0:
        # All taps inside the texture: read the depths directly, unless a depth target's view says
        # that the (at most 2 x 2) blocks they fall in still hold the clear value: then every tap does.
        shift = np.int64(info[INFO_CLEAN_SHIFT])
        if shift > 0:
            mask = np.int64(info[INFO_CLEAN_MASK])
            cols = np.int64(info[INFO_CLEAN_COLS])
            r0 = mask + ((iy - TAP_RADIUS) >> shift) * cols   # (indices >= 0 here: shifts are floor divisions)
            r1 = mask + ((iy + TAP_RADIUS) >> shift) * cols
            c0 = (ix - TAP_RADIUS) >> shift
            c1 = (ix + TAP_RADIUS) >> shift
            if (info[np.uint64(r0 + c0)] == 0.0 and info[np.uint64(r0 + c1)] == 0.0
                    and info[np.uint64(r1 + c0)] == 0.0 and info[np.uint64(r1 + c1)] == 0.0):
                if ref > np.float32(info[INFO_CLEAN_VALUE]):
                    occluded = np.float32(TAPS)
                return occluded * NINTH
        base = np.int64(info[INFO_HEADER + 2])
        for dy in range(-TAP_RADIUS, TAP_RADIUS + 1):
            row = base + (iy + dy) * w + ix
            for dx in range(-TAP_RADIUS, TAP_RADIUS + 1):
                if ref > texels[np.uint64(row + dx)]:   # (unsigned: numba adds no wraparound test)
                    occluded += F1
        return occluded * NINTH
    if (ix < -TAP_RADIUS or ix > w - 1 + TAP_RADIUS or iy < -TAP_RADIUS or iy > h - 1 + TAP_RADIUS) \
            and info[INFO_WRAP_S] == WRAP_BORDER and info[INFO_WRAP_T] == WRAP_BORDER:
        # All taps outside a clamp-to-border texture read the border depth.
        if ref > np.float32(info[INFO_BORDER]):
            occluded = np.float32(TAPS)
        return occluded * NINTH
    for dy in range(-TAP_RADIUS, TAP_RADIUS + 1):
        for dx in range(-TAP_RADIUS, TAP_RADIUS + 1):
            if ref > texel_fetch(texels, info, np.int64(0), ix + dx, iy + dy)[0]:
                occluded += F1
    return occluded * NINTH


@refcount_free
def pcf3x3_blocks(info, u, v, ref):
    """(reads, bx0, by0, bx1, by1): whether pcf3x3(texels, info, u, v, ref) reads the texture at
    all, and if so the blocks (softgfx.blocks; inclusive bounds) of its taps and FOOTPRINT_MARGIN
    more texels each way, clamped to the texture. That holds every texel it reads from a
    clamp-to-edge or clamp-to-border texture (a depth map), not the far edge a repeat wrap reads."""
    if not _looks_up(u, v, ref):
        return False, 0, 0, -1, -1
    size_x = np.float32(info[INFO_HEADER])
    size_y = np.float32(info[INFO_HEADER + 1])
    w = np.int64(size_x)
    h = np.int64(size_y)
    ix = np.int64(np.floor(u * size_x))
    iy = np.int64(np.floor(v * size_y))
    reach = TAP_RADIUS + FOOTPRINT_MARGIN
    bx0 = min(max(ix - reach, 0), w - 1) >> BLOCK_SHIFT
    bx1 = min(max(ix + reach, 0), w - 1) >> BLOCK_SHIFT
    by0 = min(max(iy - reach, 0), h - 1) >> BLOCK_SHIFT
    by1 = min(max(iy + reach, 0), h - 1) >> BLOCK_SHIFT
    return True, bx0, by0, bx1, by1


@inlined
def shadow_lookup(lx, ly, lz, n, l, bias_slope, bias_min):
    """Where a point reads an orthographic light's depth map and the depth it compares against:
    (u, v, ref) for `pcf3x3`.

    (lx, ly, lz) is the point in the light's clip space (w = 1). ref is the point's window depth
    minus the bias max(bias_slope (1 - n.l), bias_min) (n the surface normal, l toward the light);
    beyond the light's far plane (or NaN) ref is NO_LOOKUP: lit. It depends only on the surface,
    not on the map's contents."""
    z = lz * np.float32(0.5) + np.float32(0.5)
    if not (z <= F1):
        return F0, F0, NO_LOOKUP
    u = lx * np.float32(0.5) + np.float32(0.5)
    v = ly * np.float32(0.5) + np.float32(0.5)
    bias = max(bias_slope * (F1 - dot3(n, l)), bias_min)
    return u, v, z - bias
