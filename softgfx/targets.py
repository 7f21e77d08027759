"""Render targets: float32 RGBA colour, float32 depth, and framebuffers that group them.

Arrays are (height, width[, 4]) with row 0 at the bottom of the picture (GL window coordinates);
`to_rgb8` and `save_png` flip to image order (top row first).
"""
from __future__ import annotations

import numpy as np

from .clear import copy_blocks, copy_rows, fill_blocks, fill_color, fill_depth, mark_blocks
from .blocks import BLOCK, BLOCK_SHIFT
from .texture import INFO_CLEAN_SHIFT, INFO_CLEAN_COLS, INFO_CLEAN_MASK, INFO_CLEAN_VALUE
from .shade_cache import ShadeCache

MAX_COLOR_TARGETS = 4


def _check_size(width, height):
    from .setup import MAX_VIEWPORT
    if not (isinstance(width, (int, np.integer)) and isinstance(height, (int, np.integer))):
        raise TypeError(f"target size must be integers, got {width!r} x {height!r}")
    if not (1 <= width <= MAX_VIEWPORT and 1 <= height <= MAX_VIEWPORT):
        raise ValueError(f"target size must be within 1..{MAX_VIEWPORT} on each axis, got {width}x{height}")


def note_drawn(targets, boxes: np.ndarray) -> None:
    """Pixel boxes (N, 4: x0, y0, x1, y1, end-exclusive) that draws may have written into each of
    `targets` (of one size): their block masks are marked in one pass over the boxes."""
    if not boxes.shape[0] or not targets:
        return
    for t in targets:
        t.writes += 1
    masks = [m for t in targets for m in t.block_masks()]
    mark_blocks(boxes, BLOCK_SHIFT, targets[0].block_cols, tuple(m for m, _ in masks),
                np.array([o for _, o in masks], np.int64))


class _Target:
    """Reading `data` first runs any draws still deferred on a framebuffer that uses this target.

    `writes` counts what may have changed its pixels (draws, clears, taking `data`): the
    incremental pipeline knows from it whether the target still holds what it left there."""

    _array: np.ndarray
    _pending_framebuffers: list
    writes = 0

    @property
    def data(self) -> np.ndarray:
        return self.array_for_drawing()

    def array_for_drawing(self) -> np.ndarray:
        """The array after every pending draw, for the pipeline (which reports what it writes)."""
        while self._pending_framebuffers:
            self._pending_framebuffers.pop().flush()
        return self._array

    def read_array(self) -> np.ndarray:
        """The pixels for reading only (writes through it would not be tracked)."""
        return self.array_for_drawing()


