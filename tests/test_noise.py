"""Tests for softgfx.noise against independent plain-numpy references.

The reference below re-implements webgl-noise's periodic classic Perlin noise (classicnoise3D.glsl,
``pnoise``) as 4-wide numpy array code, the way the GLSL is written, for a chosen float dtype.
numpy float32 array arithmetic is IEEE float32, so the float32 reference stands in for the GLSL as
a GPU evaluates it; the float64 run shows why that matters (gradient-selection ties).
"""
from __future__ import annotations

import pathlib
import sys

import numba
import numpy as np
import pytest

try:
    from softgfx import noise
except ModuleNotFoundError:  # run from a checkout without installing the package
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    from softgfx import noise

F32 = np.float32
RNG_SEED = 20240611


# --- independent numpy reference ------------------------------------------------------------------


def ref_pnoise(P, rep, dt=np.float32):
    """webgl-noise pnoise(P, rep) for rows of P (N, 3) and rep (N, 3) or (3,), evaluated in dt."""
    c = dt  # every constant in the working precision, as a GLSL float literal would be
    P = np.asarray(P).astype(dt)
    rep = np.broadcast_to(np.asarray(rep).astype(dt), P.shape)

    def mod(x, y):
        return x - y * np.floor(x / y)

    def fract(x):
        return x - np.floor(x)

    def step(edge, x):
        return np.where(x < edge, c(0.0), c(1.0)).astype(dt)

    def mix(x, y, a):
        return x * (c(1.0) - a) + y * a

    def mod289(x):
        return x - np.floor(x * (c(1.0) / c(289.0))) * c(289.0)

    def permute(x):
        return mod289((x * c(34.0) + c(1.0)) * x)

    def fade(t):
        return t * t * t * (t * (t * c(6.0) - c(15.0)) + c(10.0))

    Pi0 = mod(np.floor(P), rep)
    Pi1 = mod(Pi0 + c(1.0), rep)
    Pi0 = mod289(Pi0)
    Pi1 = mod289(Pi1)
    Pf0 = fract(P)
    Pf1 = Pf0 - c(1.0)
    ix = np.stack([Pi0[:, 0], Pi1[:, 0], Pi0[:, 0], Pi1[:, 0]], axis=1)
    iy = np.stack([Pi0[:, 1], Pi0[:, 1], Pi1[:, 1], Pi1[:, 1]], axis=1)
    iz0 = Pi0[:, 2:3]
    iz1 = Pi1[:, 2:3]
    ixy = permute(permute(ix) + iy)
    ixy0 = permute(ixy + iz0)
    ixy1 = permute(ixy + iz1)

    def gradients(h):
        gx = h * (c(1.0) / c(7.0))
        gy = fract(np.floor(gx) * (c(1.0) / c(7.0))) - c(0.5)
        gx = fract(gx)
        gz = c(0.5) - np.abs(gx) - np.abs(gy)
        sz = step(gz, c(0.0))
        gx = gx - sz * (step(c(0.0), gx) - c(0.5))
        gy = gy - sz * (step(c(0.0), gy) - c(0.5))
        norm = c(1.79284291400159) - c(0.85373472095314) * (gx * gx + gy * gy + gz * gz)
        return gx * norm, gy * norm, gz * norm

    # Lanes are the corners (x0,y0), (x1,y0), (x0,y1), (x1,y1); layer 0 is z0, layer 1 is z1.
    fx = np.stack([Pf0[:, 0], Pf1[:, 0], Pf0[:, 0], Pf1[:, 0]], axis=1)
    fy = np.stack([Pf0[:, 1], Pf0[:, 1], Pf1[:, 1], Pf1[:, 1]], axis=1)
    gx0, gy0, gz0 = gradients(ixy0)
    gx1, gy1, gz1 = gradients(ixy1)
    n0 = gx0 * fx + gy0 * fy + gz0 * Pf0[:, 2:3]
    n1 = gx1 * fx + gy1 * fy + gz1 * Pf1[:, 2:3]

    w = fade(Pf0)
    n_z = mix(n0, n1, w[:, 2:3])
    n_yz = mix(n_z[:, 0:2], n_z[:, 2:4], w[:, 1:2])
    n_xyz = mix(n_yz[:, 0], n_yz[:, 1], w[:, 0])
    return c(2.2) * n_xyz


