"""The player's space fighter: a procedural mesh (~7,500 triangles) and its painted texture atlas.

Model space: nose toward +Z, engines at -Z, +Y up, in the original model's units: the mesh spans
exactly the original ship's extent, EXTENT = 549 x 178 x 757 units, as the original's OBJ does (the
game draws it at scale 0.01, 7.57 units long, yawed by pi so it flies away from the camera). The
parts are a lofted fuselage, a canopy, two swept wings with wing-tip cannons, two canted tail fins
and two engine nacelles whose nozzles hold a glowing exhaust. They are modelled in a compact frame
(about 270 x 80 x 280) and stretched to EXTENT; the tail sits TAIL_Z behind the origin, so that
the hull lies ahead of the ship's position, where the original's did.

Each part (left and right copies included) owns its own rectangle of one UV atlas (`ATLAS`); the
textures are painted per rectangle in the part's own (s, t) coordinates, with a gutter of a few
texels so that filtering never reaches a neighbour. Textures are float32 (H, W, C) in [0, 1], row
0 = v = 0: 'albedo' (RGB), 'specular' (1), 'emissive' (RGB, black except the nozzles), 'height'
(1: engraved panel lines) and 'normal' (RGB tangent-space, derived from the height map).
The seed only moves details (panel layout, tones, grime); the shape is fixed.
"""
from __future__ import annotations

import numpy as np

from softgfx.mesh import MeshData, compute_tangents
from softgfx.normalmap import normal_map_from_height

from .primitives import grid_surface, lathe, remap_uvs, smooth_keys

__all__ = ["ATLAS", "EXTENT", "NORMAL_STRENGTH", "TAIL_Z", "engine_positions", "hit_sphere", "make_ship",
           "make_ship_mesh", "make_ship_textures", "nose_position"]

# Atlas rectangles (u0, v0, u1, v1), one per part; no two overlap.
ATLAS: dict[str, tuple[float, float, float, float]] = {
    "fuselage": (0.0, 0.0, 0.5, 1.0),
    "wing_r": (0.5, 0.0, 0.75, 0.3), "wing_l": (0.75, 0.0, 1.0, 0.3),
    "fin_r": (0.5, 0.3, 0.75, 0.45), "fin_l": (0.75, 0.3, 1.0, 0.45),
    "engine_r": (0.5, 0.45, 0.75, 0.65), "engine_l": (0.75, 0.45, 1.0, 0.65),
    "nozzle_r": (0.5, 0.65, 0.625, 0.75), "nozzle_l": (0.625, 0.65, 0.75, 0.75),
    "lip_r": (0.75, 0.65, 0.875, 0.7), "lip_l": (0.875, 0.65, 1.0, 0.7),
    "exhaust_r": (0.75, 0.7, 0.875, 0.75), "exhaust_l": (0.875, 0.7, 1.0, 0.75),
    "canopy": (0.5, 0.75, 0.8, 1.0),
    "cannon_r": (0.8, 0.75, 0.9, 1.0), "cannon_l": (0.9, 0.75, 1.0, 1.0),
}
GUTTER_TEXELS = 3        # UVs stay this far inside their rectangle at the reference size
REFERENCE_SIZE = 512
NORMAL_STRENGTH = 2.0    # height units per texel -> normal tilt, for the normal map

# The original ship model's extent (x across, y up, z nose to tail), in its own units.
EXTENT = (549.0, 178.0, 757.0)
# The model z of the tail (the nozzle lips): the origin lies this far ahead of the tail.
TAIL_Z = -150.0

# The compact design frame the parts are modelled in (stretched to EXTENT by make_ship_mesh).
ENGINE_X, ENGINE_Y = 24.0, -5.0
NOZZLE_Z = -127.0        # the nozzle lips; the exhaust disc sits deeper, at EXHAUST_Z
EXHAUST_Z = -108.0


# --------------------------------------------------------------------------------------------
# Geometry helpers
# --------------------------------------------------------------------------------------------

def _signed_pow(c, e):
    return np.sign(c) * np.abs(c) ** e


