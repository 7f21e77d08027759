"""softgfx's own log2, exp2 and pow (softgfx.shading) and the mip level built on them
(softgfx.texture.mip_level): their accuracy against float64 numpy, their special values, and that
the shaders' samplers and lighting call no C-library transcendental (whose last bits differ
between C libraries and machines) and no C-library floor (a call keeps a loop scalar), and GLSL's
fract at any magnitude."""
from __future__ import annotations

import re

import numpy as np
from numba import njit

from softgfx.pcf import pcf3x3
from softgfx.shading import exp2, fract, log2, powf
from softgfx.texture import mip_level, sample


@njit(cache=False, error_model="numpy", inline="always")
def _log2(x):
    return log2(x)


@njit(cache=False, error_model="numpy", inline="always")
def _exp2(x):
    return exp2(x)


@njit(cache=False, error_model="numpy")
def _each(f, x):
    out = np.empty(x.shape[0], np.float32)
    for i in range(x.shape[0]):
        out[i] = f(x[i])
    return out


def _log2_all(x):
    return _each(_log2, x)


def _exp2_all(y):
    return _each(_exp2, y)


@njit(cache=False, error_model="numpy")
def _pow_all(x, e):
    out = np.empty(x.shape[0], np.float32)
    for i in range(x.shape[0]):
        out[i] = powf(x[i], e)
    return out


@njit(cache=False, error_model="numpy")
def _mip_all(rho2, top):
    levels = np.empty(rho2.shape[0], np.int32)
    blends = np.empty(rho2.shape[0], np.float32)
    for i in range(rho2.shape[0]):
        levels[i], blends[i] = mip_level(rho2[i], np.int32(top))
    return levels, blends


def test_log2_is_within_two_tenths_of_a_millionth_of_float64():
    rng = np.random.default_rng(1)
    x = np.exp(rng.uniform(-87.0, 88.0, 200_000)).astype(np.float32)
    got = _log2_all(x).astype(np.float64)
    ref = np.log2(x.astype(np.float64))
    assert np.all(np.abs(got - ref) <= 2e-7 * np.maximum(np.abs(ref), 1.0))
    # near 1, where the result is small, the error is relative to the result
    near = (np.float32(1.0) + np.arange(1, 2000, dtype=np.float32) * np.float32(2.0 ** -23))
    got, ref = _log2_all(near).astype(np.float64), np.log2(near.astype(np.float64))
    assert np.all(np.abs(got - ref) <= 2e-7 * np.abs(ref))


def test_log2_special_values():
    powers = np.float32(2.0) ** np.arange(-149, 128, dtype=np.float32)
    assert np.array_equal(_log2_all(powers), np.arange(-149, 128, dtype=np.float32))   # subnormals too
    sub = np.float32([1e-45, 3e-42, 1e-39])
    assert np.allclose(_log2_all(sub), np.log2(sub.astype(np.float64)), rtol=0, atol=1e-5)
    special = _log2_all(np.float32([0.0, -0.0, -1.0, np.nan, np.inf, -np.inf]))
    assert special[0] == -np.inf and special[1] == -np.inf
    assert np.isnan(special[2]) and np.isnan(special[3]) and np.isnan(special[5])
    assert special[4] == np.inf


def test_exp2_is_within_a_millionth_of_float64_and_exact_at_integers():
    rng = np.random.default_rng(2)
    y = rng.uniform(-126.0, 128.0, 200_000).astype(np.float32)
    got = _exp2_all(y).astype(np.float64)
    ref = np.exp2(y.astype(np.float64))
    finite = ref < np.finfo(np.float32).max
    assert np.all(np.abs(got[finite] - ref[finite]) <= 2e-7 * ref[finite])
    k = np.arange(-126, 128, dtype=np.float32)
    assert np.array_equal(_exp2_all(k), np.float32(2.0) ** k)
    special = _exp2_all(np.float32([128.0, 1e30, np.inf, -126.5, -1e30, -np.inf, np.nan]))
    assert list(special[:3]) == [np.inf] * 3 and list(special[3:6]) == [0.0] * 3 and np.isnan(special[6])


def test_pow_matches_float64_as_closely_as_float32_exp_of_log_can():
    rng = np.random.default_rng(3)
    x = rng.uniform(0.5, 1.0, 100_000).astype(np.float32)
    for e in (np.float32(300.0), np.float32(22.0), np.float32(2.5)):
        got = _pow_all(x, e).astype(np.float64)
        ref = x.astype(np.float64) ** np.float64(e)
        big = ref > 1e-30
        # log2(x) has a float32 error of about 1.2e-7 of itself, multiplied by e; the result's
        # relative error is ln 2 times that error of its exponent
        exponent_error = 2.4e-7 * float(e) * np.abs(np.log2(x[big].astype(np.float64)))
        assert np.all(np.abs(got[big] - ref[big]) <= (0.7 * exponent_error + 2e-7) * ref[big])
    assert list(_pow_all(np.float32([0.0, -1.0, np.nan]), np.float32(2.0))) == [0.0, 0.0, 0.0]