def ref_turbulence(p, period):
    """-0.5 + sum_{f=1..10} |pnoise(2^f p, period)| / 2^f in float32, accumulated in order."""
    p = np.asarray(p, dtype=np.float32)
    rep = np.full(3, period, dtype=np.float32)
    t = np.full(len(p), F32(-0.5), dtype=np.float32)
    for f in range(1, 11):
        power = F32(2.0**f)
        t = t + np.abs(ref_pnoise(power * p, rep) / power)
    return t


def ref_lattice(k):
    """Lattice values of value_noise1: lowbias32 hash of the 32-bit integer k, top 24 bits / 2^24."""
    mask = np.uint64(0xFFFFFFFF)
    x = (np.asarray(k, dtype=np.int64) & 0xFFFFFFFF).astype(np.uint64)
    x ^= x >> np.uint64(16)
    x = (x * np.uint64(0x7FEB352D)) & mask
    x ^= x >> np.uint64(15)
    x = (x * np.uint64(0x846CA68B)) & mask
    x ^= x >> np.uint64(16)
    return (x >> np.uint64(8)).astype(np.float32) * F32(2.0**-24)


def ref_value_noise1(t):
    """value_noise1 for finite t: smoothstep blend of the lattice values at floor(t), floor(t)+1."""
    t = np.asarray(t, dtype=np.float32)
    fl = np.floor(t)
    f = t - fl
    k = fl.astype(np.int64)
    a = ref_lattice(k)
    b = ref_lattice(k + 1)
    w = f * f * (F32(3.0) - F32(2.0) * f)
    return np.clip(a * (F32(1.0) - w) + b * w, F32(0.0), F32(1.0))


# --- helpers -------------------------------------------------------------------------------------


def rng():
    return np.random.default_rng(RNG_SEED)


def assert_matches_reference(P, rep, tol=1e-6):
    P = np.asarray(P, dtype=np.float32)
    got = noise.pnoise_array(P, rep)
    want = ref_pnoise(P, rep, np.float32)
    assert got.dtype == np.float32 and got.shape == (len(P),)
    err = np.abs(got.astype(np.float64) - want.astype(np.float64))
    worst = int(np.argmax(err))
    assert err[worst] <= tol, f"pnoise{tuple(P[worst])} rep {np.broadcast_to(rep, P.shape)[worst]}: {got[worst]} vs {want[worst]}"
    return got


# --- pnoise against the float32 reference -------------------------------------------------------


@pytest.mark.parametrize("period", [10.0, 90.0, 100.0, 1.0, 3.0, 7.0, 289.0, 1000.0, 7.5, 0.37])
def test_random_points_match_float32_reference(period):
    r = rng()
    P = np.concatenate([
        r.uniform(-5.0, 5.0, (1500, 3)),
        r.uniform(-300.0, 300.0, (1500, 3)),
        r.uniform(-0.5, 0.5, (500, 3)),
    ])
    assert_matches_reference(P, np.full(3, period))


def test_per_row_random_periods_match_reference():
    r = rng()
    P = r.uniform(-60.0, 60.0, (4000, 3))
    rep = r.uniform(0.05, 120.0, (4000, 3)) * r.choice([-1.0, 1.0], (4000, 3))
    rep[:1000] = np.round(rep[:1000])
    rep[rep == 0.0] = 5.0
    assert_matches_reference(P, rep)


def test_lattice_and_half_integer_points_match_reference():
    g = np.arange(-12, 13, dtype=np.float32)
    lattice = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    for period in (10.0, 90.0, 100.0):
        assert_matches_reference(lattice, np.full(3, period))
        assert_matches_reference(lattice + F32(0.5), np.full(3, period))
        mixed = lattice.copy()
        mixed[:, 1] += F32(0.5)
        assert_matches_reference(mixed, np.full(3, period))