class ColorTarget(_Target):
    """A float32 RGBA (HDR, unclamped) colour buffer.

    After `clear_to(image)` it knows which BLOCK x BLOCK blocks may differ from the
    image (the pipeline reports the boxes of what it draws; taking `data` counts as writing
    everywhere): clearing to the same read-only image again copies only those blocks.
    """

    def __init__(self, width: int, height: int, name: str = "color"):
        _check_size(width, height)
        self.width, self.height, self.name = int(width), int(height), name
        self._array = np.zeros((self.height, self.width, 4), np.float32)
        self._pending_framebuffers = []
        self.block_cols = -(-self.width // BLOCK)
        self.block_rows = -(-self.height // BLOCK)
        self._touched = np.ones(self.block_rows * self.block_cols, np.float64)
        self._background = None

    @property
    def data(self) -> np.ndarray:
        """The pixels (after pending draws); the caller may write them, so every block counts as touched."""
        array = self.array_for_drawing()
        self._touched[:] = 1.0
        self.writes += 1
        return array

    def clear(self, rgba=(0.0, 0.0, 0.0, 0.0), blocks: np.ndarray | None = None) -> None:
        """Every pixel = rgba; with `blocks` (a scissor mask, see Framebuffer.scissor) only the
        pixels of the marked blocks."""
        value = np.asarray(rgba, np.float32).reshape(-1)
        if value.shape != (4,):
            raise ValueError(f"clear colour must have 4 components, got {rgba!r}")
        self.writes += 1
        if blocks is None:
            fill_color(self.array_for_drawing(), value)
        else:
            fill_blocks(self.array_for_drawing(), value, _check_blocks(blocks, self), BLOCK_SHIFT)
            self._touched[:] = 1.0
        self._background = None

    def clear_to(self, image: np.ndarray, blocks: np.ndarray | None = None) -> None:
        """Clear to a picture instead of a colour: every pixel = image (H, W, 4) float32 (a
        background rendered once and started from every frame). With a read-only image, clearing
        to the same image again copies only the blocks drawn over since. With `blocks` (a scissor
        mask, see Framebuffer.scissor) only the marked blocks are cleared."""
        if not (isinstance(image, np.ndarray) and image.dtype == np.float32
                and image.shape == (self.height, self.width, 4) and image.flags.c_contiguous):
            raise ValueError(f"clear_to needs a C-contiguous float32 ({self.height}, {self.width}, 4) array, got "
                             f"{getattr(image, 'dtype', type(image).__name__)} {getattr(image, 'shape', '')}")
        target = self.array_for_drawing()
        if np.shares_memory(image, target):
            raise ValueError("clear_to: the image must not be the target itself")
        same = image is self._background
        self.writes += 1
        if blocks is not None:
            wanted = _check_blocks(blocks, self).reshape(-1) != 0
            if not same:   # the blocks left alone are not known to hold the image
                self._touched[:] = 1.0
            copy = np.where(wanted, self._touched, 0.0)
            copy_blocks(image, target, copy, BLOCK_SHIFT, self.block_cols)
            self._touched[wanted] = 0.0
        else:
            if same:
                copy_blocks(image, target, self._touched, BLOCK_SHIFT, self.block_cols)
            else:
                copy_rows(image, target)
            self._touched[:] = 0.0
        self._background = image if not image.flags.writeable else None

    def note_drawn(self, boxes: np.ndarray) -> None:
        """Pixel boxes (N, 4: x0, y0, x1, y1, end-exclusive) that draws may have written."""
        note_drawn([self], boxes)

    def block_masks(self) -> list:
        """(mask, offset) of each block mask that `note_drawn` marks."""
        return [(self._touched, 0)]

    def to_rgb8(self) -> np.ndarray:
        """uint8 (height, width, 3) in image order: round(clamp(c, 0, 1) * 255)."""
        rgb = np.clip(self.read_array()[::-1, :, :3], np.float32(0.0), np.float32(1.0))
        return np.floor(rgb * np.float32(255.0) + np.float32(0.5)).astype(np.uint8)

    def save_png(self, path) -> None:
        from PIL import Image
        Image.fromarray(self.to_rgb8(), "RGB").save(path)


class DepthTarget(_Target):
    """A float32 depth buffer, depth in [0, 1] (GL's default depth range); also a shadow map.

    It knows which BLOCK x BLOCK blocks still hold the value of the last clear (the
    pipeline reports the boxes of what it draws; reading `data` counts as writing everywhere) and
    tells its texture views (`Texture.from_depth`), whose samplers may then skip reading them.
    """

    def __init__(self, width: int, height: int, name: str = "depth"):
        _check_size(width, height)
        self.width, self.height, self.name = int(width), int(height), name
        self._array = np.ones((self.height, self.width), np.float32)
        self._pending_framebuffers = []
        self._views: list[np.ndarray] = []   # info arrays of the texture views, mask included
        self.changes = None   # where it changed from frame to frame (damage.DepthChanges), while sampled
        self.block_cols = -(-self.width // BLOCK)
        self.block_rows = -(-self.height // BLOCK)
        self._drawn = np.ones(self.block_rows * self.block_cols, np.float64)  # 1: may differ from clean_value
        self.clean_value = np.float32(1.0)

    @property
    def data(self) -> np.ndarray:
        """The depth array (after pending draws); the caller may write it, so no block is known clean."""
        array = self.array_for_drawing()
        self._set_mask(1.0)
        self._drawn[:] = 1.0
        self.writes += 1
        return array

    def drawn_blocks(self) -> np.ndarray:
        """uint8 (block_rows, block_cols): 1 where a block may no longer hold `clean_value`."""
        self.array_for_drawing()
        return (self._drawn != 0.0).astype(np.uint8).reshape(self.block_rows, self.block_cols)

    def clear(self, value: float = 1.0, blocks: np.ndarray | None = None) -> None:
        """Every texel = value; with `blocks` (a scissor mask, see Framebuffer.scissor) only the
        texels of the marked blocks."""
        v = np.float32(value)
        self.writes += 1
        if blocks is None:
            if v == self.clean_value:   # the blocks not drawn since hold the value already
                drawn = (self._drawn != 0.0).astype(np.uint8).reshape(self.block_rows, self.block_cols)
                fill_blocks(self.array_for_drawing()[:, :, None], np.array([v], np.float32), drawn, BLOCK_SHIFT)
            else:
                fill_depth(self.array_for_drawing(), v)
            for info in self._views:
                info[INFO_CLEAN_VALUE] = v
            self._set_mask(0.0)
            self._drawn[:] = 0.0
            self.clean_value = v
            return
        wanted = _check_blocks(blocks, self)
        flat = wanted.reshape(-1) != 0
        if self.clean_value != v:
            self._drawn[:] = 1.0
            self.clean_value = v
        # The wanted blocks not drawn since they were cleared to v hold it already (as with no mask).
        fill = (flat & (self._drawn != 0.0)).astype(np.uint8).reshape(self.block_rows, self.block_cols)
        fill_blocks(self.array_for_drawing()[:, :, None], np.array([v], np.float32), fill, BLOCK_SHIFT)
        self._drawn[flat] = 0.0
        for info in self._views:
            mask = info[int(info[INFO_CLEAN_MASK]):]
            if info[INFO_CLEAN_VALUE] != v:   # blocks clean at another value no longer count as clean
                mask[:] = 1.0
                info[INFO_CLEAN_VALUE] = v
            mask[flat] = 0.0

    def note_drawn(self, boxes: np.ndarray) -> None:
        """Pixel boxes (N, 4: x0, y0, x1, y1, end-exclusive) that draws may have written."""
        note_drawn([self], boxes)

    def block_masks(self) -> list:
        """(mask, offset) of each block mask that `note_drawn` marks: its own and its views'."""
        return [(self._drawn, 0)] + [(info, int(info[INFO_CLEAN_MASK])) for info in self._views]

    def attach_view(self, info: np.ndarray) -> np.ndarray:
        """`info` of a texture view of this target, extended with the clean-block mask (all unknown)."""
        n = self.block_cols * self.block_rows
        full = np.ones(info.shape[0] + n, np.float64)
        full[:info.shape[0]] = info
        full[INFO_CLEAN_SHIFT] = BLOCK_SHIFT
        full[INFO_CLEAN_VALUE] = 1.0
        full[INFO_CLEAN_MASK] = info.shape[0]
        full[INFO_CLEAN_COLS] = self.block_cols
        self._views.append(full)
        return full

    def _set_mask(self, value: float) -> None:
        for info in self._views:
            info[int(info[INFO_CLEAN_MASK]):] = value


def _check_blocks(blocks, target) -> np.ndarray:
    """A scissor mask for `target` (anything with block_rows / block_cols): uint8, C-contiguous."""
    shape = (target.block_rows, target.block_cols)
    if not (isinstance(blocks, np.ndarray) and blocks.dtype == np.uint8 and blocks.shape == shape
            and blocks.flags.c_contiguous):
        raise ValueError(f"a block mask must be a C-contiguous uint8 array of shape {shape} "
                         f"(blocks of {BLOCK}x{BLOCK} pixels), got "
                         f"{getattr(blocks, 'dtype', type(blocks).__name__)} {getattr(blocks, 'shape', '')}")
    return blocks


class Framebuffer:
    """Up to MAX_COLOR_TARGETS colour targets (MRT) and an optional depth target of one size.

    Draws into a framebuffer may be deferred (see pipeline.Pipeline); reading a target's `data`, any
    clear, or `Pipeline.finish(fb)` runs them first.
    """

    def __init__(self, colors=(), depth: DepthTarget | None = None):
        colors = list(colors)
        if len(colors) > MAX_COLOR_TARGETS:
            raise ValueError(f"a framebuffer holds at most {MAX_COLOR_TARGETS} colour targets, got {len(colors)}")
        sizes = {(t.width, t.height) for t in colors + ([depth] if depth is not None else [])}
        if not sizes:
            raise ValueError("a framebuffer needs at least one colour or depth target")
        if len(sizes) != 1:
            raise ValueError(f"all targets of a framebuffer must have the same size, got {sorted(sizes)}")
        for t in colors:
            if not isinstance(t, ColorTarget):
                raise TypeError(f"colour targets must be ColorTarget, got {type(t).__name__}")
        if depth is not None and not isinstance(depth, DepthTarget):
            raise TypeError(f"depth must be a DepthTarget, got {type(depth).__name__}")
        self.colors = colors
        self.depth = depth
        self.width, self.height = sizes.pop()
        self.pending = []          # deferred opaque draws (pipeline.Pipeline owns their meaning) ...
        self.visible = None        # ... and those rasterized already, not yet shaded
        self.shade_cache = ShadeCache()  # kept shading of repeated opaque draws (see shade_cache.py)
        self.history = None        # what an incremental pipeline keeps of its frames (softgfx.incremental)
        self.flush_pending = None  # set by the pipeline while draws are pending
        self.block_cols = -(-self.width // BLOCK)
        self.block_rows = -(-self.height // BLOCK)
        self._scissor = None

    @property
    def scissor(self) -> np.ndarray | None:
        """None (draw everywhere), or a uint8 (block_rows, block_cols) mask of BLOCK x
        BLOCK pixel blocks: draws and clears then change only the pixels of marked blocks
        (GL's scissor test, with a mask of blocks for a rectangle). Setting it runs pending draws."""
        return self._scissor

    @scissor.setter
    def scissor(self, blocks: np.ndarray | None) -> None:
        self.flush()
        self._scissor = None if blocks is None else _check_blocks(blocks, self)

    @classmethod
    def create(cls, width: int, height: int, colors: int = 1, depth: bool = True) -> "Framebuffer":
        return cls([ColorTarget(width, height, f"color{i}") for i in range(colors)],
                   DepthTarget(width, height) if depth else None)

    def targets(self) -> list:
        return self.colors + ([self.depth] if self.depth is not None else [])

    def mark_pending(self, flush) -> None:
        """Called by the pipeline when it defers a draw: reads of our targets will call `flush` first."""
        self.flush_pending = flush
        for t in self.targets():
            if self not in t._pending_framebuffers:
                t._pending_framebuffers.append(self)

    def flush(self) -> None:
        if self.flush_pending is not None:
            self.flush_pending(self)

    def clear(self, color=(0.0, 0.0, 0.0, 0.0), depth: float | None = 1.0, targets=None) -> None:
        """Clear the colour targets (all, or the indices in `targets`) and the depth (unless None)."""
        self.flush()
        for i, t in enumerate(self.colors):
            if targets is None or i in targets:
                t.clear(color, self._scissor)
        if depth is not None and self.depth is not None:
            self.depth.clear(depth, self._scissor)

    def clear_depth(self, value: float = 1.0) -> None:
        self.flush()
        if self.depth is None:
            raise ValueError("this framebuffer has no depth target")
        self.depth.clear(value, self._scissor)