def test_mip_level_is_the_floor_of_lambda_exactly_and_blends_by_its_fraction():
    top = 11
    # rho2 = 4^k is lambda = k exactly; the float just below it is still level k - 1
    k = np.arange(1, top, dtype=np.float32)
    at = np.float32(4.0) ** k
    below = np.nextafter(at, np.float32(0.0))
    levels, blends = _mip_all(at, top)
    assert list(levels) == list(range(1, top)) and not blends.any()
    levels, blends = _mip_all(below, top)
    assert list(levels) == list(range(0, top - 1)) and np.all((blends > 0.999) & (blends < 1.0))
    rng = np.random.default_rng(4)
    rho2 = np.exp(rng.uniform(1e-6, 15.0, 100_000)).astype(np.float32)
    levels, blends = _mip_all(rho2, top)
    lam = 0.5 * np.log2(rho2.astype(np.float64))
    inside = lam < top
    assert np.array_equal(levels[inside], np.floor(lam[inside]).astype(np.int64))
    assert np.all(np.abs(levels[inside] + blends[inside].astype(np.float64) - lam[inside]) <= 2e-7)
    assert np.all(levels[~inside] == top) and not blends[~inside].any()
    assert list(zip(*_mip_all(np.float32([np.inf, 3e38]), top))) == [(top, 0.0), (top, 0.0)]
    # magnification and a NaN footprint stay on level 0, unblended
    assert list(zip(*_mip_all(np.float32([0.0, 0.5, 1.0, np.nan, -4.0]), top))) == [(0, 0.0)] * 5
    assert list(zip(*_mip_all(np.float32([64.0, 1e3]), 0))) == [(0, 0.0), (0, 0.0)]


@njit(cache=False, error_model="numpy")
def _shade_like_a_program(texels, info, u, v, d, x, e):
    a = sample(texels, info, u, v, d, d, d, d)
    return a[0] + powf(x, e) + log2(x) + exp2(x)


def test_the_sampler_and_the_lighting_call_no_c_library_transcendental():
    from softgfx.texture import Texture
    tex = Texture(np.random.default_rng(5).random((16, 16, 3)).astype(np.float32), filter="trilinear")
    f32 = np.float32
    _shade_like_a_program(tex.texels, tex.info, f32(0.3), f32(0.6), f32(0.2), f32(0.9), f32(300.0))
    llvm = "\n".join(_shade_like_a_program.inspect_llvm().values())
    calls = set(re.findall(r"@(?:llvm\.)?(log2|log|exp2|exp|pow|powf|logf|log2f|expf|exp2f)(?:\.f32|\.f64)?\(", llvm))
    assert calls == set(), f"C-library or LLVM transcendental calls in the sampler / lighting: {sorted(calls)}"


@njit(cache=False, error_model="numpy")
def _floors_like_a_program(texels, info, nearest_texels, nearest_info, depth, depth_info, u, v, x, e):
    a = sample(texels, info, u, v, F_SMALL, F_SMALL, F_SMALL, F_SMALL)
    b = sample(nearest_texels, nearest_info, u, v, F_SMALL, F_SMALL, F_SMALL, F_SMALL)
    return a[0] + b[0] + powf(x, e) + fract(x) + pcf3x3(depth, depth_info, u, v, x)


F_SMALL = np.float32(0.01)


def test_floors_are_an_instruction_not_a_c_library_call():
    """numba compiles math.floor to a call of libm's floor / floorf, and a call keeps a loop over
    fragments from being vectorised: the samplers, pow, fract and PCF use np.floor (llvm.floor)."""
    from softgfx.texture import Texture
    rng = np.random.default_rng(6)
    tri = Texture(rng.random((16, 16, 3)).astype(np.float32), filter="trilinear")
    near = Texture(rng.random((8, 8, 4)).astype(np.float32), filter="nearest")
    depth = Texture(rng.random((16, 16)).astype(np.float32), filter="nearest", wrap="clamp_to_edge")
    f32 = np.float32
    _floors_like_a_program(tri.texels, tri.info, near.texels, near.info, depth.texels, depth.info,
                           f32(0.3), f32(0.6), f32(0.7), f32(30.0))
    llvm = "\n".join(_floors_like_a_program.inspect_llvm().values())
    calls = set(re.findall(r"call [^@\n]*@(floorf?|ceilf?|truncf?)\(", llvm))
    assert calls == set(), f"C-library rounding calls in the samplers / pow / fract / PCF: {sorted(calls)}"


@njit(cache=False, error_model="numpy")
def _fract_all(x):
    out = np.empty(x.shape[0], np.float32)
    for i in range(x.shape[0]):
        out[i] = fract(x[i])
    return out


def test_fract_is_glsl_fract_at_any_magnitude():
    """fract(x) = x - floor(x): 0 for every float32 of magnitude 2^23 and above (all integers), in
    [0, 1) below, NaN for NaN and the infinities (the old int64 round trip gave garbage at 2^63)."""
    big = np.float32([2.0 ** 23, -2.0 ** 23, 3e19, -3e19, 1e38, -1e38])
    assert not _fract_all(big).any()
    x = np.random.default_rng(7).uniform(-1e6, 1e6, 10_000).astype(np.float32)
    f = _fract_all(x)
    assert np.array_equal(f, x - np.floor(x)) and np.all((f >= 0) & (f < 1))
    assert np.isnan(_fract_all(np.float32([np.nan, np.inf, -np.inf]))).all()
