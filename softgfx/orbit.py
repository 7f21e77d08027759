"""The orbit scene: a textured, normal-mapped, shadowed scene of more than 50,000 triangles seen by
a camera that circles it, so that every frame redraws every pixel. It stands for a user's own
moving scene (the game's camera is fixed); `python -m bench --scene orbit` times it.

    scene = OrbitScene(806, 453, Pipeline(profiler=prof))
    fb = scene.frame(k)     # the light's depth map, then the lit scene; the same k, the same bytes

A finely tessellated sphere (the triangle count), a cube and a floor, all drawn by
softgfx.programs.lit_mapped (Blinn-Phong, a tangent-space normal map, 3x3 PCF) after a depth-only
pass from the light; the camera turns once every TURN_FRAMES frames.
"""
from __future__ import annotations

import math

import numpy as np

from . import shapes, transform
from .pipeline import Mesh, Pipeline
from .programs import lit_mapped
from .programs.basic import DEPTH_ONLY
from .scene import Scene
from .targets import DepthTarget, Framebuffer
from .texture import Texture

TURN_FRAMES = 240
SHADOW_SIZE = 1024
SPHERE_SEGMENTS = 160          # uv_sphere(160, 160): 50,880 triangles
LIGHT_DIR = (0.45, 0.8, 0.4)   # toward the light
BACKGROUND = (0.02, 0.03, 0.06, 1.0)


def checker(size: int, cells: int, a, b) -> np.ndarray:
    ij = np.indices((size, size)) * cells // size
    mask = ((ij[0] + ij[1]) % 2 == 0)[..., None]
    return np.where(mask, np.asarray(a, np.float32), np.asarray(b, np.float32)).astype(np.float32)


def bump_normal_map(size: int, bumps: int, strength: float) -> np.ndarray:
    """A tangent-space normal map (RGB in 0..1) of the height field sin(x) sin(y), `bumps` periods
    across, its slopes scaled by `strength`."""
    t = (np.arange(size) + 0.5) * (2.0 * math.pi * bumps / size)
    sx, cx = np.sin(t), np.cos(t)
    dx = strength * np.outer(sx, cx)   # d/dx of sin(x) sin(y), rows are y
    dy = strength * np.outer(cx, sx)
    n = np.stack([-dx, -dy, np.ones_like(dx)], -1)
    n /= np.sqrt((n * n).sum(-1, keepdims=True))
    return (n * 0.5 + 0.5).astype(np.float32)


class OrbitScene:
    """The scene's meshes, textures and targets, built once; `frame(k)` renders frame k."""

    def __init__(self, width: int, height: int, pipe: Pipeline | None = None):
        self.pipe = pipe if pipe is not None else Pipeline()
        self.fb = Framebuffer.create(width, height, colors=2)
        self.shadow_fb = Framebuffer([], DepthTarget(SHADOW_SIZE, SHADOW_SIZE, "orbit shadow map"))
        self.shadow_map = Texture.from_depth(self.shadow_fb.depth, border_depth=1.0, name="orbit shadow map")
        bumps = Texture(bump_normal_map(256, 8, 0.6), filter="trilinear", name="bumps")
        self.objects = [
            (Mesh.from_meshdata(shapes.uv_sphere(SPHERE_SEGMENTS, SPHERE_SEGMENTS), "sphere"),
             Texture(checker(256, 16, (0.85, 0.35, 0.2), (0.95, 0.85, 0.6)), filter="trilinear", name="sphere"),
             transform.compose(transform.translate(1.2, 1.0, -0.4), transform.scale(1.0))),
            (Mesh.from_meshdata(shapes.cube(), "cube"),
             Texture(checker(256, 8, (0.2, 0.45, 0.85), (0.9, 0.9, 0.95)), filter="trilinear", name="cube"),
             transform.compose(transform.translate(-1.4, 0.7, 0.6), transform.rotate(0.6, (0.2, 1.0, 0.1)),
                               transform.scale(0.7))),
            (Mesh.from_meshdata(shapes.plane(6.0, 16, uv_scale=6.0), "floor"),
             Texture(checker(256, 2, (0.55, 0.55, 0.55), (0.3, 0.32, 0.35)), filter="trilinear", name="floor"),
             transform.identity()),
        ]
        self.normal_map = bumps
        light_view = transform.look_at(tuple(transform.normalize(LIGHT_DIR) * 8.0), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
        self.light_view_projection = transform.compose(transform.orthographic(-6.5, 6.5, -6.5, 6.5, 0.5, 16.0),
                                                       light_view)
        self.projection = transform.perspective(math.radians(50.0), width / height, 0.1, 60.0)
        self.shadow_scene, self.scene = Scene(), Scene()

    @property
    def triangles(self) -> int:
        return sum(mesh.indices.shape[0] for mesh, _, _ in self.objects)

    def frame(self, k: int) -> Framebuffer:
        """Record and run frame k (the camera at k / TURN_FRAMES of its turn); returns the framebuffer."""
        angle = 2.0 * math.pi * (k % TURN_FRAMES) / TURN_FRAMES
        eye = (6.5 * math.sin(angle), 2.6, 6.5 * math.cos(angle))
        view = transform.look_at(eye, (0.0, 0.6, 0.0), (0.0, 1.0, 0.0))
        shadow = self.shadow_scene
        shadow.reset()
        shadow.label("shadow")
        shadow.clear(None, 1.0)
        for mesh, _, model in self.objects:
            shadow.draw(DEPTH_ONLY, mesh, {"mvp": transform.compose(self.light_view_projection, model)})
        self.pipe.execute(self.shadow_fb, shadow)
        main = self.scene
        main.reset()
        main.label("main")
        main.clear(BACKGROUND, 1.0)
        for mesh, albedo, model in self.objects:
            main.draw(lit_mapped.PROGRAM, mesh,
                      lit_mapped.uniforms(model, view, self.projection, eye, LIGHT_DIR, self.light_view_projection),
                      {"albedo": albedo, "normal_map": self.normal_map, "shadow": self.shadow_map})
        self.pipe.execute(self.fb, main)
        return self.fb
