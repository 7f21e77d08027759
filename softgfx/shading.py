"""Small float32 helpers for writing vertex and fragment kernels (GLSL's vocabulary, in numba).

Every helper takes and returns float32 scalars or tuples of them, and uses float32 constants, so a
kernel written with them stays in float32 as GLSL does (a float32 times a Python float is float64).
Matrices live in the flat uniform array, row-major: M[r, c] = u[offset + 4 r + c].
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

F0 = np.float32(0.0)
F1 = np.float32(1.0)
HALF = np.float32(0.5)
TWO = np.float32(2.0)


@njit(cache=True, error_model="numpy", inline="always")
def mat4_mul(u, o, x, y, z, w):
    """(M @ (x, y, z, w)) for the 4x4 matrix stored at u[o:o + 16]."""
    return (u[o + 0] * x + u[o + 1] * y + u[o + 2] * z + u[o + 3] * w,
            u[o + 4] * x + u[o + 5] * y + u[o + 6] * z + u[o + 7] * w,
            u[o + 8] * x + u[o + 9] * y + u[o + 10] * z + u[o + 11] * w,
            u[o + 12] * x + u[o + 13] * y + u[o + 14] * z + u[o + 15] * w)


@njit(cache=True, error_model="numpy", inline="always")
def mat3_mul(u, o, x, y, z):
    """(N @ (x, y, z)) for the 3x3 matrix stored at u[o:o + 9]."""
    return (u[o + 0] * x + u[o + 1] * y + u[o + 2] * z,
            u[o + 3] * x + u[o + 4] * y + u[o + 5] * z,
            u[o + 6] * x + u[o + 7] * y + u[o + 8] * z)


@njit(cache=True, error_model="numpy", inline="always")
def dot3(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, error_model="numpy", inline="always")
def cross3(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, error_model="numpy", inline="always")
def normalize3(a):
    """a / |a|; the zero vector stays zero (GLSL leaves it undefined)."""
    n2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2]
    if not (n2 > F0):
        return (F0, F0, F0)
    inv = F1 / np.float32(math.sqrt(n2))
    return (a[0] * inv, a[1] * inv, a[2] * inv)


@njit(cache=True, error_model="numpy", inline="always")
def clamp(x, lo, hi):
    return min(max(x, lo), hi)


@njit(cache=True, error_model="numpy", inline="always")
def saturate(x):
    return min(max(x, F0), F1)


@njit(cache=True, error_model="numpy", inline="always")
def mix(a, b, t):
    return a * (F1 - t) + b * t


@njit(cache=True, error_model="numpy", inline="always")
def fract(x):
    return x - np.float32(math.floor(x))


@njit(cache=True, error_model="numpy", inline="always")
def step(edge, x):
    return F0 if x < edge else F1


@njit(cache=True, error_model="numpy", inline="always")
def smoothstep(e0, e1, x):
    d = e1 - e0
    t = saturate((x - e0) / d) if d != F0 else (F0 if x < e0 else F1)
    return t * t * (np.float32(3.0) - TWO * t)


@njit(cache=True, error_model="numpy", inline="always")
def powf(x, e):
    """x ** e for x >= 0, in float32 (0 ** e is 0 for e > 0)."""
    if not (x > F0):
        return F0
    return np.float32(math.exp(np.float32(e) * np.float32(math.log(x))))


@njit(cache=True, error_model="numpy", inline="always")
def decode_normal(r, g, b):
    """A tangent-space normal stored in a texture as n * 0.5 + 0.5."""
    return normalize3((r * TWO - F1, g * TWO - F1, b * TWO - F1))


@njit(cache=True, error_model="numpy", inline="always")
def tangent_to_world(nt, t, b, n):
    """nt (tangent space) -> world, given the world tangent, bitangent and normal (the TBN matrix)."""
    return normalize3((t[0] * nt[0] + b[0] * nt[1] + n[0] * nt[2],
                       t[1] * nt[0] + b[1] * nt[1] + n[1] * nt[2],
                       t[2] * nt[0] + b[2] * nt[1] + n[2] * nt[2]))


@njit(cache=True, error_model="numpy", inline="always")
def blinn_phong(n, l, v, shininess):
    """(diffuse factor max(n.l, 0), specular factor (n.h)^shininess, zero where the diffuse is zero)."""
    ndl = dot3(n, l)
    if not (ndl > F0):
        return F0, F0
    h = normalize3((l[0] + v[0], l[1] + v[1], l[2] + v[2]))
    ndh = max(dot3(n, h), F0)
    return ndl, powf(ndh, shininess)
