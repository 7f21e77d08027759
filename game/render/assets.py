"""Everything the renderer draws with, built once: meshes uploaded, textures with their mipmaps.

Generated arrays are cached on disk (game.assets.cache, keyed by ASSET_VERSION and the seed), so a
second start skips the procedural generation.
"""
from __future__ import annotations

from softgfx.mesh import MeshData
from softgfx.pipeline import Mesh
from softgfx.texture import Texture

from ..assets import bust, digits, primitives, ship, textures
from ..assets.cache import cached
from .custom_models import load_custom_model
from .scene import GROUND_UV_REPEAT
from .texture_storage import TEXTURE_STORAGE, flat_texture

ASSET_VERSION = 3   # 3: the ship and the bust at the original's extents

MESH_FIELDS = ("positions", "normals", "uvs", "tangents", "indices")


def _mesh_arrays(md: MeshData) -> dict:
    return {f: getattr(md, f) for f in MESH_FIELDS}


def _mesh_from(arrays: dict, prefix: str) -> MeshData:
    return MeshData(*(arrays[f"{prefix}/{f}"] for f in MESH_FIELDS))


def _build_models(seed: int) -> dict:
    ship_mesh, ship_tex = ship.make_ship(seed)
    out = {"ship": _mesh_arrays(ship_mesh), "ship_tex": dict(ship_tex), "bust": _mesh_arrays(bust.make_bust(seed))}
    for d, md in enumerate(digits.make_digits()):
        out[f"digit{d}"] = _mesh_arrays(md)
    return out


def _build_textures(seed: int) -> dict:
    moon = textures.make_moon_ground(seed)
    rock = textures.make_asteroid_rock(seed)
    return {"moon": {"albedo": moon["albedo"], "normal": moon["normal"]},
            "rock": {"albedo": rock["albedo"], "normal": rock["normal"]},
            "sky": textures.make_sky(seed), "explosion": textures.make_explosion_sheet(seed),
            "crosshair": textures.make_crosshair()}


class GameAssets:
    """Meshes (softgfx Mesh) and textures (softgfx Texture) of the scene.

    `ship_obj`, `asteroid_obj`, `hologram_obj`: optional Wavefront OBJ files that replace the
    procedural models (see custom_models.py).
    """

    def __init__(self, seed: int = 0, ship_obj=None, asteroid_obj=None, hologram_obj=None):
        models = cached("models", ASSET_VERSION, seed, _build_models)
        tex = cached("textures", ASSET_VERSION, seed, _build_textures)
        ship_md = _mesh_from(models, "ship")
        bust_md = _mesh_from(models, "bust")
        self.ship = Mesh.from_meshdata(ship_md, "ship")
        self.bust = Mesh.from_meshdata(bust_md, "bust")
        self.digits = [Mesh.from_meshdata(_mesh_from(models, f"digit{d}"), f"digit {d}") for d in range(10)]
        ground = primitives.box(uv_scale=GROUND_UV_REPEAT)
        self.ground = Mesh.from_meshdata(ground, "ground")
        self.asteroid_base = Mesh.from_meshdata(primitives.icosphere(3), "asteroid base")
        self.quad = Mesh.from_meshdata(primitives.quad(), "quad")
        self.laser = Mesh.from_meshdata(primitives.laser_bolt(), "laser")

        def trilinear(a, name, wrap="repeat"):
            return Texture(a, filter="trilinear", wrap=wrap, name=name, storage=TEXTURE_STORAGE)

        self.ship_albedo = trilinear(models["ship_tex/albedo"], "ship albedo", "clamp_to_edge")
        self.ship_normal = trilinear(models["ship_tex/normal"], "ship normal", "clamp_to_edge")
        self.ship_specular = trilinear(models["ship_tex/specular"], "ship specular", "clamp_to_edge")
        self.ship_emissive = trilinear(models["ship_tex/emissive"], "ship emissive", "clamp_to_edge")
        self.moon_albedo = trilinear(tex["moon/albedo"], "moon albedo")
        self.moon_normal = trilinear(tex["moon/normal"], "moon normal")
        self.rock_albedo = trilinear(tex["rock/albedo"], "rock albedo")
        self.rock_normal = trilinear(tex["rock/normal"], "rock normal")
        self.sky = trilinear(tex["sky"], "sky", "clamp_to_edge")
        self.explosion = Texture(tex["explosion"], filter="bilinear", wrap="clamp_to_edge", name="explosion",
                                 storage=TEXTURE_STORAGE)
        self.crosshair = trilinear(tex["crosshair"], "crosshair", "clamp_to_edge")
        self.white = flat_texture((1.0, 1.0, 1.0, 1.0), "white")
        self.black = flat_texture((0.0, 0.0, 0.0, 0.0), "black")
        self.flat_normal = flat_texture((0.5, 0.5, 1.0), "flat normal")
        # The ship is drawn part by part (one part per material); the procedural ship is one part.
        self.ship_parts = [(self.ship, {"albedo": self.ship_albedo, "normal": self.ship_normal,
                                        "specular": self.ship_specular, "emissive": self.ship_emissive})]
        if ship_obj is not None:
            self.ship_parts = load_custom_model(ship_obj, "ship")
            self.ship = self.ship_parts[0][0] if len(self.ship_parts) == 1 else Mesh.from_meshdata(
                MeshData.concatenate([_meshdata_of(m) for m, _ in self.ship_parts]), "ship")
        if asteroid_obj is not None:
            mesh, textures = load_custom_model(asteroid_obj, "asteroid")[0]
            self.asteroid_base = mesh
            self.rock_albedo, self.rock_normal = textures["albedo"], textures["normal"]
        if hologram_obj is not None:
            parts = load_custom_model(hologram_obj, "hologram")
            self.bust = parts[0][0] if len(parts) == 1 else Mesh.from_meshdata(
                MeshData.concatenate([_meshdata_of(m) for m, _ in parts]), "hologram")


def _meshdata_of(mesh: Mesh) -> MeshData:
    a = mesh.attributes
    return MeshData(a[:, 0:3], a[:, 3:6], a[:, 6:8], a[:, 8:12], mesh.indices)
