"""Meshes that tile a region cover every pixel exactly once (the fill rule makes them watertight)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from raster_helpers import coverage_counts, window_to_clip

W, H = 97, 61  # odd sizes: tiles do not divide the target


def _area2(p, q, r):
    return (q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])


def random_subdivision(rng, n_splits: int, lo=(-15.0, -12.0), hi=(W + 13.0, H + 9.0), grid: float = 256.0):
    """Two triangles covering beyond the screen, split at random interior points (no T-junctions).

    Points are on a 1/grid pixel lattice (256: the one the rasterizer snaps to; 2: pixel centres and
    corners only) and strictly inside the triangle they split (exact arithmetic), so the snapped mesh
    is a true tiling: no folds, no overlaps.
    """
    pts = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
    tris = [(0, 1, 2), (0, 2, 3)]
    while len(pts) - 4 < n_splits:
        k = int(rng.integers(len(tris)))
        a, b, c = tris[k]
        r = rng.dirichlet((1.0, 1.0, 1.0))
        p = np.array(pts[a]) * r[0] + np.array(pts[b]) * r[1] + np.array(pts[c]) * r[2]
        p = np.round(p * grid) / grid
        if min(_area2(pts[a], pts[b], p), _area2(pts[b], pts[c], p), _area2(pts[c], pts[a], p)) <= 0:
            continue
        pts.append((float(p[0]), float(p[1])))
        m = len(pts) - 1
        tris[k] = (a, b, m)
        tris += [(b, c, m), (c, a, m)]
    return np.array(pts), np.array(tris)


def jittered_grid(rng, nx: int, ny: int):
    xs = np.linspace(-6.0, W + 6.0, nx + 1)
    ys = np.linspace(-6.0, H + 6.0, ny + 1)
    X, Y = np.meshgrid(xs, ys)
    step = min(xs[1] - xs[0], ys[1] - ys[0])
    inner = np.zeros_like(X, bool)
    inner[1:-1, 1:-1] = True
    X = X + np.where(inner, rng.uniform(-0.25, 0.25, X.shape) * step, 0.0)
    Y = Y + np.where(inner, rng.uniform(-0.25, 0.25, Y.shape) * step, 0.0)
    idx = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 1, a + nx + 2
            # Alternate the diagonal so both orientations of shared edges occur.
            idx += [[a, b, d], [a, d, c]] if (i + j) % 2 else [[a, b, c], [c, b, d]]
    return np.stack([X.ravel(), Y.ravel()], 1), np.array(idx)


def fan(n: int, centre, radius: float, phase: float):
    ang = phase + np.arange(n) * 2 * math.pi / n
    rim = np.stack([centre[0] + radius * np.cos(ang), centre[1] + radius * np.sin(ang)], 1)
    pts = np.vstack([np.asarray(centre)[None], rim])
    idx = [[0, 1 + k, 1 + (k + 1) % n] for k in range(n)]
    return pts, np.array(idx)


def snap_to_subpixel(pts, rng, exact_fraction=0.3):
    """Put some vertices exactly on pixel centres / edges (the fill rule's hard cases).

    Only for meshes whose triangles cannot fold over when vertices move by half a pixel.
    """
    pts = pts.copy()
    pick = rng.random(len(pts)) < exact_fraction
    pts[pick] = np.round(pts[pick] * 2.0) / 2.0
    return pts


def assert_exactly_once(counts):
    bad = np.argwhere(counts != 1)
    assert bad.size == 0, (f"{len(bad)} pixels not covered exactly once, e.g. (row, col) {bad[:5].tolist()} "
                           f"with counts {[counts[tuple(b)] for b in bad[:5]]}")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_subdivision_covers_every_pixel_once(seed):
    rng = np.random.default_rng(seed)
    pts, tris = random_subdivision(rng, 1500)
    w = rng.uniform(0.5, 3.0, len(pts))  # perspective-divided back to the same window positions
    counts = coverage_counts(window_to_clip(pts, W, H, w), tris, W, H, tile=16)
    assert_exactly_once(counts)


def test_subdivision_on_pixel_centres_covers_every_pixel_once():
    """Every vertex on a pixel centre or corner: edges run exactly through many pixel centres."""
    pts, tris = random_subdivision(np.random.default_rng(5), 800, grid=2.0)
    assert_exactly_once(coverage_counts(window_to_clip(pts, W, H), tris, W, H, tile=16))


@pytest.mark.parametrize("seed", [3, 4])
def test_jittered_grid_covers_every_pixel_once(seed):
    rng = np.random.default_rng(seed)
    pts, tris = jittered_grid(rng, 23, 17)
    pts = snap_to_subpixel(pts, rng, 0.5)
    counts = coverage_counts(window_to_clip(pts, W, H), tris, W, H, tile=8)
    assert_exactly_once(counts)


@pytest.mark.parametrize("centre", [(48.5, 30.5), (48.0, 30.0), (48.3, 29.77)])
def test_fans_cover_every_pixel_once(centre):
    pts, tris = fan(37, centre, 400.0, 0.1)
    assert_exactly_once(coverage_counts(window_to_clip(pts, W, H), tris, W, H, tile=32))
    # A dense fan of thin slivers around a point at a pixel centre.
    pts, tris = fan(360, centre, 300.0, 0.0)
    assert_exactly_once(coverage_counts(window_to_clip(pts, W, H), tris, W, H, tile=16))


def test_both_windings_cover_the_same_pixels_once():
    rng = np.random.default_rng(7)
    pts, tris = random_subdivision(rng, 600)
    flipped = tris[:, [0, 2, 1]]
    mixed = np.where((np.arange(len(tris)) % 2 == 0)[:, None], tris, flipped)
    for t in (flipped, mixed):
        assert_exactly_once(coverage_counts(window_to_clip(pts, W, H), t, W, H))


def test_coverage_does_not_depend_on_tile_size():
    rng = np.random.default_rng(11)
    pts, tris = random_subdivision(rng, 400, lo=(10.0, 5.0), hi=(80.0, 50.0))
    ref = coverage_counts(window_to_clip(pts, W, H), tris, W, H, tile=4)
    for tile in (7, 16, 64, 128):
        np.testing.assert_array_equal(coverage_counts(window_to_clip(pts, W, H), tris, W, H, tile=tile), ref)


def test_plane_crossing_the_near_plane_has_no_cracks():
    """A ground grid running under the camera is clipped at the near plane and stays watertight."""
    from softgfx import transform
    n = 24
    t = np.linspace(-60.0, 60.0, n + 1)
    X, Z = np.meshgrid(t, t)
    pos = np.stack([X.ravel(), np.full(X.size, -1.0), Z.ravel(), np.ones(X.size)], 1)
    idx = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            idx += [[a, a + n + 1, a + n + 2], [a, a + n + 2, a + 1]]
    mvp = (transform.perspective(math.radians(60), W / H, 0.1, 1000.0)
           @ transform.look_at((0.3, 0.0, 0.2), (0.0, -0.2, -5.0), (0, 1, 0))).astype(np.float64)
    clip = pos @ mvp.T
    counts = coverage_counts(clip, idx, W, H)
    assert counts.max() == 1, "a pixel was drawn twice"
    # Every row below the horizon is fully covered: no holes along the clipped or shared edges.
    covered_rows = np.where(counts.min(axis=1) == 1)[0]
    assert covered_rows.size > H // 3
    assert np.all(counts[: covered_rows.max() + 1] == 1)
