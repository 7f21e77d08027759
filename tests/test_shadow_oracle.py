"""The shadow map against the projection formula, and the PCF factor read from it.

The game's light camera (game.render.uniforms.Camera: glm's lookAt from LIGHT_POSITION toward the
origin, an orthographic box of +-SHADOW_EXTENT and SHADOW_NEAR..SHADOW_FAR) seen from first
principles: a point at distance d along the light's direction has window depth
(d - near) / (far - near), and its offsets along the light's right and up vectors, divided by the
extent, are its NDC x and y. An occluder is built in world space from those vectors alone, drawn
by the DEPTH_ONLY program into a float depth target, and the target's values are compared with
the formula texel by texel (not the 8-bit debug view, which normalises the depth away).
"""
from __future__ import annotations

import numpy as np
import pytest

from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.programs.basic import DEPTH_ONLY
from softgfx.targets import DepthTarget, Framebuffer
from softgfx.texture import Texture

SIZE = 128


def light_frame():
    """(eye, forward, right, up, extent, near, far) of the game's light, from its figures."""
    from game.render import scene as S
    eye = np.array(S.LIGHT_POSITION, np.float64)
    f = -eye / np.linalg.norm(eye)                # toward the origin
    r = np.cross(f, (0.0, 1.0, 0.0))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    return eye, f, r, u, S.SHADOW_EXTENT, S.SHADOW_NEAR, S.SHADOW_FAR


def texel_edge(k):
    """Light-space offset (world units) of the boundary between texels k - 1 and k."""
    e = light_frame()[4]
    return -e + 2.0 * e * k / SIZE


def light_point(x, y, d):
    """The world point at light-space offsets x (right), y (up) and distance d from the light."""
    eye, f, r, u = light_frame()[:4]
    return eye + f * d + r * x + u * y


def render_map(quads):
    """Depth-only render of quads (each 4 world points) through the game's light camera."""
    from game.render.uniforms import Camera
    cam = Camera.game(160, 90)
    pts = np.array([p for q in quads for p in q], np.float32)
    idx = np.array([[4 * k, 4 * k + 1, 4 * k + 2, 4 * k, 4 * k + 2, 4 * k + 3] for k in range(len(quads))]).reshape(-1, 3)
    depth = DepthTarget(SIZE, SIZE, "shadow map")
    fb = Framebuffer([], depth)
    fb.clear_depth(1.0)
    pipe = Pipeline(tile_size=32)
    pipe.draw(fb, DEPTH_ONLY, Mesh(pts, idx.astype(np.int32)), {"mvp": cam.light_vp},
              state=DrawState(cull="none"))
    pipe.finish(fb)
    return cam, depth


def window_depth(d):
    near, far = light_frame()[5:]
    return (d - near) / (far - near)


# The occluder: texel columns K0..K1-1 and rows J0..J1-1 of the map, at distance D0 from the light.
K0, K1, J0, J1 = 40, 90, 30, 100
D0 = 100.0


def occluder(d_left=D0, d_right=D0):
    """A quad over those texels (edges on texel boundaries: no centre is on an edge), its depth
    running linearly from d_left at its left edge to d_right at its right edge."""
    x0, x1, y0, y1 = texel_edge(K0), texel_edge(K1), texel_edge(J0), texel_edge(J1)
    return [light_point(x0, y0, d_left), light_point(x1, y0, d_right), light_point(x1, y1, d_right),
            light_point(x0, y1, d_left)]


def test_the_shadow_map_holds_the_projected_depth_of_a_flat_occluder():
    _, depth = render_map([occluder()])
    d = depth.data
    want = np.ones((SIZE, SIZE))
    want[J0:J1, K0:K1] = window_depth(D0)
    assert abs(window_depth(D0) - 0.2222) < 1e-3     # (50 beyond the near plane, of 225)
    np.testing.assert_allclose(d, want, rtol=0, atol=2e-6)


