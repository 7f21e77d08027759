"""Unlit textured geometry: the sky, lasers, explosions and the crosshair.

colour = texture(uv mapped into uv_rect) x tint; bright = texture x bright_tint, with the colour's
alpha (so blending treats both targets alike). Texture: image. With `at_far_plane`, the geometry is
pushed to window depth 1.0 (the sky: see game.render.frame).
"""
from __future__ import annotations

from numba import prange

from softgfx.jit import kernel
from softgfx.pipeline import Program, uniform_offsets
from softgfx.shading import F0, F1, mat4_mul
from softgfx.texture import sample

UNIFORMS = [("mvp", 16), ("uv_rect", 4), ("tint", 4), ("bright_tint", 4), ("at_far_plane", 1)]
U_MVP, U_RECT, U_TINT, U_BRIGHT, U_FAR = uniform_offsets(UNIFORMS)


@kernel(parallel=True)
def vertex(attrs, u, clip, vary):
    for i in prange(attrs.shape[0]):
        p = mat4_mul(u, U_MVP, attrs[i, 0], attrs[i, 1], attrs[i, 2], F1)
        for c in range(4):
            clip[i, c] = p[c]
        if u[U_FAR] > F0:  # z = w: window depth exactly 1, the cleared depth
            clip[i, 2] = p[3]
        vary[i, 0] = u[U_RECT] + (u[U_RECT + 2] - u[U_RECT]) * attrs[i, 6]
        vary[i, 1] = u[U_RECT + 1] + (u[U_RECT + 3] - u[U_RECT + 1]) * attrs[i, 7]


@kernel(parallel=True)
def fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    for i in prange(vary.shape[0]):
        tex = sample(texels[0], infos[0], vary[i, 0], vary[i, 1], deriv[i, 0], deriv[i, 1], deriv[i, 2], deriv[i, 3])
        a = tex[3] * u[U_TINT + 3]
        for c in range(3):
            outs[0][i, c] = tex[c] * u[U_TINT + c]
        outs[0][i, 3] = a
        if len(outs) > 1:
            for c in range(3):
                outs[1][i, c] = tex[c] * u[U_BRIGHT + c]
            outs[1][i, 3] = a


PROGRAM = Program("sprite", vertex, fragment, varyings=2, uniforms=UNIFORMS, outputs=2, uv_slot=0,
                  textures=("image",))
