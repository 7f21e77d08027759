"""softgfx.pcf: the 3x3 PCF lookup against a numpy reference (inside, at the borders, far outside,
and through a depth target's view with cleared blocks), and the texel blocks it says the lookup
reads against what the lookup does read."""
from __future__ import annotations

import numpy as np
import pytest

from softgfx.blocks import BLOCK
from softgfx.pcf import NINTH, NO_LOOKUP, TAP_RADIUS, pcf3x3, pcf3x3_blocks
from softgfx.targets import DepthTarget
from softgfx.texture import INFO_CLEAN_MASK, Texture

f32 = np.float32
W, H = 37, 29   # not multiples of the block: the last block row and column are partial


def reference_pcf(depths, wrap, border, u, v, ref):
    """The taps read one by one from the (h, w) array with GL's wrap rules for whole texels."""
    if ref == NO_LOOKUP or not (abs(u) < f32(1e6) and abs(v) < f32(1e6)):
        return f32(0.0)
    h, w = depths.shape
    ix = int(np.floor(f32(u) * f32(w)))
    iy = int(np.floor(f32(v) * f32(h)))
    occluded = 0
    for dy in range(-TAP_RADIUS, TAP_RADIUS + 1):
        for dx in range(-TAP_RADIUS, TAP_RADIUS + 1):
            x, y = ix + dx, iy + dy
            if wrap == "repeat":
                d = depths[y % h, x % w]
            elif wrap == "clamp_to_edge":
                d = depths[min(max(y, 0), h - 1), min(max(x, 0), w - 1)]
            else:
                d = depths[y, x] if 0 <= x < w and 0 <= y < h else f32(border)
            occluded += bool(f32(ref) > d)
    return f32(occluded) * NINTH


def lookups(rng, n):
    """(u, v, ref): most near the map (some taps outside), some far outside, a few with no lookup."""
    uv = rng.uniform(-0.15, 1.15, (n, 2)).astype(f32)
    uv[:n // 10] = rng.uniform(-50.0, 50.0, (n // 10, 2))
    refs = rng.choice(np.array([0.2, 0.5, 0.75, 0.76, 1.0, 1.5], f32), n)
    out = [(f32(u), f32(v), f32(r)) for (u, v), r in zip(uv, refs)]
    out += [(f32(0.5), f32(0.5), NO_LOOKUP), (f32(np.nan), f32(0.5), f32(0.5)), (f32(2e6), f32(0.5), f32(0.5))]
    return out


def depth_view(rng):
    """A depth target cleared to 0.75 with random depths drawn in one box, and its texture view
    (clamp to border, border depth 1.0): blocks away from the box are known to be clean."""
    depth = DepthTarget(W, H)
    tex = Texture.from_depth(depth)
    depth.clear(0.75)
    x0, y0, x1, y1 = 9, 6, 23, 19
    depth.array_for_drawing()[y0:y1, x0:x1] = rng.random((y1 - y0, x1 - x0)).astype(f32)
    depth.note_drawn(np.array([[x0, y0, x1, y1]], np.int32))
    assert 0 < depth.drawn_blocks().sum() < depth.drawn_blocks().size
    return tex, tex.texels.reshape(H, W)


@pytest.mark.parametrize("wrap,border", [("clamp_to_border", 0.1), ("clamp_to_border", 1.0),
                                         ("clamp_to_edge", 0.1), ("repeat", 0.1)])
def test_pcf3x3_counts_the_taps_nearer_than_the_reference(wrap, border):
    rng = np.random.default_rng(11)
    depths = rng.random((H, W)).astype(f32)
    tex = Texture(depths, filter="nearest", wrap=wrap, border=(border, 0.0, 0.0, 1.0))
    for u, v, ref in lookups(rng, 600):
        got = pcf3x3(tex.texels, tex.info, u, v, ref)
        assert got == reference_pcf(depths, wrap, border, u, v, ref), (u, v, ref)


def test_pcf3x3_through_a_depth_view_answers_cleared_blocks_as_their_depths_would():
    rng = np.random.default_rng(12)
    tex, depths = depth_view(rng)
    for u, v, ref in lookups(rng, 600):
        got = pcf3x3(tex.texels, tex.info, u, v, ref)
        assert got == reference_pcf(depths, "clamp_to_border", 1.0, u, v, ref), (u, v, ref)


def _outside(blocks_shape, bx0, by0, bx1, by1):
    """bool (block rows, block columns): True off the blocks [bx0, bx1] x [by0, by1]."""
    out = np.ones(blocks_shape, bool)
    out[by0:by1 + 1, bx0:bx1 + 1] = False
    return out


@pytest.mark.parametrize("kind", ["clamp_to_border", "clamp_to_edge", "depth view"])
def test_pcf3x3_blocks_hold_every_texel_pcf3x3_reads(kind):
    """Whatever the texels (and a depth view's clean-block mask) hold outside the blocks
    pcf3x3_blocks names, pcf3x3 gives the same answer; where it says there is no read, pcf3x3
    answers 0 even from a map of depth 0."""
    rng = np.random.default_rng(13)
    if kind == "depth view":
        tex, _ = depth_view(rng)
        mask_at = int(tex.info[INFO_CLEAN_MASK])
    else:
        tex = Texture(rng.random((H, W)).astype(f32), filter="nearest", wrap=kind, border=(0.5, 0.0, 0.0, 1.0))
        mask_at = None
    blocks_shape = (-(-H // BLOCK), -(-W // BLOCK))
    zeros = Texture(np.zeros((H, W), f32), filter="nearest", wrap="clamp_to_edge")
    read_somewhere = 0
    for u, v, ref in lookups(rng, 400):
        reads, bx0, by0, bx1, by1 = pcf3x3_blocks(tex.info, u, v, ref)
        if not reads:
            assert pcf3x3(zeros.texels, zeros.info, u, v, ref) == 0.0, (u, v, ref)
            continue
        read_somewhere += 1
        assert 0 <= bx0 <= bx1 < blocks_shape[1] and 0 <= by0 <= by1 < blocks_shape[0], (u, v, bx0, by0, bx1, by1)
        outside = _outside(blocks_shape, bx0, by0, bx1, by1)
        texels_outside = np.kron(outside, np.ones((BLOCK, BLOCK), bool))[:H, :W].reshape(-1)
        want = pcf3x3(tex.texels, tex.info, u, v, ref)
        for fill in (0.0, 2.0):   # nearer than every reference, and farther than every one
            texels, info = tex.texels.copy(), tex.info.copy()
            texels[texels_outside] = fill
            if mask_at is not None:   # blocks outside said to be clean, or not
                info[mask_at:][outside.reshape(-1)] = 0.0 if fill == 0.0 else 1.0
            assert pcf3x3(texels, info, u, v, ref) == want, (u, v, ref, fill)
    assert read_somewhere > 300
