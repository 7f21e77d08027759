"""Procedural primitive meshes: icosphere, box, quad, laser bolt, and the grid/lathe builders.

Every builder returns a `softgfx.mesh.MeshData` (float32 attributes, int32 indices) whose triangles
wind counter-clockwise seen from outside (GL convention, right-handed, +Y up). Nothing is random
here; the same arguments always give identical arrays.

`grid_surface` and `lathe` are the two shape builders the ship, the bust and the laser share:
a grid of closed rings (a tube, optionally closed by a point at either end) and a surface of
revolution about the Z axis built from a (radius, z) profile.
"""
from __future__ import annotations

import numpy as np

from softgfx.mesh import MeshData, compute_tangents, smooth_normals

__all__ = ["icosphere", "box", "quad", "laser_bolt", "grid_surface", "lathe", "remap_uvs", "smooth_keys"]


# --------------------------------------------------------------------------------------------
# Icosphere
# --------------------------------------------------------------------------------------------

def _icosahedron() -> tuple[np.ndarray, np.ndarray]:
    """The 12 unit vertices and 20 faces of a regular icosahedron, faces wound outward."""
    phi = (1.0 + np.sqrt(5.0)) / 2.0
    v = np.array([
        [-1, phi, 0], [1, phi, 0], [-1, -phi, 0], [1, -phi, 0],
        [0, -1, phi], [0, 1, phi], [0, -1, -phi], [0, 1, -phi],
        [phi, 0, -1], [phi, 0, 1], [-phi, 0, -1], [-phi, 0, 1],
    ], dtype=np.float64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    # The 20 faces as the triples of mutually adjacent vertices (edge length 2 before normalising).
    d = np.linalg.norm(v[:, None, :] - v[None, :, :], axis=2)
    edge = np.isclose(d, d[d > 1e-9].min())
    faces = [(i, j, k) for i in range(12) for j in range(i + 1, 12) for k in range(j + 1, 12)
             if edge[i, j] and edge[j, k] and edge[i, k]]
    f = np.array(faces, dtype=np.int64)
    return v, _orient_outward(v, f)


def _orient_outward(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Swap two corners of every face of a convex, origin-centred mesh whose normal points inward."""
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    inward = (n * v[f].sum(axis=1)).sum(axis=1) < 0.0
    f = f.copy()
    f[inward] = f[inward][:, [0, 2, 1]]
    return f


def _subdivide(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split each triangle in four at its edge midpoints (shared edges get one midpoint)."""
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    unique, inverse = np.unique(key, axis=0, return_inverse=True)
    mid = v[unique[:, 0]] + v[unique[:, 1]]
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    m = inverse.reshape(3, len(f)).T + len(v)  # midpoint ids of edges 01, 12, 20
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    m01, m12, m20 = m[:, 0], m[:, 1], m[:, 2]
    new = np.concatenate([
        np.stack([a, m01, m20], 1), np.stack([b, m12, m01], 1),
        np.stack([c, m20, m12], 1), np.stack([m01, m12, m20], 1),
    ])
    return np.concatenate([v, mid]), new


def icosphere(subdivisions: int = 3) -> MeshData:
    """A unit-radius icosphere: 10*4^s+2 shared vertices, 20*4^s triangles (642 / 1,280 at s=3).

    Normals equal positions. UVs are spherical, u = 0.5 + atan2(x, z) / 2pi, v = 0.5 + asin(y) / pi.
    The vertices are shared (no seam duplication, to keep the 642 count of the original), so the
    triangles that straddle the u = 0 / 1 seam (at -Z, x ~ 0) interpolate u across the whole texture
    in a thin strip: an accepted artefact. Tangents are analytic (d position / d u: the direction
    of increasing longitude, (z, 0, -x) normalised; +X at the two poles) with w = +1, so the seam
    does not disturb normal mapping.
    """
    if not isinstance(subdivisions, (int, np.integer)) or isinstance(subdivisions, bool):
        raise TypeError(f"icosphere: subdivisions must be an int, got {type(subdivisions).__name__}")
    if not 0 <= subdivisions <= 7:
        raise ValueError(f"icosphere: subdivisions must be in [0, 7], got {subdivisions}")
    v, f = _icosahedron()
    for _ in range(int(subdivisions)):
        v, f = _subdivide(v, f)
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    uv = np.stack([0.5 + np.arctan2(x, z) / (2.0 * np.pi),
                   0.5 + np.arcsin(np.clip(y, -1.0, 1.0)) / np.pi], axis=1)
    t = np.stack([z, np.zeros_like(x), -x], axis=1)
    tl = np.linalg.norm(t, axis=1, keepdims=True)
    t = np.where(tl > 1e-9, t / np.where(tl > 1e-9, tl, 1.0), [[1.0, 0.0, 0.0]])
    tangents = np.concatenate([t, np.ones((len(v), 1))], axis=1)
    return MeshData(v, v, uv, tangents, f.astype(np.int32))


# --------------------------------------------------------------------------------------------
# Box and quad
# --------------------------------------------------------------------------------------------

# (normal, tangent = direction of increasing u); the bitangent (increasing v) is normal x tangent.
_BOX_FACES = (
    ((1, 0, 0), (0, 0, -1)), ((-1, 0, 0), (0, 0, 1)),
    ((0, 1, 0), (1, 0, 0)), ((0, -1, 0), (1, 0, 0)),
    ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (-1, 0, 0)),
)


def box(uv_scale: float = 1.0) -> MeshData:
    """The cube [-1, 1]^3: 24 vertices (4 per face, flat normals), 12 triangles.

    Each face's UVs run from (0, 0) to (uv_scale, uv_scale), u along the face's tangent, v along
    normal x tangent (on the side faces v points up); tangents have w = +1.
    """
    uv_scale = float(uv_scale)
    if not np.isfinite(uv_scale) or uv_scale <= 0.0:
        raise ValueError(f"box: uv_scale must be a positive finite number, got {uv_scale}")
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)
    pos, nor, uv, tan, idx = [], [], [], [], []
    for face, (n, t) in enumerate(_BOX_FACES):
        n, t = np.array(n, np.float64), np.array(t, np.float64)
        b = np.cross(n, t)
        pos.append(n + corners[:, :1] * t + corners[:, 1:] * b)
        nor.append(np.repeat(n[None], 4, 0))
        uv.append((corners + 1.0) * 0.5 * uv_scale)
        tan.append(np.repeat(np.append(t, 1.0)[None], 4, 0))
        o = 4 * face
        idx += [[o, o + 1, o + 2], [o, o + 2, o + 3]]
    return MeshData(np.concatenate(pos), np.concatenate(nor), np.concatenate(uv),
                    np.concatenate(tan), np.array(idx, np.int32))


