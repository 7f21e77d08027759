"""Helpers shared by the game's lit programs: their vertex stage and the original's shadow bias
(Blinn-Phong, normal mapping and PCF themselves are softgfx.shading's and softgfx.pcf's)."""
from __future__ import annotations

import numpy as np

from softgfx.jit import inlined, refcount_free
from softgfx.pcf import pcf3x3, shadow_lookup
from softgfx.shading import F1, mat3_mul, mat4_mul, tangent_frame

SHADOW_BIAS_SLOPE = np.float32(0.05)
SHADOW_BIAS_MIN = np.float32(0.005)


@inlined
def lit_vertex(position, normal, tangent, mvp, model, normal_matrix):
    """The vertex stage shared by lit programs (MeshData attributes): the clip position, and as
    varyings the world position, the world normal and the world tangent with its sign."""
    x, y, z = position
    p = mat4_mul(mvp, 0, x, y, z, F1)
    w = mat4_mul(model, 0, x, y, z, F1)
    n = mat3_mul(normal_matrix, 0, normal[0], normal[1], normal[2])
    return p, (w[0], w[1], w[2]), n, tangent_frame(model, tangent)


@inlined
def shadow_reference(lx, ly, lz, n, l):
    """softgfx.pcf.shadow_lookup with the original's bias, max(0.05 (1 - n.l), 0.005)."""
    return shadow_lookup(lx, ly, lz, n, l, SHADOW_BIAS_SLOPE, SHADOW_BIAS_MIN)


@refcount_free
def shadow_pcf(shadow_texels, shadow_info, lx, ly, lz, n, l):
    """The 3x3 PCF shadow factor of a point (0 = lit): shadow_reference, then softgfx.pcf.pcf3x3
    (outside the map the border depth, 1.0 for the game's map, reads as lit)."""
    u, v, ref = shadow_reference(lx, ly, lz, n, l)
    return pcf3x3(shadow_texels, shadow_info, u, v, ref)
