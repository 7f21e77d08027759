"""game.assets.textures (procedural textures) and game.assets.cache (the .npz disk cache)."""
from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

from game.assets import cache as cache_mod
from game.assets import textures as tx
from game.assets.cache import cache_dir, cache_path, cached


def check_texture(a, shape):
    assert a.shape == shape
    assert a.dtype == np.float32
    assert a.flags.c_contiguous
    assert np.isfinite(a).all()
    assert a.min() >= 0.0 and a.max() <= 1.0


def wrap_ratio(image: np.ndarray, axis: int) -> float:
    """Mean jump across the wrap (last -> first row/column) over the mean jump between neighbours.

    About 1 for a texture that continues across its edges; much larger for one that does not.
    """
    a = np.moveaxis(np.asarray(image, np.float64), axis, 0)
    inner = np.abs(np.diff(a, axis=0)).mean()
    across = np.abs(a[0] - a[-1]).mean()
    return across / inner


@pytest.fixture(scope="module")
def moon():
    return tx.make_moon_ground(seed=3, size=256)


@pytest.fixture(scope="module")
def sheet():
    return tx.make_explosion_sheet(seed=1, frame_size=32)


# --------------------------------------------------------------------------------------------
# Shapes, types, ranges at the default sizes
# --------------------------------------------------------------------------------------------

def test_default_sizes_shapes_dtypes_ranges():
    ground = tx.make_moon_ground()
    assert set(ground) == {"albedo", "height", "normal"}
    check_texture(ground["albedo"], (1024, 1024, 3))
    check_texture(ground["height"], (1024, 1024))
    check_texture(ground["normal"], (1024, 1024, 3))
    rock = tx.make_asteroid_rock()
    assert set(rock) == {"albedo", "normal"}
    check_texture(rock["albedo"], (512, 512, 3))
    check_texture(rock["normal"], (512, 512, 3))
    check_texture(tx.make_sky(), (1024, 2048, 3))
    check_texture(tx.make_explosion_sheet(), (1024, 1024, 4))
    check_texture(tx.make_crosshair(), (128, 128, 4))
    check_texture(tx.make_vignette(1036, 583), (583, 1036, 4))


def test_normal_maps_are_unit_tangent_space_normals(moon):
    for normal in (moon["normal"], tx.make_asteroid_rock(seed=2, size=64)["normal"]):
        n = normal.astype(np.float64) * 2.0 - 1.0
        np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-5)
        assert n[..., 2].min() > 0.0  # all face out of the surface
        assert n[..., 0].std() > 0.02 and n[..., 1].std() > 0.02  # and there is relief


def test_moon_normal_map_follows_its_height(moon):
    # A height rising toward +u tilts the normal toward -u (red < 0.5), as softgfx.normalmap says.
    h = moon["height"].astype(np.float64)
    du = np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)
    dv = np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)
    nx = moon["normal"][..., 0] - 0.5
    ny = moon["normal"][..., 1] - 0.5
    assert np.corrcoef(du.ravel(), nx.ravel())[0, 1] < -0.9
    assert np.corrcoef(dv.ravel(), ny.ravel())[0, 1] < -0.9


def test_moon_is_grey_and_cratered(moon):
    albedo = moon["albedo"]
    assert np.abs(albedo[..., 0] - albedo[..., 2]).max() < 0.05  # grey, barely tinted
    assert 0.2 < albedo.mean() < 0.7
    h = moon["height"]
    assert h.min() == 0.0 and h.max() == 1.0
    # Craters: bowls are local minima well below their surroundings, many of them.
    from_below = h < 0.5 * np.median(h)
    assert 0.005 < from_below.mean() < 0.4


def test_sky_is_mostly_dark_with_stars_and_a_faint_nebula():
    sky = tx.make_sky(seed=5, size=(512, 256))
    check_texture(sky, (256, 512, 3))
    lum = sky @ np.float32([0.2126, 0.7152, 0.0722])
    assert np.median(lum) < 0.03
    assert (lum > 0.5).sum() >= 4  # bright stars
    assert 50 < (lum > 0.08).sum() < 0.05 * lum.size  # many small ones, but sparse
    dark = lum < 0.05
    r, g, b = (sky[..., c][dark].mean() for c in range(3))
    assert b > g and r > g  # the glow between stars is purple / blue


