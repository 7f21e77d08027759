"""Helpers shared by the rasterizer tests: draw clip-space or window-space triangles and count hits."""
from __future__ import annotations

import numpy as np

from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.programs.basic import PASSTHROUGH
from softgfx.targets import Framebuffer

# Additive blending of alpha 1 counts how many times each pixel is drawn.
COUNTING = DrawState(depth_test="always", depth_write=False, blend="add", cull="none")


def window_to_clip(xy: np.ndarray, width: int, height: int, w=None, z=None) -> np.ndarray:
    """(N, 2) window coordinates (pixels, y up) to clip (N, 4), optionally scaled by per-vertex w."""
    n = len(xy)
    clip = np.zeros((n, 4), np.float64)
    clip[:, 0] = xy[:, 0] / width * 2.0 - 1.0
    clip[:, 1] = xy[:, 1] / height * 2.0 - 1.0
    clip[:, 2] = 0.0 if z is None else z
    clip[:, 3] = 1.0
    if w is not None:
        clip *= np.asarray(w, np.float64)[:, None]
    return clip


def passthrough_mesh(clip: np.ndarray, indices, colors=None) -> Mesh:
    n = len(clip)
    attrs = np.zeros((n, 8), np.float32)
    attrs[:, :4] = clip
    attrs[:, 4:8] = 1.0 if colors is None else colors
    return Mesh(attrs, np.asarray(indices, np.int32).reshape(-1, 3))


def coverage_counts(clip, indices, width, height, tile=16, state=COUNTING) -> np.ndarray:
    """How many times each pixel (row 0 = bottom) is hit by the triangles."""
    fb = Framebuffer.create(width, height, colors=1)
    fb.clear((0.0, 0.0, 0.0, 0.0))
    colors = np.zeros((len(clip), 4), np.float32)
    colors[:, 3] = 1.0
    Pipeline(tile_size=tile).draw(fb, PASSTHROUGH, passthrough_mesh(clip, indices, colors), state=state)
    return fb.colors[0].data[:, :, 3].copy()


def render(fb, meshes_states, tile=16, lanes=None):
    pipe = Pipeline(tile_size=tile, lanes=lanes)
    for mesh, state in meshes_states:
        pipe.draw(fb, PASSTHROUGH, mesh, state=state)
    pipe.finish(fb)
    return pipe