def quad() -> MeshData:
    """The square [-1, 1]^2 at z = 0 facing +Z; UV (0, 0) bottom-left to (1, 1) top-right."""
    p = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    n = np.tile(np.float32([0, 0, 1]), (4, 1))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    t = np.tile(np.float32([1, 0, 0, 1]), (4, 1))
    return MeshData(p, n, uv, t, np.array([[0, 1, 2], [0, 2, 3]], np.int32))


# --------------------------------------------------------------------------------------------
# Grid surfaces and lathes
# --------------------------------------------------------------------------------------------

def smooth_keys(x, xp, fp):
    """Cubic Hermite interpolation through key values (Catmull-Rom slopes, non-uniform keys)."""
    x, xp, fp = (np.asarray(a, np.float64) for a in (x, xp, fp))
    m = np.empty_like(fp)
    m[1:-1] = (fp[2:] - fp[:-2]) / (xp[2:] - xp[:-2])
    m[0] = (fp[1] - fp[0]) / (xp[1] - xp[0])
    m[-1] = (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
    i = np.clip(np.searchsorted(xp, x) - 1, 0, len(xp) - 2)
    h = xp[i + 1] - xp[i]
    t = np.clip((x - xp[i]) / h, 0.0, 1.0)
    t2, t3 = t * t, t * t * t
    return ((2 * t3 - 3 * t2 + 1) * fp[i] + (t3 - 2 * t2 + t) * h * m[i]
            + (-2 * t3 + 3 * t2) * fp[i + 1] + (t3 - t2) * h * m[i + 1])


def remap_uvs(uv: np.ndarray, rect) -> np.ndarray:
    """Map UVs in [0, 1]^2 into the atlas rectangle rect = (u0, v0, u1, v1)."""
    u0, v0, u1, v1 = (float(c) for c in rect)
    uv = np.asarray(uv, np.float64)
    return np.stack([u0 + uv[:, 0] * (u1 - u0), v0 + uv[:, 1] * (v1 - v0)], axis=1)


def grid_surface(points, uv_rect=(0.0, 0.0, 1.0, 1.0), start_pole=None, end_pole=None,
                 normals=None, ring_v=None) -> MeshData:
    """A tube through K closed rings of S points each, optionally capped by a point at either end.

    points: (K, S, 3). Ring k is closed (its last point joins its first). With d_s the direction
    along a ring and d_k the direction from ring k to ring k+1, the front side (CCW) of the surface
    is d_s x d_k; e.g. rings counter-clockwise seen from +Z, stacked toward +Z, face outward.
    start_pole / end_pole: optional (3,) points joined by a fan to ring 0 / ring K-1, which closes
    the tube. normals: optional (K, S, 3) ring normals and (3,) pole normals as a tuple
    (ring_normals, start_normal, end_normal); by default they are smooth normals of the welded grid.

    The seam column is duplicated (S+1 columns, u = s/S) and each pole is one vertex per fan
    triangle (u at the triangle's middle) so UVs are continuous; normals come from the welded grid,
    so the seam does not show in the shading. v runs from 0 (start pole or ring 0) to 1 evenly per
    ring, or ring_v gives each ring its v (K increasing values in (0, 1) with poles, [0, 1]
    without); (u, v) are then mapped into uv_rect. Tangents from the UVs (Lengyel).
    """
    p = np.asarray(points, np.float64)
    if p.ndim != 3 or p.shape[2] != 3 or p.shape[0] < 1 or p.shape[1] < 3:
        raise ValueError(f"grid_surface: points must have shape (K>=1, S>=3, 3), got {p.shape}")
    K, S = p.shape[:2]
    if K < 2 and (start_pole is None or end_pole is None):
        raise ValueError("grid_surface: a single ring needs both poles")
    poles = [q for q in (start_pole, end_pole) if q is not None]
    welded = np.concatenate([p.reshape(-1, 3)] + [np.asarray(q, np.float64)[None] for q in poles])
    sp = K * S if start_pole is not None else -1
    ep = K * S + (start_pole is not None) if end_pole is not None else -1

    # Welded topology.
    k, s = np.meshgrid(np.arange(K - 1), np.arange(S), indexing="ij")
    a, b = k * S + s, k * S + (s + 1) % S
    c, d = (k + 1) * S + (s + 1) % S, (k + 1) * S + s
    tris = [np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], 2).reshape(-1, 3)]
    ring = np.arange(S)
    if start_pole is not None:
        tris.insert(0, np.stack([np.full(S, sp), (ring + 1) % S, ring], 1))
    if end_pole is not None:
        last = (K - 1) * S
        tris.append(np.stack([last + ring, last + (ring + 1) % S, np.full(S, ep)], 1))
    welded_idx = np.concatenate(tris).astype(np.int64)

    if normals is None:
        wn = smooth_normals(welded, welded_idx).astype(np.float64)
    else:
        rn, sn, en = normals
        parts = [np.asarray(rn, np.float64).reshape(-1, 3)]
        if start_pole is not None:
            parts.append(np.asarray(sn, np.float64)[None])
        if end_pole is not None:
            parts.append(np.asarray(en, np.float64)[None])
        wn = np.concatenate(parts)
        wn /= np.maximum(np.linalg.norm(wn, axis=1, keepdims=True), 1e-20)

    # Expanded vertices: K rings of S+1 columns, then S start-pole copies, then S end-pole copies.
    n_rows = K + (start_pole is not None) + (end_pole is not None)
    row0 = 1 if start_pole is not None else 0
    if ring_v is None:
        vk = (np.arange(K) + row0) / max(n_rows - 1, 1)
    else:
        vk = np.asarray(ring_v, np.float64)
        if vk.shape != (K,) or np.any(np.diff(vk) <= 0.0) or vk.min() < 0.0 or vk.max() > 1.0:
            raise ValueError("grid_surface: ring_v must be K increasing values in [0, 1]")
    kk, ss = np.meshgrid(np.arange(K), np.arange(S + 1), indexing="ij")
    src = [(kk * S + ss % S).reshape(-1)]
    uv = [np.stack([(ss / S).reshape(-1), vk[kk].reshape(-1)], 1)]
    mid_u = (np.arange(S) + 0.5) / S
    if start_pole is not None:
        src.append(np.full(S, sp))
        uv.append(np.stack([mid_u, np.zeros(S)], 1))
    if end_pole is not None:
        src.append(np.full(S, ep))
        uv.append(np.stack([mid_u, np.ones(S)], 1))
    src = np.concatenate(src)
    uv = remap_uvs(np.concatenate(uv), uv_rect)

    W = S + 1
    k, s = np.meshgrid(np.arange(K - 1), np.arange(S), indexing="ij")
    a, b, c, d = k * W + s, k * W + s + 1, (k + 1) * W + s + 1, (k + 1) * W + s
    body = np.stack([np.stack([a, b, c], -1), np.stack([a, c, d], -1)], 2).reshape(-1, 3)
    out = [body]
    base = K * W
    if start_pole is not None:
        out.insert(0, np.stack([base + ring, ring + 1, ring], 1))
        base += S
    if end_pole is not None:
        last = (K - 1) * W
        out.append(np.stack([last + ring, last + ring + 1, base + ring], 1))
    idx = np.concatenate(out).astype(np.int32)

    pos, nor = welded[src], wn[src]
    tan = compute_tangents(pos, nor, uv, idx)
    return MeshData(pos, nor, uv, tan, idx)


