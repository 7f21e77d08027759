"""Lighting helpers shared by the game's lit programs (Blinn-Phong, normal mapping, shadow PCF)."""
from __future__ import annotations

import numpy as np
from numba import njit

from softgfx.pcf import NO_LOOKUP, pcf3x3
from softgfx.shading import F0, F1, cross3, dot3, mat3_mul, mat4_mul, normalize3

SHADOW_BIAS_SLOPE = np.float32(0.05)
SHADOW_BIAS_MIN = np.float32(0.005)


@njit(cache=True, error_model="numpy", inline="always")
def lit_vertex(attrs, i, u, u_mvp, u_model, u_normal, clip, vary, v_pos, v_normal, v_uv, v_tangent):
    """The vertex stage shared by lit programs (MeshData attribute layout): the clip position, and
    as varyings the world position, the world normal, the UV and the world tangent with its sign."""
    x, y, z = attrs[i, 0], attrs[i, 1], attrs[i, 2]
    p = mat4_mul(u, u_mvp, x, y, z, F1)
    w = mat4_mul(u, u_model, x, y, z, F1)
    n = mat3_mul(u, u_normal, attrs[i, 3], attrs[i, 4], attrs[i, 5])
    # The tangent is a direction on the surface: it transforms with the model matrix.
    m = u_model
    t = (u[m] * attrs[i, 8] + u[m + 1] * attrs[i, 9] + u[m + 2] * attrs[i, 10],
         u[m + 4] * attrs[i, 8] + u[m + 5] * attrs[i, 9] + u[m + 6] * attrs[i, 10],
         u[m + 8] * attrs[i, 8] + u[m + 9] * attrs[i, 9] + u[m + 10] * attrs[i, 10])
    for c in range(4):
        clip[i, c] = p[c]
    for c in range(3):
        vary[i, v_pos + c] = w[c]
        vary[i, v_normal + c] = n[c]
        vary[i, v_tangent + c] = t[c]
    vary[i, v_uv] = attrs[i, 6]
    vary[i, v_uv + 1] = attrs[i, 7]
    vary[i, v_tangent + 3] = attrs[i, 11]


@njit(cache=True, error_model="numpy", inline="always")
def tbn_normal(vary, i, n0, t0, nt):
    """World normal from the interpolated normal (n0), tangent (t0 + w at vary[i, t0 + 3]) and the
    tangent-space normal `nt`; the tangent is re-orthogonalised against the normal."""
    n = normalize3((vary[i, n0], vary[i, n0 + 1], vary[i, n0 + 2]))
    t = (vary[i, t0], vary[i, t0 + 1], vary[i, t0 + 2])
    d = dot3(n, t)
    t = normalize3((t[0] - n[0] * d, t[1] - n[1] * d, t[2] - n[2] * d))
    w = F1 if vary[i, t0 + 3] >= F0 else -F1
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
