"""The hologram figure: a human head-and-shoulders bust (~13,800 triangles), procedurally.

The shape is an implicit surface: a signed-distance-like function built from ellipsoids, capsules
and spheres (torso, chest, shoulders, neck, cranium, jaw, chin, cheekbones, brow, nose, lips,
ears) joined by smooth minima, with the eye sockets carved out by smooth subtraction and the base
cut flat at y = 0. It is sampled on a "capsule" grid of rays: horizontal rays from the vertical
axis for the body, a fan of rays from the head centre for the crown and from just above the base
for the bottom. Along each ray the outermost surface crossing is found (coarse steps, then
bisection), so the grid is one closed, watertight surface with no self-intersections by
construction. Columns are denser toward the face (+Z), rows denser over the head.

The result stands on y = 0, is 1 unit tall, is centred on the Y axis and faces +Z. The seed
varies the proportions a few percent; the same seed always gives identical arrays.
"""
from __future__ import annotations

import numpy as np

from softgfx.mesh import MeshData

from .primitives import grid_surface

__all__ = ["make_bust", "bust_distance", "COLUMNS", "ROWS"]

COLUMNS = 96          # around the vertical axis
ROWS = 72             # rings from the base to the crown (the two poles come on top)
_BASE_ORIGIN = 0.04   # rays of the bottom cap start here on the axis
_HEAD_ORIGIN = 0.82   # rays of the crown start here on the axis (the cranium centre)
_REACH = 0.46         # no part of the bust is farther from the axis than this
_COARSE = 48          # coarse samples per ray
_BISECT = 12          # bisection steps on the outermost bracket


# --------------------------------------------------------------------------------------------
# Distance primitives on component arrays x, y, z (approximate where exact is costly; the surface
# is where the sign changes, and the smooth unions only need distances of the right magnitude)
# --------------------------------------------------------------------------------------------

def _sphere(x, y, z, c, r):
    return np.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + (z - c[2]) ** 2) - r


def _ellipsoid(x, y, z, c, radii):
    qx, qy, qz = (x - c[0]) / radii[0], (y - c[1]) / radii[1], (z - c[2]) / radii[2]
    k0 = np.sqrt(qx * qx + qy * qy + qz * qz)
    k1 = np.sqrt((qx / radii[0]) ** 2 + (qy / radii[1]) ** 2 + (qz / radii[2]) ** 2)
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


def _capsule(x, y, z, a, b, ra, rb=None):
    """A capsule from a to b whose radius goes linearly from ra to rb (a rounded cone, approx.)."""
    rb = ra if rb is None else rb
    bx, by, bz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    px, py, pz = x - a[0], y - a[1], z - a[2]
    h = np.clip((px * bx + py * by + pz * bz) / (bx * bx + by * by + bz * bz), 0.0, 1.0)
    return np.sqrt((px - h * bx) ** 2 + (py - h * by) ** 2 + (pz - h * bz) ** 2) - (ra + (rb - ra) * h)


def _rounded_box(x, y, z, c, half, r):
    qx, qy, qz = np.abs(x - c[0]) - half[0], np.abs(y - c[1]) - half[1], np.abs(z - c[2]) - half[2]
    outside = np.sqrt(np.maximum(qx, 0.0) ** 2 + np.maximum(qy, 0.0) ** 2 + np.maximum(qz, 0.0) ** 2)
    return outside + np.minimum(np.maximum(np.maximum(qx, qy), qz), 0.0) - r


