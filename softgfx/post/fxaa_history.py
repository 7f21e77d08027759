"""FXAA quality across frames: decide again only where the luma changed.

What FXAA quality does to a pixel (``fxaa_quality_plan``: keep it, or blend it toward one
neighbour by some weight) depends only on the luma in a cross around it: the 3 x 3
neighbourhood, and the rows y - 1 .. y + 1 out to the columns its edge search reached (a
horizontal edge's search), or the columns x - 1 .. x + 1 out to the rows it reached (a vertical
edge's); the plan says how far that was (``far``).  The colours enter only at the end, in the
blend (``apply_plan``).

``FxaaHistory`` keeps the luma and the plan of every pixel from the last frame, and per block how
far its pixels' plans read.  Each frame:

1. the luma pass compares each new luma with the kept one and marks the 8 x 8 blocks where
   any changed (lumas are never -0, so equal values are equal bits);
2. a block is planned again when a changed block lies within its cross: as many blocks along a
   row as its horizontal edges' searches reached, as many along a column as its vertical
   edges' did (at least one), one block across; every other block read the same luma as when it
   was planned, so it keeps its plans (and how far they read);
3. the composite applies the plans to this frame's colours.

The result is bit-identical to FXAA without history (the tests run sequences of frames both
ways).  The first frame, and any frame after the tuning changed, plans every block.  The
history belongs to one stream of frames of one size: give each its own.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..blocks import BLOCK, BLOCK_SHIFT
from ..jit import kernel, zero_fill
from ..damage import grow_blocks
from ..work_order import spread_stride
from .fxaa import F0, PLAN_COPY, PLAN_N, PLAN_S, apply_plan, contrast_flags, fxaa_quality_plan, luma_of

NO_BLOOM = np.zeros((0, 0), np.uint8)   # output_blocks' bloom_written when there is no bloom term


class FxaaHistory:
    """The kept luma and FXAA plans of a stream of (height, width) frames (see the module doc)."""

    def __init__(self, height: int, width: int):
        self.height, self.width = int(height), int(width)
        if self.height < 1 or self.width < 1:
            raise ValueError(f"FxaaHistory needs a positive size, got {width}x{height}")
        self.luma = np.zeros((self.height, self.width), np.float32)
        self.codes = np.zeros((self.height, self.width), np.uint8)
        self.offsets = np.zeros((self.height, self.width), np.float32)
        blocks = ((self.height + BLOCK - 1) >> BLOCK_SHIFT, (self.width + BLOCK - 1) >> BLOCK_SHIFT)
        # Per pixel row and block column: how far the plans of the block's pixels in that row read
        # along the row (horizontal edges) and along the column (vertical ones), in pixels; each
        # row of the planning kernel writes only its own. (Before any plan: farther than the image.)
        far = self.height + self.width
        self.far_x = np.full((self.height, blocks[1]), far, np.int32)
        self.far_y = np.full((self.height, blocks[1]), far, np.int32)
        self.changed = np.zeros(blocks, np.uint8)
        self.replan = np.ones(blocks, np.uint8)
        self._tuning = None           # the (thresholds, subpix, steps) the kept plans were made with
        self.blocks_planned = 0       # blocks planned again by the last frame (for the bench)
        self.redo = np.ones(blocks, np.uint8)
        self._output = None           # (out, the composite's other inputs) of the last frame
        self.blocks_composited = 0    # blocks of the output composited again by the last frame

    @property
    def blocks(self) -> int:
        return int(self.changed.size)

    def invalidate(self) -> None:
        """Forget the kept plans and output: the next frame plans and composites every block."""
        self._tuning = None
        self._output = None

    def output_blocks(self, out, written, bloom_written, inputs) -> np.ndarray:
        """The blocks of ``out`` to composite again (after ``update``): all of them unless ``out``
        is the array of the last frame and the composite's other ``inputs`` are the same; then the
        replanned blocks, the blocks within one of a written one (a blend reads a neighbour
        pixel) and those whose bloom may have changed (``bloom_written``; NO_BLOOM: none)."""
        redo = self.redo
        last, self._output = self._output, (out, inputs)
        vignette = inputs[-1]
        same = (last is not None and last[0] is out and written is not None and bloom_written is not None
                and last[1][:3] == inputs[:3] and last[1][3] is vignette
                and (vignette is None or not vignette.flags.writeable))
        if not same:
            redo[...] = 1
        else:
            redo[...] = self.replan
            redo |= grow_blocks(written, 1)
            if bloom_written is not NO_BLOOM:
                if bloom_written.shape != redo.shape:
                    raise ValueError(f"bloom_written must be a block mask of shape {redo.shape}")
                redo |= bloom_written != 0
        self.blocks_composited = int(np.count_nonzero(redo))
        return redo

    def update(self, src, tuning, written=None) -> None:
        """The luma of ``src`` into ``self.luma`` and the blocks to plan again into ``self.replan``.

        ``written``: None, or a uint8 mask of the 8 x 8 blocks where ``src`` may differ from the
        frame of the last update (the damage since then); the luma is computed only there."""
        if src.shape[:2] != (self.height, self.width):
            raise ValueError(f"FxaaHistory is for {self.width}x{self.height} frames, got "
                             f"{src.shape[1]}x{src.shape[0]}")
        thr, thr_min, subpix, steps = tuning
        key = (float(thr), float(thr_min), float(subpix), steps.tobytes())
        if written is None or key != self._tuning:
            _luma_changes_kernel(src, self.luma, self.changed, self.replan, False,
                                 spread_stride(self.changed.shape[0]))
        else:
            if not (isinstance(written, np.ndarray) and written.dtype == np.uint8
                    and written.shape == self.changed.shape):
                raise ValueError(f"written must be a uint8 block mask of shape {self.changed.shape}")
            _luma_changes_kernel(src, self.luma, self.changed, written, True,
                                 spread_stride(self.changed.shape[0]))
        if key != self._tuning:
            self.replan[...] = 1
            self._tuning = key
        else:
            _replan_kernel(self.changed, self.far_x, self.far_y, self.replan)
        self.blocks_planned = int(np.count_nonzero(self.replan))


@kernel(parallel=True)
def _luma_changes_kernel(src, luma, changed, written, only_written, stride):
    """luma = the FXAA luma of src; changed[block] = 1 where any luma differs from what luma held.
    With only_written, the blocks not marked in `written` are known unchanged and skipped. Block
    rows in `stride` order (softgfx.work_order: the written blocks cluster)."""
    h, w = src.shape[0], src.shape[1]
    n_rows, n_cols = changed.shape[0], changed.shape[1]
    for i in prange(n_rows):
        br = (np.int64(i) * stride) % n_rows
        y0 = np.int64(br) << BLOCK_SHIFT
        differs = np.empty(w, np.uint8)     # per column, over the block's rows
        zero_fill(differs)
        if only_written:
            for bc in range(n_cols):
                if written[br, bc] == 0:
                    changed[br, bc] = 0
                    continue
                x0 = np.int64(bc) << BLOCK_SHIFT
                x1 = min(x0 + BLOCK, w)
                hit = False
                for y in range(y0, min(y0 + BLOCK, h)):
                    for x in range(x0, x1):
                        v = luma_of(src[y, x, 0], src[y, x, 1], src[y, x, 2])
                        hit |= v != luma[y, x]
                        luma[y, x] = v
                changed[br, bc] = 1 if hit else 0
            continue
        for y in range(y0, min(y0 + BLOCK, h)):
            srow = src[y]
            lrow = luma[y]
            for x in range(w):
                v = luma_of(srow[x, 0], srow[x, 1], srow[x, 2])
                differs[x] |= v != lrow[x]
                lrow[x] = v
        for bc in range(n_cols):
            x0 = np.int64(bc) << BLOCK_SHIFT
            hit = np.uint8(0)
            for x in range(x0, min(x0 + BLOCK, w)):
                hit |= differs[x]
            changed[br, bc] = hit


@kernel(parallel=True)
def _replan_kernel(changed, far_x, far_y, replan):
    """replan[b] = 1 where a changed block lies in b's cross: one block across, and along a row as
    many blocks as b's pixels' plans read along their rows (``far_x``, the most over the block's
    pixel rows, in pixels: ceil(far / BLOCK) blocks reach it from any pixel of the block), along a
    column as many as they read along their columns (``far_y``). Separably: per row, each block's
    distance to the nearest changed block of its row; then per block, whether a row within 1 has
    one within its row radius, or a row within its column radius has one within 1."""
    n_rows, n_cols = changed.shape[0], changed.shape[1]
    h = far_x.shape[0]
    far = n_cols + 2         # farther than any block of the row
    dist = np.empty((n_rows, n_cols), np.int64)
    for br in prange(n_rows):
        row = changed[br]
        near = far           # to the nearest changed block on the left, then on either side
        for bc in range(n_cols):
            near = 0 if row[bc] != 0 else min(near + 1, far)
            dist[br, bc] = near
        near = far
        for bc in range(n_cols - 1, -1, -1):
            near = 0 if row[bc] != 0 else min(near + 1, far)
            dist[br, bc] = min(dist[br, bc], near)
    for br in prange(n_rows):
        y0 = np.int64(br) << BLOCK_SHIFT
        reach_x = np.empty(n_cols, np.int32)   # the most over the block's pixel rows (at least 1)
        reach_y = np.empty(n_cols, np.int32)
        for bc in range(n_cols):
            reach_x[bc] = 1
            reach_y[bc] = 1
        for y in range(y0, min(y0 + BLOCK, h)):
            fx_row = far_x[y]
            fy_row = far_y[y]
            for bc in range(n_cols):
                reach_x[bc] = max(reach_x[bc], fx_row[bc])
                reach_y[bc] = max(reach_y[bc], fy_row[bc])
        for bc in range(n_cols):
            # (a row with no changed block keeps `far`, beyond any radius)
            radius_x = min((np.int64(reach_x[bc]) + BLOCK - 1) >> BLOCK_SHIFT, n_cols)
            radius_y = min((np.int64(reach_y[bc]) + BLOCK - 1) >> BLOCK_SHIFT, n_rows)
            hit = False
            for r in range(max(br - 1, 0), min(br + 2, n_rows)):
                hit |= dist[r, bc] <= radius_x
            for r in range(max(br - radius_y, 0), min(br + radius_y + 1, n_rows)):
                hit |= dist[r, bc] <= 1
            replan[br, bc] = 1 if hit else 0


@njit(cache=True, error_model="numpy")
def plan_row(luma, y, codes_row, offsets_row, far_x_row, far_y_row, replan_row, flags,
             edge_threshold, edge_threshold_min, subpix, steps):
    """Plan again the pixels of row ``y`` that lie in the blocks marked in ``replan_row``: the
    contrast pre-pass of ``fxaa_quality_row`` (when any block of the row is replanned), then
    ``fxaa_quality_plan`` for the pixels that pass it; per replanned block, how far its pixels'
    plans read along the row and along the column goes to ``far_x_row`` and ``far_y_row``."""
    w = luma.shape[1]
    y = np.int64(y)
    n_cols = replan_row.shape[0]
    any_block = False
    for bc in range(n_cols):
        any_block |= replan_row[bc] != 0
    if not any_block:
        return
    contrast_flags(luma, y, flags, edge_threshold, edge_threshold_min)
    for bc in range(n_cols):
        if replan_row[bc] == 0:
            continue
        reach_x = np.int64(1)   # (a copy reads the 3 x 3 neighbourhood)
        reach_y = np.int64(1)
        for x in range(np.int64(bc) << BLOCK_SHIFT, min((np.int64(bc) + 1) << BLOCK_SHIFT, w)):
            code = PLAN_COPY
            offset = F0
            if flags[x]:
                code, offset, far = fxaa_quality_plan(luma, x, y, edge_threshold, edge_threshold_min,
                                                      subpix, steps)
                if code == PLAN_N or code == PLAN_S:
                    reach_x = max(reach_x, far)
                else:
                    reach_y = max(reach_y, far)
            codes_row[x] = code
            offsets_row[x] = offset
        far_x_row[bc] = reach_x   # (at most the image's width or height: a walk's reads are clamped)
        far_y_row[bc] = reach_y


@njit(cache=True, error_model="numpy")
def apply_plan_span(src, y, codes_row, offsets_row, out, x0, x1):
    """Columns [x0, x1) of row ``y`` of ``src`` with their plans applied, into ``out`` ((W, 4)
    float32, the same columns)."""
    y = np.int64(y)
    for x in range(x0, x1):
        r, g, b, a = apply_plan(src, x, y, codes_row[x], offsets_row[x])
        out[x, 0] = r
        out[x, 1] = g
        out[x, 2] = b
        out[x, 3] = a
