"""Procedural meshes and the ship's textures: counts, determinism, validity, orientation, closure,
bounding boxes, texture layout, and normal maps derived from height maps.

The references are independent of the code under test: volumes from closed-form geometry, edge
counts from position-welded topology, tangent directions from each triangle's UV gradients.
"""
from __future__ import annotations

import numpy as np
import pytest

from game.assets import bust as bust_mod
from game.assets import digits as digits_mod
from game.assets import ship as ship_mod
from game.assets.bust import make_bust
from game.assets.digits import make_digit, make_digits
from game.assets.primitives import box, icosphere, laser_bolt, quad
from game.assets.ship import ATLAS, make_ship
from game.render import scene
from softgfx.mesh import MeshData
from softgfx.normalmap import normal_map_from_height


# --------------------------------------------------------------------------------------------
# Independent mesh checks
# --------------------------------------------------------------------------------------------

def triangle_normals(m: MeshData) -> np.ndarray:
    p = m.positions.astype(np.float64)
    i = m.indices
    return np.cross(p[i[:, 1]] - p[i[:, 0]], p[i[:, 2]] - p[i[:, 0]])


def check_valid(m: MeshData, max_degenerate: float = 1e-3) -> None:
    """dtypes, ranges, unit normals, orthonormal tangent frames, few degenerate triangles, and
    windings that agree with the normals (counter-clockwise seen from the side they face)."""
    assert m.positions.dtype == np.float32 and m.normals.dtype == np.float32
    assert m.uvs.dtype == np.float32 and m.tangents.dtype == np.float32
    assert m.indices.dtype == np.int32
    n = m.vertex_count
    assert m.indices.min() >= 0 and m.indices.max() < n
    for a in (m.positions, m.normals, m.uvs, m.tangents):
        assert np.all(np.isfinite(a))
    assert np.allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-4)
    t = m.tangents[:, :3].astype(np.float64)
    assert np.allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-4)
    assert np.abs((t * m.normals).sum(1)).max() < 1e-3
    assert set(np.unique(m.tangents[:, 3])) <= {-1.0, 1.0}
    fn = triangle_normals(m)
    area = 0.5 * np.linalg.norm(fn, axis=1)
    extent = float(np.ptp(m.positions, axis=0).max())
    degenerate = area <= 1e-10 * extent * extent
    assert degenerate.mean() <= max_degenerate
    # Each corner's normal should lie on the front side of its (non-degenerate) triangle.
    ok = ~degenerate
    agree = np.stack([(fn * m.normals[m.indices[:, k]]).sum(1) > 0 for k in range(3)], 1)
    assert agree[ok].mean() > 0.99


def weld(m: MeshData, decimals: int = 5) -> np.ndarray:
    """Indices re-expressed on vertices merged by position (seams and flat-shaded corners join)."""
    _, inverse = np.unique(np.round(m.positions.astype(np.float64), decimals), axis=0,
                           return_inverse=True)
    return inverse.reshape(-1)[m.indices]


def assert_watertight(idx: np.ndarray) -> None:
    """Every edge is shared by exactly two triangles, traversed once in each direction."""
    directed = np.concatenate([idx[:, [0, 1]], idx[:, [1, 2]], idx[:, [2, 0]]])
    assert np.all(directed[:, 0] != directed[:, 1]), "collapsed edge"
    uniq, counts = np.unique(directed, axis=0, return_counts=True)
    assert counts.max() == 1, "an edge is traversed twice in the same direction"
    undirected = np.sort(directed, axis=1)
    _, ucounts = np.unique(undirected, axis=0, return_counts=True)
    assert np.all(ucounts == 2), "an edge is not shared by exactly two triangles"


def signed_volume(m: MeshData) -> float:
    p = m.positions.astype(np.float64)
    a, b, c = (p[m.indices[:, k]] for k in range(3))
    return float((a * np.cross(b, c)).sum() / 6.0)


