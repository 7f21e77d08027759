"""The 8x8 block: the unit of everything softgfx tracks per area — cleared depth blocks, the
scissor and the frame's damage, FXAA's history, the bloom's spans, the shade cache's footprints.

Pixel (or texel) (x, y) lies in block (y >> BLOCK_SHIFT, x >> BLOCK_SHIFT). Stated once so that a
mask made by one of those (a frame's damage, a depth target's changed blocks) is read by the others
as it is.
"""
from __future__ import annotations

BLOCK_SHIFT = 3
BLOCK = 1 << BLOCK_SHIFT