@pytest.mark.parametrize("period", [10.0, 90.0, 100.0, 13.0])
def test_points_near_and_beyond_the_period_match_reference(period):
    r = rng()
    k = r.integers(-3, 4, (3000, 3)).astype(np.float64)
    P = k * period + r.uniform(-1.0, 1.0, (3000, 3))
    P[:300] = k[:300] * period  # exactly on the period boundary
    P[300:600] = k[300:600] * period - np.float64(np.finfo(np.float32).eps)
    assert_matches_reference(P, np.full(3, period))


def test_float64_evaluation_differs_but_float32_reference_agrees():
    r = rng()
    P = r.uniform(-50.0, 50.0, (3000, 3))
    rep = np.full(3, 10.0)
    got = assert_matches_reference(P, rep)
    in64 = ref_pnoise(P.astype(np.float32), rep, np.float64)
    diff = np.abs(in64 - got.astype(np.float64))
    assert diff.max() > 0.1, "the float64 evaluation should resolve gradient ties differently"
    assert np.mean(diff > 1e-3) > 0.05


def test_scalar_and_tuple_entry_points_match_array():
    r = rng()
    P = r.uniform(-40.0, 40.0, (200, 3)).astype(np.float32)
    reps = [(10.0, 10.0, 10.0), (90.0, 100.0, 10.0), (7.5, 3.0, 289.0)]
    for rep in reps:
        arr = noise.pnoise_array(P, rep)
        rep32 = tuple(F32(v) for v in rep)
        for i in range(0, len(P), 7):
            p32 = tuple(F32(v) for v in P[i])
            p64 = tuple(float(v) for v in P[i])
            a = noise.pnoise3(*p32, *rep32)
            b = noise.pnoise(p32, rep32)
            c = noise.pnoise(p64, tuple(float(v) for v in rep))
            d = noise.pnoise3(*p64, *rep)
            for v in (a, b, c, d):
                assert v == arr[i]
    # Float64 input is rounded to float32 first, like the array path does.
    p = (0.1234567890123, -7.777777777777, 33.333333333333)
    assert noise.pnoise(p, (10.0, 10.0, 10.0)) == noise.pnoise_array(np.array([p]), np.full(3, 10.0))[0]


# --- known properties ----------------------------------------------------------------------------


def test_zero_at_integer_lattice_points():
    r = rng()
    P = r.integers(-1000, 1000, (3000, 3)).astype(np.float32)
    for period in (10.0, 90.0, 100.0, 7.0):
        assert np.all(noise.pnoise_array(P, np.full(3, period)) == 0.0)
    assert noise.pnoise3(3.0, -4.0, 5.0, 10.0, 10.0, 10.0) == 0.0


def test_zero_period_gives_nan_instead_of_raising():
    assert np.isnan(noise.pnoise3(0.5, 0.5, 0.5, 0.0, 10.0, 10.0))
    assert np.isnan(noise.pnoise((0.5, 0.5, 0.5), (10.0, 0.0, 10.0)))
    out = noise.pnoise_array(np.full((3, 3), 0.5), np.array([[10.0, 10.0, 0.0], [10.0] * 3, [0.0] * 3]))
    assert np.isnan(out[0]) and np.isfinite(out[1]) and np.isnan(out[2])


def test_range_is_bounded_and_not_trivial():
    r = rng()
    P = r.uniform(-100.0, 100.0, (20000, 3))
    n = noise.pnoise_array(P, np.full(3, 100.0))
    assert np.all(np.isfinite(n))
    assert np.abs(n).max() <= 2.2 * 1.1
    assert n.std() > 0.1 and n.min() < -0.5 and n.max() > 0.5