def _inset(rect):
    """The part of an atlas rectangle its UVs use: GUTTER_TEXELS (at 512 texels) inside its edges."""
    g = GUTTER_TEXELS / REFERENCE_SIZE
    u0, v0, u1, v1 = rect
    return (u0 + g, v0 + g, u1 - g, v1 - g)


def _mirror_x(m: MeshData) -> MeshData:
    """The part reflected through the plane x = 0 (winding reversed so it still faces outward)."""
    p = m.positions.copy()
    n = m.normals.copy()
    p[:, 0] *= -1.0
    n[:, 0] *= -1.0
    idx = m.indices[:, [0, 2, 1]]
    return MeshData(p, n, m.uvs, compute_tangents(p, n, m.uvs, idx), idx)


def _in_rect(m: MeshData, rect) -> MeshData:
    """The part with its local [0, 1]^2 UVs moved into an atlas rectangle."""
    uv = remap_uvs(m.uvs, rect)
    return MeshData(m.positions, m.normals, uv, compute_tangents(m.positions, m.normals, uv, m.indices),
                    m.indices)


# Fuselage keys along z: half width, height above / below the centre line, centre line height.
_FUS_Z = [-100, -80, -45, -10, 30, 70, 105, 130, 146]
_FUS_W = [22, 27, 29, 28, 24, 17, 11, 6, 2.5]
_FUS_HT = [17, 20, 21, 21, 19, 15, 10, 6, 2.5]
_FUS_HB = [13, 15, 16, 15, 13, 10, 7, 4, 2.0]
_FUS_YC = [0, 0, 0, 0, -1, -3, -5, -6, -6.5]


def _fuselage(rings: int = 36, segments: int = 36) -> MeshData:
    """A lofted body of rounded-rectangle (superellipse) sections from the tail to the nose."""
    t = np.linspace(0.0, 1.0, rings)
    t = 0.6 * t + 0.4 * (0.5 - 0.5 * np.cos(np.pi * t))     # denser toward both ends
    z = _FUS_Z[0] + (_FUS_Z[-1] - _FUS_Z[0]) * t
    w, ht, hb, yc = (smooth_keys(z, _FUS_Z, k) for k in (_FUS_W, _FUS_HT, _FUS_HB, _FUS_YC))
    theta = -np.pi / 2 + 2.0 * np.pi * np.arange(segments) / segments  # seam underneath
    c, s = np.cos(theta), np.sin(theta)
    sx, sy = _signed_pow(c, 2.0 / 2.6), _signed_pow(s, 2.0 / 2.6)
    h = np.where(s[None, :] > 0.0, ht[:, None], hb[:, None])
    pts = np.stack([w[:, None] * sx[None, :], yc[:, None] + h * sy[None, :],
                    np.repeat(z[:, None], segments, 1)], -1)
    tail = (0.0, 0.0, _FUS_Z[0] - 3.0)
    nose = (0.0, _FUS_YC[-1], _FUS_Z[-1] + 4.0)
    v = (z - tail[2]) / (nose[2] - tail[2])
    return grid_surface(pts, start_pole=tail, end_pole=nose, ring_v=v)


def _canopy(rings: int = 14, segments: int = 24) -> MeshData:
    """A teardrop bubble along the spine, its lower half sunk into the fuselage."""
    z_back, z_front, z_mid = 14.0, 102.0, 62.0
    a = np.linspace(0.0, 1.0, rings + 2)[1:-1]
    z = z_back + (z_front - z_back) * a
    half = np.where(z < z_mid, z_mid - z_back, z_front - z_mid)
    f = np.sqrt(np.clip(1.0 - ((z - z_mid) / half) ** 2, 0.0, 1.0)) ** 0.9
    yc = 9.0 - 0.09 * (z - z_mid)
    theta = -np.pi / 2 + 2.0 * np.pi * np.arange(segments) / segments
    c, s = np.cos(theta), np.sin(theta)
    pts = np.stack([10.0 * f[:, None] * c[None, :], yc[:, None] + 11.5 * f[:, None] * s[None, :],
                    np.repeat(z[:, None], segments, 1)], -1)
    back = (0.0, 9.0 - 0.09 * (z_back - z_mid), z_back)
    front = (0.0, 9.0 - 0.09 * (z_front - z_mid), z_front)
    return grid_surface(pts, start_pole=back, end_pole=front, ring_v=a)


