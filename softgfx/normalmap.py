"""Tangent-space normal maps derived from height maps by image processing.

The convention matches softgfx's textures and MeshData tangents: row 0 of an image is v = 0,
columns run along +u; the tangent points toward +u, the bitangent toward +v, the normal out of the
surface. A height that rises toward +u tilts the normal toward -u (its red channel drops below 0.5).
"""
from __future__ import annotations

import numpy as np

__all__ = ["normal_map_from_height"]


def normal_map_from_height(height, strength: float = 1.0, wrap: bool = True) -> np.ndarray:
    """A (H, W, 3) float32 normal map in [0, 1] encoding (n * 0.5 + 0.5) from an (H, W) height map.

    Slopes are central differences in height units per texel, dh/du along the columns and dh/dv
    along the rows; the normal is normalize(-strength * dh/du, -strength * dh/dv, 1). With wrap the
    image tiles (differences wrap around the borders, as for a repeating texture); without it the
    border texels are repeated outward. An (H, W, 1) height is accepted too.
    """
    h = np.asarray(height)
    if h.ndim == 3 and h.shape[2] == 1:
        h = h[:, :, 0]
    if h.ndim != 2 or h.shape[0] < 1 or h.shape[1] < 1:
        raise ValueError(f"normal_map_from_height: height must be (H, W) or (H, W, 1), got {h.shape}")
    if h.dtype.kind not in "fiu":
        raise TypeError(f"normal_map_from_height: height must be numeric, got {h.dtype}")
    strength = float(strength)
    if not np.isfinite(strength):
        raise ValueError(f"normal_map_from_height: strength must be finite, got {strength}")
    h = h.astype(np.float64)
    if not np.all(np.isfinite(h)):
        raise ValueError("normal_map_from_height: height contains NaN or infinity")
    if wrap:
        du = 0.5 * (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1))
        dv = 0.5 * (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0))
    else:
        p = np.pad(h, 1, mode="edge")
        du = 0.5 * (p[1:-1, 2:] - p[1:-1, :-2])
        dv = 0.5 * (p[2:, 1:-1] - p[:-2, 1:-1])
    n = np.stack([-strength * du, -strength * dv, np.ones_like(h)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return (n * 0.5 + 0.5).astype(np.float32)
