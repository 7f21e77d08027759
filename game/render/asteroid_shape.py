"""The asteroids' procedural shape: the original vertex stage's displacement, in local space.

For each vertex of the unit icosphere (REFERENCE.md, 'Asteroids'):
    noise = -turbulence(0.5 normal)                        (period 10)
    low   = 5 p1 pnoise(0.05 p3 pos, period 100)
    high  = 3 p2 pnoise(0.15 p4 pos, period 90)
    displacement = 1.8 noiseK noise + max(0.8 (low + high), 1.0)
    position = pos + normal |displacement|
All of it depends only on the asteroid's random terms, never on time, so the vertex stage's local-space
part runs once when an asteroid is (re)spawned instead of on every frame and every pass: the result
is the same, at 1/100 of the cost. The per-frame vertex stage then transforms the displaced mesh.
Normals are recomputed from the displaced surface (the lumps are lit), tangents re-orthogonalised.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from softgfx.jit import kernel
from softgfx.mesh import smooth_normals
from softgfx.noise import pnoise3, turbulence

f32 = np.float32


@kernel(parallel=True)
def displace(positions, normals, p1, p2, p3, p4, noise_k, out_pos, out_noise):
    for i in prange(positions.shape[0]):
        x, y, z = positions[i, 0], positions[i, 1], positions[i, 2]
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        noise = -turbulence(f32(0.5) * nx, f32(0.5) * ny, f32(0.5) * nz, f32(10.0))
        a = f32(0.05) * p3
        low = f32(5.0) * p1 * pnoise3(a * x, a * y, a * z, f32(100.0), f32(100.0), f32(100.0))
        b = f32(0.15) * p4
        high = f32(3.0) * p2 * pnoise3(b * x, b * y, b * z, f32(90.0), f32(90.0), f32(90.0))
        d = abs(f32(1.8) * noise_k * noise + max(f32(0.8) * (low + high), f32(1.0)))
        out_pos[i, 0] = x + nx * d
        out_pos[i, 1] = y + ny * d
        out_pos[i, 2] = z + nz * d
        out_noise[i] = noise


def asteroid_attributes(base_attrs: np.ndarray, indices: np.ndarray, p, noise_k: float) -> np.ndarray:
    """Attributes (N, 13) of one asteroid: the displaced MeshData layout plus the noise column."""
    n = base_attrs.shape[0]
    pos = np.empty((n, 3), np.float32)
    noise = np.empty(n, np.float32)
    displace(base_attrs[:, 0:3].copy(), base_attrs[:, 3:6].copy(), f32(p[0]), f32(p[1]), f32(p[2]), f32(p[3]),
             f32(noise_k), pos, noise)
    normals = smooth_normals(pos, indices)
    t = base_attrs[:, 8:11].astype(np.float64)
    t -= normals * (normals * t).sum(axis=1, keepdims=True)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    out = np.empty((n, 13), np.float32)
    out[:, 0:3] = pos
    out[:, 3:6] = normals
    out[:, 6:8] = base_attrs[:, 6:8]
    out[:, 8:11] = t
    out[:, 11] = base_attrs[:, 11]
    out[:, 12] = noise
    return out