def _wing(stations: int = 12, segments: int = 28) -> MeshData:
    """The right (+x) wing: an airfoil section swept back and tapered, from inside the body out."""
    x = np.linspace(18.0, 128.0, stations)
    a = (x - x[0]) / (x[-1] - x[0])
    chord = 95.0 - 61.0 * a
    z_le = 60.0 - 63.0 * a
    zc = z_le - chord / 2
    half_thick = 5.0 - 3.4 * a
    y = -5.0 + 4.0 * a
    phi = np.pi / 2 + 2.0 * np.pi * np.arange(segments) / segments   # seam at the leading edge
    c, s = np.cos(phi), np.sin(phi)
    yy = y[:, None] + half_thick[:, None] * c[None, :] * (1.0 + 0.35 * s[None, :])
    zz = zc[:, None] + 0.5 * chord[:, None] * s[None, :]
    pts = np.stack([np.repeat(x[:, None], segments, 1), yy, zz], -1)
    root = (x[0] - 1.0, y[0], zc[0])
    tip = (x[-1] + 1.2, y[-1], zc[-1])
    return grid_surface(pts, start_pole=root, end_pole=tip, ring_v=0.02 + 0.96 * a)


def _fin(stations: int = 8, segments: int = 20) -> MeshData:
    """The right tail fin: a thin swept section rising from the rear spine, canted outward."""
    y = np.linspace(12.0, 60.0, stations)
    a = (y - y[0]) / (y[-1] - y[0])
    chord = 56.0 - 33.0 * a
    z_le = -48.0 - 40.0 * a
    zc = z_le - chord / 2
    half_thick = 3.0 - 1.8 * a
    x = 12.0 + (y - y[0]) * np.tan(np.radians(18.0))
    phi = 2.0 * np.pi * np.arange(segments) / segments               # seam at the leading edge
    c, s = np.cos(phi), np.sin(phi)
    xx = x[:, None] + half_thick[:, None] * s[None, :]
    zz = zc[:, None] + 0.5 * chord[:, None] * c[None, :]
    pts = np.stack([xx, np.repeat(y[:, None], segments, 1), zz], -1)
    root = (x[0], y[0] - 1.0, zc[0])
    tip = (x[-1] + 0.5, y[-1] + 1.0, zc[-1])
    return grid_surface(pts, start_pole=root, end_pole=tip, ring_v=0.03 + 0.94 * a)


def _engine_parts(segments: int = 32) -> dict[str, MeshData]:
    """The right engine: nacelle shell, nozzle lip, inner nozzle wall and the exhaust disc."""
    c = (ENGINE_X, ENGINE_Y)
    shell = lathe([12.5, 13.2, 13.8, 14.0, 14.0, 14.0, 13.8, 12.8, 10.5, 7.0, 0.0],
                  [NOZZLE_Z, -120, -112, -104, -90, -70, -55, -45, -37, -32, -30], segments, c)
    lip = lathe([10.5, 11.5, 12.5], [NOZZLE_Z, NOZZLE_Z - 1.2, NOZZLE_Z], segments, c)
    inner = lathe([8.5, 9.2, 9.9, 10.5], [EXHAUST_Z, -114.0, -120.5, NOZZLE_Z], segments, c)
    disc = lathe([0.0, 4.0, 8.5], [EXHAUST_Z, EXHAUST_Z, EXHAUST_Z], segments, c)
    return {"engine": shell, "lip": lip, "nozzle": inner, "exhaust": disc}


def _cannon(segments: int = 12) -> MeshData:
    """The right wing-tip cannon: a slim barrel along +Z with a muzzle."""
    return lathe([0.0, 2.6, 2.6, 1.7, 1.7, 2.2, 0.0], [-27, -25, 15, 19, 59, 61, 62],
                 segments, (131.0, -1.0))