def uv_frames_agree(m: MeshData) -> np.ndarray:
    """Per triangle (with a usable UV map): do the vertex tangents point along +u and the
    bitangents (w * n x t) along +v? Reference: the triangle's own dP/du and dP/dv."""
    p = m.positions.astype(np.float64)
    uv = m.uvs.astype(np.float64)
    i = m.indices
    e1, e2 = p[i[:, 1]] - p[i[:, 0]], p[i[:, 2]] - p[i[:, 0]]
    d1, d2 = uv[i[:, 1]] - uv[i[:, 0]], uv[i[:, 2]] - uv[i[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    usable = np.abs(det) > 1e-12
    det = np.where(usable, det, 1.0)
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) / det[:, None]
    dpdv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) / det[:, None]
    res = []
    for k in range(3):
        t = m.tangents[i[:, k], :3].astype(np.float64)
        w = m.tangents[i[:, k], 3:4].astype(np.float64)
        b = w * np.cross(m.normals[i[:, k]].astype(np.float64), t)
        res.append(((t * dpdu).sum(1) > 0) & ((b * dpdv).sum(1) > 0))
    return np.all(res, axis=0)[usable]


def same_bytes(a: MeshData, b: MeshData) -> bool:
    return all(getattr(a, k).tobytes() == getattr(b, k).tobytes()
               for k in ("positions", "normals", "uvs", "tangents", "indices"))


def polygon_area(n: int, r: float) -> float:
    return 0.5 * n * r * r * np.sin(2 * np.pi / n)


# --------------------------------------------------------------------------------------------
# Primitives
# --------------------------------------------------------------------------------------------

def test_icosphere_counts_unit_radius_and_shared_vertices():
    m = icosphere(3)
    assert (m.vertex_count, m.triangle_count) == (642, 1280)
    for s in range(5):
        ms = icosphere(s)
        assert (ms.vertex_count, ms.triangle_count) == (10 * 4 ** s + 2, 20 * 4 ** s)
    assert np.allclose(np.linalg.norm(m.positions, axis=1), 1.0, atol=1e-6)
    assert np.array_equal(m.normals, m.positions)
    assert len(np.unique(np.round(m.positions, 5), axis=0)) == 642   # no duplicated vertices
    check_valid(m)


def test_icosphere_is_closed_outward_and_close_to_the_sphere_volume():
    m = icosphere(3)
    assert_watertight(m.indices)         # shared vertices: closed without welding
    v = signed_volume(m)
    assert 0.98 * 4 / 3 * np.pi < v < 4 / 3 * np.pi
    # Edge lengths fairly uniform (a geodesic sphere, not a UV sphere).
    e = np.linalg.norm(m.positions[m.indices[:, 0]] - m.positions[m.indices[:, 1]], axis=1)
    assert e.max() / e.min() < 1.5


def test_icosphere_uvs_and_tangents_are_spherical():
    m = icosphere(3)
    p = m.positions.astype(np.float64)
    u = 0.5 + np.arctan2(p[:, 0], p[:, 2]) / (2 * np.pi)
    v = 0.5 + np.arcsin(np.clip(p[:, 1], -1, 1)) / np.pi
    assert np.allclose(m.uvs[:, 0], u, atol=1e-6) and np.allclose(m.uvs[:, 1], v, atol=1e-6)
    # Tangents follow the increasing longitude, bitangents point north (w = +1).
    east = np.stack([p[:, 2], np.zeros(len(p)), -p[:, 0]], 1)
    away_from_poles = np.linalg.norm(east, axis=1) > 1e-3
    assert np.all((m.tangents[away_from_poles, :3] * east[away_from_poles]).sum(1) > 0)
    assert np.all(m.tangents[:, 3] == 1.0)
    b = np.cross(m.normals, m.tangents[:, :3])
    assert np.all(b[away_from_poles, 1] > 0)
    # Away from the u seam, each triangle's UV gradients agree with the frames.
    assert uv_frames_agree(m).mean() > 0.95


def test_icosphere_rejects_bad_subdivisions():
    with pytest.raises(ValueError):
        icosphere(-1)
    with pytest.raises(TypeError):
        icosphere(2.5)


