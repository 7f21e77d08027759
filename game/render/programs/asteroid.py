"""The asteroids' material: Blinn-Phong with a normal map, grey desaturation by r, the fake ambient
occlusion (albedo x 4 x noise, the displacement noise carried from the vertex stage), and the alpha
of the fade-in.

Attributes: the MeshData layout plus column 12 = the vertex's displacement noise (see
game.render.asteroid_shape). Textures: albedo, normal. Outputs: colour (alpha = fade-in), bright = 0.
"""
from __future__ import annotations

import numpy as np

from softgfx.shader import MESH_ATTRIBUTES, shader_program
from softgfx.shading import F0, blinn_phong, decode_normal, mix, normalize3, tbn_normal
from softgfx.texture import texture

from .lighting import lit_vertex

UNIFORMS = [("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_dir", 3), ("eye", 3),
            ("light_ambient", 3), ("light_diffuse", 3), ("light_specular", 3), ("ka", 1), ("kd", 1), ("ks", 1),
            ("shininess", 1), ("desaturation", 1), ("alpha", 1)]
ATTRIBUTES = MESH_ATTRIBUTES + (("noise", 1),)   # column 12: the vertex's displacement noise
VARYINGS = [("world", 3), ("world_normal", 3), ("uv", 2), ("tangent", 4), ("noise", 1)]

LUMA = (np.float32(0.3), np.float32(0.59), np.float32(0.11))
AO_SCALE = np.float32(4.0)
AMBIENT_HALF = np.float32(0.5)


def vertex(position, normal, uv, tangent, noise, u):
    clip, world, n, t = lit_vertex(position, normal, tangent, u.mvp, u.model, u.normal_matrix)
    return clip, world, n, uv, t, noise


def fragment(world, world_normal, uv, tangent, noise, u, albedo, normal):
    light = normalize3(u.light_dir)
    r = u.desaturation
    s, t = uv
    c = texture(albedo, s, t)
    nt = texture(normal, s, t)
    _, n = tbn_normal(world_normal, tangent, decode_normal(nt[0], nt[1], nt[2]))
    v = normalize3((u.eye[0] - world[0], u.eye[1] - world[1], u.eye[2] - world[2]))
    diff, spec = blinn_phong(n, light, v, u.shininess)
    grey = LUMA[0] * c[0] + LUMA[1] * c[1] + LUMA[2] * c[2]
    ao = AO_SCALE * noise
    la, ld, ls = u.light_ambient, u.light_diffuse, u.light_specular
    a0, a1, a2 = mix(c[0], grey, r) * ao, mix(c[1], grey, r) * ao, mix(c[2], grey, r) * ao
    return ((la[0] * u.ka * AMBIENT_HALF * a0 + ld[0] * u.kd * diff * a0 + ls[0] * u.ks * spec,
             la[1] * u.ka * AMBIENT_HALF * a1 + ld[1] * u.kd * diff * a1 + ls[1] * u.ks * spec,
             la[2] * u.ka * AMBIENT_HALF * a2 + ld[2] * u.kd * diff * a2 + ls[2] * u.ks * spec, u.alpha),
            (F0, F0, F0, u.alpha))


PROGRAM = shader_program("asteroid", vertex, fragment, uniforms=UNIFORMS, attributes=ATTRIBUTES, varyings=VARYINGS,
                         textures=("albedo", "normal"), outputs=2)
