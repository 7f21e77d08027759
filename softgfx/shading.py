"""Small float32 helpers for writing vertex and fragment kernels (GLSL's vocabulary, in numba).

Every helper takes and returns float32 scalars or tuples of them, and uses float32 constants, so a
kernel written with them stays in float32 as GLSL does (a float32 times a Python float is float64).
Matrices live in the flat uniform array, row-major: M[r, c] = u[offset + 4 r + c].
"""
from __future__ import annotations

import math

import numpy as np

from .jit import inlined

F0 = np.float32(0.0)
F1 = np.float32(1.0)
HALF = np.float32(0.5)
TWO = np.float32(2.0)


@inlined
def mat4_mul(u, o, x, y, z, w):
    """(M @ (x, y, z, w)) for the 4x4 matrix stored at u[o:o + 16]."""
    return (u[o + 0] * x + u[o + 1] * y + u[o + 2] * z + u[o + 3] * w,
            u[o + 4] * x + u[o + 5] * y + u[o + 6] * z + u[o + 7] * w,
            u[o + 8] * x + u[o + 9] * y + u[o + 10] * z + u[o + 11] * w,
            u[o + 12] * x + u[o + 13] * y + u[o + 14] * z + u[o + 15] * w)


@inlined
def mat3_mul(u, o, x, y, z):
    """(N @ (x, y, z)) for the 3x3 matrix stored at u[o:o + 9]."""
    return (u[o + 0] * x + u[o + 1] * y + u[o + 2] * z,
            u[o + 3] * x + u[o + 4] * y + u[o + 5] * z,
            u[o + 6] * x + u[o + 7] * y + u[o + 8] * z)


