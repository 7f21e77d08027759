"""Indexed triangle meshes as plain numpy arrays, and the per-vertex tangents normal mapping needs."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class MeshData:
    """An indexed triangle list; counter-clockwise triangles face the viewer (as in GL).

    positions (N,3), normals (N,3), uvs (N,2), tangents (N,4: xyz and the bitangent sign)
    are float32; indices (M,3) is int32.
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    tangents: np.ndarray
    indices: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.positions)
        for name, width in (("positions", 3), ("normals", 3), ("uvs", 2), ("tangents", 4)):
            a = np.ascontiguousarray(getattr(self, name), dtype=np.float32)
            if a.shape != (n, width):
                raise ValueError(f"MeshData.{name} must have shape ({n}, {width}), got {a.shape}")
            setattr(self, name, a)
        idx = np.ascontiguousarray(self.indices)
        if idx.ndim != 2 or idx.shape[1] != 3:
            raise ValueError(f"MeshData.indices must have shape (M, 3), got {idx.shape}")
        if not np.issubdtype(idx.dtype, np.integer):
            raise TypeError(f"MeshData.indices must be integers, got {idx.dtype}")
        if idx.size and (idx.min() < 0 or idx.max() >= n):
            raise ValueError(f"MeshData.indices must lie in [0, {n}), got [{idx.min()}, {idx.max()}]")
        self.indices = idx.astype(np.int32)

    @property
    def triangle_count(self) -> int:
        return len(self.indices)

    @property
    def vertex_count(self) -> int:
        return len(self.positions)

    @staticmethod
    def build(positions, indices, normals=None, uvs=None, tangents=None) -> "MeshData":
        """Fill in what is missing: smooth normals, zero UVs, tangents from the UVs."""
        p = np.asarray(positions, dtype=np.float32)
        idx = np.asarray(indices, dtype=np.int32).reshape(-1, 3)
        n = smooth_normals(p, idx) if normals is None else np.asarray(normals, np.float32)
        uv = np.zeros((len(p), 2), np.float32) if uvs is None else np.asarray(uvs, np.float32)
        t = compute_tangents(p, n, uv, idx) if tangents is None else np.asarray(tangents, np.float32)
        return MeshData(p, n, uv, t, idx)

    @staticmethod
    def concatenate(meshes: list["MeshData"]) -> "MeshData":
        offsets = np.cumsum([0] + [m.vertex_count for m in meshes[:-1]])
        return MeshData(
            np.concatenate([m.positions for m in meshes]),
            np.concatenate([m.normals for m in meshes]),
            np.concatenate([m.uvs for m in meshes]),
            np.concatenate([m.tangents for m in meshes]),
            np.concatenate([m.indices + o for m, o in zip(meshes, offsets)]),
        )


def _normalize_rows(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    length = np.sqrt((v.astype(np.float64) ** 2).sum(axis=1, keepdims=True))
    ok = length[:, 0] > 1e-20
    out = np.where(ok[:, None], v / np.where(ok[:, None], length, 1.0), fallback)
    return out.astype(np.float32)


def smooth_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (sums in a fixed order, so they are reproducible)."""
    p = positions.astype(np.float64)
    a, b, c = p[indices[:, 0]], p[indices[:, 1]], p[indices[:, 2]]
    face = np.cross(b - a, c - a)
    acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(acc, indices[:, k], face)
    return _normalize_rows(acc, np.array([0.0, 0.0, 1.0]))


def compute_tangents(positions, normals, uvs, indices) -> np.ndarray:
    """Per-vertex tangent frames from the UV parameterisation (Lengyel's method).

    Returns (N,4): the tangent, Gram-Schmidt orthogonalised against the normal, and in w the sign
    of the bitangent, so that bitangent = w * cross(normal, tangent).
    """
    p = np.asarray(positions, np.float64)
    n = np.asarray(normals, np.float64)
    uv = np.asarray(uvs, np.float64)
    i0, i1, i2 = indices[:, 0], indices[:, 1], indices[:, 2]
    e1, e2 = p[i1] - p[i0], p[i2] - p[i0]
    d1, d2 = uv[i1] - uv[i0], uv[i2] - uv[i0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    r = np.where(np.abs(det) > 1e-20, 1.0 / np.where(det == 0, 1.0, det), 0.0)[:, None]
    sdir = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
    tdir = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
    tan1 = np.zeros_like(p)
    tan2 = np.zeros_like(p)
    for k in (i0, i1, i2):
        np.add.at(tan1, k, sdir)
        np.add.at(tan2, k, tdir)
    t = tan1 - n * (n * tan1).sum(axis=1, keepdims=True)
    # Where the UVs give no direction, any vector perpendicular to the normal will do.
    helper = np.where(np.abs(n[:, 0:1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    fallback = np.cross(n, helper)
    fallback /= np.maximum(np.linalg.norm(fallback, axis=1, keepdims=True), 1e-20)
    t = _normalize_rows(t, fallback).astype(np.float64)
    w = np.where((np.cross(n, t) * tan2).sum(axis=1) < 0.0, -1.0, 1.0)
    return np.concatenate([t, w[:, None]], axis=1).astype(np.float32)