def lathe(radii, zs, segments: int, center=(0.0, 0.0), uv_rect=(0.0, 0.0, 1.0, 1.0),
          start_angle: float = -np.pi / 2) -> MeshData:
    """A surface of revolution about the axis x = center[0], y = center[1] (parallel to Z).

    The profile (radii[i], zs[i]) is walked in order; the surface faces the side to the right of
    the walking direction in the (r, z) half-plane, i.e. its normal is (dz, -dr): a profile walked
    toward +z at r > 0 faces away from the axis. A radius of 0 at the first or last point closes
    that end with a pole. Rings run counter-clockwise seen from +Z starting at start_angle (the
    default puts the UV seam underneath, at -Y). Normals are analytic from the profile (one-sided
    differences at its ends, so separate lathe pieces give crisp creases); u goes around, v along
    the profile in proportion to its arc length.
    """
    r = np.asarray(radii, np.float64)
    z = np.asarray(zs, np.float64)
    if r.ndim != 1 or r.shape != z.shape or len(r) < 2:
        raise ValueError("lathe: radii and zs must be 1-D arrays of the same length >= 2")
    if np.any(r < 0.0) or np.any(r[1:-1] <= 0.0):
        raise ValueError("lathe: radii must be > 0 except possibly at the two ends")
    if not isinstance(segments, (int, np.integer)) or segments < 3:
        raise ValueError(f"lathe: segments must be an int >= 3, got {segments}")
    # Profile normals in (r, z): perpendicular to the profile direction, facing right of it.
    dr, dz = np.gradient(r), np.gradient(z)
    nr, nz = dz, -dr
    ln = np.maximum(np.hypot(nr, nz), 1e-20)
    nr, nz = nr / ln, nz / ln
    theta = start_angle + 2.0 * np.pi * np.arange(segments) / segments
    cos, sin = np.cos(theta), np.sin(theta)
    cx, cy = float(center[0]), float(center[1])

    def rings(rr, zz, nnr, nnz):
        pts = np.stack(np.broadcast_arrays(cx + rr[:, None] * cos, cy + rr[:, None] * sin,
                                           zz[:, None] + 0 * cos), -1)
        nrm = np.stack(np.broadcast_arrays(nnr[:, None] * cos, nnr[:, None] * sin,
                                           nnz[:, None] + 0 * cos), -1)
        return pts, nrm

    lo = 1 if r[0] == 0.0 else 0
    hi = len(r) - 1 if r[-1] == 0.0 else len(r)
    pts, nrm = rings(r[lo:hi], z[lo:hi], nr[lo:hi], nz[lo:hi])
    start = (cx, cy, z[0]) if lo else None
    end = (cx, cy, z[-1]) if hi < len(r) else None
    axial = lambda i: np.array([0.0, 0.0, np.sign(nz[i]) or 1.0])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    if arc[-1] <= 0.0 or np.any(np.diff(arc) <= 0.0):
        raise ValueError("lathe: consecutive profile points must differ")
    return grid_surface(pts, uv_rect, start, end, normals=(nrm, axial(0), axial(-1)),
                        ring_v=arc[lo:hi] / arc[-1])


def laser_bolt(segments: int = 14) -> MeshData:
    """A laser bolt along the Z axis, pointing toward -Z: a cylinder of radius 0.06 with pointed
    caps, from z = -1 to z = +1 (length 2). With 14 segments: 84 triangles, closed."""
    radii = np.array([0.0, 0.06, 0.06, 0.06, 0.0])
    zs = np.array([-1.0, -0.8, 0.0, 0.8, 1.0])
    return lathe(radii, zs, segments)