def _design_mesh() -> MeshData:
    """All parts in the compact design frame, UVs in their atlas rectangles."""
    right = {"wing": _wing(), "fin": _fin(), "cannon": _cannon(), **_engine_parts()}
    parts = [_in_rect(_fuselage(), _inset(ATLAS["fuselage"])),
             _in_rect(_canopy(), _inset(ATLAS["canopy"]))]
    for name, mesh in right.items():
        parts.append(_in_rect(mesh, _inset(ATLAS[name + "_r"])))
        parts.append(_in_rect(_mirror_x(mesh), _inset(ATLAS[name + "_l"])))
    return MeshData.concatenate(parts)


def _design_bounds() -> tuple[np.ndarray, np.ndarray]:
    p = _design_mesh().positions.astype(np.float64)
    return p.min(axis=0), p.max(axis=0)


def _to_model(points, lo, hi) -> np.ndarray:
    """Design-frame points (..., 3) in model space: stretched to EXTENT, centred in x, the design's
    centre line kept at y = 0, the tail at TAIL_Z."""
    stretch = np.asarray(EXTENT) / (hi - lo)
    shift = np.array([-(lo[0] + hi[0]) / 2, 0.0, -lo[2]]) * stretch + [0.0, 0.0, TAIL_Z]
    return np.asarray(points, np.float64) * stretch + shift


