"""The hologram figure: a cloaked human head-and-shoulders bust (~13,800 triangles), procedurally.

The shape is an implicit surface: a signed-distance-like function of a head (cranium, jaw, chin,
cheekbones, brow, eyes in carved sockets, nose, lips, ears), a neck, and a high-collared cloak
that falls from the neck over broad shoulders to a round hem, built from ellipsoids, capsules and
spheres joined by smooth minima; the base is cut flat. It is sampled on a "capsule" grid of rays:
horizontal rays from the vertical axis for the body, a fan of rays from the head centre for the
crown and from just above the base for the bottom. Along each ray the outermost surface crossing
is found (coarse steps, then bisection), so the grid is one closed, watertight surface with no
self-intersections by construction. Columns are denser toward the face (+Z), rows denser over the
head.

The result spans the original hologram model's extent, EXTENT = 2.6 (x) by 2.2 (y) by 2.6 (z) (the
cloak's round hem sets the width and the depth), is centred on the Y axis with its base
BASE_DEPTH below the origin (where the original's model had it: the bust then fills the screen's
lower-left corner as in the original's frame) and faces +Z. The seed varies the proportions a few
percent; the same seed always gives identical arrays.
"""
from __future__ import annotations

import numpy as np

from softgfx.mesh import MeshData

from .primitives import grid_surface, smooth_keys

__all__ = ["make_bust", "bust_distance", "BASE_DEPTH", "COLUMNS", "EXTENT", "ROWS"]

EXTENT = (2.6, 2.2, 2.6)  # the original hologram model's extent (x, y, z), in model units
BASE_DEPTH = 0.9          # the base lies this far below the origin, as the original's did
COLUMNS = 96          # around the vertical axis
ROWS = 72             # rings from the base to the crown (the two poles come on top)

# Modelling units: the base at y = 0 (make_bust scales the whole to EXTENT). The head (modelled
# with its crown at 0.99) is enlarged by _HEAD_SCALE about the point _HEAD_PIVOT on the axis.
_HEAD_SCALE = 1.45
_HEAD_PIVOT = 0.62
_CROWN = _HEAD_PIVOT + (0.99 - _HEAD_PIVOT) * _HEAD_SCALE
_HEM_RADIUS = 0.5 * _CROWN * EXTENT[0] / EXTENT[1]   # the hem's diameter is the width and depth
_BASE_ORIGIN = 0.04   # rays of the bottom cap start here on the axis
_HEAD_ORIGIN = _HEAD_PIVOT + (0.82 - _HEAD_PIVOT) * _HEAD_SCALE   # the crown's rays start here
_REACH = 1.05 * _HEM_RADIUS   # no part of the bust is farther from the axis than this
_COARSE = 64          # coarse samples per ray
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


