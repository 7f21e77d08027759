"""Texture sampling against numpy references: nearest, bilinear, wrap modes, mip selection."""
from __future__ import annotations

import numpy as np
import pytest

from numba import njit

from softgfx.texture import (INFO_HEADER, INFO_LEVEL_STRIDE, Texture, _inner_footprint, _sample_lod_any, mip_lods,
                             sample, sample_lod, sampler_params, texel_fetch)


def ramp(w=8, h=4):
    y, x = np.mgrid[0:h, 0:w]
    return np.stack([x / w, y / h, (x + y) % 2, np.ones_like(x, float)], -1).astype(np.float32)


def test_nearest_picks_the_texel_under_the_coordinate():
    img = ramp()
    t = Texture(img, filter="nearest")
    for u, v in ((0.01, 0.01), (0.5, 0.5), (0.99, 0.74), (0.124, 0.26)):
        got = sample(t.texels, t.info, u, v, 0, 0, 0, 0)
        np.testing.assert_array_equal(got, img[int(v * 4), int(u * 8)])


def test_bilinear_blends_the_four_neighbours_with_gl_texel_centres():
    img = ramp()
    t = Texture(img, filter="bilinear", wrap="clamp_to_edge")
    u, v = (2 + 0.5 + 0.25) / 8, (1 + 0.5 + 0.75) / 4  # a quarter and three quarters past texel centres
    want = (img[1, 2] * 0.75 * 0.25 + img[1, 3] * 0.25 * 0.25 + img[2, 2] * 0.75 * 0.75 + img[2, 3] * 0.25 * 0.75)
    np.testing.assert_allclose(sample(t.texels, t.info, u, v, 0, 0, 0, 0), want, atol=1e-6)
    # At a texel centre: exactly that texel.
    np.testing.assert_array_equal(sample(t.texels, t.info, 2.5 / 8, 1.5 / 4, 0, 0, 0, 0), img[1, 2])


@pytest.mark.parametrize("wrap", ["repeat", "clamp_to_edge", "clamp_to_border"])
def test_wrap_modes(wrap):
    img = ramp()
    t = Texture(img, filter="nearest", wrap=wrap, border=(0.1, 0.2, 0.3, 0.4))
    got = np.array(sample(t.texels, t.info, -0.01, 0.3, 0, 0, 0, 0))
    want = {"repeat": img[1, 7], "clamp_to_edge": img[1, 0], "clamp_to_border": np.float32([0.1, 0.2, 0.3, 0.4])}
    np.testing.assert_array_equal(got, want[wrap])
    got = np.array(sample(t.texels, t.info, 0.3, 2.2, 0, 0, 0, 0))
    want = {"repeat": img[0, 2], "clamp_to_edge": img[3, 2], "clamp_to_border": np.float32([0.1, 0.2, 0.3, 0.4])}
    np.testing.assert_array_equal(got, want[wrap])


@pytest.mark.parametrize("size", [(8, 4), (6, 3)])
def test_repeat_wraps_every_period_alike_for_power_of_two_and_other_sizes(size):
    """Texel fetches far outside [0, 1) in both directions read the texel that the Python modulo
    of the index names (power-of-two sizes wrap by a mask, others by a division: the same texels)."""
    w, h = size
    img = np.random.default_rng(3).random((h, w, 4), dtype=np.float32)
    t = Texture(img, filter="bilinear", wrap="repeat")
    for ix in range(-3 * w - 1, 3 * w + 2, 5):
        for iy in range(-2 * h - 1, 2 * h + 2, 3):
            np.testing.assert_array_equal(texel_fetch(t.texels, t.info, 0, ix, iy), img[iy % h, ix % w])
    for u, v in ((-2.3, 0.4), (5.05, -7.9), (0.999, 1.001)):
        x, y = u * w - 0.5, v * h - 0.5
        x0, y0 = int(np.floor(x)), int(np.floor(y))
        ax, ay = np.float32(x - x0), np.float32(y - y0)
        taps = [img[(y0 + dy) % h, (x0 + dx) % w] for dy in (0, 1) for dx in (0, 1)]
        want = (taps[0] * (1 - ax) * (1 - ay) + taps[1] * ax * (1 - ay) + taps[2] * (1 - ax) * ay + taps[3] * ax * ay)
        np.testing.assert_allclose(sample(t.texels, t.info, u, v, 0, 0, 0, 0), want, atol=1e-5)


