"""Basic shapes as MeshData: a cube, a UV sphere and a plane (counter-clockwise seen from outside)."""
from __future__ import annotations

import numpy as np

from .mesh import MeshData

# (normal, u axis, v axis) of the cube's six faces; u x v = normal keeps them counter-clockwise.
_FACES = [((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
          ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
          ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]


def cube(uv_scale: float = 1.0) -> MeshData:
    """The cube [-1, 1]^3: 24 vertices (flat normals), UVs 0..uv_scale on every face."""
    pos, nrm, uvs, idx = [], [], [], []
    for n, a, b in _FACES:
        n, a, b = (np.asarray(v, np.float64) for v in (n, a, b))
        base = len(pos)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(n + su * a + sv * b)
            nrm.append(n)
            uvs.append(((su + 1) / 2 * uv_scale, (sv + 1) / 2 * uv_scale))
        idx += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return MeshData.build(np.array(pos), np.array(idx), normals=np.array(nrm), uvs=np.array(uvs))


def uv_sphere(segments: int = 32, rings: int = 16) -> MeshData:
    """A unit sphere on a latitude-longitude grid (u around, v from the south to the north pole)."""
    if segments < 3 or rings < 2:
        raise ValueError("uv_sphere needs at least 3 segments and 2 rings")
    u = np.linspace(0.0, 1.0, segments + 1)
    v = np.linspace(0.0, 1.0, rings + 1)
    U, V = np.meshgrid(u, v)
    theta, phi = U * 2 * np.pi, (V - 0.5) * np.pi
    p = np.stack([np.cos(phi) * np.sin(theta), np.sin(phi), np.cos(phi) * np.cos(theta)], -1).reshape(-1, 3)
    idx = []
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b, c, d = a + 1, a + segments + 1, a + segments + 2
            if r > 0:
                idx.append([a, b, d])
            if r < rings - 1:
                idx.append([a, d, c])
    uvs = np.stack([U.ravel(), V.ravel()], -1)
    return MeshData.build(p, np.array(idx), normals=p, uvs=uvs)


def plane(size: float = 1.0, divisions: int = 1, uv_scale: float = 1.0) -> MeshData:
    """The square [-size, size]^2 in the xz plane at y = 0 facing +y, split into divisions^2 quads."""
    t = np.linspace(-size, size, divisions + 1)
    X, Z = np.meshgrid(t, -t)
    p = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], -1)
    n = divisions + 1
    idx = []
    for j in range(divisions):
        for i in range(divisions):
            a = j * n + i
            idx += [[a, a + n + 1, a + n], [a, a + 1, a + n + 1]]
    uvs = (p[:, [0, 2]] * [1, -1] / size + 1) / 2 * uv_scale
    return MeshData.build(p, np.array(idx), normals=np.tile([0.0, 1.0, 0.0], (len(p), 1)), uvs=uvs)