def _smin(a, b, k):
    """Polynomial smooth minimum: a union with a fillet of size about k."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def _smax(a, b, k):
    return -_smin(-a, -b, k)


def _proportions(seed: int) -> dict[str, float]:
    """Per-seed scale factors of a few features (all 1 for seed 0)."""
    keys = ("shoulders", "head", "jaw", "nose", "neck")
    if seed == 0:
        return {k: 1.0 for k in keys}
    rng = np.random.default_rng(seed)
    return {k: float(v) for k, v in zip(keys, rng.uniform(0.95, 1.05, len(keys)))}


_FAR = 10.0   # "no surface near here": a finite stand-in, so that smooth unions stay exact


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


# The cloak's cross-section, an ellipse of half-widths (x, z) at each height: round at the hem,
# flaring below the chest, broad and shallow at the shoulders (y ~ 0.52), then the collar up the
# neck.
_CLOAK_Y = [0.0, 0.06, 0.14, 0.24, 0.34, 0.42, 0.48, 0.52, 0.545, 0.565, 0.6, 0.66, 0.7]
_CLOAK_RX = [1.0, 0.97, 0.9, 0.83, 0.8, 0.8, 0.79, 0.74, 0.62, 0.4, 0.2, 0.17, 0.175]
_CLOAK_RZ = [1.0, 0.9, 0.72, 0.52, 0.4, 0.35, 0.32, 0.29, 0.25, 0.21, 0.17, 0.15, 0.155]
_COLLAR_TOP = 0.7


def _cloak(x, y, z, k):
    """A cloak from a high collar over the shoulders to a round hem at y = 0 (radius _HEM_RADIUS)."""
    yc = np.clip(y, 0.0, _COLLAR_TOP)
    widen = 1.0 + (k["shoulders"] - 1.0) * np.clip(y / 0.5, 0.0, 1.0)
    rx = smooth_keys(yc, _CLOAK_Y, _CLOAK_RX) * _HEM_RADIUS * widen
    rz = smooth_keys(yc, _CLOAK_Y, _CLOAK_RZ) * _HEM_RADIUS
    q = np.sqrt((x / rx) ** 2 + (z / rz) ** 2)
    d = (q - 1.0) * np.minimum(rx, rz)
    # The collar is open in front, below the chin: cut away where z > 0 near the top.
    d = np.maximum(d, y - _COLLAR_TOP + 0.06 * np.clip(z / (0.16 * _HEM_RADIUS), 0.0, 1.0) ** 2)
    return d


def _scaled_head(x, y, z, k):
    s = _HEAD_SCALE
    return s * _head(x / s, (y - _HEAD_PIVOT) / s + _HEAD_PIVOT, z / s, k)


def bust_distance(x, y, z, seed: int = 0) -> np.ndarray:
    """The bust's implicit function at points (x, y, z): negative inside, positive outside.

    In the module's modelling units (base at y = 0, crown near _CROWN; make_bust scales to EXTENT)."""
    k = _proportions(seed)
    x, y, z = (np.asarray(a, np.float64) for a in np.broadcast_arrays(x, y, z))
    neck = _on((y > 0.25) & (y < 0.86), _neck, x, y, z, k)
    head = _on(y > _HEAD_PIVOT - 0.12 * _HEAD_SCALE, _scaled_head, x, y, z, k)
    cloak = _on(y < _COLLAR_TOP + 0.02, _cloak, x, y, z, k)
    d = _smin(_smin(cloak, neck, 0.03), head, 0.03)
    return np.maximum(d, -y)     # flat base at y = 0


# --------------------------------------------------------------------------------------------
# Sampling the surface
# --------------------------------------------------------------------------------------------

def _ray_grid():
    """Ray origins (R, 3) and directions (R, C, 3) for the rings, and the two pole rays."""
    bottom = np.radians(np.linspace(-90.0, 0.0, 5)[1:-1])                      # 3 rings
    middle = np.concatenate([[0.005, 0.02], np.linspace(_BASE_ORIGIN, 0.46, 13, endpoint=False),
                             np.linspace(0.46, _HEAD_ORIGIN, 36, endpoint=False)])  # 51 rings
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
    EXTENT[1] tall from y = -BASE_DEPTH, centred on the Y axis, facing +Z; smooth normals, UVs (u around, v up),
    tangents."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"make_bust: seed must be a non-negative int, got {seed!r}")
    origins, dirs = _ray_grid()
    o = np.broadcast_to(origins[:, None, :], dirs.shape)
    ring_pts = o + dirs * _outermost_hits(o, dirs, seed)[..., None]
    pole_o = np.array([[0.0, _BASE_ORIGIN, 0.0], [0.0, _HEAD_ORIGIN, 0.0]])
    pole_d = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
    poles = pole_o + pole_d * _outermost_hits(pole_o, pole_d, seed)[:, None]
    poles[0, 1] = 0.0
    scale = EXTENT[1] / poles[1, 1]       # EXTENT[1] tall ...
    centre = np.array([0.0, BASE_DEPTH, 0.0])         # ... its base BASE_DEPTH below the origin
    return grid_surface(ring_pts * scale - centre, start_pole=poles[0] * scale - centre,
                        end_pole=poles[1] * scale - centre)