def test_the_shadow_map_holds_the_projected_depth_of_a_tilted_occluder():
    _, depth = render_map([occluder(80.0, 160.0)])
    cols = np.arange(SIZE)
    e = light_frame()[4]
    x = -e + (cols + 0.5) * 2 * e / SIZE                      # texel centres, light space
    t = (x - texel_edge(K0)) / (texel_edge(K1) - texel_edge(K0))
    want = np.ones((SIZE, SIZE))
    want[J0:J1, K0:K1] = window_depth(80.0 + 80.0 * t[K0:K1])[None, :]
    np.testing.assert_allclose(depth.data, want, rtol=0, atol=5e-6)


def pcf(cam, depth, point, normal):
    """The game's PCF factor for a world point with a world normal, from the rendered map."""
    from game.render.programs.lighting import shadow_pcf
    tex = Texture.from_depth(depth, border_depth=1.0)
    p = cam.light_vp.astype(np.float64) @ np.r_[point, 1.0]
    f32 = np.float32
    n = tuple(f32(c) for c in normal)
    light = tuple(f32(c) for c in cam.light_dir)
    return float(shadow_pcf(tex.texels, tex.info, f32(p[0]), f32(p[1]), f32(p[2]), n, light))


def texel_centre(k):
    return texel_edge(k) + light_frame()[4] / SIZE


def test_pcf_inside_on_and_beyond_the_occluders_edge():
    """A receiver 30 units behind the occluder, facing the light, moved across its left edge and
    its top edge texel by texel: 9 taps, so 0, 3/9, 6/9, 9/9 of them occluded."""
    cam, depth = render_map([occluder()])
    facing = cam.light_dir
    ymid, xmid = texel_centre((J0 + J1) // 2), texel_centre((K0 + K1) // 2)
    got = [pcf(cam, depth, light_point(texel_centre(k), ymid, D0 + 30.0), facing) for k in range(K0 - 3, K0 + 3)]
    np.testing.assert_allclose(got, [0, 0, 1 / 3, 2 / 3, 1, 1], atol=1e-6)
    got = [pcf(cam, depth, light_point(xmid, texel_centre(j), D0 + 30.0), facing) for j in range(J1 - 3, J1 + 3)]
    np.testing.assert_allclose(got, [1, 1, 2 / 3, 1 / 3, 0, 0], atol=1e-6)
    # The corner texel K0, J0: 4 of its 9 taps are on the occluder.
    assert pcf(cam, depth, light_point(texel_centre(K0), texel_centre(J0), D0 + 30.0), facing) == \
        pytest.approx(4 / 9, abs=1e-6)
    # In front of the occluder (nearer the light): lit, whatever the map says.
    assert pcf(cam, depth, light_point(xmid, ymid, D0 - 10.0), facing) == 0


@pytest.mark.parametrize("cos_nl", [1.0, 0.8, 0.5, 0.0])
def test_the_slope_bias(cos_nl):
    """Behind the occluder by less than the bias max(0.05 (1 - n.l), 0.005) (window depth): lit;
    by more: shadowed. n is tilted away from the light so that n.l = cos_nl."""
    cam, depth = render_map([occluder()])
    l = np.asarray(cam.light_dir, np.float64)
    side = np.cross(l, (0.0, 1.0, 0.0))
    side /= np.linalg.norm(side)
    normal = cos_nl * l + np.sqrt(1 - cos_nl ** 2) * side
    bias = max(0.05 * (1 - cos_nl), 0.005)
    near, far = light_frame()[5:]
    xmid, ymid = texel_centre((K0 + K1) // 2), texel_centre((J0 + J1) // 2)
    for factor, shadowed in ((0.7, 0.0), (1.3, 1.0)):
        d = D0 + factor * bias * (far - near)        # that much window depth behind the occluder
        assert pcf(cam, depth, light_point(xmid, ymid, d), normal) == pytest.approx(shadowed, abs=1e-6), factor
