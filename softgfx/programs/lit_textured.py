"""Blinn-Phong lit, textured surfaces under one directional light (the README's example program).

Uniforms: mvp, model (4x4), normal_matrix (3x3), light_dir (3, toward the light), eye (3, world),
light_color (3), ambient, diffuse, specular, shininess. Texture: albedo (trilinear).
Outputs: 0 = lit colour, 1 (if the framebuffer has it) = black (nothing here glows).
"""
from __future__ import annotations

import numpy as np

from ..shader import shader_program
from ..shading import F0, F1, blinn_phong, mat3_mul, mat4_mul, normalize3
from ..texture import texture


def vertex(position, normal, uv, u):
    x, y, z = position
    world = mat4_mul(u.model, 0, x, y, z, F1)
    n = mat3_mul(u.normal_matrix, 0, normal[0], normal[1], normal[2])
    return mat4_mul(u.mvp, 0, x, y, z, F1), (world[0], world[1], world[2]), n, uv


def fragment(world, normal, uv, u, albedo):
    n = normalize3(normal)
    v = normalize3((u.eye[0] - world[0], u.eye[1] - world[1], u.eye[2] - world[2]))
    c = texture(albedo, uv[0], uv[1])
    diff, spec = blinn_phong(n, normalize3(u.light_dir), v, u.shininess)
    lc = u.light_color
    return ((c[0] * lc[0] * (u.ambient + u.diffuse * diff) + lc[0] * u.specular * spec,
             c[1] * lc[1] * (u.ambient + u.diffuse * diff) + lc[1] * u.specular * spec,
             c[2] * lc[2] * (u.ambient + u.diffuse * diff) + lc[2] * u.specular * spec, F1),
            (F0, F0, F0, F0))


PROGRAM = shader_program(
    "lit textured", vertex, fragment,
    uniforms=[("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_dir", 3), ("eye", 3), ("light_color", 3),
              ("ambient", 1), ("diffuse", 1), ("specular", 1), ("shininess", 1)],
    varyings=[("world", 3), ("normal", 3), ("uv", 2)], textures=("albedo",), outputs=2)


def uniforms(model, view, projection, eye, light_dir, light_color=(1.0, 1.0, 1.0), ambient=0.25, diffuse=0.8,
             specular=0.4, shininess=32.0) -> dict:
    """The uniform dict for `PROGRAM` from the usual matrices."""
    from ..transform import compose, normal_matrix
    model = np.asarray(model, np.float32)
    return {"mvp": compose(projection, view, model), "model": model, "normal_matrix": normal_matrix(model),
            "light_dir": light_dir, "eye": eye, "light_color": light_color, "ambient": ambient,
            "diffuse": diffuse, "specular": specular, "shininess": shininess}
