"""PostChain: a stream of frames' post-processing, as the write-up's last two passes run it.

    post = PostChain(h, w, bloom_levels=0, fxaa="quality")     # once
    damage = pipe.execute(fb, scene)                            # each frame ...
    post.run(colour_target, bright_target, damage, vignette, flash, rgb8)

bloom: the bright target blurred (BloomChain); composite: FXAA (off, console or quality) of the
colour target with the bloom and the vignette x flash added, to 8-bit RGB (fxaa_composite).

`damage` says where the targets may have changed since the last frame (the block mask that
`Pipeline.execute` returns; None: anywhere). Incremental, the chain keeps what did not change:
the bloom scans only the changed blocks for glow, FXAA quality decides again only where the luma
changed, and only the output blocks that can differ are composited again (the same bits).
"""
from __future__ import annotations

import numpy as np

from ..blocks import BLOCK
from ..damage import grow_blocks
from ..profiler import NullProfiler
from ..targets import ColorTarget
from .blur import BloomChain
from .composite import composite_to_rgb8, fxaa_composite
from .fxaa_history import FxaaHistory

FXAA_MODES = ("quality", "console", "off")


class PostChain:
    def __init__(self, height: int, width: int, *, bloom_levels: int = 0, bloom_iterations: int = 3,
                 fxaa: str = "quality", incremental: bool = True, profiler=None):
        if fxaa not in FXAA_MODES:
            raise ValueError(f"fxaa must be one of {FXAA_MODES}, got {fxaa!r}")
        self.size = (int(height), int(width))
        self.fxaa = fxaa
        self.incremental = bool(incremental)
        self.profiler = profiler if profiler is not None else NullProfiler()
        self.bloom = BloomChain(height, width, bloom_levels, bloom_iterations)
        self.bloom_input = None   # what the bloom ran on in the last frame (the bright image, or its copy)
        self.history = FxaaHistory(height, width) if self.incremental and fxaa == "quality" else None
        self.luma = np.empty(self.size, np.float32) if self.history is None else None
        self._written = None      # the blocks changed since the history last composited (None: any)

    def run(self, color: ColorTarget, bright: ColorTarget | None, damage: np.ndarray | None,
            vignette: np.ndarray | None, flash: float, out: np.ndarray) -> np.ndarray:
        """Bloom of `bright` (None: no bloom), then the composite of `color` into `out` (H, W, 3)
        uint8, top row first. Incremental, `out` must be the array of the last call, unchanged."""
        for name, t in (("color", color), ("bright", bright)):
            if t is not None and (not isinstance(t, ColorTarget) or (t.height, t.width) != self.size):
                raise ValueError(f"PostChain.run: {name} must be a ColorTarget of {self.size[1]}x{self.size[0]}")
        prof = self.profiler
        if self._written is not None:
            if damage is None:
                self._written = None
            else:
                self._written |= damage
        glow = None
        with prof.section("bloom"):
            if bright is None:
                self.bloom_input = None
            elif self.incremental:
                # The bright target keeps its picture for the next frame's partial redraw: a
                # full-resolution chain blurs into a buffer of its own instead of in place.
                image = bright.read_array()
                glow = self.bloom.run(image, keep_input=True, changed_blocks=damage)
                self.bloom_input = glow if not self.bloom.levels else image
            else:
                self.bloom_input = bright.data
                glow = self.bloom.run(self.bloom_input)
        with prof.section("composite"):
            image = color.read_array()
            if self.fxaa == "off":
                composite_to_rgb8(image, glow, vignette, flash, out)
            elif self.history is not None:
                written = self._written
                bloom_written = None
                if written is not None and glow is not None:   # the glow moves within the bloom's reach
                    bloom_written = grow_blocks(written, -(-self.bloom.reach() // BLOCK))
                fxaa_composite(image, None, glow, vignette, flash, out, history=self.history,
                               written=written, bloom_written=bloom_written)
                self._written = None if damage is None else np.zeros_like(damage)
                prof.count("composited_blocks", self.history.blocks_composited)
                prof.count("fxaa_blocks_planned", self.history.blocks_planned)
                prof.count("fxaa_blocks", self.history.blocks)
            else:
                fxaa_composite(image, self.luma, glow, vignette, flash, out, quality=self.fxaa == "quality")
        return out
