"""Swapping in a user's Wavefront OBJ model for the ship, the asteroid or the hologram.

The model is loaded with softgfx.obj (materials and their textures included), then moved and
scaled to stand where the procedural one stood:
- ship: nose toward +Z, +Y up; centred and scaled to the procedural ship's length;
- asteroid: centred and scaled to a unit radius (the displacement then shapes it as usual);
- hologram: standing on y = 0, centred on the Y axis, scaled to the procedural bust's height.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from softgfx.mesh import MeshData
from softgfx.obj import load_obj
from softgfx.pipeline import Mesh
from softgfx.texture import Texture

KINDS = ("ship", "asteroid", "hologram")


def _fit(md: MeshData, kind: str, reference: MeshData) -> MeshData:
    p = md.positions.astype(np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    ref = reference.positions.astype(np.float64)
    rlo, rhi = ref.min(axis=0), ref.max(axis=0)
    if kind == "asteroid":
        centre = (lo + hi) / 2
        radius = np.linalg.norm(p - centre, axis=1).max()
        q = (p - centre) / max(radius, 1e-12)
    elif kind == "ship":
        centre = (lo + hi) / 2
        q = (p - centre) * ((rhi[2] - rlo[2]) / max(hi[2] - lo[2], 1e-12)) + (rlo + rhi) / 2
    else:
        scale = (rhi[1] - rlo[1]) / max(hi[1] - lo[1], 1e-12)
        q = (p - [(lo[0] + hi[0]) / 2, lo[1], (lo[2] + hi[2]) / 2]) * scale + [0.0, rlo[1], 0.0]
    return MeshData(q.astype(np.float32), md.normals, md.uvs, md.tangents, md.indices)


def _texture(image, fallback_rgb, name, normal=False) -> Texture:
    from .assets import TEXTURE_STORAGE, flat_texture
    if image is not None:
        return Texture(image, filter="trilinear", name=name, storage=TEXTURE_STORAGE)
    value = (0.5, 0.5, 1.0) if normal else tuple(float(c) for c in np.asarray(fallback_rgb).reshape(-1)[:3])
    return flat_texture(value, name)


def load_custom_model(path: str | Path, kind: str, reference: MeshData) -> list[tuple[Mesh, dict]]:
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
    fitted = _fit(whole, kind, reference)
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
