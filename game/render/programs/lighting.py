"""Lighting helpers shared by the game's lit programs (Blinn-Phong, normal mapping, shadow PCF)."""
from __future__ import annotations

import numpy as np
from numba import njit

from softgfx.pcf import NO_LOOKUP, pcf3x3
from softgfx.shading import F0, F1, cross3, dot3, mat3_mul, mat4_mul, normalize3

SHADOW_BIAS_SLOPE = np.float32(0.05)
SHADOW_BIAS_MIN = np.float32(0.005)


@njit(cache=True, error_model="numpy", inline="always")
def lit_vertex(position, normal, tangent, mvp, model, normal_matrix):
    """The vertex stage shared by lit programs (MeshData attributes): the clip position, and as
    varyings the world position, the world normal and the world tangent with its sign."""
    x, y, z = position
    p = mat4_mul(mvp, 0, x, y, z, F1)
    w = mat4_mul(model, 0, x, y, z, F1)
    n = mat3_mul(normal_matrix, 0, normal[0], normal[1], normal[2])
    # The tangent is a direction on the surface: it transforms with the model matrix.
    m = model
    t = (m[0] * tangent[0] + m[1] * tangent[1] + m[2] * tangent[2],
         m[4] * tangent[0] + m[5] * tangent[1] + m[6] * tangent[2],
         m[8] * tangent[0] + m[9] * tangent[1] + m[10] * tangent[2], tangent[3])
    return p, (w[0], w[1], w[2]), n, t


@njit(cache=True, error_model="numpy", inline="always")
def tbn_normal(normal, tangent, nt):
    """World normal from the interpolated normal, the tangent (xyz, handedness w) and the
    tangent-space normal `nt`; the tangent is re-orthogonalised against the normal. Returns
    (the interpolated normal normalised, the mapped normal)."""
    n = normalize3(normal)
    t = (tangent[0], tangent[1], tangent[2])
    d = dot3(n, t)
    t = normalize3((t[0] - n[0] * d, t[1] - n[1] * d, t[2] - n[2] * d))
    w = F1 if tangent[3] >= F0 else -F1
    b = cross3(n, t)
    b = (b[0] * w, b[1] * w, b[2] * w)
    return n, normalize3((t[0] * nt[0] + b[0] * nt[1] + n[0] * nt[2],
                          t[1] * nt[0] + b[1] * nt[1] + n[1] * nt[2],
                          t[2] * nt[0] + b[2] * nt[1] + n[2] * nt[2]))


@njit(cache=True, error_model="numpy", inline="always")
def shadow_reference(lx, ly, lz, n, l):
    """Where a point looks up the shadow map and the depth it compares against: (u, v, ref).

    (lx, ly, lz) is the point in the light's clip space (orthographic: w = 1). ref is the point's
    window depth minus the bias max(0.05 (1 - n.l), 0.005); beyond the light's far plane (or NaN)
    ref is softgfx.pcf.NO_LOOKUP (-inf): lit. This half depends only on the surface, not on the
    map's contents.
    """
    z = lz * np.float32(0.5) + np.float32(0.5)
    if not (z <= F1):
        return F0, F0, NO_LOOKUP
    u = lx * np.float32(0.5) + np.float32(0.5)
    v = ly * np.float32(0.5) + np.float32(0.5)
    bias = max(SHADOW_BIAS_SLOPE * (F1 - dot3(n, l)), SHADOW_BIAS_MIN)
    return u, v, z - bias


@njit(cache=True, error_model="numpy")
def shadow_pcf(shadow_texels, shadow_info, lx, ly, lz, n, l):
    """The 3x3 PCF shadow factor of a point (0 = lit): shadow_reference, then softgfx.pcf.pcf3x3
    (outside the map the border depth, 1.0 for the game's map, reads as lit)."""
    u, v, ref = shadow_reference(lx, ly, lz, n, l)
    return pcf3x3(shadow_texels, shadow_info, u, v, ref)
