"""Lighting helpers shared by the game's lit programs (Blinn-Phong, normal mapping, shadow PCF)."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from softgfx.shading import F0, F1, cross3, dot3, mat3_mul, mat4_mul, normalize3
from softgfx.texture import (INFO_BORDER, INFO_CHANNELS, INFO_CLEAN_SHIFT, INFO_CLEAN_COLS, INFO_CLEAN_MASK,
                             INFO_CLEAN_VALUE, INFO_HEADER, INFO_SCALE, INFO_WRAP_S, INFO_WRAP_T, WRAP_MODES,
                             texel_fetch)

SHADOW_BIAS_SLOPE = np.float32(0.05)
SHADOW_BIAS_MIN = np.float32(0.005)
NINTH = np.float32(1.0 / 9.0)
WRAP_BORDER = float(WRAP_MODES["clamp_to_border"])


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


NEG_INF = np.float32(-np.inf)


@njit(cache=True, error_model="numpy", inline="always")
def shadow_reference(lx, ly, lz, n, l):
    """Where a point looks up the shadow map and the depth it compares against: (u, v, ref).

    (lx, ly, lz) is the point in the light's clip space (orthographic: w = 1). ref is the point's
    window depth minus the bias max(0.05 (1 - n.l), 0.005); beyond the light's far plane (or NaN)
    ref is -inf: lit. This half depends only on the surface, not on the map's contents.
    """
    z = lz * np.float32(0.5) + np.float32(0.5)
    if not (z <= F1):
        return F0, F0, NEG_INF
    u = lx * np.float32(0.5) + np.float32(0.5)
    v = ly * np.float32(0.5) + np.float32(0.5)
    bias = max(SHADOW_BIAS_SLOPE * (F1 - dot3(n, l)), SHADOW_BIAS_MIN)
    return u, v, z - bias


@njit(cache=True, error_model="numpy")
def shadow_pcf_at(shadow_texels, shadow_info, u, v, ref):
    """Fraction of the 9 shadow-map taps (whole-texel offsets around (u, v)) nearer than `ref`
    (0 = lit). Outside the map the border depth (1.0 for the game's map) reads as lit."""
    if ref == NEG_INF or not (abs(u) < np.float32(1e6) and abs(v) < np.float32(1e6)):
        return F0
    size_x = np.float32(shadow_info[INFO_HEADER])
    size_y = np.float32(shadow_info[INFO_HEADER + 1])
    ix = np.int64(math.floor(u * size_x))
    iy = np.int64(math.floor(v * size_y))
    w = np.int64(size_x)
    h = np.int64(size_y)
    occluded = F0
    if 1 <= ix < w - 1 and 1 <= iy < h - 1 and np.int64(shadow_info[INFO_CHANNELS]) == 1 \
            and shadow_info[INFO_SCALE] == 1.0:
        # All nine taps inside the map: read the depths directly, unless the map says that the
        # (at most 2 x 2) blocks they fall in still hold the clear value: then that is every tap.
        shift = np.int64(shadow_info[INFO_CLEAN_SHIFT])
        if shift > 0:
            mask = np.int64(shadow_info[INFO_CLEAN_MASK])
            cols = np.int64(shadow_info[INFO_CLEAN_COLS])
            r0 = mask + ((iy - 1) >> shift) * cols   # (indices >= 0 here: shifts are floor divisions)
            r1 = mask + ((iy + 1) >> shift) * cols
            c0 = (ix - 1) >> shift
            c1 = (ix + 1) >> shift
            if shadow_info[r0 + c0] == 0.0 and shadow_info[r0 + c1] == 0.0 and shadow_info[r1 + c0] == 0.0 \
                    and shadow_info[r1 + c1] == 0.0:
                if ref > np.float32(shadow_info[INFO_CLEAN_VALUE]):
                    occluded = np.float32(9.0)
                return occluded * NINTH
        base = np.int64(shadow_info[INFO_HEADER + 2])
        for dy in range(-1, 2):
            row = base + (iy + dy) * w + ix
            for dx in range(-1, 2):
                if ref > shadow_texels[row + dx]:
                    occluded += F1
        return occluded * NINTH
    if (ix < -1 or ix > w or iy < -1 or iy > h) and shadow_info[INFO_WRAP_S] == WRAP_BORDER \
            and shadow_info[INFO_WRAP_T] == WRAP_BORDER:
        # All nine taps outside a clamp-to-border map read the border depth.
        if ref > np.float32(shadow_info[INFO_BORDER]):
            occluded = np.float32(9.0)
        return occluded * NINTH
    for dy in range(-1, 2):
        for dx in range(-1, 2):
            if ref > texel_fetch(shadow_texels, shadow_info, 0, ix + dx, iy + dy)[0]:
                occluded += F1
    return occluded * NINTH


@njit(cache=True, error_model="numpy")
def shadow_pcf(shadow_texels, shadow_info, lx, ly, lz, n, l):
    """The 3x3 PCF shadow factor of a point (0 = lit): shadow_reference, then shadow_pcf_at."""
    u, v, ref = shadow_reference(lx, ly, lz, n, l)
    return shadow_pcf_at(shadow_texels, shadow_info, u, v, ref)
