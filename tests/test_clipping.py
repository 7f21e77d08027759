"""Clipping and bad geometry: near plane, behind the camera, huge, NaN and Inf positions."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from raster_helpers import COUNTING, passthrough_mesh
from softgfx import transform
from softgfx.pipeline import DrawState, Pipeline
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
def test_huge_coordinates_are_clipped_to_the_band_they_cover(big):
    """(-0.5, -0.5), (big, -0.5), (-0.5, 0.5): on screen, the band -0.5 <= y < 0.5 from x = -0.5 to the
    right (big > 0) or to the left (big < 0); its far vertex is clipped at the guard band, where
    the slanted edge is still within 1/big of y = 0.5. No edge passes through a pixel centre."""
    clip = np.array([[-0.5, -0.5, 0, 1], [big, -0.5, 0, 1], [-0.5, 0.5, 0, 1]], np.float64)
    counts, stats = draw_counting(clip, [[0, 1, 2]])
    expected = np.zeros((H, W))
    cols = slice(W // 4, W) if big > 0 else slice(0, W // 4)
    expected[H // 4:3 * H // 4, cols] = 1
    np.testing.assert_array_equal(counts, expected)
    assert (stats.submitted, stats.clipped, stats.outside, stats.invalid) == (1, 1, 0, 0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_positions_drop_the_triangle(bad):
    clip = np.array([[-0.5, -0.5, 0, 1], [0.5, -0.5, 0, 1], [-0.5, 0.5, 0, 1], [0.5, 0.5, 0, 1]], np.float64)
    clip[3, 1] = bad
    counts, stats = draw_counting(clip, [[0, 1, 2], [2, 1, 3]])
    assert stats.invalid == 1
    ok, _ = draw_counting(clip[:3], [[0, 1, 2]])
    np.testing.assert_array_equal(counts, ok)


def test_triangles_with_no_vertex_in_front_of_the_eye_are_dropped():
    """w = 0 at every vertex, or w <= 0 at every vertex: nothing of them is in front of the eye."""
    clip = np.array([[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0.5, 0.5, 0.2, -1.0]], np.float64)
    counts, stats = draw_counting(clip, [[0, 1, 2], [0, 1, 3], [1, 2, 3]])
    assert counts.sum() == 0
    assert (stats.submitted, stats.outside, stats.clipped, stats.invalid) == (3, 3, 0, 0)


# ------------------------------------------------------------------- against the clip-space reference

def draw_both_paths(clip, attrs):
    """One triangle drawn forward (additive: counts and varyings) and opaque (depth, varyings)."""
    mesh = passthrough_mesh(clip.astype(np.float32), [[0, 1, 2]], attrs.astype(np.float32))
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0, 0, 0, 0))
    pipe = Pipeline(tile_size=16)
    pipe.draw(fb, PASSTHROUGH, mesh, state=COUNTING)
    forward = fb.colors[0].data.copy()
    stats_forward = pipe.stats
    fb.clear((0, 0, 0, 0), depth=1.0)
    pipe = Pipeline(tile_size=8)
    pipe.draw(fb, PASSTHROUGH, mesh, state=DrawState(cull="none", depth_test="lequal"))
    pipe.finish(fb)
    return forward, stats_forward, fb.colors[0].data.copy(), fb.depth.data.copy(), pipe.stats


def check_against_reference(clip, attrs=None, min_pixels=0):
    """Coverage, depth and varyings of one clip-space triangle against clip_reference, on the
    pixels where the reference is clear and regular; returns (covered pixels, forward stats)."""
    from clip_reference import reference
    clip = np.asarray(clip, np.float32)   # (what the pipeline takes: the reference uses the same values)
    if attrs is None:
        attrs = np.array([[0.9, 0.1, 0.3, 1.0], [0.2, 0.8, -0.5, 1.0], [0.4, 0.6, 2.0, 1.0]])
    attrs = np.asarray(attrs, np.float32)
    covered, clear, regular, depth, vary, depth_tol, vary_tol = reference(clip, attrs, W, H)
    clear &= regular
    forward, stats, opaque, zbuf, stats_opaque = draw_both_paths(clip, attrs)
    count = forward[:, :, 3]
    assert count.max() <= 1
    got = count > 0
    wrong = clear & (got != covered)
    assert not wrong.any(), f"{int(wrong.sum())} pixels differ from the reference, e.g. {np.argwhere(wrong)[:5].tolist()}"
    # Near edges (unclear pixels) either answer is right, but there are few of them.
    assert (regular & ~clear).sum() <= W + H, "the reference is unclear almost everywhere"
    np.testing.assert_array_equal(opaque[:, :, 3] > 0, got)   # both paths cover the same pixels
    sel = clear & covered
    assert sel.sum() >= min_pixels
    for image in (forward, opaque):
        err = np.abs(image[sel][:, :3] - vary[sel][:, :3])
        assert (err <= vary_tol[sel][:, :3]).all(), f"varyings off by up to {err.max()}"
    zerr = np.abs(zbuf[sel] - depth[sel])
    assert (zerr <= depth_tol[sel]).all(), f"depth off by up to {zerr.max()}"
    assert (zbuf[~got] == 1.0).all()
    for st in (stats, stats_opaque):
        assert st.invalid == 0 and st.submitted == 1
    return int(sel.sum()), stats


def test_apex_behind_the_eye_matches_the_reference():
    """One vertex at w < 0 (behind the eye): the near plane cuts the triangle (w = 0 is never reached)."""
    clip = np.array([[-0.8, -0.6, 0.2, 1.0], [0.7, -0.5, 0.5, 1.2], [0.1, 0.4, 0.9, -0.6]])
    n, stats = check_against_reference(clip, min_pixels=50)
    assert stats.clipped == 1


def test_a_vertex_at_w_zero_matches_the_reference():
    clip = np.array([[-0.8, -0.6, 0.2, 1.0], [0.7, -0.5, 0.5, 1.2], [0.3, 0.2, 0.1, 0.0]])
    n, stats = check_against_reference(clip, min_pixels=400)
    assert stats.clipped == 1


def test_through_the_near_plane_matches_the_reference():
    """All w > 0, one vertex nearer than the near plane (z < -w)."""
    clip = np.array([[-0.9, -0.7, 0.3, 1.0], [0.8, -0.6, 0.1, 1.0], [0.0, 0.8, -3.0, 1.5]])
    n, stats = check_against_reference(clip, min_pixels=400)
    assert stats.clipped == 1


def test_through_the_far_plane_matches_the_reference():
    """All w > 0, one vertex beyond the far plane (z > w): the part beyond it is not drawn."""
    clip = np.array([[-0.9, -0.7, 0.3, 1.0], [0.8, -0.6, 0.1, 1.0], [0.0, 0.8, 3.0, 1.5]])
    n, stats = check_against_reference(clip, min_pixels=400)
    assert stats.clipped == 1


def test_through_near_and_far_matches_the_reference():
    clip = np.array([[-0.9, -0.9, -2.0, 1.0], [0.9, -0.6, 0.1, 1.0], [0.0, 0.9, 2.5, 1.0]])
    n, stats = check_against_reference(clip, min_pixels=600)
    assert stats.clipped == 1


def test_far_past_the_guard_band_matches_the_reference():
    """A vertex 10^4 screens to the right: clipped at the guard band, the screen's part unchanged."""
    clip = np.array([[-0.7, -0.8, 0.0, 1.0], [2e4, 0.3, 0.2, 1.0], [-0.5, 0.7, -0.3, 1.0]])
    n, stats = check_against_reference(clip, min_pixels=1200)
    assert stats.clipped == 1


def test_inside_every_plane_is_not_clipped():
    clip = np.array([[-0.7, -0.8, 0.0, 1.0], [0.9, 0.3, 0.2, 2.0], [-0.5, 0.7, -0.3, 0.5]])
    n, stats = check_against_reference(clip, min_pixels=800)
    assert stats.clipped == 0


W_VALUES = (-1.5, -0.4, 0.0, 1e-3, 0.3, 1.0, 2.5)


@settings(max_examples=150)
@given(st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3), st.sampled_from(W_VALUES)),
                min_size=3, max_size=3))
def test_random_clip_space_triangles_match_the_reference(verts):
    """Any triangle in clip space: vertices behind the eye, at w = 0, through near and far, far
    beyond the guard band (x / w up to 3000 screens): coverage, depth and varyings."""
    from clip_reference import reference
    clip = np.array([(x * abs(w) if w else x, y * abs(w) if w else y, z * max(abs(w), 1.0), w)
                     for x, y, z, w in verts], np.float32)
    # (a triangle whose plane holds the eye projects to a line: the reference cannot say)
    assume(reference(clip, np.zeros((3, 1)), W, H)[2].mean() > 0.99)
    check_against_reference(clip)