def _smin(a, b, k):
    """Polynomial smooth minimum: a union with a fillet of size about k."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def _smax(a, b, k):
    return -_smin(-a, -b, k)


def _proportions(seed: int) -> dict[str, float]:
    """Per-seed scale factors of a few features (all 1 for seed 0)."""
    keys = ("shoulders", "head", "jaw", "nose", "neck", "chest")
    if seed == 0:
        return {k: 1.0 for k in keys}
    rng = np.random.default_rng(seed)
    return {k: float(v) for k, v in zip(keys, rng.uniform(0.95, 1.05, len(keys)))}


_FAR = 10.0   # "no surface near here": a finite stand-in, so that smooth unions stay exact


def _body(x, y, z, k):
    """Torso, chest, clavicles, shoulders, deltoids and trapezius (all below y = 0.65)."""
    sh, ch = k["shoulders"], k["chest"]
    d = _ellipsoid(x, y, z, (0.0, 0.22, -0.025), (0.27 * sh, 0.36, 0.155 * ch))
    for sx in (1.0, -1.0):
        d = _smin(d, _ellipsoid(x, y, z, (sx * 0.1, 0.29, 0.05), (0.13, 0.1, 0.09 * ch)), 0.08)
    d = _smin(d, _capsule(x, y, z, (-0.24 * sh, 0.38, -0.03), (0.24 * sh, 0.38, -0.03), 0.068), 0.08)
    for sx in (1.0, -1.0):
        d = _smin(d, _ellipsoid(x, y, z, (sx * 0.285 * sh, 0.33, -0.022), (0.08, 0.105, 0.085)), 0.07)
        d = _smin(d, _capsule(x, y, z, (0.0, 0.55, -0.06), (sx * 0.22 * sh, 0.41, -0.045), 0.05, 0.055),
                  0.06)
        d = _smin(d, _capsule(x, y, z, (sx * 0.035, 0.44, 0.085), (sx * 0.2 * sh, 0.445, 0.025), 0.014),
                  0.03)
    return d


def _neck(x, y, z, k):
    return _capsule(x, y, z, (0.0, 0.4, -0.035), (0.0, 0.72, -0.04), 0.08 * k["neck"])


def _head(x, y, z, k):
    """Cranium, face, jaw, chin, cheekbones, brow, eyes, nose, lips and ears (above y = 0.5)."""
    hd, jw, ns = k["head"], k["jaw"], k["nose"]
    h = _ellipsoid(x, y, z, (0.0, 0.84, -0.035), (0.123 * hd, 0.15 * hd, 0.15 * hd))
    h = _smin(h, _ellipsoid(x, y, z, (0.0, 0.72, 0.02), (0.09 * jw, 0.11, 0.1)), 0.05)
    h = _smin(h, _ellipsoid(x, y, z, (0.0, 0.626, 0.085), (0.04 * jw, 0.03, 0.034)), 0.035)
    for sx in (1.0, -1.0):
        h = _smin(h, _capsule(x, y, z, (sx * 0.098 * jw, 0.71, -0.035), (sx * 0.035 * jw, 0.625, 0.07),
                              0.028, 0.026), 0.045)
        h = _smin(h, _sphere(x, y, z, (sx * 0.08, 0.765, 0.058), 0.028), 0.04)
        h = _smin(h, _capsule(x, y, z, (sx * 0.012, 0.838, 0.108), (sx * 0.075, 0.845, 0.09), 0.011),
                  0.03)

    # Eye sockets carved out, eyeballs set in them.
    for sx in (1.0, -1.0):
        h = _smax(h, -_ellipsoid(x, y, z, (sx * 0.048, 0.802, 0.132), (0.03, 0.02, 0.028)), 0.015)
        h = np.minimum(h, _sphere(x, y, z, (sx * 0.048, 0.801, 0.093), 0.023))

    # Nose: bridge to tip, with the wings of the nostrils.
    tip = (0.0, 0.72, 0.112 + 0.04 * ns)
    h = _smin(h, _capsule(x, y, z, (0.0, 0.81, 0.112), tip, 0.011, 0.017), 0.015)
    h = _smin(h, _capsule(x, y, z, (tip[0], tip[1] - 0.006, tip[2] - 0.012), (0.0, 0.688, 0.108),
                          0.01, 0.008), 0.015)
    for sx in (1.0, -1.0):
        h = _smin(h, _sphere(x, y, z, (sx * 0.02, 0.71, 0.127), 0.014), 0.012)

    # Lips (each a slight bow of two capsules), and the mouth line between them.
    for sx in (1.0, -1.0):
        h = _smin(h, _capsule(x, y, z, (0.0, 0.669, 0.117), (sx * 0.03, 0.666, 0.103), 0.008), 0.012)
        h = _smin(h, _capsule(x, y, z, (0.0, 0.652, 0.112), (sx * 0.026, 0.655, 0.099), 0.0095), 0.012)
    h = _smax(h, -_capsule(x, y, z, (-0.032, 0.6605, 0.124), (0.032, 0.6605, 0.124), 0.0045), 0.004)

    # Ears, each with a hollow.
    for sx in (1.0, -1.0):
        ear = _ellipsoid(x, y, z, (sx * 0.122 * hd, 0.78, -0.03), (0.02, 0.05, 0.032))
        ear = _smax(ear, -_sphere(x, y, z, (sx * 0.142 * hd, 0.785, -0.025), 0.017), 0.006)
        h = _smin(h, ear, 0.012)
    return h


def _on(mask, part, x, y, z, k):
    """A part's distance where mask holds, _FAR elsewhere (the part cannot reach there)."""
    out = np.full(x.shape, _FAR)
    if mask.any():
        out[mask] = part(x[mask], y[mask], z[mask], k)
    return out