@pytest.mark.parametrize("uv_scale", [1.0, 4.0])
def test_box_faces_uvs_and_frames(uv_scale):
    m = box(uv_scale)
    assert (m.vertex_count, m.triangle_count) == (24, 12)
    assert set(np.unique(m.positions)) == {-1.0, 1.0}
    check_valid(m)
    assert_watertight(weld(m))
    assert signed_volume(m) == pytest.approx(8.0)
    # Flat normals: every corner's normal is its triangle's normal.
    fn = triangle_normals(m)
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    for k in range(3):
        assert np.allclose(m.normals[m.indices[:, k]], fn, atol=1e-6)
    # u grows along the tangent and v along the bitangent, from 0 to uv_scale across each face.
    t = m.tangents[:, :3]
    b = m.tangents[:, 3:] * np.cross(m.normals, t)
    assert np.allclose(m.uvs[:, 0], ((m.positions * t).sum(1) + 1) / 2 * uv_scale, atol=1e-6)
    assert np.allclose(m.uvs[:, 1], ((m.positions * b).sum(1) + 1) / 2 * uv_scale, atol=1e-6)
    assert uv_frames_agree(m).all()
    # Side faces have v pointing up.
    side = np.abs(m.normals[:, 1]) < 0.5
    assert np.allclose(b[side], [0, 1, 0])


def test_box_scaled_as_the_ground():
    m = box()
    p = m.positions * np.float32([40, 10, 40])
    assert np.allclose(p.min(0), [-40, -10, -40]) and np.allclose(p.max(0), [40, 10, 40])
    with pytest.raises(ValueError):
        box(0.0)


def test_quad():
    m = quad()
    check_valid(m)
    assert np.array_equal(m.positions[:, 2], np.zeros(4, np.float32))
    assert np.allclose(m.normals, [0, 0, 1])
    assert np.all(triangle_normals(m)[:, 2] > 0)
    # UVs follow x, y: (0, 0) at the bottom left, (1, 1) at the top right.
    assert np.allclose(m.uvs, (m.positions[:, :2] + 1) / 2)
    assert uv_frames_agree(m).all()


def test_laser_bolt_shape_and_closure():
    m = laser_bolt()
    assert m.triangle_count == 84
    check_valid(m)
    lo, hi = m.positions.min(0), m.positions.max(0)
    assert np.allclose([lo[2], hi[2]], [-1.0, 1.0], atol=1e-6)
    r = np.hypot(m.positions[:, 0], m.positions[:, 1])
    assert r.max() == pytest.approx(0.06, abs=1e-6)
    assert_watertight(weld(m))
    # A 14-gon prism 1.6 long and two cones 0.2 high.
    a = polygon_area(14, 0.06)
    assert signed_volume(m) == pytest.approx(a * 1.6 + 2 * a * 0.2 / 3, rel=1e-4)
    assert uv_frames_agree(m).mean() > 0.95


# --------------------------------------------------------------------------------------------
# Normal maps from height maps
# --------------------------------------------------------------------------------------------

def test_normal_map_of_flat_height_points_straight_out():
    for wrap in (True, False):
        n = normal_map_from_height(np.full((8, 12), 0.7, np.float32), 5.0, wrap=wrap)
        assert n.shape == (8, 12, 3) and n.dtype == np.float32
        assert np.array_equal(n, np.broadcast_to(np.float32([0.5, 0.5, 1.0]), n.shape))


def test_normal_map_of_ramps_tilts_downhill():
    j = np.arange(16, dtype=np.float32)
    ramp_u = np.tile(0.1 * j, (10, 1))                 # rises toward +u (along a row)
    n = normal_map_from_height(ramp_u, 2.0, wrap=False)
    ref = np.array([-0.2, 0.0, 1.0]) / np.sqrt(1.04)
    assert np.allclose(n[:, 1:-1], ref * 0.5 + 0.5, atol=1e-6)
    assert np.all(n[..., 0] < 0.5) and np.allclose(n[..., 1], 0.5)
    # At the clamped borders the difference is one-sided: half the slope.
    edge = np.array([-0.1, 0.0, 1.0]) / np.sqrt(1.01)
    assert np.allclose(n[:, 0], edge * 0.5 + 0.5, atol=1e-6)
    ramp_v = ramp_u.T.copy()                          # rises toward +v (down the rows)
    n = normal_map_from_height(ramp_v, 2.0, wrap=False)
    assert np.all(n[..., 1] < 0.5) and np.allclose(n[..., 0], 0.5)
    # A stronger factor tilts further.
    assert np.all(normal_map_from_height(ramp_v, 4.0, wrap=False)[..., 1] < n[..., 1])


