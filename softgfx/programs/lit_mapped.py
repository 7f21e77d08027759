"""Blinn-Phong with a tangent-space normal map and a 3x3 PCF shadow under one directional light.

Uniforms: mvp, model (4x4), normal_matrix (3x3), light_mvp (4x4, the shadow map's view-projection),
light_dir (3, toward the light), eye (3, world), light_color (3), ambient, diffuse, specular,
shininess. Textures: albedo, normal_map (tangent space, 0..1), shadow (the light's depth map,
softgfx.texture.Texture.from_depth). Outputs: 0 = lit colour, 1 = black.
"""
from __future__ import annotations

import numpy as np

from ..pcf import pcf3x3, shadow_lookup
from ..shader import MESH_ATTRIBUTES, shader_program
from ..shading import F0, F1, blinn_phong, decode_normal, mat3_mul, mat4_mul, normalize3, tangent_frame, tbn_normal
from ..texture import texture

SHADOW_BIAS_SLOPE = np.float32(0.004)
SHADOW_BIAS_MIN = np.float32(0.001)


def vertex(position, normal, uv, tangent, u):
    x, y, z = position
    world = mat4_mul(u.model, 0, x, y, z, F1)
    n = mat3_mul(u.normal_matrix, 0, normal[0], normal[1], normal[2])
    lp = mat4_mul(u.light_mvp, 0, x, y, z, F1)
    return (mat4_mul(u.mvp, 0, x, y, z, F1), (world[0], world[1], world[2]), n, uv,
            tangent_frame(u.model, tangent), (lp[0], lp[1], lp[2]))


def fragment(world, world_normal, uv, tangent, light_clip, u, albedo, normal_map, shadow):
    light = normalize3(u.light_dir)
    c = texture(albedo, uv[0], uv[1])
    nt = texture(normal_map, uv[0], uv[1])
    geo, n = tbn_normal(world_normal, tangent, decode_normal(nt[0], nt[1], nt[2]))
    v = normalize3((u.eye[0] - world[0], u.eye[1] - world[1], u.eye[2] - world[2]))
    diff, spec = blinn_phong(n, light, v, u.shininess)
    s, t, ref = shadow_lookup(light_clip[0], light_clip[1], light_clip[2], geo, light, SHADOW_BIAS_SLOPE,
                              SHADOW_BIAS_MIN)
    lit = F1 - pcf3x3(shadow[0], shadow[1], s, t, ref)
    lc = u.light_color
    return ((c[0] * lc[0] * (u.ambient + lit * u.diffuse * diff) + lit * lc[0] * u.specular * spec,
             c[1] * lc[1] * (u.ambient + lit * u.diffuse * diff) + lit * lc[1] * u.specular * spec,
             c[2] * lc[2] * (u.ambient + lit * u.diffuse * diff) + lit * lc[2] * u.specular * spec, F1),
            (F0, F0, F0, F0))


PROGRAM = shader_program(
    "lit mapped", vertex, fragment,
    uniforms=[("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_mvp", 16), ("light_dir", 3), ("eye", 3),
              ("light_color", 3), ("ambient", 1), ("diffuse", 1), ("specular", 1), ("shininess", 1)],
    attributes=MESH_ATTRIBUTES, varyings=[("world", 3), ("world_normal", 3), ("uv", 2), ("tangent", 4),
                                          ("light_clip", 3)],
    textures=("albedo", "normal_map", "shadow"), outputs=2)


def uniforms(model, view, projection, eye, light_dir, light_view_projection, light_color=(1.0, 1.0, 1.0),
             ambient=0.2, diffuse=0.85, specular=0.35, shininess=48.0) -> dict:
    """The uniform dict for `PROGRAM` from the usual matrices."""
    from ..transform import compose, normal_matrix
    model = np.asarray(model, np.float32)
    return {"mvp": compose(projection, view, model), "model": model, "normal_matrix": normal_matrix(model),
            "light_mvp": compose(light_view_projection, model), "light_dir": light_dir, "eye": eye,
            "light_color": light_color, "ambient": ambient, "diffuse": diffuse, "specular": specular,
            "shininess": shininess}