def test_mip_chain_is_a_box_filter_and_trilinear_selects_by_footprint():
    rng = np.random.default_rng(0)
    img = rng.random((16, 16, 3)).astype(np.float32)
    t = Texture(img, filter="trilinear")
    assert t.levels == 5
    lvl1 = img.reshape(8, 2, 8, 2, 3).astype(np.float64).mean(axis=(1, 3))
    np.testing.assert_allclose(texel_fetch(t.texels, t.info, 1, 3, 5)[:3], lvl1[5, 3], atol=1e-6)
    # A footprint of 4 texels per pixel -> lambda = 2: exactly level 2 (sampled at a texel centre).
    lvl2 = img.reshape(4, 4, 4, 4, 3).astype(np.float64).mean(axis=(1, 3))
    u, v = 1.5 / 4, 2.5 / 4
    np.testing.assert_allclose(sample(t.texels, t.info, u, v, 4 / 16, 0, 0, 4 / 16)[:3], lvl2[2, 1], atol=1e-6)
    # lambda = 1.5: the mean of levels 1 and 2 at that point.
    s = 2 ** 1.5 / 16
    a = np.array(sample(t.texels, t.info, u, v, s, 0, 0, 0))
    l1 = np.array(sample(t.texels, t.info, u, v, 2 / 16, 0, 0, 0))
    l2 = np.array(sample(t.texels, t.info, u, v, 4 / 16, 0, 0, 0))
    np.testing.assert_allclose(a, 0.5 * (l1 + l2), atol=1e-6)
    # Magnification: bilinear on level 0; huge minification: the 1x1 level (the mean).
    np.testing.assert_allclose(sample(t.texels, t.info, 0.5, 0.5, 1e3, 0, 0, 0)[:3], img.mean(axis=(0, 1)), atol=1e-5)


def test_bad_coordinates_are_defined():
    t = Texture(ramp(), filter="trilinear")
    for u, v, d in ((np.nan, 0.5, 0.0), (np.inf, -np.inf, 0.1), (1e30, 1e-30, np.nan), (0.5, 0.5, np.inf)):
        assert np.all(np.isfinite(sample(t.texels, t.info, u, v, d, d, d, d)))


def test_single_channel_and_uint8_textures():
    t = Texture(np.array([[0, 255]], np.uint8), filter="nearest")
    np.testing.assert_array_equal(sample(t.texels, t.info, 0.75, 0.5, 0, 0, 0, 0), (1, 0, 0, 1))


def test_uint8_storage_rounds_to_255ths_and_samples_alike():
    rng = np.random.default_rng(3)
    img = rng.random((16, 16, 3)).astype(np.float32)
    f = Texture(img, filter="trilinear")
    q = Texture(img, filter="trilinear", storage="uint8")
    assert q.texels.dtype == np.uint8 and q.texels.size == f.texels.size
    np.testing.assert_array_equal(q.texels, np.floor(np.clip(f.texels, 0, 1) * 255 + 0.5).astype(np.uint8))
    for u, v, d in ((0.3, 0.7, 0.0), (0.51, 0.12, 0.2), (0.9, 0.9, 0.05)):
        a = np.array(sample(f.texels, f.info, u, v, d, 0, 0, d))
        b = np.array(sample(q.texels, q.info, u, v, d, 0, 0, d))
        np.testing.assert_allclose(a, b, atol=0.5 / 255 + 1e-6)
    with pytest.raises(ValueError, match="storage"):
        Texture(img, storage="float16")