def test_normal_map_wraps_periodic_heights():
    k = 2 * np.pi / 32
    j = np.arange(32)
    h = np.tile(np.sin(k * j), (4, 1)).astype(np.float32)
    n = normal_map_from_height(h, 3.0, wrap=True) * 2 - 1
    slope = np.cos(k * j) * np.sin(k)              # exact central difference of a sine
    ref = np.stack([-3.0 * slope, np.zeros(32), np.ones(32)], 1)
    ref /= np.linalg.norm(ref, axis=1, keepdims=True)
    assert np.allclose(n[2], ref, atol=1e-6)
    assert np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-5)
    # (H, W, 1) is accepted; bad shapes are not.
    assert np.array_equal(normal_map_from_height(h[..., None], 3.0), normal_map_from_height(h, 3.0))
    with pytest.raises(ValueError):
        normal_map_from_height(np.zeros((4, 4, 3)), 1.0)
    with pytest.raises(ValueError):
        normal_map_from_height(np.full((4, 4), np.nan), 1.0)


# --------------------------------------------------------------------------------------------
# Ship
# --------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ship():
    return make_ship(0)


def texel(img: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Nearest texel at each UV, row 0 = v = 0."""
    h, w = img.shape[:2]
    c = np.clip(np.floor(uv[:, 0] * w).astype(int), 0, w - 1)
    r = np.clip(np.floor(uv[:, 1] * h).astype(int), 0, h - 1)
    return img[r, c]


def test_ship_counts_validity_and_orientation(ship):
    m, _ = ship
    assert m.triangle_count >= 7000
    check_valid(m)
    assert signed_volume(m) > 0
    assert uv_frames_agree(m).mean() > 0.97


def test_ship_is_deterministic(ship):
    m, tex = ship
    m2, tex2 = make_ship(0)
    assert same_bytes(m, m2)
    assert all(tex[k].tobytes() == tex2[k].tobytes() for k in tex)
    _, tex3 = make_ship(1)
    assert tex3["albedo"].tobytes() != tex["albedo"].tobytes()


def test_ship_has_the_originals_extent_nose_forward_engines_back(ship):
    m, tex = ship
    p = m.positions.astype(np.float64)
    extent = np.ptp(p, axis=0)
    # The original's model, 549 x 178 x 757 units (5.5 x 1.8 x 7.6 world units at its 0.01), +-10%.
    original = np.array([549.0, 178.0, 757.0])
    assert np.all(np.abs(extent / original - 1.0) <= 0.10), extent
    assert np.all(np.abs(extent * scene.SHIP_SCALE / [5.5, 1.8, 7.6] - 1.0) <= 0.10)
    assert np.allclose(p[:, 0].max(), -p[:, 0].min(), atol=1e-3)   # left-right symmetric
    nose = p[np.argmax(p[:, 2])]
    assert abs(nose[0]) < 1.0
    assert p[:, 2].min() == pytest.approx(ship_mod.TAIL_Z, abs=1e-3)   # the tail behind the origin
    glowing = texel(tex["emissive"], m.uvs).max(1) > 0.2
    assert glowing.sum() > 50
    # The glow is at the back (-Z), in the rearmost tenth of the hull, in two engines.
    assert np.all(p[glowing, 2] < p[:, 2].min() + 0.1 * extent[2])
    assert (p[glowing, 0] > 10).any() and (p[glowing, 0] < -10).any()
    right, left = ship_mod.engine_positions()
    assert right[0] > 10 and left[0] == -right[0] and right[2] < p[:, 2].min() + 0.1 * extent[2]


def test_ship_atlas_regions_do_not_overlap_and_hold_the_uvs(ship):
    m, tex = ship
    rects = np.array(list(ATLAS.values()))
    assert np.all(rects[:, :2] >= 0) and np.all(rects[:, 2:] <= 1)
    assert np.all(rects[:, 2] > rects[:, 0]) and np.all(rects[:, 3] > rects[:, 1])
    for i in range(len(rects)):
        for j in range(i + 1, len(rects)):
            a, b = rects[i], rects[j]
            overlap = min(a[2], b[2]) - max(a[0], b[0]) > 1e-9 and min(a[3], b[3]) - max(a[1], b[1]) > 1e-9
            assert not overlap, (list(ATLAS)[i], list(ATLAS)[j])
    # Every vertex lies in one region, at least a texel clear of its edges.
    texel_size = 1.0 / tex["albedo"].shape[0]
    uv = m.uvs.astype(np.float64)[:, None, :]
    inside = ((uv[..., 0] >= rects[:, 0] + texel_size) & (uv[..., 0] <= rects[:, 2] - texel_size)
              & (uv[..., 1] >= rects[:, 1] + texel_size) & (uv[..., 1] <= rects[:, 3] - texel_size))
    assert np.all(inside.sum(1) == 1)
    # Each triangle stays inside one region.
    region = np.argmax(inside, axis=1)
    assert np.all(region[m.indices[:, 0]] == region[m.indices[:, 1]])
    assert np.all(region[m.indices[:, 0]] == region[m.indices[:, 2]])
    assert len(np.unique(region)) == len(ATLAS)      # every region is used


def test_ship_textures_shapes_ranges_and_normal_map(ship):
    m, tex = ship
    channels = {"albedo": 3, "specular": 1, "emissive": 3, "height": 1, "normal": 3}
    assert set(tex) == set(channels)
    for k, c in channels.items():
        assert tex[k].shape == (512, 512, c) and tex[k].dtype == np.float32, k
        assert tex[k].min() >= 0.0 and tex[k].max() <= 1.0, k
    assert np.array_equal(tex["normal"], normal_map_from_height(tex["height"][..., 0],
                                                                 ship_mod.NORMAL_STRENGTH, wrap=True))
    # Panel lines are engraved: the height has grooves, and the normal map tilts there.
    h = tex["height"][..., 0]
    assert (h < 0.6).mean() > 0.02 and (h > 0.99).mean() > 0.3
    n = tex["normal"] * 2 - 1
    assert np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-5)
    assert (n[..., 2] < 0.9).mean() > 0.02
    # Emissive is black outside the nozzles and exhausts; the canopy is darker than the hull.
    emissive_parts = [r for k, r in ATLAS.items() if k.startswith(("nozzle", "exhaust"))]
    mask = np.zeros((512, 512), bool)
    for u0, v0, u1, v1 in emissive_parts:
        mask[round(v0 * 512):round(v1 * 512), round(u0 * 512):round(u1 * 512)] = True
    assert tex["emissive"][~mask].max() == 0.0
    assert tex["emissive"][mask].mean() > 0.3
    glow = tex["emissive"][mask]
    assert (glow[:, 0] > glow[:, 2] + 0.2).any() and (glow[:, 2] > glow[:, 0] + 0.2).any()  # orange, blue
    lum = tex["albedo"] @ np.float32([0.3, 0.59, 0.11])

    def region_mean(name):
        u0, v0, u1, v1 = ATLAS[name]
        return lum[round(v0 * 512):round(v1 * 512), round(u0 * 512):round(u1 * 512)].mean()
    assert region_mean("canopy") < 0.6 * region_mean("fuselage")


def test_ship_texture_rows_follow_v(ship):
    """Row 0 is v = 0: the exhaust discs' UVs (v near 0.7) sample their own glowing texels."""
    m, tex = ship
    u0, v0, u1, v1 = ATLAS["exhaust_r"]
    in_exhaust = ((m.uvs[:, 0] > u0) & (m.uvs[:, 0] < u1) & (m.uvs[:, 1] > v0) & (m.uvs[:, 1] < v1))
    assert in_exhaust.sum() > 10
    assert texel(tex["emissive"], m.uvs[in_exhaust]).max(1).min() > 0.3
    flipped = m.uvs[in_exhaust] * [1, -1] + [0, 1]
    assert texel(tex["emissive"], flipped).max() == 0.0


def test_ship_texture_size_option():
    with pytest.raises(ValueError):
        ship_mod.make_ship_textures(0, 300)
    with pytest.raises(ValueError):
        make_ship(-1)


# --------------------------------------------------------------------------------------------
# Bust
# --------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def bust():
    return make_bust(0)


def test_bust_counts_validity_and_closure(bust):
    m = bust
    assert m.triangle_count >= 13000
    assert m.triangle_count == 2 * bust_mod.COLUMNS * bust_mod.ROWS
    check_valid(m)
    assert_watertight(weld(m, 6))
    assert signed_volume(m) > 0
    assert uv_frames_agree(m).mean() > 0.97


def test_bust_is_deterministic_and_seeded(bust):
    assert same_bytes(bust, make_bust(0))
    assert not np.array_equal(make_bust(3).positions, bust.positions)


def test_bust_has_the_originals_extent_and_reads_as_head_and_shoulders(bust):
    p = bust.positions.astype(np.float64)
    extent = np.ptp(p, axis=0)
    # The original's model, 2.6 x 2.2 x 2.6 units (3.9 x 3.3 x 3.9 world units at its 1.5), +-10%.
    assert np.all(np.abs(extent / [2.6, 2.2, 2.6] - 1.0) <= 0.10), extent
    assert np.all(np.abs(extent * scene.HOLOGRAM_SCALE / [3.9, 3.3, 3.9] - 1.0) <= 0.10)
    assert p[:, 1].min() == pytest.approx(-bust_mod.BASE_DEPTH, abs=1e-5)   # the base, flat
    assert abs(p[:, 0].max() + p[:, 0].min()) < 1e-4          # centred on the vertical axis

    def half_width(y0, y1):
        sel = (p[:, 1] > y0) & (p[:, 1] < y1)
        return np.abs(p[sel, 0]).max()
    # Seen from the front, a head on a neck on broad shoulders over a flaring cloak: the neck
    # narrower than the head, the head under 40% of the shoulders, the hem widest.
    top = p[:, 1].max()
    shoulders = half_width(-0.1, 0.1)
    neck = half_width(0.25, 0.35)
    head = half_width(0.55, 0.9)
    assert neck < 0.85 * head < 0.4 * shoulders
    assert half_width(-0.9, -0.85) > shoulders
    assert top - 0.9 > 0.0 and head > 0.25                    # the head is no dot on top
    # The face looks along +Z: above the shoulders the foremost point is the nose, on the centre
    # line, below the eyes.
    upper = p[p[:, 1] > 0.2]
    tip = upper[np.argmax(upper[:, 2])]
    assert abs(tip[0]) < 0.02 and 0.4 < tip[1] < 0.7
    # Ears: at ear height the head sticks out sideways beyond the cranium above, behind the face.
    assert half_width(0.6, 0.75) > half_width(0.95, 1.1) + 0.02
    band = (p[:, 1] > 0.6) & (p[:, 1] < 0.75)
    assert p[band][np.argmax(np.abs(p[band, 0])), 2] < 0.05


# --------------------------------------------------------------------------------------------
# Digits
# --------------------------------------------------------------------------------------------

def segment_area(length: float) -> float:
    """A hexagonal segment: a bar of the given centre-line length shortened by the gaps at both
    ends, with its four corners cut at 45 degrees."""
    h = digits_mod.BAR / 2
    return (length - 2 * digits_mod.GAP) * digits_mod.BAR - 2 * h * h


def test_digits_closed_outward_and_of_the_right_volume():
    horizontal = digits_mod.WIDTH - digits_mod.BAR
    vertical = digits_mod.HEIGHT / 2 - digits_mod.BAR / 2
    digits = make_digits()
    assert len(digits) == 10
    for d, m in enumerate(digits):
        assert m.triangle_count >= 32
        check_valid(m)
        assert_watertight(weld(m))
        segs = digits_mod.SEGMENTS[d]
        n_h = sum(s in "adg" for s in segs)
        area = n_h * segment_area(horizontal) + (len(segs) - n_h) * segment_area(vertical)
        assert signed_volume(m) == pytest.approx(area * digits_mod.DEPTH, rel=1e-5), d
        assert uv_frames_agree(m).all()
        assert same_bytes(m, make_digit(d))


def test_digits_bounds_and_front_faces():
    half = np.array([digits_mod.WIDTH, digits_mod.HEIGHT, digits_mod.DEPTH]) / 2
    for d in range(10):
        m = make_digit(d)
        lo, hi = m.positions.min(0), m.positions.max(0)
        assert np.all(lo >= -half - 1e-6) and np.all(hi <= half + 1e-6)
        assert np.allclose([lo[2], hi[2]], [-half[2], half[2]])
        front = m.normals[:, 2] > 0.99
        assert np.allclose(m.positions[front, 2], half[2])
    eight = make_digit(8)
    assert np.allclose(eight.positions.min(0), -half)
    assert np.allclose(eight.positions.max(0), half)
    # At the game's scale the digits stand about as tall as the original's (0.7-0.8 units).
    assert 0.7 <= digits_mod.HEIGHT * scene.DIGIT_SCALE <= 0.8
    # Different digits differ (segment sets are distinct).
    shapes = {make_digit(d).positions.tobytes() for d in range(10)}
    assert len(shapes) == 10
    with pytest.raises(ValueError):
        make_digit(10)
    with pytest.raises(TypeError):
        make_digit(1.0)
