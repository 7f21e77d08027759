"""A per-pixel reference for clipped triangles, by solving in clip space (not by clipping).

A clip-space triangle is the set of points P = b0 V0 + b1 V1 + b2 V2 with b >= 0 and b0 + b1 + b2 = 1.
The eye ray of a pixel whose centre is at NDC (nx, ny) meets the triangle's plane where
P.x = nx P.w and P.y = ny P.w: with the sum of the b, three linear equations in b. The pixel sees
the triangle when that b is >= 0 and P lies in the view volume (w > 0, -w <= z <= w); its window
depth is P.z / P.w / 2 + 1/2 and its varyings, perspective-correct, are b0 a0 + b1 a1 + b2 a2 (the
barycentrics in clip space are the perspective-correct ones). Vertices behind the eye (w <= 0),
beyond the near or far plane or the guard band need no special case here.
"""
from __future__ import annotations

import numpy as np

# Sample offsets (pixels) around each centre: a pixel whose samples disagree lies within a hair
# of an edge or a clip plane, where snapping to 1/256 pixel may decide either way.
OFFSETS = ((0.0, 0.0), (0.02, 0.0), (-0.02, 0.0), (0.0, 0.02), (0.0, -0.02))


def _solve(clip: np.ndarray, attrs: np.ndarray, nx: np.ndarray, ny: np.ndarray):
    """(covered, depth, varyings, ok) at NDC points (nx, ny); ok is False where the system is singular."""
    v = clip.astype(np.float64)
    m = np.empty(nx.shape + (3, 3))
    m[..., 0, :] = v[:, 0][None] - nx[..., None] * v[:, 3][None]
    m[..., 1, :] = v[:, 1][None] - ny[..., None] * v[:, 3][None]
    m[..., 2, :] = 1.0
    det = np.linalg.det(m)
    scale = np.abs(m).reshape(m.shape[:-2] + (9,)).max(-1) ** 3
    ok = np.abs(det) > 1e-9 * scale
    m[~ok] = np.eye(3)
    rhs = np.zeros(nx.shape + (3,))
    rhs[..., 2] = 1.0
    b = np.linalg.solve(m, rhs[..., None])[..., 0]
    p = b @ v
    inside = (b >= 0).all(-1) & (p[..., 3] > 0) & (p[..., 2] >= -p[..., 3]) & (p[..., 2] <= p[..., 3]) & ok
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = p[..., 2] / p[..., 3] * 0.5 + 0.5
    vary = b @ attrs.astype(np.float64)
    return inside, depth, vary, ok


def reference(clip: np.ndarray, attrs: np.ndarray, width: int, height: int):
    """For one triangle (clip (3, 4), per-vertex attrs (3, A)) on a width x height screen (row 0 at
    the bottom): covered (H, W) bool, clear (H, W) bool (every sample agrees), regular (H, W)
    bool (the system is regular at every sample: False where the eye ray runs in the triangle's
    plane), depth (H, W), varyings (H, W, A), and the tolerances of depth and varyings (what a
    shift of 0.02 pixel changes, plus float32 rounding)."""
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    results = []
    for dx, dy in OFFSETS:
        nx = (xs + 0.5 + dx) / width * 2.0 - 1.0
        ny = (ys + 0.5 + dy) / height * 2.0 - 1.0
        results.append(_solve(clip, attrs, nx, ny))
    covered, depth, vary, ok = results[0]
    regular = ok.copy()
    clear = np.ones(ok.shape, bool)
    for c, _, _, k in results[1:]:
        regular &= k
        clear &= c == covered
    with np.errstate(invalid="ignore"):
        depth_tol = 1e-6 + np.max([np.abs(d - depth) for _, d, _, _ in results[1:]], axis=0)
        vary_tol = 1e-5 * (1 + np.abs(vary)) + np.max([np.abs(a - vary) for _, _, a, _ in results[1:]], axis=0)
    return covered, clear, regular, depth, vary, depth_tol, vary_tol
