"""Unlit textured geometry: the sky, lasers, explosions and the crosshair.

colour = texture(uv mapped into uv_rect) x tint; bright = texture x bright_tint, with the colour's
alpha (so blending treats both targets alike). Texture: image. With `at_far_plane`, the geometry is
pushed to window depth 1.0 (the sky: see game.render.frame).
"""
from __future__ import annotations

from softgfx.shader import shader_program
from softgfx.shading import F0, F1, mat4_mul
from softgfx.texture import texture


def vertex(position, uv, u):
    p = mat4_mul(u.mvp, 0, position[0], position[1], position[2], F1)
    if u.at_far_plane > F0:  # z = w: window depth exactly 1, the cleared depth
        p = (p[0], p[1], p[3], p[3])
    r = u.uv_rect
    return p, (r[0] + (r[2] - r[0]) * uv[0], r[1] + (r[3] - r[1]) * uv[1])


def fragment(uv, u, image):
    c = texture(image, uv[0], uv[1])
    tint, bright = u.tint, u.bright_tint
    a = c[3] * tint[3]
    return (c[0] * tint[0], c[1] * tint[1], c[2] * tint[2], a), (c[0] * bright[0], c[1] * bright[1], c[2] * bright[2], a)


PROGRAM = shader_program("sprite", vertex, fragment,
                         uniforms=[("mvp", 16), ("uv_rect", 4), ("tint", 4), ("bright_tint", 4), ("at_far_plane", 1)],
                         varyings=[("uv", 2)], textures=("image",), outputs=2)