@njit(cache=False, error_model="numpy")
def _samples_one_by_one(texels, info, uv, deriv):
    out = np.empty((uv.shape[0], 4), np.float32)
    for i in range(uv.shape[0]):
        out[i] = sample(texels, info, uv[i, 0], uv[i, 1], deriv[i, 0], deriv[i, 1], deriv[i, 2], deriv[i, 3])
    return out


@njit(cache=False, error_model="numpy")
def _samples_of_a_run(texels, infos, k, uv, deriv):
    levels, blends = mip_lods(deriv, infos)
    params = sampler_params(infos[k])
    out = np.empty((uv.shape[0], 4), np.float32)
    for i in range(uv.shape[0]):
        out[i] = sample_lod(texels, infos[k], params, uv[i, 0], uv[i, 1], levels[k, i], blends[k, i])
    return out


def test_a_runs_mip_levels_give_each_sample_the_bits_it_gets_alone():
    """The generated kernels pick a run's mip levels in one vectorised loop per texture (mip_lods)
    and sample at them (sample_lod): the same bits as `sample` with each fragment's derivatives,
    for footprints from magnified to beyond the last level, NaN, Inf and zero ones included."""
    rng = np.random.default_rng(9)
    n = 5000
    uv = rng.uniform(-1.5, 2.5, (n, 2)).astype(np.float32)
    deriv = (rng.standard_normal((n, 4)) * np.exp2(rng.uniform(-12.0, 2.0, (n, 1)))).astype(np.float32)
    deriv[:8] = [[0, 0, 0, 0], [np.nan, 0, 0, 0], [np.inf, 0, 0, 0], [0, 0, 0, -np.inf],
                 [1e30, 1e30, 1e30, 1e30], [1 / 64, 0, 0, 1 / 64], [1 / 32, 0, 0, 0], [0, 1e-30, 0, 0]]
    textures = [Texture(rng.random((64, 32, 3)).astype(np.float32), filter="trilinear"),
                Texture(rng.random((16, 16, 4)).astype(np.float32), filter="trilinear", wrap="clamp_to_edge"),
                Texture(rng.random((8, 8)).astype(np.float32), filter="bilinear"),
                Texture((rng.random((32, 32, 4)) * 255).astype(np.uint8), filter="trilinear", storage="uint8")]
    infos = tuple(t.info for t in textures)
    for k, tex in enumerate(textures):
        alone = _samples_one_by_one(tex.texels, tex.info, uv, deriv)
        run = _samples_of_a_run(tex.texels, infos, k, uv, deriv)
        assert np.array_equal(alone.view(np.uint32), run.view(np.uint32)), tex
    # a level outside the chain reads its nearest end, unblended
    tex = textures[0]
    top = tex.levels - 1
    end = _samples_of_level(tex.texels, tex.info, np.int32(top), np.float32(0.0))
    assert np.array_equal(_samples_of_level(tex.texels, tex.info, np.int32(99), np.float32(0.5)), end)
    assert np.array_equal(_samples_of_level(tex.texels, tex.info, np.int32(top), np.float32(np.nan)), end)
    assert np.array_equal(_samples_of_level(tex.texels, tex.info, np.int32(-7), np.float32(0.0)),
                          _samples_of_level(tex.texels, tex.info, np.int32(0), np.float32(0.0)))


@njit(cache=False, error_model="numpy")
def _samples_of_level(texels, info, level, blend):
    out = np.empty((3, 4), np.float32)
    for i in range(3):
        out[i] = sample_lod(texels, info, sampler_params(info), np.float32(0.3 * i), np.float32(0.7), level, blend)
    return out