def test_period_wraps_around_exactly_for_exact_shifts():
    r = rng()
    # Multiples of 1/64 in [-20, 20]: P + rep * k is exact in float32 for these integer periods.
    P = r.integers(-1280, 1281, (2000, 3)).astype(np.float64) / 64.0
    for period in (10.0, 90.0, 100.0, 7.0):
        base = noise.pnoise_array(P, np.full(3, period))
        for k in (-2, -1, 1, 3):
            shifted = P + period * k
            assert np.array_equal(shifted.astype(np.float32).astype(np.float64), shifted)
            moved = noise.pnoise_array(shifted, np.full(3, period))
            np.testing.assert_allclose(moved, base, rtol=0, atol=1e-6)
    # Shifting one axis at a time by its own period (periods differ per axis).
    rep = np.array([10.0, 90.0, 100.0])
    base = noise.pnoise_array(P, rep)
    for axis in range(3):
        shifted = P.copy()
        shifted[:, axis] += rep[axis]
        np.testing.assert_allclose(noise.pnoise_array(shifted, rep), base, rtol=0, atol=1e-6)


def test_period_wraps_around_within_rounding_for_random_points():
    r = rng()
    P = r.uniform(-10.0, 10.0, (2000, 3)).astype(np.float32).astype(np.float64)
    base = noise.pnoise_array(P, np.full(3, 10.0))
    moved = noise.pnoise_array(P + 20.0, np.full(3, 10.0))
    # P + 20 rounds to float32 steps of up to 4e-6 here; the noise is Lipschitz (slope < 10).
    np.testing.assert_allclose(moved, base, rtol=0, atol=1e-4)


