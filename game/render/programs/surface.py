"""The ship's and the ground's material: Blinn-Phong with a tangent-space normal map, a specular
map, an emissive map (written to the bright target as well: the engine glow) and a 3x3 PCF shadow.

Textures: albedo, normal, specular (r), emissive, shadow (the light's depth map).
Outputs: 0 colour = ambient + (1 - shadow) (diffuse + specular) + emissive; 1 bright = emissive.
Without `has_specular_map` / `has_emissive_map` the maps read as 1 and 0 (and cost nothing).
The `debug_view` uniform shows the normal-mapped normal or the shadow factor instead.
"""
from __future__ import annotations

import numpy as np

from softgfx.blocks import BLOCK_SHIFT
from softgfx.jit import kernel
from softgfx.pcf import NO_LOOKUP, pcf3x3, pcf3x3_blocks
from softgfx.shader import CachedStages, shader_program
from softgfx.shading import F0, F1, blinn_phong, decode_normal, mat4_mul, normalize3, tbn_normal
from softgfx.texture import texture

from .lighting import lit_vertex, shadow_reference

UNIFORMS = [("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_mvp", 16), ("light_dir", 3), ("eye", 3),
            ("light_ambient", 3), ("light_diffuse", 3), ("light_specular", 3), ("ka", 1), ("kd", 1), ("ks", 1),
            ("shininess", 1), ("receive_shadow", 1), ("debug_view", 1), ("has_specular_map", 1),
            ("has_emissive_map", 1)]
VARYINGS = [("world", 3), ("world_normal", 3), ("uv", 2), ("tangent", 4), ("light_clip", 3)]

DEBUG_NONE, DEBUG_NORMALS, DEBUG_SHADOW = 0, 1, 2  # debug_view: the lit colour, n * 0.5 + 0.5, 1 - shadow


def vertex(position, normal, uv, tangent, u):
    clip, world, n, t = lit_vertex(position, normal, tangent, u.mvp, u.model, u.normal_matrix)
    lp = mat4_mul(u.light_mvp, 0, position[0], position[1], position[2], F1)
    return clip, world, n, uv, t, (lp[0], lp[1], lp[2])


# What `prepare` keeps per pixel (see softgfx.shade_cache): everything but the shadow map lookup.
P_AMBIENT, P_LIGHT, P_EMISSIVE, P_SHADOW = 0, 3, 6, 9   # rgb, rgb (diffuse + specular), rgb, (u, v, ref)
PREPARED = 12


def prepare(world, world_normal, uv, tangent, light_clip, u, albedo, normal, specular, emissive):
    """The material, lit by the sun, and where the shadow map is to be read: PREPARED float32s.

    In the debug views the first three hold n * 0.5 + 0.5 (normals) instead of the ambient term."""
    light = normalize3(u.light_dir)
    s, t = uv
    c = texture(albedo, s, t)
    nt = texture(normal, s, t)
    spec_map = F1
    if u.has_specular_map > F0:
        spec_map = texture(specular, s, t)[0]
    glow = (F0, F0, F0, F0)
    if u.has_emissive_map > F0:
        glow = texture(emissive, s, t)
    geo_n, n = tbn_normal(world_normal, tangent, decode_normal(nt[0], nt[1], nt[2]))
    v = normalize3((u.eye[0] - world[0], u.eye[1] - world[1], u.eye[2] - world[2]))
    diff, spec = blinn_phong(n, light, v, u.shininess)
    su, sv, ref = F0, F0, NO_LOOKUP
    if u.receive_shadow > F0:
        su, sv, ref = shadow_reference(light_clip[0], light_clip[1], light_clip[2], geo_n, light)
    if u.debug_view != F0:
        half = np.float32(0.5)
        return (n[0] * half + half, n[1] * half + half, n[2] * half + half, F0, F0, F0, F0, F0, F0, su, sv, ref)
    la, ld, ls = u.light_ambient, u.light_diffuse, u.light_specular
    return (la[0] * u.ka * c[0], la[1] * u.ka * c[1], la[2] * u.ka * c[2],
            ld[0] * u.kd * diff * c[0] + ls[0] * u.ks * spec * spec_map,
            ld[1] * u.kd * diff * c[1] + ls[1] * u.ks * spec * spec_map,
            ld[2] * u.kd * diff * c[2] + ls[2] * u.ks * spec * spec_map,
            glow[0], glow[1], glow[2], su, sv, ref)


def resolve(p, u, shadow):
    """(colour, bright) RGBA: colour = ambient + (1 - shadow) (diffuse + specular) + emissive,
    bright = emissive (in the debug views, colour = the normal or the lit factor, bright = 0)."""
    lit = F1 - pcf3x3(shadow[0], shadow[1], p[P_SHADOW], p[P_SHADOW + 1], p[P_SHADOW + 2])
    if u.debug_view != F0:
        if u.debug_view == F1:
            return (p[P_AMBIENT], p[P_AMBIENT + 1], p[P_AMBIENT + 2], F1), (F0, F0, F0, F0)
        return (lit, lit, lit, F1), (F0, F0, F0, F0)
    return ((p[P_AMBIENT] + lit * p[P_LIGHT] + p[P_EMISSIVE],
             p[P_AMBIENT + 1] + lit * p[P_LIGHT + 1] + p[P_EMISSIVE + 1],
             p[P_AMBIENT + 2] + lit * p[P_LIGHT + 2] + p[P_EMISSIVE + 2], F1),
            (p[P_EMISSIVE], p[P_EMISSIVE + 1], p[P_EMISSIVE + 2], F1))


@kernel()
def footprint(fx, fy, values, info, rects):
    """The shadow-map blocks each kept pixel's resolve reads (see FragmentStages.footprint):
    softgfx.pcf.pcf3x3_blocks of its lookup, gathered per screen block."""
    for i in range(fx.shape[0]):
        x = np.int64(fx[i])
        y = np.int64(fy[i])
        reads, tx0, ty0, tx1, ty1 = pcf3x3_blocks(info, values[y, x, P_SHADOW], values[y, x, P_SHADOW + 1],
                                                  values[y, x, P_SHADOW + 2])
        if not reads:
            continue
        r = rects[y >> BLOCK_SHIFT, x >> BLOCK_SHIFT]
        r[0] = min(r[0], tx0)
        r[1] = min(r[1], ty0)
        r[2] = max(r[2], tx1)
        r[3] = max(r[3], ty1)


PROGRAM = shader_program("surface", vertex, uniforms=UNIFORMS, varyings=VARYINGS,
                         textures=("albedo", "normal", "specular", "emissive", "shadow"), outputs=2,
                         stages=CachedStages(prepare, resolve, PREPARED, resolve_textures=("shadow",),
                                             footprint=footprint))