@njit(cache=False, error_model="numpy")
def _both_paths(texels, info, uv, levels, blends):
    """sample_lod (the vector path where it applies) and _sample_lod_any (texel by texel) at each uv."""
    params = sampler_params(info)
    fast = np.empty((uv.shape[0], 4), np.float32)
    slow = np.empty((uv.shape[0], 4), np.float32)
    for i in range(uv.shape[0]):
        fast[i] = sample_lod(texels, info, params, uv[i, 0], uv[i, 1], levels[i], blends[i])
        slow[i] = _sample_lod_any(texels, info, params, uv[i, 0], uv[i, 1], levels[i], blends[i])
    return fast, slow


def _texture_cases(rng):
    for channels in (1, 2, 3, 4):
        for storage in ("float32", "uint8"):
            for (w, h), wrap in (((16, 8), "repeat"), ((12, 5), "repeat"), ((16, 16), "clamp_to_edge"),
                                 ((8, 4), "clamp_to_border")):
                data = rng.random((h, w, channels)).astype(np.float32)
                for filt in ("nearest", "bilinear", "trilinear"):
                    yield Texture(data, filter=filt, wrap=wrap, storage=storage, border=(0.2, 0.4, 0.6, 0.8))


def test_the_vector_path_gives_the_texel_by_texel_bits():
    """sample_lod reads footprints inside their levels four channels at a time (from the levels'
    integer table): the same bits as the texel-by-texel path for every channel count, storage,
    wrap mode and filter, over coordinates inside, across and far outside the texture, NaN and
    Inf among them, and levels and blends in and out of range."""
    rng = np.random.default_rng(17)
    n = 4000
    uv = rng.uniform(-2.5, 3.5, (n, 2)).astype(np.float32)
    uv[:6] = [[np.nan, 0.5], [0.5, np.inf], [1e31, 0.2], [0.0, 0.0], [1.0, 1.0], [-0.0, 0.999]]
    levels = rng.integers(-2, 7, n).astype(np.int32)
    blends = rng.random(n).astype(np.float32)
    blends[rng.random(n) < 0.3] = 0.0
    blends[:3] = np.nan
    for tex in _texture_cases(rng):
        fast, slow = _both_paths(tex.texels, tex.info, uv, levels, blends)
        assert np.array_equal(fast.view(np.uint32), slow.view(np.uint32)), tex


def test_the_vector_path_is_taken_inside_a_level_and_never_reads_past_the_arrays():
    """A footprint inside a level is the vector path's (`_inner_footprint` says inside, with the
    repeat mask applied far outside [0, 1)); an info cut short of its level table, or texels cut
    short of what the table says, fall back to the texel-by-texel path, which then gives the
    bits: the vector loads are checked against the arrays' sizes, not against what the info says."""
    rng = np.random.default_rng(5)
    tex = Texture(rng.random((16, 16, 3)).astype(np.float32), filter="trilinear")
    table = tex.info.view(np.int64)
    first = INFO_HEADER + INFO_LEVEL_STRIDE * tex.levels
    for u, v in ((0.5, 0.5), (7.51, -3.26)):
        inside, q, row, ax, ay = _inner_footprint(table, first, 3, np.float32(u), np.float32(v))
        assert inside and row == 16 * 3 and 0 <= q < 16 * 16 * 3
    uv = rng.uniform(-1.0, 2.0, (500, 2)).astype(np.float32)
    levels = rng.integers(0, 5, 500).astype(np.int32)
    blends = rng.random(500).astype(np.float32)
    short_info = tex.info[:first].copy()     # no level table
    want = _both_paths(tex.texels, tex.info, uv, levels, blends)[1]
    fast, slow = _both_paths(tex.texels, short_info, uv, levels, blends)
    assert np.array_equal(fast.view(np.uint32), want.view(np.uint32))
    # the same table over fewer texels: only footprints inside what is there use vectors
    cut = tex.texels[:16 * 16 * 3].copy()    # level 0 alone
    fast, slow = _both_paths(cut, tex.info, uv, np.zeros(500, np.int32), np.zeros(500, np.float32))
    assert np.array_equal(fast.view(np.uint32), slow.view(np.uint32))
