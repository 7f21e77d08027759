"""Perspective-correct varyings against an analytic plane, window depth, and depth-test order."""
from __future__ import annotations

import math

import numpy as np
import pytest

from raster_helpers import passthrough_mesh, render
from softgfx import transform
from softgfx.pipeline import DrawState
from softgfx.targets import Framebuffer

W, H = 80, 60
NEAR, FAR = 0.5, 50.0


def camera():
    proj = transform.perspective(math.radians(55), W / H, NEAR, FAR).astype(np.float64)
    view = transform.look_at((0.4, 1.5, 3.0), (0.0, 0.0, -4.0), (0, 1, 0)).astype(np.float64)
    return proj, view


def test_varyings_are_perspective_correct_on_a_tilted_plane():
    """The varyings are the world x and z of the plane; each pixel must see its ray's hit point."""
    proj, view = camera()
    mvp = proj @ view
    corners = np.array([[-6.0, -0.5, 2.5], [6.0, -0.5, 2.5], [6.0, 0.8, -20.0], [-6.0, 0.8, -20.0]])
    clip = np.c_[corners, np.ones(4)] @ mvp.T
    colors = np.c_[corners[:, 0], corners[:, 2], np.zeros(4), np.ones(4)].astype(np.float32)
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0, 0, 0, 0))
    render(fb, [(passthrough_mesh(clip, [[0, 1, 2], [0, 2, 3]], colors), DrawState())])
    img = fb.colors[0].data
    hit = img[:, :, 3] > 0
    assert hit.sum() > 0.3 * W * H
    # Reference: intersect each pixel-centre ray with the plane.
    inv = np.linalg.inv(mvp)
    ys, xs = np.nonzero(hit)
    ndc = np.stack([(xs + 0.5) / W * 2 - 1, (ys + 0.5) / H * 2 - 1, np.zeros_like(xs, float), np.ones_like(xs, float)], 1)
    p0 = ndc @ inv.T
    p0 = p0[:, :3] / p0[:, 3:]
    eye = np.array([0.4, 1.5, 3.0])
    d = p0 - eye
    a, b, c = corners[0], corners[1], corners[2]
    n = np.cross(b - a, c - a)
    t = ((a - eye) @ n) / (d @ n)
    p = eye + d * t[:, None]
    # Vertices are snapped to 1/256 pixel, so allow the world size of a fraction of a pixel.
    np.testing.assert_allclose(img[ys, xs, 0], p[:, 0], rtol=1e-3, atol=1e-3)
    np.testing.assert_allclose(img[ys, xs, 1], p[:, 2], rtol=1e-3, atol=1e-3)
    # Screen-linear interpolation of the same values would be far off in the distance.
    lin = np.interp(ys, [ys.min(), ys.max()], [p[:, 2][ys == ys.min()].mean(), p[:, 2][ys == ys.max()].mean()])
    assert np.abs(lin - p[:, 2]).max() > 1.0


def test_window_depth_matches_the_projection():
    proj, view = camera()
    for z_eye in (-0.6, -2.0, -10.0, -49.0):
        quad = np.array([[-50, -50, z_eye], [50, -50, z_eye], [50, 50, z_eye], [-50, 50, z_eye]], np.float64)
        clip = np.c_[quad, np.ones(4)] @ proj.T
        fb = Framebuffer.create(W, H, colors=1)
        fb.clear((0, 0, 0, 0))
        render(fb, [(passthrough_mesh(clip, [[0, 1, 2], [0, 2, 3]]), DrawState())])
        ndc_z = (proj[2, 2] * z_eye + proj[2, 3]) / (-z_eye)
        np.testing.assert_allclose(fb.depth.data, ndc_z * 0.5 + 0.5, atol=1e-6)


def flat_quad(z_ndc, color, x0=-0.8, x1=0.8):
    clip = np.array([[x0, -0.8, z_ndc, 1], [x1, -0.8, z_ndc, 1], [x1, 0.8, z_ndc, 1], [x0, 0.8, z_ndc, 1]])
    return passthrough_mesh(clip, [[0, 1, 2], [0, 2, 3]], np.tile(np.asarray(color, np.float32), (4, 1)))


RED, GREEN = (1, 0, 0, 1), (0, 1, 0, 1)


@pytest.mark.parametrize("blend", ["none", "alpha"])  # deferred (visibility buffer) and forward paths
def test_depth_test_order(blend):
    def draw(first, second, func):
        fb = Framebuffer.create(W, H, colors=1)
        fb.clear((0, 0, 0, 0))
        st = DrawState(depth_test=func, blend=blend)
        render(fb, [(first, st), (second, st)])
        return tuple(fb.colors[0].data[H // 2, W // 2])

    near, far = flat_quad(-0.5, RED), flat_quad(0.5, GREEN)
    for func in ("less", "lequal"):
        assert draw(near, far, func) == RED
        assert draw(far, near, func) == RED
    same_a, same_b = flat_quad(0.1, RED), flat_quad(0.1, GREEN)
    assert draw(same_a, same_b, "less") == RED      # equal depth fails LESS: the first stays
    assert draw(same_a, same_b, "lequal") == GREEN  # and passes LEQUAL: the second wins
    assert draw(near, far, "always") == GREEN


def test_depth_write_off_and_color_mask():
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0, 0, 0, 0))
    render(fb, [(flat_quad(-0.5, RED), DrawState(depth_write=False)), (flat_quad(0.5, GREEN), DrawState())])
    assert tuple(fb.colors[0].data[H // 2, W // 2]) == GREEN  # the red quad left no depth behind
    fb.clear((0, 0, 0, 0))
    render(fb, [(flat_quad(0.0, (1, 1, 1, 1)), DrawState(color_write=(True, False, True, False)))])
    assert tuple(fb.colors[0].data[H // 2, W // 2]) == (1, 0, 1, 0)


def test_alpha_and_additive_blending():
    fb = Framebuffer.create(W, H, colors=1)
    fb.clear((0.2, 0.4, 0.6, 1.0))
    render(fb, [(flat_quad(0.0, (1.0, 0.0, 0.0, 0.25)), DrawState(blend="alpha", depth_write=False))])
    got = fb.colors[0].data[H // 2, W // 2].copy()
    f = np.float32
    np.testing.assert_array_equal(got, [f(1) * f(0.25) + f(0.2) * f(0.75), f(0.4) * f(0.75), f(0.6) * f(0.75),
                                        f(0.25) * f(0.25) + f(1.0) * f(0.75)])
    render(fb, [(flat_quad(0.0, (0.5, 0.5, 0.5, 0.5)), DrawState(blend="add", depth_test="always", depth_write=False))])
    np.testing.assert_allclose(fb.colors[0].data[H // 2, W // 2], got + 0.5, rtol=0, atol=1e-7)


def test_mrt_writes_both_targets():
    fb = Framebuffer.create(W, H, colors=2)
    fb.clear((0, 0, 0, 0))
    render(fb, [(flat_quad(0.0, GREEN), DrawState())])
    for t in fb.colors:
        assert tuple(t.data[H // 2, W // 2]) == GREEN
