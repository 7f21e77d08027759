"""The ship's and the ground's material: Blinn-Phong with a tangent-space normal map, a specular
map, an emissive map (written to the bright target as well: the engine glow) and a 3x3 PCF shadow.

Textures: albedo, normal, specular (r), emissive, shadow (the light's depth map).
Outputs: 0 colour = ambient + (1 - shadow) (diffuse + specular) + emissive; 1 bright = emissive.
Without `has_specular_map` / `has_emissive_map` the maps read as 1 and 0 (and cost nothing).
The `debug_view` uniform shows the normal-mapped normal or the shadow factor instead.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from softgfx.jit import kernel
from softgfx.pipeline import Program, uniform_offsets
from softgfx.shade_cache import FragmentStages
from softgfx.shading import F0, F1, blinn_phong, decode_normal, mat4_mul, normalize3
from softgfx.blocks import BLOCK_SHIFT
from softgfx.pcf import NO_LOOKUP, pcf3x3, pcf3x3_blocks
from softgfx.texture import sample

from .lighting import lit_vertex, shadow_reference, tbn_normal

UNIFORMS = [("mvp", 16), ("model", 16), ("normal_matrix", 9), ("light_mvp", 16), ("light_dir", 3), ("eye", 3),
            ("light_ambient", 3), ("light_diffuse", 3), ("light_specular", 3), ("ka", 1), ("kd", 1), ("ks", 1),
            ("shininess", 1), ("receive_shadow", 1), ("debug_view", 1), ("has_specular_map", 1),
            ("has_emissive_map", 1)]
(U_MVP, U_MODEL, U_NORMAL, U_LIGHT_MVP, U_LIGHT_DIR, U_EYE, U_LA, U_LD, U_LS, U_KA, U_KD, U_KS, U_SHINE,
 U_SHADOW, U_DEBUG, U_HAS_SPEC, U_HAS_EMIT) = uniform_offsets(UNIFORMS)

DEBUG_NONE, DEBUG_NORMALS, DEBUG_SHADOW = 0, 1, 2  # debug_view: the lit colour, n * 0.5 + 0.5, 1 - shadow

# Varyings: world position, normal, uv, tangent + handedness, light clip position.
V_POS, V_NORMAL, V_UV, V_TANGENT, V_LIGHT = 0, 3, 6, 8, 12
N_VARYINGS = 15


@kernel(parallel=True)
def vertex(attrs, u, clip, vary):
    for i in prange(attrs.shape[0]):
        lit_vertex(attrs, i, u, U_MVP, U_MODEL, U_NORMAL, clip, vary, V_POS, V_NORMAL, V_UV, V_TANGENT)
        lp = mat4_mul(u, U_LIGHT_MVP, attrs[i, 0], attrs[i, 1], attrs[i, 2], F1)
        for c in range(3):
            vary[i, V_LIGHT + c] = lp[c]


# What `prepare` keeps per pixel (see softgfx.shade_cache): everything but the shadow map lookup.
P_AMBIENT, P_LIGHT, P_EMISSIVE, P_SHADOW = 0, 3, 6, 9   # rgb, rgb (diffuse + specular), rgb, (u, v, ref)
PREPARED = 12


@njit(cache=True, error_model="numpy", inline="always")
def _prepare_pixel(vary, deriv, i, u, texels, infos, light):
    """The material, lit by the sun, and where the shadow map is to be read: PREPARED float32s.

    In the debug views the first three hold n * 0.5 + 0.5 (normals) instead of the ambient term."""
    s, t = vary[i, V_UV], vary[i, V_UV + 1]
    d0, d1, d2, d3 = deriv[i, 0], deriv[i, 1], deriv[i, 2], deriv[i, 3]
    albedo = sample(texels[0], infos[0], s, t, d0, d1, d2, d3)
    nt = sample(texels[1], infos[1], s, t, d0, d1, d2, d3)
    spec_map = F1
    if u[U_HAS_SPEC] > F0:
        spec_map = sample(texels[2], infos[2], s, t, d0, d1, d2, d3)[0]
    emissive = (F0, F0, F0, F0)
    if u[U_HAS_EMIT] > F0:
        emissive = sample(texels[3], infos[3], s, t, d0, d1, d2, d3)
    geo_n, n = tbn_normal(vary, i, V_NORMAL, V_TANGENT, decode_normal(nt[0], nt[1], nt[2]))
    v = normalize3((u[U_EYE] - vary[i, V_POS], u[U_EYE + 1] - vary[i, V_POS + 1],
                    u[U_EYE + 2] - vary[i, V_POS + 2]))
    diff, spec = blinn_phong(n, light, v, u[U_SHINE])
    su, sv, ref = F0, F0, NO_LOOKUP
    if u[U_SHADOW] > F0:
        su, sv, ref = shadow_reference(vary[i, V_LIGHT], vary[i, V_LIGHT + 1], vary[i, V_LIGHT + 2], geo_n, light)
    if u[U_DEBUG] != F0:
        half = np.float32(0.5)
        return (n[0] * half + half, n[1] * half + half, n[2] * half + half, F0, F0, F0, F0, F0, F0, su, sv, ref)
    a0 = u[U_LA] * u[U_KA] * albedo[0]
    a1 = u[U_LA + 1] * u[U_KA] * albedo[1]
    a2 = u[U_LA + 2] * u[U_KA] * albedo[2]
    l0 = u[U_LD] * u[U_KD] * diff * albedo[0] + u[U_LS] * u[U_KS] * spec * spec_map
    l1 = u[U_LD + 1] * u[U_KD] * diff * albedo[1] + u[U_LS + 1] * u[U_KS] * spec * spec_map
    l2 = u[U_LD + 2] * u[U_KD] * diff * albedo[2] + u[U_LS + 2] * u[U_KS] * spec * spec_map
    return (a0, a1, a2, l0, l1, l2, emissive[0], emissive[1], emissive[2], su, sv, ref)


@njit(cache=True, error_model="numpy", inline="always")
def _resolve_pixel(p, u, texels, infos):
    """(colour, bright) RGBA: colour = ambient + (1 - shadow) (diffuse + specular) + emissive,
    bright = emissive (in the debug views, colour = the normal or the lit factor, bright = 0)."""
    lit = F1 - pcf3x3(texels[4], infos[4], p[P_SHADOW], p[P_SHADOW + 1], p[P_SHADOW + 2])
    if u[U_DEBUG] != F0:
        if u[U_DEBUG] == F1:
            return (p[P_AMBIENT], p[P_AMBIENT + 1], p[P_AMBIENT + 2], F1), (F0, F0, F0, F0)
        return (lit, lit, lit, F1), (F0, F0, F0, F0)
    return ((p[P_AMBIENT] + lit * p[P_LIGHT] + p[P_EMISSIVE],
             p[P_AMBIENT + 1] + lit * p[P_LIGHT + 1] + p[P_EMISSIVE + 1],
             p[P_AMBIENT + 2] + lit * p[P_LIGHT + 2] + p[P_EMISSIVE + 2], F1),
            (p[P_EMISSIVE], p[P_EMISSIVE + 1], p[P_EMISSIVE + 2], F1))


@kernel(parallel=True)
def fragment(frag_coord, vary, deriv, u, texels, infos, outs, keep):
    light = normalize3((u[U_LIGHT_DIR], u[U_LIGHT_DIR + 1], u[U_LIGHT_DIR + 2]))
    for i in prange(vary.shape[0]):
        colour, bright = _resolve_pixel(_prepare_pixel(vary, deriv, i, u, texels, infos, light), u, texels, infos)
        for c in range(4):
            outs[0][i, c] = colour[c]
        if len(outs) > 1:
            for c in range(4):
                outs[1][i, c] = bright[c]


@kernel(parallel=True)
def prepare(frag_coord, vary, deriv, u, texels, infos, values):
    light = normalize3((u[U_LIGHT_DIR], u[U_LIGHT_DIR + 1], u[U_LIGHT_DIR + 2]))
    for i in prange(vary.shape[0]):
        p = _prepare_pixel(vary, deriv, i, u, texels, infos, light)
        for c in range(PREPARED):
            values[i, c] = p[c]


@kernel(parallel=True)
def resolve(fx, fy, values, u, texels, infos, targets):
    for i in prange(fx.shape[0]):
        x, y = fx[i], fy[i]
        p = (values[y, x, 0], values[y, x, 1], values[y, x, 2], values[y, x, 3], values[y, x, 4], values[y, x, 5],
             values[y, x, 6], values[y, x, 7], values[y, x, 8], values[y, x, 9], values[y, x, 10], values[y, x, 11])
        colour, bright = _resolve_pixel(p, u, texels, infos)
        for c in range(4):
            targets[0][y, x, c] = colour[c]
        if len(targets) > 1:
            for c in range(4):
                targets[1][y, x, c] = bright[c]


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


PROGRAM = Program("surface", vertex, fragment, varyings=N_VARYINGS, uniforms=UNIFORMS, outputs=2, uv_slot=V_UV,
                  textures=("albedo", "normal", "specular", "emissive", "shadow"),
                  stages=FragmentStages(prepare, resolve, PREPARED, resolve_textures=("shadow",),
                                        footprint=footprint))
