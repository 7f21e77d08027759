"""Swapping in a user's Wavefront OBJ model for the ship, the asteroid or the hologram.

The model is loaded with softgfx.obj (materials and their textures included), then scaled
uniformly to the size of the original program's model, so that the original's own files land
where the original drew them (its ship OBJ, fitted by length, comes out at exactly its scale):
- ship: nose toward +Z, +Y up; scaled to the original ship's length (game.assets.ship.EXTENT);
- hologram: facing +Z, +Y up; scaled to the original bust's height (game.assets.bust.EXTENT);
- asteroid: centred and scaled to a unit radius, the original's base sphere (the displacement
  then shapes it as usual).
The ship and the hologram keep their own origin as the point they are placed and turned about,
as the original program drew its models; a model whose bounding box does not hold its origin is
centred on its box first. A missing or unreadable texture falls back to the material's scalar
colour (Kd, Ks, Ke; the flat normal for a normal map), as softgfx.obj leaves it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from softgfx.mesh import MeshData
from softgfx.obj import load_obj
from softgfx.pipeline import Mesh
from softgfx.texture import Texture

from ..assets import bust, ship
from .texture_storage import TEXTURE_STORAGE, flat_texture

KINDS = ("ship", "asteroid", "hologram")
# The axis each kind is fitted along and the original model's extent on it.
FIT_AXIS = {"ship": (2, ship.EXTENT[2]), "hologram": (1, bust.EXTENT[1])}


def fit_model(md: MeshData, kind: str) -> MeshData:
    """The mesh scaled (and, for an asteroid or a model away from its origin, moved) for `kind`.
    ValueError for a model with no size to fit (a point, or flat along the fitted axis)."""
    p = md.positions.astype(np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre = (lo + hi) / 2
    if kind == "asteroid":
        radius = np.linalg.norm(p - centre, axis=1).max()
        if not radius > 0.0:
            raise ValueError("all its vertices are at one point")
        q = (p - centre) / radius
    else:
        axis, extent = FIT_AXIS[kind]
        size = hi[axis] - lo[axis]
        if not size > 0.0:
            raise ValueError(f"it has no extent along {'xyz'[axis]} to fit")
        pivot = np.zeros(3) if ((lo <= 0.0) & (hi >= 0.0)).all() else centre
        q = (p - pivot) * (extent / size)
    return MeshData(q.astype(np.float32), md.normals, md.uvs, md.tangents, md.indices)


def _texture(image, fallback_rgb, name, normal=False) -> Texture:
    if image is not None:
        return Texture(image, filter="trilinear", name=name, storage=TEXTURE_STORAGE)
    value = (0.5, 0.5, 1.0) if normal else tuple(float(c) for c in np.asarray(fallback_rgb).reshape(-1)[:3])
    return flat_texture(value, name)


def load_custom_model(path: str | Path, kind: str) -> list[tuple[Mesh, dict]]:
    """[(mesh, textures)] per material of the OBJ at `path`, fitted for `kind` (see module docstring).

    textures: albedo, specular, emissive, normal (softgfx Textures; flat defaults where the material
    has no map). Raises softgfx.obj.ObjError (a ValueError naming the file and line) for a bad file.
    """
    if kind not in KINDS:
        raise ValueError(f"custom model kind must be one of {KINDS}, got {kind!r}")
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{kind} model {path}: no such file")
    parts = [p for p in load_obj(path) if p.mesh.triangle_count]
    if not parts:
        raise ValueError(f"{kind} model {path}: it has no faces")
    whole = MeshData.concatenate([p.mesh for p in parts])
    try:
        fitted = fit_model(whole, kind)
    except ValueError as e:
        raise ValueError(f"{kind} model {path}: {e}") from None
    out, start = [], 0
    for part in parts:
        n = part.mesh.vertex_count
        md = MeshData(fitted.positions[start:start + n], part.mesh.normals, part.mesh.uvs, part.mesh.tangents,
                      part.mesh.indices)
        start += n
        m = part.material
        tex = {"albedo": _texture(m.map_Kd, m.Kd, f"{part.name} albedo"),
               "specular": _texture(m.map_Ks, m.Ks, f"{part.name} specular"),
               "emissive": _texture(m.map_Ke, m.Ke, f"{part.name} emissive"),
               "normal": _texture(m.map_Bump, None, f"{part.name} normal", normal=True)}
        out.append((Mesh.from_meshdata(md, f"{kind}: {part.name}"), tex))
    return out
