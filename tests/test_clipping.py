"""Clipping and bad geometry: near plane, behind the camera, huge, NaN and Inf positions."""
from __future__ import annotations

import math
import tempfile

import numpy as np
import pytest

from conftest import run_python
from raster_helpers import COUNTING, passthrough_mesh
from softgfx import transform
from softgfx.pipeline import Pipeline
from softgfx.programs.basic import PASSTHROUGH
from softgfx.targets import Framebuffer

W, H = 64, 48


def perspective_mvp():
    return (transform.perspective(math.radians(60), W / H, 0.5, 100.0)
            @ transform.look_at((0, 0, 0), (0, 0, -1), (0, 1, 0))).astype(np.float64)


def to_clip(world, mvp):
    world = np.asarray(world, np.float64)
    return np.c_[world, np.ones(len(world))] @ mvp.T


def draw_counting(clip, idx):
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0, 0, 0, 0))
    colors = np.zeros((len(clip), 4), np.float32)
    colors[:, 3] = 1
    pipe = Pipeline(tile_size=16)
    pipe.draw(fb, PASSTHROUGH, passthrough_mesh(clip, idx, colors), state=COUNTING)
    return fb.colors[0].data[:, :, 3], pipe.stats


def ray_hits_triangle(mvp, tri_world, near):
    """For each pixel centre, does the eye ray hit the triangle beyond the near plane? (reference)"""
    inv = np.linalg.inv(mvp)
    ys, xs = np.mgrid[0:H, 0:W]
    ndc = np.stack([(xs + 0.5) / W * 2 - 1, (ys + 0.5) / H * 2 - 1], -1)
    far_pts = np.concatenate([ndc, np.ones(ndc.shape[:2] + (1,)), np.ones(ndc.shape[:2] + (1,))], -1) @ inv.T
    d = far_pts[..., :3] / far_pts[..., 3:]
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    a, b, c = (np.asarray(p, np.float64) for p in tri_world)
    n = np.cross(b - a, c - a)
    t = (n @ a) / (d @ n)
    p = d * t[..., None]
    inside = np.ones(t.shape, bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= (np.cross(v - u, p - u) @ n) >= 0
    return inside & (-p[..., 2] >= near)


def test_triangle_crossing_the_near_plane_is_clipped_to_what_the_camera_sees():
    mvp = perspective_mvp()
    tri = [(-3.0, -1.0, -6.0), (3.0, -1.0, -6.0), (0.0, -1.0, 4.0)]  # its apex is behind the camera
    counts, stats = draw_counting(to_clip(tri, mvp), [[0, 1, 2]])
    assert stats.clipped == 1
    expected = ray_hits_triangle(mvp, tri, 0.5)
    got = counts > 0
    assert counts.max() == 1
    # Identical away from the triangle's edges (pixel centres within a hair of an edge may go either way).
    assert (got != expected).sum() <= 2, np.argwhere(got != expected)[:10]
    assert got.sum() > 200


def test_triangle_entirely_behind_the_camera_draws_nothing():
    mvp = perspective_mvp()
    counts, stats = draw_counting(to_clip([(-1, 0, 3), (1, 0, 3), (0, 1, 3)], mvp), [[0, 1, 2]])
    assert counts.sum() == 0 and stats.outside == 1


@pytest.mark.parametrize("big", [1e30, -1e30, 1e12, 3.4e38])
def test_huge_coordinates_are_defined(big):
    clip = np.array([[-0.5, -0.5, 0, 1], [big, -0.5, 0, 1], [-0.5, 0.5, 0, 1]], np.float64)
    counts, stats = draw_counting(clip, [[0, 1, 2]])
    assert np.isfinite(counts).all() and counts.max() <= 1
    again, _ = draw_counting(clip, [[0, 1, 2]])
    np.testing.assert_array_equal(counts, again)
    if big > 0:  # the triangle runs off to the right: the band between y = -0.5 and the slope is drawn
        assert counts[H // 4 + 1, W - 1] == 1


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_positions_drop_the_triangle(bad):
    clip = np.array([[-0.5, -0.5, 0, 1], [0.5, -0.5, 0, 1], [-0.5, 0.5, 0, 1], [0.5, 0.5, 0, 1]], np.float64)
    clip[3, 1] = bad
    counts, stats = draw_counting(clip, [[0, 1, 2], [2, 1, 3]])
    assert stats.invalid == 1
    ok, _ = draw_counting(clip[:3], [[0, 1, 2]])
    np.testing.assert_array_equal(counts, ok)


def test_zero_and_negative_w_are_never_divided_by():
    clip = np.array([[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0.5, 0.5, 0.2, -1.0]], np.float64)
    counts, stats = draw_counting(clip, [[0, 1, 2], [0, 1, 3], [1, 2, 3]])
    assert np.isfinite(counts).all()


BOUNDS_SCRIPT = r'''
import numpy as np, math, sys
sys.path.insert(0, "tests")
from raster_helpers import COUNTING, passthrough_mesh
from softgfx.pipeline import Pipeline, DrawState
from softgfx.programs.basic import PASSTHROUGH
from softgfx.targets import Framebuffer
rng = np.random.default_rng(1234)
specials = np.array([0.0, -0.0, 1e-30, -1e-30, 1e30, -1e30, 3.4e38, -3.4e38, np.nan, np.inf, -np.inf, 1.0, -1.0])
for case in range(60):
    w, h = int(rng.integers(1, 70)), int(rng.integers(1, 50))
    n = int(rng.integers(3, 40))
    clip = rng.normal(0, [1.5, 1.5, 1.5, 1.0], (n, 4))
    clip[:, 3] = np.abs(clip[:, 3]) + 0.01
    m = rng.random((n, 4)) < 0.15
    clip[m] = rng.choice(specials, m.sum())
    idx = rng.integers(0, n, (int(rng.integers(1, 60)), 3))
    fb = Framebuffer.create(w, h, colors=2)
    if case % 2:   # half the cases scissored to random blocks
        fb.scissor = (rng.random((fb.block_rows, fb.block_cols)) < 0.5).astype(np.uint8)
        fb.clear(color=(0.0, 0.0, 0.0, 0.0), depth=1.0)
    pipe = Pipeline(tile_size=int(rng.choice([4, 8, 16, 64])))
    for state in (COUNTING, DrawState(cull="none"), DrawState(blend="alpha", depth_write=False), DrawState()):
        pipe.draw(fb, PASSTHROUGH, passthrough_mesh(clip, idx), state=state)
    pipe.finish(fb)
    assert not np.isnan(fb.depth.data).any()
print("ok", pipe.stats.invalid >= 0)
'''


@pytest.mark.slow
def test_fuzzed_geometry_under_numba_boundscheck():
    """Random and extreme geometry with every bounds check on (a separate cache: checked code)."""
    with tempfile.TemporaryDirectory() as cache:
        out = run_python(BOUNDS_SCRIPT, env={"NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": cache}, timeout=1500)
    assert out.startswith("ok")