def test_continuity_including_across_cell_boundaries():
    r = rng()
    eps = 1e-3
    centre = r.uniform(-30.0, 30.0, (3000, 3))
    centre[:1000] = np.round(centre[:1000])  # straddle lattice planes on every axis
    centre[1000:1500] = np.round(centre[1000:1500] / 10.0) * 10.0  # straddle the period seam
    d = r.normal(size=(3000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    a = noise.pnoise_array(centre - eps * d, np.full(3, 10.0)).astype(np.float64)
    b = noise.pnoise_array(centre + eps * d, np.full(3, 10.0)).astype(np.float64)
    assert np.abs(a - b).max() < 10.0 * 2 * eps


# --- turbulence -----------------------------------------------------------------------------------


def test_turbulence_matches_reference():
    r = rng()
    normals = r.normal(size=(600, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    p = np.concatenate([0.5 * normals, r.uniform(-3.0, 3.0, (400, 3))]).astype(np.float32)
    want = ref_turbulence(p, 10.0)
    got = np.array([noise.turbulence(x, y, z, F32(10.0)) for x, y, z in p])
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-6)
    got64 = np.array([noise.turbulence(float(x), float(y), float(z), 10.0) for x, y, z in p[:50]])
    assert np.array_equal(got64, got[:50])
    assert isinstance(noise.turbulence(F32(0.1), F32(0.2), F32(0.3), F32(10.0)), float)
    # turbulence >= -0.5 and each octave adds at most ~2.42 / 2^f.
    assert got.min() >= -0.5 and got.max() < -0.5 + 2.42 and got.std() > 0.01


# --- value_noise1 ---------------------------------------------------------------------------------


def test_value_noise1_matches_reference():
    r = rng()
    t = np.concatenate([
        r.uniform(-100.0, 100.0, 3000),
        r.uniform(-1e6, 1e6, 500),
        np.arange(-50, 50, dtype=np.float64),
        np.arange(-50, 50, dtype=np.float64) + 0.5,
    ]).astype(np.float32)
    want = ref_value_noise1(t)
    got = np.array([noise.value_noise1(v) for v in t], dtype=np.float32)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_value_noise1_is_deterministic_bounded_and_continuous():
    r = rng()
    t = r.uniform(-1e4, 1e4, 2000)
    first = np.array([noise.value_noise1(v) for v in t])
    second = np.array([noise.value_noise1(v) for v in t])
    assert np.array_equal(first, second)
    assert first.min() >= 0.0 and first.max() <= 1.0
    specials = [np.inf, -np.inf, np.nan, 1e30, -1e30, 3.4e38, 0.0, -0.0]
    for v in specials:
        x = noise.value_noise1(v)
        assert 0.0 <= x <= 1.0
    # Lattice values at the integers, continuous through them.
    for k in range(-20, 20):
        at = noise.value_noise1(float(k))
        assert at == ref_lattice(k)
        assert abs(noise.value_noise1(k - 1e-4) - at) < 1e-3
        assert abs(noise.value_noise1(k + 1e-4) - at) < 1e-3
    # The lattice values look like a hash: spread over [0, 1), neighbours uncorrelated.
    lat = ref_lattice(np.arange(-5000, 5000))
    assert abs(lat.mean() - 0.5) < 0.02 and lat.std() > 0.25
    assert abs(np.corrcoef(lat[:-1], lat[1:])[0, 1]) < 0.05
    assert np.array_equal(np.array([noise.value_noise1(float(k)) for k in range(-300, 300)]),
                          ref_lattice(np.arange(-300, 300)))


# --- pnoise_array wrapper -------------------------------------------------------------------------


def test_pnoise_array_validates_arguments():
    P = np.zeros((4, 3))
    with pytest.raises(ValueError):
        noise.pnoise_array(np.zeros((4, 2)), np.ones(3))
    with pytest.raises(ValueError):
        noise.pnoise_array(np.zeros(3), np.ones(3))
    with pytest.raises(ValueError):
        noise.pnoise_array(P, np.ones((3, 3)))
    with pytest.raises(ValueError):
        noise.pnoise_array(P, np.ones(4))
    with pytest.raises(TypeError):
        noise.pnoise_array(P.astype(complex), np.ones(3))
    with pytest.raises(TypeError):
        noise.pnoise_array(P, np.array(["a", "b", "c"]))
    assert noise.pnoise_array(np.zeros((0, 3)), np.ones(3)).shape == (0,)


def test_pnoise_array_is_thread_count_independent():
    r = rng()
    P = r.uniform(-100.0, 100.0, (5000, 3))
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = noise.pnoise_array(P, np.full(3, 90.0))
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = noise.pnoise_array(P, np.full(3, 90.0))
    finally:
        numba.set_num_threads(before)
    assert one.tobytes() == two.tobytes()


# --- numba typing ---------------------------------------------------------------------------------


def _typed_lines(dispatcher, sig):
    """The ':: type' annotation lines numba recorded for one compiled signature."""
    ann = dispatcher.overloads[sig].type_annotation
    text = ann if isinstance(ann, str) else str(ann)
    return [ln for ln in text.splitlines() if ln.lstrip().startswith("#") and " :: " in ln]


def test_float32_arguments_keep_everything_float32():
    x = F32(1.25)
    assert isinstance(noise.pnoise3(x, x, x, F32(10), F32(10), F32(10)), float)
    noise.turbulence(x, x, x, F32(10))
    noise.pnoise((x, x, x), (F32(10), F32(10), F32(10)))
    f32 = numba.float32
    sig = (f32,) * 6
    assert sig in noise.pnoise3.overloads
    assert noise.pnoise3.overloads[sig].signature.return_type == f32
    ret = {s.args: s.return_type for s in noise.pnoise3.nopython_signatures}
    assert ret[sig] == f32
    # No float64 anywhere in the float32 specialisations (a stray Python float literal would show).
    # Helpers are called directly too: when pnoise3 comes from numba's disk cache they are not
    # compiled (or loaded) on their own, so they would have no signatures to inspect.
    helpers = {noise._corner: 4, noise._fract: 1, noise._glsl_mod: 2, noise._step: 2,
               noise._mix: 3, noise._mod289: 1, noise._permute: 1, noise._fade: 1}
    for disp, arity in helpers.items():
        assert isinstance(disp(*([F32(0.75)] * arity)), float)
    checked = 0
    for disp in (noise.pnoise3, noise.pnoise, noise.turbulence, *helpers):
        for s in disp.signatures:
            if all(a == f32 or (isinstance(a, numba.types.UniTuple) and a.dtype == f32) for a in s):
                lines = _typed_lines(disp, s)
                assert lines, f"no type annotation for {disp.__name__}{s}"
                bad = [ln for ln in lines if "float64" in ln]
                assert not bad, f"{disp.__name__}{s} promotes to float64:\n" + "\n".join(bad[:5])
                assert disp.overloads[s].signature.return_type == f32
                checked += 1
    assert checked >= 11