def test_crosshair_is_a_cyan_ring_with_ticks():
    c = tx.make_crosshair(size=128)
    alpha = c[..., 3]
    assert alpha[0, 0] == 0 and alpha[-1, -1] == 0 and alpha[0, -1] == 0
    assert 0.02 < (alpha > 0.5).mean() < 0.3  # transparent almost everywhere
    opaque = c[alpha > 0.5][:, :3]
    assert (opaque[:, 1] > 0.9).all() and (opaque[:, 2] > 0.9).all() and (opaque[:, 0] < 0.5).all()
    np.testing.assert_array_equal(alpha, alpha[::-1])  # symmetric both ways
    np.testing.assert_array_equal(alpha, alpha[:, ::-1])
    np.testing.assert_array_equal(alpha, alpha.T)
    # The ring crosses the diagonal at ~0.55 of the half size.
    k = int(64 + 0.55 * 64 / np.sqrt(2))
    assert alpha[k - 1:k + 2, k - 1:k + 2].max() > 0.9
    assert alpha[64 + 20, 64 + 20] == 0  # inside the ring, off the axes: clear


@pytest.mark.parametrize("width, height", [(1036, 583), (64, 64), (33, 17)])
def test_vignette_clear_at_centre_red_at_corners(width, height):
    v = tx.make_vignette(width, height)
    check_texture(v, (height, width, 4))
    alpha = v[..., 3]
    assert alpha[height // 2, width // 2] == 0.0
    for corner in (alpha[0, 0], alpha[0, -1], alpha[-1, 0], alpha[-1, -1]):
        assert 0.8 < corner <= 0.9
    row = alpha[height // 2, width // 2:]
    assert (np.diff(row) >= 0).all()  # rising toward the edge
    np.testing.assert_array_equal(v[..., 0], 1.0)
    assert v[..., 1].max() < 0.1 and v[..., 2].max() < 0.1


# --------------------------------------------------------------------------------------------
# Determinism
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("make", [
    lambda seed: tx.make_moon_ground(seed, size=64),
    lambda seed: tx.make_asteroid_rock(seed, size=64),
    lambda seed: {"sky": tx.make_sky(seed, size=(128, 64))},
    lambda seed: {"sheet": tx.make_explosion_sheet(seed, frame_size=16)},
])
def test_same_seed_same_bytes_other_seed_different(make):
    a, b, c = make(7), make(7), make(8)
    for key in a:
        assert a[key].tobytes() == b[key].tobytes()
        assert not np.array_equal(a[key], c[key])


def test_smaller_size_is_the_same_surface():
    # Features are placed in texture fractions, so a 2x downsample looks like the small texture.
    big = tx.make_moon_ground(seed=1, size=256)["height"]
    small = tx.make_moon_ground(seed=1, size=128)["height"]
    down = big.reshape(128, 2, 128, 2).mean(axis=(1, 3))
    assert np.corrcoef(down.ravel(), small.ravel())[0, 1] > 0.9


# --------------------------------------------------------------------------------------------
# Tileability
# --------------------------------------------------------------------------------------------

def test_moon_ground_tiles_seamlessly(moon):
    for name in ("height", "albedo", "normal"):
        for axis in (0, 1):
            assert wrap_ratio(moon[name], axis) < 1.6, (name, axis, wrap_ratio(moon[name], axis))


def test_wrap_ratio_detects_a_seam(moon):
    # The check above can fail: half of the texture does not wrap onto itself.
    half = moon["height"][:, :128]
    assert wrap_ratio(half, 1) > 3.0


def test_asteroid_rock_tiles_seamlessly():
    rock = tx.make_asteroid_rock(seed=4, size=128)
    for name in ("albedo", "normal"):
        for axis in (0, 1):
            assert wrap_ratio(rock[name], axis) < 1.6, (name, axis)


# --------------------------------------------------------------------------------------------
# Explosion sheet
# --------------------------------------------------------------------------------------------

def frame(sheet: np.ndarray, k: int) -> np.ndarray:
    """Frame k cut out with explosion_frame_uv (in storage order, row 0 = v0)."""
    h, w = sheet.shape[:2]
    u0, v0, u1, v1 = tx.explosion_frame_uv(k)
    return sheet[round(v0 * h):round(v1 * h), round(u0 * w):round(u1 * w)]


def test_explosion_frame_uv_layout():
    assert tx.explosion_frame_uv(0) == (0.0, 0.875, 0.125, 1.0)  # top-left as a viewer sees it
    assert tx.explosion_frame_uv(7) == (0.875, 0.875, 1.0, 1.0)
    assert tx.explosion_frame_uv(8) == (0.0, 0.75, 0.125, 0.875)
    assert tx.explosion_frame_uv(63) == (0.875, 0.0, 1.0, 0.125)
    for bad in (-1, 64):
        with pytest.raises(ValueError):
            tx.explosion_frame_uv(bad)
    with pytest.raises(TypeError):
        tx.explosion_frame_uv(1.0)


def test_explosion_uv_matches_the_viewer_layout(sheet):
    view = sheet[::-1]  # as an image viewer shows it: row 0 at the top
    fs = 32
    for k in (0, 9, 30, 63):
        row, col = k // 8, k % 8
        cell = view[row * fs:(row + 1) * fs, col * fs:(col + 1) * fs]
        np.testing.assert_array_equal(frame(sheet, k), cell[::-1])


def test_explosion_expands_cools_and_fades(sheet):
    alpha = np.array([frame(sheet, k)[..., 3].sum() for k in range(64)])
    assert frame(sheet, 0)[..., 3].max() > 0.95
    assert frame(sheet, 63)[..., 3].max() < 1e-3  # gone at the last frame
    assert (np.diff(alpha[32:]) <= 1e-3).all()  # fading over the second half
    # Expanding: the covered area grows over the first frames.
    covered = [(frame(sheet, k)[..., 3] > 0.3).sum() for k in (0, 8, 16, 24)]
    assert covered == sorted(covered) and covered[-1] > 1.5 * covered[0]

    def mean_colour(k):
        f = frame(sheet, k)
        w = f[..., 3:4]
        return (f[..., :3] * w).sum(axis=(0, 1)) / w.sum()

    hot, warm, cold = mean_colour(1), mean_colour(20), mean_colour(45)
    assert hot.min() > 0.7  # white-yellow
    assert warm[0] > 0.4 and warm[1] < 0.6 * warm[0] and warm[2] < 0.3 * warm[0]  # orange-red
    assert cold.max() < 0.35  # dark smoke
    # Every frame keeps a transparent border, so filtering never bleeds across frames.
    for k in range(64):
        f = frame(sheet, k)[..., 3]
        assert f[0].max() == 0 and f[-1].max() == 0 and f[:, 0].max() == 0 and f[:, -1].max() == 0


def test_explosion_fewer_frames_leave_cells_empty():
    s = tx.make_explosion_sheet(seed=0, frame_size=16, frames=10)
    assert frame(s, 0)[..., 3].max() > 0.9
    assert frame(s, 9)[..., 3].max() < 1e-3  # the last frame drawn has faded out
    assert all(frame(s, k)[..., 3].max() == 0 for k in range(10, 64))


@pytest.mark.parametrize("call, error", [
    (lambda: tx.make_moon_ground(size=4), ValueError),
    (lambda: tx.make_moon_ground(size=64.0), TypeError),
    (lambda: tx.make_sky(size=512), TypeError),
    (lambda: tx.make_explosion_sheet(frames=65), ValueError),
    (lambda: tx.make_vignette(0, 10), ValueError),
])
def test_bad_arguments(call, error):
    with pytest.raises(error):
        call()


# --------------------------------------------------------------------------------------------
# Cache
# --------------------------------------------------------------------------------------------

@pytest.fixture
def cache_in_tmp(tmp_path, monkeypatch):
    directory = tmp_path / "cache"
    monkeypatch.setenv("SPACEFLIGHT_CACHE_DIR", str(directory))
    monkeypatch.setattr(cache_mod, "_warned_dirs", set())
    return directory


class Builder:
    """Counts its calls and returns a nested dict of arrays that depends on the seed."""

    def __init__(self):
        self.calls = []

    def __call__(self, seed):
        self.calls.append(seed)
        rng = np.random.default_rng(seed)
        return {"albedo": rng.random((4, 5, 3), dtype=np.float32),
                "maps": {"height": np.arange(6, dtype=np.int16).reshape(2, 3) + seed,
                         "deep": {"flag": np.array([True, False])}}}


def assert_same_arrays(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape
        np.testing.assert_array_equal(a[k], b[k])


def test_cache_dir_sources(tmp_path, monkeypatch):
    monkeypatch.delenv("SPACEFLIGHT_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "spaceflight"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/is/ignored")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "spaceflight"
    monkeypatch.setenv("SPACEFLIGHT_CACHE_DIR", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"


def test_miss_builds_and_stores_then_hit_skips_the_builder(cache_in_tmp):
    build = Builder()
    first = cached("moon", 1, 42, build)
    assert build.calls == [42]
    assert set(first) == {"albedo", "maps/height", "maps/deep/flag"}
    assert cache_path("moon", 1, 42).is_file()
    assert cache_path("moon", 1, 42).parent == cache_in_tmp
    second = cached("moon", 1, 42, build)
    assert build.calls == [42]  # not called again
    assert_same_arrays(first, second)
    assert_same_arrays(second, {k: v for k, v in
                                [("albedo", build(42)["albedo"]),
                                 ("maps/height", np.arange(6, dtype=np.int16).reshape(2, 3) + 42),
                                 ("maps/deep/flag", np.array([True, False]))]})
    leftovers = [p for p in os.listdir(cache_in_tmp) if not p.endswith(".npz")]
    assert leftovers == []  # the temporary file was renamed into place


def test_version_seed_and_name_are_part_of_the_key(cache_in_tmp):
    build = Builder()
    cached("moon", 1, 0, build)
    cached("moon", 2, 0, build)  # version change: rebuilt
    cached("moon", 2, 1, build)  # seed change: rebuilt
    cached("rock", 2, 1, build)  # other asset
    assert build.calls == [0, 0, 1, 1]
    cached("moon", 1, 0, build)
    cached("rock", 2, 1, build)
    cached("moon", "2", 1, build)  # versions compare as text: "2" is version 2
    assert build.calls == [0, 0, 1, 1]


@pytest.mark.parametrize("damage", [
    lambda p: p.write_bytes(b"definitely not a zip file"),
    lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]),  # truncated
    lambda p: p.write_bytes(b""),
])
def test_corrupt_file_is_rebuilt(cache_in_tmp, damage):
    build = Builder()
    good = cached("sky", 3, 5, build)
    damage(cache_path("sky", 3, 5))
    again = cached("sky", 3, 5, build)
    assert build.calls == [5, 5]
    assert_same_arrays(good, again)
    cached("sky", 3, 5, build)  # and the rebuilt file is good again
    assert build.calls == [5, 5]


def test_file_written_for_another_key_is_rebuilt(cache_in_tmp):
    build = Builder()
    cached("a", 1, 1, build)
    cache_path("a", 1, 1).replace(cache_path("b", 1, 1))  # e.g. a hash collision or a rename
    cached("b", 1, 1, build)
    assert build.calls == [1, 1]


def test_unwritable_directory_skips_caching_with_one_warning(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("in the way")
    monkeypatch.setenv("SPACEFLIGHT_CACHE_DIR", str(blocker / "cache"))  # cannot be created
    monkeypatch.setattr(cache_mod, "_warned_dirs", set())
    build = Builder()
    with pytest.warns(RuntimeWarning, match="asset cache disabled"):
        first = cached("moon", 1, 0, build)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no second warning
        second = cached("moon", 1, 0, build)
    assert build.calls == [0, 0]  # nothing cached, so built each time; never an exception
    assert_same_arrays(first, second)


def test_bad_builder_results_and_keys(cache_in_tmp):
    with pytest.raises(TypeError):
        cached("x", 1, 0, lambda seed: np.zeros(3))
    with pytest.raises(ValueError):
        cached("x", 1, 0, lambda seed: {"a/b": np.zeros(3)})
    with pytest.raises(TypeError):
        cached("x", 1, 0, lambda seed: {"a": np.array([object()])})
    with pytest.raises(TypeError):
        cached("", 1, 0, Builder())
    with pytest.raises(TypeError):
        cached("x", 1.5, 0, Builder())


def test_caching_real_textures(cache_in_tmp):
    first = cached("moon_ground", 1, 0, lambda seed: tx.make_moon_ground(seed, size=64))
    second = cached("moon_ground", 1, 0, lambda seed: pytest.fail("should come from the cache"))
    assert_same_arrays(first, second)
    assert second["albedo"].dtype == np.float32 and second["height"].shape == (64, 64)