@inlined
def dot3(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@inlined
def cross3(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@inlined
def normalize3(a):
    """a / |a|; the zero vector stays zero (GLSL leaves it undefined)."""
    n2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
    if not (n2 > F0):
        return (F0, F0, F0)
    inv = F1 / np.float32(math.sqrt(n2))
    return (a[0] * inv, a[1] * inv, a[2] * inv)


@inlined
def clamp(x, lo, hi):
    return min(max(x, lo), hi)


@inlined
def saturate(x):
    return min(max(x, F0), F1)


@inlined
def mix(a, b, t):
    return a * (F1 - t) + b * t


@inlined
def fract(x):
    return x - np.floor(x)


@inlined
def step(edge, x):
    return F0 if x < edge else F1


@inlined
def smoothstep(e0, e1, x):
    d = e1 - e0
    t = saturate((x - e0) / d) if d != F0 else (F0 if x < e0 else F1)
    return t * t * (np.float32(3.0) - TWO * t)


# log2 and exp2 by float32 arithmetic of softgfx's own, not by the C library (whose last bits
# differ between libraries and machines): exponent bits taken apart and put together exactly, and
# a short series in between.
# log2(y) = 2 atanh(s) / ln 2 with s = (y - 1) / (y + 1): the odd series' terms 2 s^k / (k ln 2);
# for y in [sqrt(1/2), sqrt(2)), |s| < 0.172 and the terms up to s^9 leave an error below 1e-9.
_LOG2_SERIES = tuple(np.float32(2.0 / (k * math.log(2.0))) for k in (1, 3, 5, 7, 9))
# 2^f = e^(f ln 2) = sum (f ln 2)^k / k!; for |f| <= 1/2 the terms up to k = 7 leave an error below 1e-8.
_EXP2_SERIES = tuple(np.float32(math.log(2.0) ** k / math.factorial(k)) for k in range(1, 8))
_SQRT2 = np.float32(math.sqrt(2.0))
_MANTISSA = np.int32(0x7FFFFF)
_ONE_BITS = np.int32(0x3F800000)


@inlined
def _log2_near_one(y):
    """log2(y) for y in [sqrt(1/2), sqrt(2))."""
    s = (y - F1) / (y + F1)
    s2 = s * s
    c1, c3, c5, c7, c9 = _LOG2_SERIES
    return s * (c1 + s2 * (c3 + s2 * (c5 + s2 * (c7 + s2 * c9))))


@inlined
def log2(x):
    """GLSL's log2 in float32: -inf at 0, NaN below 0 and for NaN, inf at inf."""
    v = np.float32(x)
    if not (v > F0):
        return np.float32(-np.inf) if v == F0 else np.float32(np.nan)
    if v == np.float32(np.inf):
        return v
    subnormal = v < np.float32(2.0 ** -126)   # (made normal first, exactly)
    bits = np.float32(v * (np.float32(2.0 ** 24) if subnormal else F1)).view(np.int32)
    e = (bits >> 23) - (127 + 24 if subnormal else 127)
    m = np.int32((bits & _MANTISSA) | _ONE_BITS).view(np.float32)   # v = m 2^e, m in [1, 2)
    return log2_of_parts(e, m)


@inlined
def log2_of_parts(e, m):
    """log2(m 2^e) for an integer e and m in [1, 2), as `log2` computes it, without a branch (so
    that a loop of them vectorises)."""
    big = m >= _SQRT2   # (selects, not branches: a mispredicted branch costs more than the series)
    return np.float32(e + (1 if big else 0)) + _log2_near_one(m * (HALF if big else F1))


@inlined
def exp2(y):
    """GLSL's exp2 in float32: inf from 128 on, NaN for NaN, and 0 below -126 (where the result
    would be subnormal: GPUs flush those to 0 as well)."""
    v = np.float32(y)
    if not (v < np.float32(128.0)):
        return v if v != v else np.float32(np.inf)
    if not (v >= np.float32(-126.0)):
        return F0
    n = np.int32(np.floor(v + HALF))
    f = v - np.float32(n)   # (exact) in [-1/2, 1/2]
    c1, c2, c3, c4, c5, c6, c7 = _EXP2_SERIES
    p = F1 + f * (c1 + f * (c2 + f * (c3 + f * (c4 + f * (c5 + f * (c6 + f * c7))))))
    if n > np.int32(127):   # (v just below 128: 2^128 f rounds to at most the largest float)
        return p * TWO * np.int32((n + 126) << 23).view(np.float32)
    return p * np.int32((n + 127) << 23).view(np.float32)


@inlined
def powf(x, e):
    """x ** e for x >= 0, in float32, as GLSL's pow: exp2(e log2(x)) (0 ** e is 0 for e > 0)."""
    if not (x > F0):
        return F0
    return exp2(np.float32(e) * log2(x))


@inlined
def decode_normal(r, g, b):
    """A tangent-space normal stored in a texture as n * 0.5 + 0.5."""
    return normalize3((r * TWO - F1, g * TWO - F1, b * TWO - F1))


@inlined
def tangent_to_world(nt, t, b, n):
    """nt (tangent space) -> world, given the world tangent, bitangent and normal (the TBN matrix)."""
    return normalize3((t[0] * nt[0] + b[0] * nt[1] + n[0] * nt[2],
                       t[1] * nt[0] + b[1] * nt[1] + n[1] * nt[2],
                       t[2] * nt[0] + b[2] * nt[1] + n[2] * nt[2]))


@inlined
def blinn_phong(n, l, v, shininess):
    """(diffuse factor max(n.l, 0), specular factor (n.h)^shininess, zero where the diffuse is zero)."""
    ndl = dot3(n, l)
    if not (ndl > F0):
        return F0, F0
    h = normalize3((l[0] + v[0], l[1] + v[1], l[2] + v[2]))
    ndh = max(dot3(n, h), F0)
    return ndl, powf(ndh, shininess)


@inlined
def tangent_frame(model, tangent):
    """A vertex tangent (xyz, bitangent sign w) in world space: a direction on the surface, it
    transforms with the model matrix (`model`: 16 floats, row-major); w is kept."""
    m = model
    return (m[0] * tangent[0] + m[1] * tangent[1] + m[2] * tangent[2],
            m[4] * tangent[0] + m[5] * tangent[1] + m[6] * tangent[2],
            m[8] * tangent[0] + m[9] * tangent[1] + m[10] * tangent[2], tangent[3])


@inlined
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