def make_ship_mesh() -> MeshData:
    """The fighter's mesh in model space (see the module doc): UVs inside the ATLAS rectangles
    (clear of their gutters), normals of the stretched surface, tangents."""
    m = _design_mesh()
    p = m.positions.astype(np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    stretch = np.asarray(EXTENT) / (hi - lo)
    positions = _to_model(p, lo, hi).astype(np.float32)
    # A normal of a surface scaled by S is the inverse transpose's image: n / S, renormalised.
    n = m.normals.astype(np.float64) / stretch
    normals = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    return MeshData(positions, normals, m.uvs, compute_tangents(positions, normals, m.uvs, m.indices),
                    m.indices)


def engine_positions() -> np.ndarray:
    """Model-space centres of the two exhaust discs (right, left), (2, 3): where the glow is."""
    lo, hi = _design_bounds()
    return _to_model([[ENGINE_X, ENGINE_Y, EXHAUST_Z], [-ENGINE_X, ENGINE_Y, EXHAUST_Z]], lo, hi)


def nose_position(mesh: MeshData) -> np.ndarray:
    """The model-space point of the mesh farthest forward (+Z): where the lasers leave."""
    p = mesh.positions.astype(np.float64)
    return p[int(np.argmax(p[:, 2]))]


def hit_sphere(mesh: MeshData) -> tuple[np.ndarray, float]:
    """The ship's bounding sphere as the write-up computes one (model space): centred on the hull's
    box, its radius the hull's mean radius (the surface's area-weighted mean distance from that
    centre), as an asteroid's is its base sphere's radius times its mean scale."""
    p = mesh.positions.astype(np.float64)
    centre = (p.min(axis=0) + p.max(axis=0)) / 2
    a, b, c = (p[mesh.indices[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    distance = np.linalg.norm((a + b + c) / 3 - centre, axis=1)
    return centre, float((area * distance).sum() / area.sum())


# --------------------------------------------------------------------------------------------
# Texture painting
# --------------------------------------------------------------------------------------------

def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


class _Region:
    """The texels of one atlas rectangle, with the part's local (s, t) at their centres."""

    def __init__(self, rect, size):
        u0, v0, u1, v1 = rect
        iu0, iu1 = int(round(u0 * size)), int(round(u1 * size))
        iv0, iv1 = int(round(v0 * size)), int(round(v1 * size))
        self.rows, self.cols = slice(iv0, iv1), slice(iu0, iu1)
        a0, b0, a1, b1 = _inset(rect)
        u = (np.arange(iu0, iu1) + 0.5) / size
        v = (np.arange(iv0, iv1) + 0.5) / size
        self.s, self.t = np.meshgrid((u - a0) / (a1 - a0), (v - b0) / (b1 - b0))
        self.tex_s = (a1 - a0) * size   # texels per unit of s
        self.tex_t = (b1 - b0) * size
        self.shape = self.s.shape


def _panels(reg: _Region, rng, n_s: int, n_t: int, width: float = 1.1):
    """Engraved panel lines: rows of panels along t, staggered along s (periodic in s).

    Returns (groove in [0, 1], 1 on the lines; tone in [-1, 1], one value per panel)."""
    inner = (np.arange(1, n_t) + rng.uniform(-0.3, 0.3, n_t - 1)) / n_t
    edges = np.concatenate([[-1e9], inner, [1e9]])
    band = np.clip(np.searchsorted(edges, reg.t) - 1, 0, n_t - 1)
    d_t = np.minimum(reg.t - edges[band], edges[band + 1] - reg.t) * reg.tex_t
    offset = rng.uniform(0.0, 1.0, n_t)
    x = reg.s * n_s + offset[band]
    d_s = np.abs(x - np.round(x)) / n_s * reg.tex_s
    groove = 1.0 - _smoothstep(0.0, width, np.minimum(d_s, d_t))
    tones = rng.uniform(-1.0, 1.0, (n_t, n_s))
    tone = tones[band, np.floor(x).astype(np.int64) % n_s]
    return groove, tone


def _band(x, lo, hi, soft=0.004):
    return _smoothstep(lo - soft, lo + soft, x) * (1.0 - _smoothstep(hi - soft, hi + soft, x))


def _mix(a, b, w):
    return a * (1.0 - w[..., None]) + np.asarray(b, np.float64) * w[..., None]


HULL = np.array([0.80, 0.81, 0.83])
HULL_DARK = np.array([0.42, 0.44, 0.48])
STRIPE = np.array([0.86, 0.30, 0.08])
STRIPE_BLUE = np.array([0.12, 0.30, 0.70])
GUNMETAL = np.array([0.30, 0.32, 0.35])


def _paint_hull(reg, rng, n_s, n_t, base=HULL, tone_amount=0.05):
    groove, tone = _panels(reg, rng, n_s, n_t)
    albedo = base[None, None, :] * (1.0 + tone_amount * tone)[..., None]
    albedo = _mix(albedo, base * 0.45, 0.8 * groove)
    spec = 0.65 + 0.08 * tone - 0.45 * groove
    height = 1.0 - 0.7 * groove
    return albedo, spec, np.zeros(reg.shape + (3,)), height


def _paint_fuselage(reg, rng):
    albedo, spec, emis, height = _paint_hull(reg, rng, 12, 16)
    s, t = reg.s, reg.t
    belly = 1.0 - _band(s, 0.18, 0.82, 0.02)
    albedo = _mix(albedo, albedo * 0.72, belly)
    stripes = (_band(s, 0.462, 0.482) + _band(s, 0.518, 0.538)) * _band(t, 0.02, 0.47)
    albedo = _mix(albedo, STRIPE, 0.9 * stripes)
    nose_band = _band(t, 0.86, 0.885) + _band(t, 0.9, 0.91)
    albedo = _mix(albedo, STRIPE_BLUE, 0.9 * nose_band)
    anti_glare = _band(t, 0.81, 0.99, 0.01) * _band(s, 0.38, 0.62, 0.02)
    albedo = _mix(albedo, HULL_DARK * 0.6, anti_glare)
    tail_code = _band(t, 0.1, 0.22) * (_band(s, 0.3, 0.36) + _band(s, 0.64, 0.7))
    albedo = _mix(albedo, STRIPE_BLUE, 0.8 * tail_code)
    return albedo, spec, emis, height


def _paint_wing(reg, rng):
    albedo, spec, emis, height = _paint_hull(reg, rng, 8, 6)
    s, t = reg.s, reg.t
    underside = _band(s, 0.0, 0.5, 0.01)
    albedo = _mix(albedo, albedo * 0.75, underside)
    leading = 1.0 - _band(s, 0.035, 0.965, 0.006)
    albedo = _mix(albedo, HULL_DARK, leading)
    albedo = _mix(albedo, STRIPE, 0.9 * (_band(t, 0.76, 0.83) + _band(t, 0.86, 0.88)))
    albedo = _mix(albedo, STRIPE_BLUE, 0.9 * _band(t, 0.95, 1.2))
    # A roundel on the upper surface.
    ds = (s - 0.75) * reg.tex_s
    dt = (t - 0.45) * reg.tex_t
    r = np.hypot(ds, dt)
    albedo = _mix(albedo, STRIPE_BLUE, 1.0 - _smoothstep(13.0, 14.0, r))
    albedo = _mix(albedo, HULL, 1.0 - _smoothstep(9.0, 10.0, r))
    albedo = _mix(albedo, STRIPE, 1.0 - _smoothstep(5.0, 6.0, r))
    return albedo, spec, emis, height


def _paint_fin(reg, rng):
    albedo, spec, emis, height = _paint_hull(reg, rng, 6, 4)
    t = reg.t
    albedo = _mix(albedo, STRIPE_BLUE, 0.9 * _band(t, 0.55, 0.68))
    albedo = _mix(albedo, STRIPE, 0.9 * _band(t, 0.82, 1.2))
    return albedo, spec, emis, height


def _paint_engine(reg, rng):
    albedo, spec, emis, height = _paint_hull(reg, rng, 10, 6, base=GUNMETAL * 1.5, tone_amount=0.08)
    t = reg.t
    albedo = _mix(albedo, STRIPE, 0.85 * _band(t, 0.16, 0.2))
    heat = 1.0 - _smoothstep(0.0, 0.12, t)
    albedo = _mix(albedo, np.array([0.28, 0.22, 0.30]), 0.6 * heat)
    spec = spec * (1.0 - 0.3 * heat)
    return albedo, spec, emis, height


GLOW_BLUE = np.array([0.35, 0.6, 1.0])
GLOW_WHITE = np.array([0.85, 0.93, 1.0])
GLOW_ORANGE = np.array([1.0, 0.5, 0.12])


def _paint_nozzle(reg, rng):
    """The inner nozzle wall: t = 0 deep inside (blue-white heat), t = 1 at the lip (orange)."""
    t = np.clip(reg.t, 0.0, 1.0)
    rings = 0.5 + 0.5 * np.cos(2.0 * np.pi * (reg.t * 6.0))
    albedo = np.broadcast_to(GUNMETAL * 0.6, reg.shape + (3,)) * (0.8 + 0.2 * rings)[..., None]
    emis = _mix(np.broadcast_to(GLOW_BLUE, reg.shape + (3,)), GLOW_ORANGE, _smoothstep(0.15, 0.9, t))
    emis = emis * (0.75 + 0.25 * rings)[..., None]
    spec = np.full(reg.shape, 0.3)
    height = 1.0 - 0.4 * (1.0 - _smoothstep(0.0, 0.35, np.abs(rings - 1.0)))
    return albedo, spec, emis, height


def _paint_lip(reg, rng):
    albedo = np.broadcast_to(GUNMETAL * 0.8, reg.shape + (3,)).copy()
    emis = np.zeros(reg.shape + (3,))
    return albedo, np.full(reg.shape, 0.5), emis, np.ones(reg.shape)


def _paint_exhaust(reg, rng):
    """The exhaust disc seen down the nozzle: t = 0 at its centre, white-blue; blue at the edge."""
    t = np.clip(reg.t, 0.0, 1.0)
    blades = 0.85 + 0.15 * np.cos(2.0 * np.pi * 16.0 * reg.s)
    emis = _mix(np.broadcast_to(GLOW_WHITE, reg.shape + (3,)), GLOW_BLUE, _smoothstep(0.2, 1.0, t))
    emis = emis * blades[..., None]
    albedo = np.broadcast_to(GLOW_WHITE * 0.5, reg.shape + (3,)).copy()
    return albedo, np.full(reg.shape, 0.2), emis, np.ones(reg.shape)


def _paint_canopy(reg, rng):
    """Dark tinted glass with a sky reflection, a frame sill and two cross bars."""
    s, t = reg.s, reg.t
    glass = np.array([0.05, 0.08, 0.16])
    sheen = np.exp(-((s - 0.43) / 0.05) ** 2) * _band(t, 0.2, 0.9, 0.1)
    albedo = _mix(np.broadcast_to(glass, reg.shape + (3,)), np.array([0.35, 0.45, 0.6]), 0.6 * sheen)
    frame = (1.0 - _band(s, 0.29, 0.71, 0.006)) + _band(t, 0.34, 0.37) + _band(t, 0.64, 0.67) \
        + _band(s, 0.497, 0.503) * _band(t, 0.0, 0.35)
    frame = np.clip(frame, 0.0, 1.0)
    albedo = _mix(albedo, HULL_DARK, frame)
    spec = 1.0 - 0.5 * frame
    # The frame stands proud of the glass: engrave the glass instead.
    height = 1.0 - 0.5 * (1.0 - frame)
    return albedo, spec, np.zeros(reg.shape + (3,)), height


def _paint_cannon(reg, rng):
    albedo, spec, emis, height = _paint_hull(reg, rng, 4, 3, base=GUNMETAL, tone_amount=0.05)
    albedo = _mix(albedo, STRIPE, 0.9 * _band(reg.t, 0.55, 0.6))
    return albedo, spec, emis, height


_PAINTERS = {"fuselage": _paint_fuselage, "wing": _paint_wing, "fin": _paint_fin,
             "engine": _paint_engine, "nozzle": _paint_nozzle, "lip": _paint_lip,
             "exhaust": _paint_exhaust, "canopy": _paint_canopy, "cannon": _paint_cannon}


def _grime(rng, size, cells=24):
    """Smooth low-frequency value noise in [-1, 1] over the whole atlas (bilinear, tiling)."""
    g = rng.uniform(-1.0, 1.0, (cells, cells))
    x = (np.arange(size) + 0.5) / size * cells - 0.5
    i0 = np.floor(x).astype(np.int64)
    f = x - i0
    f = f * f * (3.0 - 2.0 * f)
    i0m, i1m = i0 % cells, (i0 + 1) % cells
    rows = g[i0m] * (1.0 - f)[:, None] + g[i1m] * f[:, None]
    return rows[:, i0m] * (1.0 - f)[None, :] + rows[:, i1m] * f[None, :]


def make_ship_textures(seed: int = 0, size: int = REFERENCE_SIZE) -> dict[str, np.ndarray]:
    """The painted atlas: albedo, specular, emissive, height and normal (see the module doc)."""
    if size not in (512, 1024):
        raise ValueError(f"make_ship_textures: size must be 512 or 1024, got {size}")
    rng = np.random.default_rng(seed)
    albedo = np.full((size, size, 3), 0.5)
    spec = np.full((size, size), 0.5)
    emis = np.zeros((size, size, 3))
    height = np.ones((size, size))
    for name in ATLAS:                      # fixed order: the dict's insertion order
        reg = _Region(ATLAS[name], size)
        part_rng = np.random.default_rng([seed, list(ATLAS).index(name)])
        a, sp, e, h = _PAINTERS[name.rsplit("_", 1)[0] if name.endswith(("_r", "_l")) else name](
            reg, part_rng)
        albedo[reg.rows, reg.cols] = a
        spec[reg.rows, reg.cols] = sp
        emis[reg.rows, reg.cols] = e
        height[reg.rows, reg.cols] = h
    albedo *= (1.0 + 0.06 * _grime(rng, size))[..., None]
    height_f = np.clip(height, 0.0, 1.0).astype(np.float32)
    return {
        "albedo": np.clip(albedo, 0.0, 1.0).astype(np.float32),
        "specular": np.clip(spec, 0.0, 1.0).astype(np.float32)[..., None],
        "emissive": np.clip(emis, 0.0, 1.0).astype(np.float32),
        "height": height_f[..., None],
        "normal": normal_map_from_height(height_f, NORMAL_STRENGTH, wrap=True),
    }


def make_ship(seed: int = 0, texture_size: int = REFERENCE_SIZE) -> tuple[MeshData, dict]:
    """The fighter: (mesh, textures). Same seed, identical arrays. See the module docstring."""
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"make_ship: seed must be a non-negative int, got {seed!r}")
    return make_ship_mesh(), make_ship_textures(seed, texture_size)
