"""A reference rasterizer for the coverage tests, written from the rules alone (not from softgfx).

The rules, as the README states them:
- a clip-space vertex (x, y, z, w) lands at window ((x/w + 1)/2 * W, (y/w + 1)/2 * H), y up;
- window positions are snapped to the nearest 1/256 pixel (a tie, exactly between two grid
  points, goes up: floor(v * 256 + 1/2));
- a pixel (i, j) is sampled at its centre (i + 1/2, j + 1/2);
- a centre exactly on an edge belongs to the triangle when the edge is a top or a left edge of
  the picture as it is seen (window y up: the top of the picture is the largest y).

The tie rule is applied here as a perturbation, not as a per-edge table: a centre on an edge is
covered when the point moved by (+e, -e^2) (right, and a far smaller step down) is strictly inside,
for an infinitesimal e. Moving right enters the triangle exactly through its left edges; for a
horizontal edge only the step down counts, which enters through a top edge. Everything is exact:
window positions are Fractions, edge functions Python or int64 integers.
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np

GRID = 256   # sub-pixel steps per pixel


def exact_window(clip, width: int, height: int) -> tuple[Fraction, Fraction]:
    """The exact window position of one clip-space vertex (its float values taken as exact)."""
    x, y, _, w = (Fraction(float(c)) for c in clip)
    return (x / w + 1) / 2 * width, (y / w + 1) / 2 * height


def snap(v: Fraction) -> int:
    """v in 1/256 pixel, rounded to the nearest integer, ties toward +infinity."""
    return (v * GRID + Fraction(1, 2)).__floor__()


def float64_projection_is_exact(clip, width: int, height: int) -> bool:
    """Whether the usual float64 viewport transform of this vertex has no rounding error: the
    test inputs are chosen so, which makes the oracle's exact positions those any float64
    implementation computes (a premise of the test data, not a check of softgfx)."""
    x, y, _, w = (float(c) for c in clip)
    ex, ey = exact_window(clip, width, height)
    return Fraction((x / w * 0.5 + 0.5) * width) == ex and Fraction((y / w * 0.5 + 0.5) * height) == ey


def snapped_triangles(clip: np.ndarray, indices: np.ndarray, width: int, height: int) -> np.ndarray:
    """(T, 3, 2) int64: every triangle's vertices on the 1/256 grid."""
    verts = np.array([[snap(c) for c in exact_window(v, width, height)] for v in clip], np.int64).reshape(-1, 2)
    return verts[np.asarray(indices, np.int64).reshape(-1, 3)]


def _inside(tri: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Which sample points (px, py, on the 1/256 grid) the snapped triangle covers."""
    (ax, ay), (bx, by), (cx, cy) = (tuple(int(v) for v in p) for p in tri)
    orient = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
    if orient == 0:
        return np.zeros(px.shape, bool)
    sign = 1 if orient > 0 else -1   # the interior is on the left of each edge when sign is +1
    covered = np.ones(px.shape, bool)
    for (x0, y0), (x1, y1) in (((ax, ay), (bx, by)), ((bx, by), (cx, cy)), ((cx, cy), (ax, ay))):
        dx, dy = x1 - x0, y1 - y0
        e = sign * (dx * (py - y0) - dy * (px - x0))   # > 0: strictly on the interior's side
        # On the edge: the sign of e at (p + (eps, -eps^2)), whose leading term is -dy * eps, and
        # -dx * eps^2 when the edge is horizontal.
        lead = sign * (-dy if dy != 0 else -dx)
        covered &= (e > 0) | ((e == 0) & (lead > 0))
    return covered


def coverage(tris: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W) int: how many of the snapped triangles cover each pixel centre (row 0 = bottom)."""
    counts = np.zeros((height, width), np.int64)
    for tri in tris:
        region = _pixel_region(tri, width, height)
        if region is None:
            continue
        (i0, i1), (j0, j1) = region
        jj, ii = np.mgrid[j0:j1, i0:i1]
        counts[j0:j1, i0:i1] += _inside(tri, ii.astype(np.int64) * GRID + GRID // 2,
                                        jj.astype(np.int64) * GRID + GRID // 2)
    return counts


def first_cover(tris: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W) int: the index of the first triangle covering each pixel centre, -1 where none does."""
    first = np.full((height, width), -1, np.int64)
    for k, tri in enumerate(tris):
        region = _pixel_region(tri, width, height)
        if region is None:
            continue
        (i0, i1), (j0, j1) = region
        jj, ii = np.mgrid[j0:j1, i0:i1]
        hit = _inside(tri, ii.astype(np.int64) * GRID + GRID // 2, jj.astype(np.int64) * GRID + GRID // 2)
        view = first[j0:j1, i0:i1]
        view[hit & (view < 0)] = k
    return first


def _pixel_region(tri, width, height):
    """Pixel columns and rows that hold every centre the triangle can cover: its bounds widened
    by a pixel (generous on purpose: `_inside` decides), on screen; None when that is empty."""
    lo = tri.min(axis=0) // GRID - 1
    hi = tri.max(axis=0) // GRID + 2
    i0, i1 = max(int(lo[0]), 0), min(int(hi[0]), width)
    j0, j1 = max(int(lo[1]), 0), min(int(hi[1]), height)
    if i0 >= i1 or j0 >= j1:
        return None
    return (i0, i1), (j0, j1)
