"""The shade cache: per-pixel results of opaque draws that are repeated with identical inputs.

An opaque draw goes through the visibility buffer, so the fragment shaded at pixel (x, y) is the one
of the draw's own triangles that is nearest there (ties broken by the depth function), and what the
program computes for it depends only on the pixel, the mesh, the uniforms and the textures. A draw
made again with byte-identical inputs (a fixed camera's sky and ground, every frame) therefore
shades every pixel it wins to exactly the same values as the last time: those values can be kept.

Two kinds of program are cached:
- a program whose textures are all immutable `Texture`s: its outputs are kept per pixel, and a
  repeated draw copies them instead of interpolating and shading;
- a program split into two stages (`FragmentStages`): `prepare` computes per-pixel values from the
  interpolated inputs and the immutable textures (the material and the lighting), `resolve` turns
  them into the outputs with the textures that change between draws (the shadow map). The prepared
  values are kept; a repeated draw runs only `resolve`. The program's fused `fragment` must compute
  exactly prepare-then-resolve (softgfx.shader writes all three kernels from the same two functions).

A cache entry is made the second time the same key is seen (draws that change every time never pay
for one). Each pixel is prepared the first time the draw wins it, so pixels uncovered later (the ship
moving away) fill in as they appear. The result is bit-identical to shading without the cache: the
tests render flights both ways and compare the bytes.

Kernel signatures of the stages:
    prepare(fragments, uniforms, texels, infos, values (F, C) f32)   (fragments: see softgfx.pipeline)
    resolve(fx, fy, values (H, W, C) f32, uniforms, texels, infos, targets)
`resolve` writes all four channels of every bound colour target (targets[k], k < len(targets), each
(H, W, 4) f32) at each fragment's pixel: cached draws bypass the fragment arrays and the merge (they
are opaque, with every channel written; other draws are not cached).
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from numba import prange

from .blocks import BLOCK
from .jit import kernel, refcount_free
from .work_order import ROWS_PER_CALL

MAX_SEEN_KEYS = 64          # keys remembered while waiting for their second use
DEFAULT_BUDGET_BYTES = 512 << 20  # per framebuffer; least recently used entries go first


@dataclass(frozen=True)
class FragmentStages:
    """The two stages of a cacheable fragment program (see the module docstring).

    `width`: floats prepared per pixel; `resolve_textures`: the names of the program's textures that
    only `resolve` reads (they may change between draws; every other texture must be immutable).
    `footprint` (optional): a kernel telling which texels of the first resolve texture a pixel's
    resolve reads, for softgfx.damage:

        footprint(fx, fy, values (H, W, C) f32, info (the texture's info), rects (R, C, 4) int32)

    grows rects[by, bx] (x0, y0, x1, y1 inclusive, in the texture's blocks of softgfx.blocks, empty while
    x1 < x0) of the screen block of each pixel (fx[i], fy[i]) to hold the blocks its resolve reads.
    """

    prepare: object
    resolve: object
    width: int
    resolve_textures: tuple = ()
    footprint: object = None


class CacheEntry:
    """The kept values of one key: per-pixel arrays and which pixels hold a value."""

    def __init__(self, height: int, width: int, channels: list[int]):
        self.valid = np.zeros((height, width), np.uint8)
        self.values = [np.zeros((height, width, c), np.float32) for c in channels]
        # Set once the draw was shaded with nothing scissored away inside its box: from then on every
        # pixel it wins holds a value (softgfx.damage relies on it).
        self.complete = False
        # Per screen block (softgfx.blocks), the texel blocks of the resolve texture its kept pixels read
        # (FragmentStages.footprint; made on first use).
        self.footprints = None

    def footprint_rects(self) -> np.ndarray:
        if self.footprints is None:
            h, w = self.valid.shape
            self.footprints = np.empty((-(-h // BLOCK), -(-w // BLOCK), 4), np.int32)
            self.footprints[..., :2] = np.iinfo(np.int32).max
            self.footprints[..., 2:] = -1
        return self.footprints

    @property
    def nbytes(self) -> int:
        return self.valid.nbytes + sum(v.nbytes for v in self.values) + (
            self.footprints.nbytes if self.footprints is not None else 0)


class ShadeCache:
    """The entries of one framebuffer, keyed on everything a draw's shading depends on."""

    def __init__(self, budget_bytes: int = DEFAULT_BUDGET_BYTES):
        self.budget_bytes = int(budget_bytes)
        self.entries: OrderedDict = OrderedDict()
        self.seen: OrderedDict = OrderedDict()

    def lookup(self, key, height: int, width: int, channels: list[int]) -> CacheEntry | None:
        """The entry for `key`; made on the key's second use, None on its first."""
        entry = self.entries.get(key)
        if entry is not None:
            self.entries.move_to_end(key)
            return entry
        if key not in self.seen:
            self.seen[key] = None
            if len(self.seen) > MAX_SEEN_KEYS:
                self.seen.popitem(last=False)
            return None
        del self.seen[key]
        entry = CacheEntry(height, width, channels)
        if entry.nbytes > self.budget_bytes:
            return None
        self.entries[key] = entry
        while sum(e.nbytes for e in self.entries.values()) > self.budget_bytes:
            self.entries.popitem(last=False)
        return entry

    def clear(self) -> None:
        self.entries.clear()
        self.seen.clear()

    @property
    def nbytes(self) -> int:
        return sum(e.nbytes for e in self.entries.values())


MISS_CHUNK = 4096  # fragments per chunk of the parallel miss search


@kernel(parallel=True)
def find_misses(fx, fy, valid, misses):
    """Indices (in order) of the fragments whose pixel holds no kept value; returns their count.

    Chunks of fragments are counted in parallel, then each writes at its prefix-sum offset, so the
    order is the fragments' order whatever the number of threads."""
    n = fx.shape[0]
    chunks = (n + MISS_CHUNK - 1) // MISS_CHUNK
    counts = np.empty(chunks + 1, np.int64)
    counts[0] = 0
    for c in prange(chunks):
        k = 0
        for i in range(c * MISS_CHUNK, min(n, (c + 1) * MISS_CHUNK)):
            if valid[np.uint64(fy[i]), np.uint64(fx[i])] == 0:   # (unsigned, as in store)
                k += 1
        counts[c + 1] = k
    for c in range(chunks):
        counts[c + 1] += counts[c]
    if counts[chunks] == 0:
        return 0  # every pixel kept (the usual case once a draw has been seen)
    for c in prange(chunks):
        k = counts[c]
        for i in range(c * MISS_CHUNK, min(n, (c + 1) * MISS_CHUNK)):
            if valid[np.uint64(fy[i]), np.uint64(fx[i])] == 0:   # (unsigned, as in store)
                misses[k] = i
                k += 1
    return counts[chunks]


@kernel(parallel=True)
def store(fx, fy, src, dst, valid):
    """dst[fy[i], fx[i]] = src[i] and mark the pixel; fragments come one per pixel (no races)."""
    nc = src.shape[1]
    for i in prange(fx.shape[0]):
        x = np.uint64(fx[i])   # (pixel indices are never negative: unsigned ones spare numba's
        y = np.uint64(fy[i])   # wraparound test on every access)
        for c in range(nc):
            dst[y, x, c] = src[i, c]
        valid[y, x] = 1


@kernel(parallel=True)
def copy_kept(fx, fy, kept, targets):
    """targets[k][fy[i], fx[i]] = kept[k][fy[i], fx[i]] (RGBA): kept outputs into the colour targets."""
    n = fx.shape[0]
    for r in prange((n + ROWS_PER_CALL - 1) // ROWS_PER_CALL):
        _copy_kept_run(r * ROWS_PER_CALL, min(n, (r + 1) * ROWS_PER_CALL), fx, fy, kept, targets)


@refcount_free
def _copy_kept_run(lo, hi, fx, fy, kept, targets):
    """copy_kept's fragments lo .. hi - 1."""
    for i in range(lo, hi):
        x = np.uint64(fx[i])   # (unsigned, as in store)
        y = np.uint64(fy[i])
        for k in range(len(targets)):
            for c in range(4):
                targets[k][y, x, c] = kept[k][y, x, c]


@kernel()
def prefix_sum_2d(mask):
    """The 2-D prefix sum of a uint8 mask (R, C), as int64 (R + 1, C + 1): entry [y, x] counts the
    marked cells above and to the left of it (row 0 and column 0 are 0)."""
    rows, cols = mask.shape[0], mask.shape[1]
    out = np.zeros((rows + 1, cols + 1), np.int64)
    for y in range(rows):
        run = 0
        for x in range(cols):
            run += mask[y, x] != 0
            out[y + 1, x + 1] = out[y, x + 1] + run
    return out


@kernel()
def footprint_hits(rects, bx0, by0, bx1, by1, changed_sum, out):
    """out[by, bx] = 1 for the screen blocks in [bx0, bx1] x [by0, by1] whose footprint rectangle
    (rects, see FragmentStages.footprint) holds a changed texel block. `changed_sum` is the 2-D
    prefix sum of the changed-block mask, (R + 1, C + 1): the count in a rectangle is four reads."""
    rows = changed_sum.shape[0] - 1
    cols = changed_sum.shape[1] - 1
    for by in range(by0, by1 + 1):
        for bx in range(bx0, bx1 + 1):
            x0 = max(rects[by, bx, 0], 0)
            y0 = max(rects[by, bx, 1], 0)
            x1 = min(rects[by, bx, 2], cols - 1)
            y1 = min(rects[by, bx, 3], rows - 1)
            if x1 < x0 or y1 < y0:
                continue
            n = changed_sum[y1 + 1, x1 + 1] - changed_sum[y0, x1 + 1] - changed_sum[y1 + 1, x0] + changed_sum[y0, x0]
            if n > 0:
                out[by, bx] = 1