def bust_distance(x, y, z, seed: int = 0) -> np.ndarray:
    """The bust's implicit function at points (x, y, z): negative inside, positive outside.

    In the module's modelling units (base at y = 0, crown near y = 0.99; make_bust scales to 1)."""
    k = _proportions(seed)
    x, y, z = (np.asarray(a, np.float64) for a in np.broadcast_arrays(x, y, z))
    body = _on(y < 0.68, _body, x, y, z, k)
    neck = _on((y > 0.25) & (y < 0.86), _neck, x, y, z, k)
    head = _on(y > 0.5, _head, x, y, z, k)
    d = _smin(_smin(body, neck, 0.07), head, 0.03)
    return np.maximum(d, -y)     # flat base at y = 0


# --------------------------------------------------------------------------------------------
# Sampling the surface
# --------------------------------------------------------------------------------------------

def _ray_grid():
    """Ray origins (R, 3) and directions (R, C, 3) for the rings, and the two pole rays."""
    bottom = np.radians(np.linspace(-90.0, 0.0, 5)[1:-1])                      # 3 rings
    middle = np.concatenate([np.linspace(_BASE_ORIGIN, 0.5, 15, endpoint=False),
                             np.linspace(0.5, _HEAD_ORIGIN, 36, endpoint=False)])  # 51 rings
    top = np.radians(np.linspace(0.0, 90.0, 19)[:-1])                           # 18 rings
    elevation = np.concatenate([bottom, np.zeros(len(middle)), top])
    origin_y = np.concatenate([np.full(len(bottom), _BASE_ORIGIN), middle,
                               np.full(len(top), _HEAD_ORIGIN)])
    assert len(elevation) == ROWS
    x = -np.pi + 2.0 * np.pi * np.arange(COLUMNS) / COLUMNS     # seam at the back (-Z)
    phi = x - 0.45 * np.sin(x)                                   # denser toward the face
    ce, se = np.cos(elevation)[:, None], np.sin(elevation)[:, None]
    dirs = np.stack(np.broadcast_arrays(ce * np.sin(phi)[None], se, ce * np.cos(phi)[None]), -1)
    origins = np.stack([np.zeros(ROWS), origin_y, np.zeros(ROWS)], -1)
    return origins, dirs


def _outermost_hits(origins, dirs, seed):
    """Distance along each ray (origins (..., 3), dirs (..., 3)) to the outermost crossing."""
    steps = np.linspace(0.0, _REACH, _COARSE)
    pts = [origins[..., None, i] + dirs[..., None, i] * steps for i in range(3)]
    inside = bust_distance(*pts, seed) < 0.0
    last = _COARSE - 1 - np.argmax(inside[..., ::-1], axis=-1)
    lo = steps[np.minimum(last, _COARSE - 1)]
    hi = steps[np.minimum(last + 1, _COARSE - 1)]
    hi = np.where(last + 1 >= _COARSE, _REACH, hi)
    for _ in range(_BISECT):
        mid = 0.5 * (lo + hi)
        p = origins + dirs * mid[..., None]
        inner = bust_distance(p[..., 0], p[..., 1], p[..., 2], seed) < 0.0
        lo, hi = np.where(inner, mid, lo), np.where(inner, hi, mid)
    # Every ray starts inside the figure; should one not, its vertex stays on the axis.
    return np.where(inside.any(axis=-1), 0.5 * (lo + hi), 0.0)


def make_bust(seed: int = 0) -> MeshData:
    """The hologram bust: a closed mesh of COLUMNS x ROWS rings plus two poles (13,824 triangles),
    base on y = 0, height 1, facing +Z; smooth normals, UVs (u around, v up), tangents."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"make_bust: seed must be a non-negative int, got {seed!r}")
    origins, dirs = _ray_grid()
    o = np.broadcast_to(origins[:, None, :], dirs.shape)
    ring_pts = o + dirs * _outermost_hits(o, dirs, seed)[..., None]
    pole_o = np.array([[0.0, _BASE_ORIGIN, 0.0], [0.0, _HEAD_ORIGIN, 0.0]])
    pole_d = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
    poles = pole_o + pole_d * _outermost_hits(pole_o, pole_d, seed)[:, None]
    poles[0, 1] = 0.0
    scale = 1.0 / poles[1, 1]             # 1 unit tall
    mesh = grid_surface(ring_pts * scale, start_pole=poles[0] * scale, end_pole=poles[1] * scale)
    return mesh
