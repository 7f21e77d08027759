"""Procedural noise for shaders: periodic 3D Perlin noise, turbulence and a 1D value noise.

`pnoise3` / `pnoise` reproduce the classic periodic Perlin noise of Ashima Arts' webgl-noise
(Stefan Gustavson's ``pnoise(vec3 P, vec3 rep)`` from classicnoise3D.glsl) as a GPU evaluates it:
every operation is done in float32, in the GLSL's order, with GLSL's definitions

    mod(x, y)     = x - y * floor(x / y)
    fract(x)      = x - floor(x)
    step(edge, x) = x < edge ? 0 : 1
    mix(x, y, a)  = x * (1 - a) + y * a

Why float32 matters: the gradient of each lattice corner is selected from a hash through
``fract(h / 7)`` and sign tests on the result, which have exact ties; float64 resolves them
differently and then the noise differs by up to 1.2 on about a third of the inputs.

All functions are ``@njit(cache=True, error_model="numpy")`` module-level functions of scalars/tuples, so numba
kernels can call them and so can Python. They use numba's "numpy" error model, so a division by
zero (a zero period) gives IEEE inf/NaN as on a GPU instead of raising ZeroDivisionError. They
allocate nothing (the GLSL's 4-wide vector operations are written out lane by lane) and every
literal is a float32 constant, so float32 arguments keep the whole computation in float32 (see
``tests/test_noise.py`` for the typing check). `pnoise3` is `softgfx.jit.inlined`: LLVM copies
it, and its helpers with it, into each caller. Called once per iteration, it kept a loop over
fragments scalar; inlined, LLVM vectorises such a loop (element-wise float32 operations, so the
same bits).
`pnoise_array` is the vectorised entry point for Python (a validating wrapper around a
parallel kernel whose iterations write disjoint outputs, hence deterministic).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .jit import inlined

# float32 constants: a Python float literal would turn float32 arithmetic into float64 in numba.
_F0 = np.float32(0.0)
_F_HALF = np.float32(0.5)
_F1 = np.float32(1.0)
_F2 = np.float32(2.0)
_F3 = np.float32(3.0)
_F6 = np.float32(6.0)
_F10 = np.float32(10.0)
_F15 = np.float32(15.0)
_F34 = np.float32(34.0)
_F289 = np.float32(289.0)
_F_INV_289 = np.float32(1.0) / np.float32(289.0)  # the GLSL's (1.0 / 289.0), folded in float32
_F_INV_7 = np.float32(1.0) / np.float32(7.0)  # the GLSL's (1.0 / 7.0), folded in float32
_F_TAYLOR_A = np.float32(1.79284291400159)
_F_TAYLOR_B = np.float32(0.85373472095314)
_F_SCALE = np.float32(2.2)
_F_TURB_START = np.float32(-0.5)
_F_INV_2_24 = np.float32(1.0 / 16777216.0)

# 32-bit integer hash constants (Chris Wellons' "lowbias32" avalanche hash), kept in uint64 so the
# products never overflow; every constant is uint64 (mixing uint64 with int64 would give float64).
_U_MASK32 = np.uint64(0xFFFFFFFF)
_U_MUL_A = np.uint64(0x7FEB352D)
_U_MUL_B = np.uint64(0x846CA68B)
_U_SH8 = np.uint64(8)
_U_SH15 = np.uint64(15)
_U_SH16 = np.uint64(16)


# --- GLSL scalar built-ins, float32 in and out -----------------------------------------------


@njit(cache=True, error_model="numpy")
def _fract(x):
    """GLSL fract: x - floor(x)."""
    return x - np.floor(x)


@njit(cache=True, error_model="numpy")
def _glsl_mod(x, y):
    """GLSL mod: x - y * floor(x / y) (the sign follows y)."""
    return x - y * np.floor(x / y)


@njit(cache=True, error_model="numpy")
def _step(edge, x):
    """GLSL step: 0 if x < edge else 1."""
    return _F0 if x < edge else _F1


@njit(cache=True, error_model="numpy")
def _mix(x, y, a):
    """GLSL mix: x * (1 - a) + y * a."""
    return x * (_F1 - a) + y * a


@njit(cache=True, error_model="numpy")
def _mod289(x):
    """x - floor(x * (1/289)) * 289: keeps permutation inputs small enough to stay exact."""
    return x - np.floor(x * _F_INV_289) * _F289


@njit(cache=True, error_model="numpy")
def _permute(x):
    """The webgl-noise permutation polynomial mod289((34 x + 1) x)."""
    return _mod289((x * _F34 + _F1) * x)


@njit(cache=True, error_model="numpy")
def _fade(t):
    """Perlin's quintic interpolant t^3 (t (6 t - 15) + 10), in the GLSL's operation order."""
    return t * t * t * (t * (t * _F6 - _F15) + _F10)


@njit(cache=True, error_model="numpy")
def _corner(h, fx, fy, fz):
    """Contribution of one lattice corner: its gradient picked from hash h, dotted with (fx, fy, fz).

    One lane of the GLSL's gx/gy/gz/sz vector code, then taylorInvSqrt normalisation.
    """
    gx = h * _F_INV_7
    gy = _fract(np.floor(gx) * _F_INV_7) - _F_HALF
    gx = _fract(gx)
    gz = _F_HALF - np.abs(gx) - np.abs(gy)
    sz = _step(gz, _F0)
    gx = gx - sz * (_step(_F0, gx) - _F_HALF)
    gy = gy - sz * (_step(_F0, gy) - _F_HALF)
    norm = _F_TAYLOR_A - _F_TAYLOR_B * (gx * gx + gy * gy + gz * gz)
    return (gx * norm) * fx + (gy * norm) * fy + (gz * norm) * fz


# --- public noise functions ---------------------------------------------------------------------


@inlined
def pnoise3(px, py, pz, rx, ry, rz):
    """Periodic classic Perlin noise at (px, py, pz) with period (rx, ry, rz), as float32.

    Arguments of any numeric type are converted to float32 first. The result is the GLSL's
    ``2.2 * n_xyz``: zero at integer lattice points, |value| a little above 1 at most.
    A zero period component gives NaN, as on a GPU.
    """
    px = np.float32(px)
    py = np.float32(py)
    pz = np.float32(pz)
    rx = np.float32(rx)
    ry = np.float32(ry)
    rz = np.float32(rz)

    # Integer part modulo the period, then the integer part + 1 modulo the period.
    i0x = _glsl_mod(np.floor(px), rx)
    i0y = _glsl_mod(np.floor(py), ry)
    i0z = _glsl_mod(np.floor(pz), rz)
    i1x = _glsl_mod(i0x + _F1, rx)
    i1y = _glsl_mod(i0y + _F1, ry)
    i1z = _glsl_mod(i0z + _F1, rz)
    i0x = _mod289(i0x)
    i0y = _mod289(i0y)
    i0z = _mod289(i0z)
    i1x = _mod289(i1x)
    i1y = _mod289(i1y)
    i1z = _mod289(i1z)

    # Fractional parts for interpolation, and the fractional parts - 1.
    f0x = _fract(px)
    f0y = _fract(py)
    f0z = _fract(pz)
    f1x = f0x - _F1
    f1y = f0y - _F1
    f1z = f0z - _F1

    # ixy = permute(permute(ix) + iy) with ix = (x0, x1, x0, x1), iy = (y0, y0, y1, y1).
    px0 = _permute(i0x)
    px1 = _permute(i1x)
    h00 = _permute(px0 + i0y)
    h10 = _permute(px1 + i0y)
    h01 = _permute(px0 + i1y)
    h11 = _permute(px1 + i1y)

    n000 = _corner(_permute(h00 + i0z), f0x, f0y, f0z)
    n100 = _corner(_permute(h10 + i0z), f1x, f0y, f0z)
    n010 = _corner(_permute(h01 + i0z), f0x, f1y, f0z)
    n110 = _corner(_permute(h11 + i0z), f1x, f1y, f0z)
    n001 = _corner(_permute(h00 + i1z), f0x, f0y, f1z)
    n101 = _corner(_permute(h10 + i1z), f1x, f0y, f1z)
    n011 = _corner(_permute(h01 + i1z), f0x, f1y, f1z)
    n111 = _corner(_permute(h11 + i1z), f1x, f1y, f1z)

    wx = _fade(f0x)
    wy = _fade(f0y)
    wz = _fade(f0z)
    nz00 = _mix(n000, n001, wz)
    nz10 = _mix(n100, n101, wz)
    nz01 = _mix(n010, n011, wz)
    nz11 = _mix(n110, n111, wz)
    ny0 = _mix(nz00, nz01, wy)
    ny1 = _mix(nz10, nz11, wy)
    return _F_SCALE * _mix(ny0, ny1, wx)


@njit(cache=True, error_model="numpy")
def pnoise(P, rep):
    """pnoise(vec3 P, vec3 rep) of webgl-noise: P and rep are 3-tuples (or length-3 arrays).

    Components are converted to float32, so float64 tuples from Python give the float32 result.
    """
    return pnoise3(P[0], P[1], P[2], rep[0], rep[1], rep[2])


@njit(cache=True, error_model="numpy")
def turbulence(px, py, pz, period):
    """-0.5 + sum over f = 1..10 of |pnoise(2^f p, (period,)*3)| / 2^f, in float32.

    The asteroid displacement's turbulence, accumulated in the shader's order.
    """
    px = np.float32(px)
    py = np.float32(py)
    pz = np.float32(pz)
    r = np.float32(period)
    t = _F_TURB_START
    power = _F1
    for _ in range(10):
        power = power * _F2
        n = pnoise3(power * px, power * py, power * pz, r, r, r)
        t = t + np.abs(n / power)
    return t


@njit(cache=True, error_model="numpy")
def _hash_unit(k):
    """A lattice value in [0, 1) from a 32-bit integer k (given in a uint64): lowbias32 avalanche."""
    x = k & _U_MASK32
    x = x ^ (x >> _U_SH16)
    x = (x * _U_MUL_A) & _U_MASK32
    x = x ^ (x >> _U_SH15)
    x = (x * _U_MUL_B) & _U_MASK32
    x = x ^ (x >> _U_SH16)
    return np.float32(x >> _U_SH8) * _F_INV_2_24  # top 24 bits: exact in float32


@njit(cache=True, error_model="numpy")
def value_noise1(t):
    """1D value noise in [0, 1]: hashed values at the integers, blended by smoothstep(fract(t)).

    The lattice value at integer k comes from an integer hash of k (two's complement, 32 bits),
    so it is the same on every CPU. t is converted to float32; a non-finite t gives the lattice
    value of its clamped integer part (NaN counts as 0).
    """
    t = np.float32(t)
    fl = np.floor(t)
    f = t - fl
    # Integer part as int64, clamped so the float -> int conversion is always defined.
    fd = np.float64(fl)
    if not (fd == fd):
        fd = 0.0
        f = _F0
    elif fd < -2147483648.0:
        fd = -2147483648.0
        f = _F0
    elif fd > 2147483647.0:
        fd = 2147483647.0
        f = _F0
    k = np.int64(fd)
    a = _hash_unit(np.uint64(k & 0xFFFFFFFF))
    b = _hash_unit(np.uint64((k + 1) & 0xFFFFFFFF))
    w = f * f * (_F3 - _F2 * f)
    v = _mix(a, b, w)
    if v < _F0:
        v = _F0
    if v > _F1:
        v = _F1
    return v


@njit(cache=True, parallel=True, error_model="numpy")
def _pnoise_rows(P, rep, out):
    """out[i] = pnoise(P[i], rep[i] or rep[0]); does nothing on shapes it does not understand."""
    n = min(P.shape[0], out.shape[0])
    if P.shape[1] < 3 or rep.shape[1] < 3 or rep.shape[0] == 0:
        return
    per_row = rep.shape[0] != 1
    if per_row and rep.shape[0] < n:
        return
    if per_row:
        for i in prange(n):
            out[i] = pnoise3(P[i, 0], P[i, 1], P[i, 2], rep[i, 0], rep[i, 1], rep[i, 2])
    else:
        rx = rep[0, 0]
        ry = rep[0, 1]
        rz = rep[0, 2]
        for i in prange(n):
            out[i] = pnoise3(P[i, 0], P[i, 1], P[i, 2], rx, ry, rz)


def pnoise_array(P, rep) -> np.ndarray:
    """pnoise for many points: P (N, 3), rep (3,) shared or (N, 3) per point -> float32 (N,).

    Inputs are converted to float32 first (as `pnoise` does); the values are bit-identical
    to calling `pnoise3` on each row.
    """
    P = np.asarray(P)
    rep = np.asarray(rep)
    for name, a in (("P", P), ("rep", rep)):
        if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
            raise TypeError(f"pnoise_array: {name} must be real numbers, got dtype {a.dtype}")
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValueError(f"pnoise_array: P must have shape (N, 3), got {P.shape}")
    if rep.shape == (3,):
        rep = rep.reshape(1, 3)
    elif rep.shape != P.shape:
        raise ValueError(f"pnoise_array: rep must have shape (3,) or {P.shape}, got {rep.shape}")
    P32 = np.ascontiguousarray(P, dtype=np.float32)
    rep32 = np.ascontiguousarray(rep, dtype=np.float32)
    out = np.zeros(P32.shape[0], dtype=np.float32)
    _pnoise_rows(P32, rep32, out)
    return out
