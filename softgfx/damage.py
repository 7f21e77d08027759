"""Damage tracking: redraw only the blocks of a frame that can differ from the frame before.

A pixel's final value depends only on the sequence of draws (and clears) that can touch it, on
their inputs, and on the texels of the textures they read. `DamageTracker.update` takes a frame's
commands, prepared but not yet run (`Pipeline.prepare`), and compares them with the last frame's,
run by run between markers, and inside a run position by position:

- where the draws at one position differ (another signature, or one frame has no draw there),
  every block of both of their boxes is damaged; if the markers are not the same ones in the
  same order, everything is;
- a draw equal to the last frame's that reads a dynamic texture damages the blocks where it may
  read texels that changed (`Pipeline.texture_damage`: to the block for shade-cached draws whose
  program tells its footprint, the whole box otherwise); `DepthChanges` tells which blocks of a
  depth target (the shadow map) changed.

Every other block is made, pixel for pixel, of the same draws of the same inputs as in the last
frame, so it already holds its value. The caller sets the mask as the framebuffer's scissor and
runs the frame's clears and draws as usual: the picture is the same bits as redrawing everything
(the tests render flights both ways). The first frame, and a frame whose size or structure is new,
is all damage.

Commands are prepared draws or hashable markers for what else the frame does between them (a
clear: `("clear depth", 1.0)`), which apply to the whole framebuffer. A pixel outside the damage
is covered by the same draws of each run, in the same order, as in the last frame, and the runs
are separated by the same markers: its sequence of commands is the same.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from .blocks import BLOCK, BLOCK_SHIFT
from .jit import kernel
from .pipeline import Pipeline, PreparedDraw
from .targets import DepthTarget, Framebuffer


class DamageTracker:
    """The damaged blocks of each frame drawn into one framebuffer (see the module docstring)."""

    def __init__(self, fb: Framebuffer):
        self.fb = fb
        self._last: list | None = None
        self.mask = np.ones((fb.block_rows, fb.block_cols), np.uint8)
        self.damaged_blocks = self.mask.size   # in the last update (for the bench)

    @property
    def blocks(self) -> int:
        return int(self.mask.size)

    def reset(self) -> None:
        """Forget the last frame: the next one is all damage."""
        self._last = None

    def update(self, pipe: Pipeline, commands: list, texture_changes: dict | None = None) -> np.ndarray:
        """The damage of this frame's `commands`: a uint8 block mask for `fb.scissor`.

        `texture_changes` maps the dynamic textures the draws read to the uint8 masks of their 8x8
        texel blocks that changed since the last frame (a texture left out counts as changed
        everywhere)."""
        changes = texture_changes or {}
        now = [(self._signature(c), c.box if isinstance(c, PreparedDraw) else None, c) for c in commands]
        mask = self.mask
        segments_now, segments_last = _segments(now), _segments(self._last)
        if self._last is None or [m for m, _ in segments_now] != [m for m, _ in segments_last]:
            mask[...] = 1   # the first frame, or the markers (clears) are not the same ones
        else:
            mask[...] = 0
            for (_, cur), (_, old) in zip(segments_now, segments_last):
                for i in range(max(len(cur), len(old))):
                    a = cur[i] if i < len(cur) else None
                    b = old[i] if i < len(old) else None
                    if a is not None and b is not None and a[0] == b[0]:
                        self._texture_damage(pipe, a[2], changes, mask)
                        continue
                    for entry in (a, b):
                        if entry is not None:
                            _mark_box(mask, entry[1])
        self._last = [(sig, box, None) for sig, box, _ in now]
        self.damaged_blocks = int(np.count_nonzero(mask))
        return mask

    def _texture_damage(self, pipe, draw, changes, mask) -> None:
        for t in draw.textures:
            if not t.dynamic:
                continue
            changed = changes.get(t)
            if changed is None:
                _mark_box(mask, draw.box)
            else:
                pipe.texture_damage(self.fb, draw, t, changed, mask)

    def _signature(self, command):
        if isinstance(command, PreparedDraw):
            if command.size != (self.fb.width, self.fb.height):
                raise ValueError("DamageTracker: a draw prepared for another framebuffer size")
            return ("draw", command.signature)
        hash(command)
        return ("marker", command)


def _segments(entries):
    """[(marker before, [draw entries])]: the draws between markers, each run compared with the
    last frame's on its own (a draw added to one run does not shift the next runs)."""
    if entries is None:
        return []
    out = [(None, [])]
    for entry in entries:
        if entry[0][0] == "marker":
            out.append((entry[0], []))
        else:
            out[-1][1].append(entry)
    return out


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


def _mark_box(mask: np.ndarray, box) -> None:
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
        return changed


@kernel(parallel=True)
def _compare_blocks(current, kept, candidates, changed):
    """changed[b] = 1 for the candidate blocks where current differs from kept (bit for bit, NaN
    included); kept follows current there."""
    h, w = current.shape[0], current.shape[1]
    size = BLOCK
    cur_bits = current.view(np.int32)
    kept_bits = kept.view(np.int32)
    for by in prange(candidates.shape[0]):
        for bx in range(candidates.shape[1]):
            if candidates[by, bx] == 0:
                continue
            differs = False
            for y in range(by * size, min((by + 1) * size, h)):
                for x in range(bx * size, min((bx + 1) * size, w)):
                    differs |= cur_bits[y, x] != kept_bits[y, x]
            if differs:
                changed[by, bx] = 1
                for y in range(by * size, min((by + 1) * size, h)):
                    for x in range(bx * size, min((bx + 1) * size, w)):
                        kept[y, x] = current[y, x]
