"""Damage tracking: redraw only the blocks of a frame that can differ from the frame before.

A pixel's final value depends only on the sequence of draws (and clears) that can touch it, on
their inputs, and on the texels of the textures they read. `DamageTracker.update` takes a frame's
commands as (signature, box) entries (`Pipeline.execute` makes them from a recorded scene) and
matches them with the last frame's:

- the clears (which apply to the whole framebuffer) must be the same ones in the same order, or
  everything is damaged; between two clears the draws are matched in order: the common run at the
  start, the common run at the end, and the rest position by position;
- a draw with no equal partner (another signature, or a draw that came or went) damages every
  block of its box; a matched draw that reads a dynamic texture damages the blocks where it may
  read texels that changed (the caller's `texture_damage`).

Matched pairs keep their order in both frames, so a pixel outside the damage is covered by the
same draws, in the same order, between the same clears as in the last frame, and already holds its
value. The caller sets the mask as the framebuffer's scissor and runs the frame's commands as
usual: the picture is the same bits as redrawing everything (the tests render flights both ways).
The first frame, and a frame of a new size, is all damage.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from .blocks import BLOCK, BLOCK_SHIFT
from .jit import kernel
from .targets import DepthTarget


class DamageTracker:
    """The damaged blocks of each frame drawn into one framebuffer (see the module docstring)."""

    def __init__(self, block_rows: int, block_cols: int):
        self._last: list | None = None
        self.mask = np.ones((block_rows, block_cols), np.uint8)
        self.damaged_blocks = self.mask.size   # in the last update (for the bench)

    @property
    def blocks(self) -> int:
        return int(self.mask.size)

    def reset(self) -> None:
        """Forget the last frame: the next one is all damage."""
        self._last = None

    def update(self, entries: list, texture_damage=None) -> np.ndarray:
        """The damage of this frame: a uint8 block mask (the tracker's own array, for a scissor).

        `entries`: (signature, box, draw) per command in order; a clear has box None.
        `texture_damage(draw, mask)` is called for each draw matched with an equal one of the last
        frame, to mark where it may draw differently because a texture it reads changed."""
        mask = self.mask
        now, last = _segments(entries), _segments(self._last)
        if self._last is None or [c for c, _ in now] != [c for c, _ in last]:
            mask[...] = 1   # the first frame, or the clears are not the same ones
        else:
            mask[...] = 0
            for (_, cur), (_, old) in zip(now, last):
                for a, b in _pairs(cur, old):
                    if a is not None and b is not None and a[0] == b[0]:
                        if texture_damage is not None:
                            texture_damage(a[2], mask)
                        continue
                    for entry in (a, b):
                        if entry is not None:
                            mark_box(mask, entry[1])
        self._last = [(sig, box, None) for sig, box, _ in entries]
        self.damaged_blocks = int(np.count_nonzero(mask))
        return mask


def _segments(entries):
    """[(clear before, [draw entries])]: the draws between clears, each run matched on its own."""
    if entries is None:
        return []
    out = [(None, [])]
    for entry in entries:
        if entry[1] is None:
            out.append((entry[0], []))
        else:
            out[-1][1].append(entry)
    return out


def _pairs(cur: list, old: list):
    """(this frame's entry or None, the last frame's or None), in order: the common run at the
    start, then the rest position by position, then the common run at the end (matched from the
    end, so that a draw that came or went in the middle does not shift the draws after it)."""
    n, m = len(cur), len(old)
    head = 0
    while head < n and head < m and cur[head][0] == old[head][0]:
        head += 1
    tail = 0
    while tail < n - head and tail < m - head and cur[n - 1 - tail][0] == old[m - 1 - tail][0]:
        tail += 1
    for i in range(head):
        yield cur[i], old[i]
    for i in range(max(n, m) - head - tail):
        a = cur[head + i] if head + i < n - tail else None
        b = old[head + i] if head + i < m - tail else None
        yield a, b
    for i in range(tail):
        yield cur[n - tail + i], old[m - tail + i]


def grow_blocks(mask: np.ndarray, radius: int) -> np.ndarray:
    """A new uint8 mask: the blocks within `radius` blocks (a square) of a marked one."""
    near = np.ascontiguousarray(mask != 0).view(np.uint8)
    if near.ndim != 2:
        raise ValueError(f"grow_blocks needs a 2-D block mask, got shape {near.shape}")
    out = np.zeros(near.shape, np.uint8)
    _grow_blocks(near, max(int(radius), 0), out)
    return out


@kernel()
def _grow_blocks(near, radius, out):
    """out = 1 within `radius` blocks (a square) of every marked block of `near`. Marked blocks
    are few (the frame's damage), so each fills its square: about 25 writes for a damaged block,
    against a whole-mask numpy pass per shift (27 us for radius 2 at 806x453, now ~2 us)."""
    h, w = near.shape[0], near.shape[1]
    for y in range(h):
        for x in range(w):
            if near[y, x] != 0:
                for yy in range(max(y - radius, 0), min(y + radius + 1, h)):
                    for xx in range(max(x - radius, 0), min(x + radius + 1, w)):
                        out[yy, xx] = 1


def mark_box(mask: np.ndarray, box) -> None:
    x0, y0, x1, y1 = box
    if x1 > x0 and y1 > y0:
        mask[y0 >> BLOCK_SHIFT:((y1 - 1) >> BLOCK_SHIFT) + 1, x0 >> BLOCK_SHIFT:((x1 - 1) >> BLOCK_SHIFT) + 1] = 1


class DepthChanges:
    """Which 8x8 blocks of a depth target changed between calls of `update` (contents compared).

    Only blocks drawn in this frame or the last can differ when both frames cleared to the same
    value; those are compared with a kept copy, and the copy follows."""

    def __init__(self, target: DepthTarget):
        self.target = target
        self._copy = None
        self._drawn = None
        self._clean_value = None
        self.updates = 0          # how many times `update` ran
        self.writes_after = -1    # the target's write count when it last ran
        self.changed = None       # what it returned then

    def update(self, within: np.ndarray | None = None) -> np.ndarray:
        """uint8 (block_rows, block_cols): 1 where the target differs from the last update.

        `within` (a block mask, the scissor the target was drawn under since): no other block was
        written, so only these are compared."""
        t = self.target
        depth = t.array_for_drawing()
        drawn = t.drawn_blocks()
        if self._copy is None or self._clean_value != t.clean_value:
            self._copy = depth.copy()
            changed = np.ones_like(drawn)
        else:
            candidates = (drawn | self._drawn).astype(np.uint8)
            if within is not None:
                candidates &= (within != 0)
            changed = np.zeros_like(drawn)
            _compare_blocks(depth, self._copy, candidates, changed)
        self._drawn = drawn
        self._clean_value = t.clean_value
        self.updates += 1
        self.writes_after = t.writes
        self.changed = changed
        return changed


@kernel(parallel=True)
def _compare_blocks(current, kept, candidates, changed):
    """changed[b] = 1 for the candidate blocks where current differs from kept (bit for bit, NaN
    included); kept follows current there."""
    h, w = current.shape[0], current.shape[1]
    # Flat bit views with unsigned offsets, and one pass that compares and copies: each row of a
    # block is a short loop of loads, XORs and stores that LLVM turns into vector operations
    # (copying a block that did not change writes the bits it already holds).
    cur_bits = current.reshape(h * w).view(np.uint32)
    kept_bits = kept.reshape(h * w).view(np.uint32)
    uw = np.uint64(w)
    for by in prange(candidates.shape[0]):
        y0 = np.uint64(by) << np.uint64(BLOCK_SHIFT)
        y1 = min(y0 + np.uint64(BLOCK), np.uint64(h))
        for bx in range(candidates.shape[1]):
            if candidates[by, bx] == 0:
                continue
            x0 = np.uint64(bx) << np.uint64(BLOCK_SHIFT)
            if x0 >= uw:   # (a mask wider than the target: nothing there)
                break
            n = min(np.uint64(BLOCK), uw - x0)
            bits = np.uint32(0)
            for y in range(y0, y1):
                row = y * uw + x0
                for x in range(n):
                    c = cur_bits[row + x]
                    bits |= c ^ kept_bits[row + x]
                    kept_bits[row + x] = c
            if bits != 0:
                changed[by, bx] = 1
