"""One frame of SpaceFlight, pass by pass, as the write-up describes it. Read `GameRenderer.render`.

    1 shadow     depth-only from the light into a 1024x1024 map (the ship casts, as in the original)
    2 main       MRT (colour, bright): sky, depth cleared, ship, ground, asteroids, lasers, then the
                 blended explosions and crosshair
    3 hologram   depth cleared; the bust and the two score digits, alpha blended, 0.35 x colour glow
    4 bloom      the bright target: 3 x (horizontal + vertical) gaussian passes, at full or reduced size
    5 composite  FXAA on the colour target + bloom + the red vignette x flash, to 8-bit RGB

Rendering reads the world; it never changes it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from softgfx import transform as tf
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.post import PostChain, to_rgb8
from softgfx.profiler import Profiler
from softgfx.programs.basic import DEPTH_ONLY
from softgfx.scene import Scene
from softgfx.targets import ColorTarget, DepthTarget, Framebuffer
from softgfx.texture import Texture

from ..assets.textures import explosion_frame_uv, make_vignette
from ..settings import BLOOM_LEVELS, DEBUG_VIEWS, FXAA_MODES
from . import scene as S
from .asteroid_shape import asteroid_attributes
from .assets import GameAssets
from . import uniforms as U
from .uniforms import Camera
from .programs import asteroid, hologram, sprite, surface

OPAQUE = DrawState()
BLENDED = DrawState(blend="alpha", depth_write=False)
BLENDED_BILLBOARD = DrawState(blend="alpha", depth_write=False, cull="none")
HOLOGRAM = DrawState(blend="alpha", depth_write=True)
FADING = DrawState(blend="alpha", depth_write=True)


@dataclass
class RenderOptions:
    """Quality switches; the defaults are the write-up's quality."""

    shadows: bool = True
    shadow_size: int = S.SHADOW_SIZE
    bloom: bool = True
    bloom_levels: int = BLOOM_LEVELS[0]   # game.settings.BLOOM_LEVELS: full, half or quarter resolution
    bloom_iterations: int = 3
    fxaa: str = FXAA_MODES[0]              # game.settings.FXAA_MODES
    hologram: bool = True
    tile_size: int = 64
    debug_view: str = DEBUG_VIEWS[0]       # game.settings.DEBUG_VIEWS
    # Keep what does not change from frame to frame (the picture is the same bits either way):
    # softgfx's incremental pipeline and post chain (softgfx.incremental, softgfx.post.chain).
    cache_static: bool = True

    def __post_init__(self):
        if self.fxaa not in FXAA_MODES:
            raise ValueError(f"fxaa must be one of {FXAA_MODES}, got {self.fxaa!r}")
        if self.debug_view not in DEBUG_VIEWS:
            raise ValueError(f"debug_view must be one of {DEBUG_VIEWS}, got {self.debug_view!r}")


class GameRenderer:
    """Renders a `game.sim.World` to uint8 RGB (height, width, 3), top row first.

    `render` returns the renderer's own output array, updated in place by the next frame (only
    where the picture changes): read or copy it, do not write to it."""

    def __init__(self, width: int, height: int, profiler: Profiler | None = None, seed: int = 0,
                 models: dict | None = None, **options):
        """`models` may name OBJ files: {'ship_obj': path, 'asteroid_obj': path, 'hologram_obj': path}."""
        models = models or {}
        self.width, self.height = int(width), int(height)
        self.options = o = RenderOptions(**options)
        self.profiler = profiler if profiler is not None else Profiler(keep_frames=240)
        # softgfx keeps what does not change from frame to frame behind this one switch (cache_static).
        self.pipe = Pipeline(tile_size=o.tile_size, profiler=self.profiler, incremental=o.cache_static)
        self.post = PostChain(self.height, self.width, bloom_levels=o.bloom_levels,
                              bloom_iterations=o.bloom_iterations, fxaa=o.fxaa, incremental=o.cache_static,
                              profiler=self.profiler)
        self.assets = GameAssets(seed, **models)
        self.color = ColorTarget(self.width, self.height, "colour")
        self.bright = ColorTarget(self.width, self.height, "bright")
        self.fb = Framebuffer([self.color, self.bright], DepthTarget(self.width, self.height))
        self.shadow_fb = Framebuffer([], DepthTarget(o.shadow_size, o.shadow_size, "shadow map"))
        self.shadow_map = Texture.from_depth(self.shadow_fb.depth, border_depth=1.0)
        self.no_shadow = Texture(np.ones((1, 1), np.float32), filter="nearest", wrap="clamp_to_border",
                                 border=(1.0, 0.0, 0.0, 1.0), name="no shadow")
        self.shadow_scene, self.scene = Scene(), Scene()
        self.vignette = np.ascontiguousarray(make_vignette(self.width, self.height)[::-1])
        self.vignette.flags.writeable = False
        self.out = np.empty((self.height, self.width, 3), np.uint8)
        self.cam = Camera.game(self.width, self.height)
        view = tf.look_at(S.CAMERA_EYE, S.CAMERA_TARGET, S.CAMERA_UP)
        self.billboard = np.eye(4, dtype=np.float32)
        self.billboard[:3, :3] = view[:3, :3].T  # turns quads to face the camera
        self._asteroids: list[Mesh | None] = [None] * 4
        self._asteroid_serials = [-1] * 4
        self.ground_model = tf.compose(tf.translate(*S.GROUND_POSITION), tf.rotate_x(S.GROUND_TILT),
                                       tf.scale(*S.GROUND_SCALE))
        self.sky_model = tf.compose(tf.translate(0.0, 0.0, S.SKY_Z),
                                    tf.scale(S.SKY_HALF_HEIGHT * self.width / self.height, S.SKY_HALF_HEIGHT, 1.0))

    # ------------------------------------------------------------------------------ the frame

    def render(self, world) -> np.ndarray:
        prof = self.profiler
        prof.begin_frame()
        with prof.section("frame"):
            ship_model = self.ship_model(world)
            self.record_shadow(self.shadow_scene, ship_model)
            self.pipe.execute(self.shadow_fb, self.shadow_scene)
            scene = self.scene
            scene.reset()
            self.record_main(scene, world, ship_model)
            self.record_hologram(scene, world)
            damage = self.pipe.execute(self.fb, scene)
            self.post_process(world, damage)
        prof.end_frame()
        return self.out

    def record_shadow(self, scene: Scene, ship_model) -> None:
        """Pass 1: the ship's depth as the light sees it. Only the ship casts: in the original
        program the asteroids neither cast nor receive shadows (that code was switched off)."""
        scene.reset()
        scene.label("shadow")
        scene.clear_depth(1.0)
        if self.options.shadows:
            scene.draw(DEPTH_ONLY, self.assets.ship, {"mvp": tf.compose(self.cam.light_vp, ship_model)})

    def record_main(self, scene: Scene, world, ship_model) -> None:
        """Pass 2, into the colour and bright targets: the sky, the depth cleared, then ship, ground,
        asteroids, lasers, and the blended explosions and crosshair."""
        a, cam = self.assets, self.cam
        shadows_on = self.options.shadows
        debug = {"normals": surface.DEBUG_NORMALS, "shadow_factor": surface.DEBUG_SHADOW}.get(
            self.options.debug_view, surface.DEBUG_NONE)
        shadow = self.shadow_map if shadows_on else self.no_shadow
        scene.label("main")
        scene.clear(color=(0.0, 0.0, 0.0, 1.0), depth=1.0)
        scene.draw(sprite.PROGRAM, a.quad, U.sprite_uniforms(cam, self.sky_model, bright=(0, 0, 0, 0), far=True),
                   {"image": a.sky}, OPAQUE)
        scene.clear_depth(1.0)   # (the sky at window depth 1.0 is behind everything drawn later)
        ship_u = U.surface_uniforms(cam, ship_model, S.SHIP_MATERIAL, True, shadows_on, debug)
        for mesh, textures in a.ship_parts:
            scene.draw(surface.PROGRAM, mesh, ship_u, {**textures, "shadow": shadow}, OPAQUE)
        scene.draw(surface.PROGRAM, a.ground,
                   U.surface_uniforms(cam, self.ground_model, S.GROUND_MATERIAL, False, shadows_on, debug),
                   {"albedo": a.moon_albedo, "normal": a.moon_normal, "specular": a.white, "emissive": a.black,
                    "shadow": shadow}, OPAQUE)
        for mesh, model, alpha, desat in self.visible_asteroids(world):
            scene.draw(asteroid.PROGRAM, mesh, U.asteroid_uniforms(cam, model, alpha, desat),
                       {"albedo": a.rock_albedo, "normal": a.rock_normal}, OPAQUE if alpha >= 1.0 else FADING)
        for k in np.flatnonzero(world.las_active):
            model = tf.trs(world.las_pos[k], (), S.LASER_SCALE)
            scene.draw(sprite.PROGRAM, a.laser, U.sprite_uniforms(cam, model, S.LASER_COLOR, S.LASER_BLOOM),
                       {"image": a.white}, OPAQUE)
        for k in np.flatnonzero(world.exp_active):
            frame = min(int(world.exp_frame[k]), S.EXPLOSION_FRAMES - 1)
            half = 0.5 * float(world.exp_scale[k])
            model = tf.compose(tf.translate(*world.exp_pos[k]), self.billboard,
                               tf.rotate_z(float(world.exp_roll[k])), tf.scale(half, half, 1.0))
            g = S.EXPLOSION_BLOOM
            scene.draw(sprite.PROGRAM, a.quad,
                       U.sprite_uniforms(cam, model, bright=(g, g, g, 1.0), rect=explosion_frame_uv(frame)),
                       {"image": a.explosion}, BLENDED_BILLBOARD)
        cross = tf.compose(tf.translate(*(world.ship_pos + np.asarray(S.CROSSHAIR_OFFSET))), self.billboard,
                           tf.scale(S.CROSSHAIR_SIZE))
        g = S.CROSSHAIR_BLOOM
        scene.draw(sprite.PROGRAM, a.quad, U.sprite_uniforms(cam, cross, bright=(g, g, g, 1.0)),
                   {"image": a.crosshair}, BLENDED_BILLBOARD)

    def record_hologram(self, scene: Scene, world) -> None:
        """Pass 3, over the main pass: the depth cleared, then the bust and the two score digits, blended."""
        if not self.options.hologram:
            return
        a, cam = self.assets, self.cam
        t = float(world.time)
        spin = tf.trs(S.HOLOGRAM_POSITION, (("y", S.HOLOGRAM_SPIN * t),), (S.HOLOGRAM_SCALE,) * 3)
        scene.label("hologram")
        scene.clear_depth(1.0)
        scene.draw(hologram.PROGRAM, a.bust, U.hologram_uniforms(cam, spin, t), {}, HOLOGRAM)
        score = int(world.score)
        for pos, digit in zip(S.DIGIT_POSITIONS, ((score // 10) % 10, score % 10)):
            model = tf.trs(pos, (), (S.DIGIT_SCALE,) * 3)
            scene.draw(hologram.PROGRAM, a.digits[digit], U.hologram_uniforms(cam, model, t), {}, HOLOGRAM)

    def post_process(self, world, damage) -> None:
        """Passes 4 and 5: the bloom of the bright target, then FXAA, bloom and the red vignette x
        flash composited to 8-bit RGB (or a debug view)."""
        view = self.options.debug_view
        glows = self.options.bloom and view in ("final", "bright")   # (normals / shadow factor: no glow over them)
        self.post.run(self.color, self.bright if glows else None, damage,
                      self.vignette, float(world.flash), self.out)
        if view in ("shadow_map", "bright", "no_bloom"):
            self.out[...] = self.debug_image(view)

    # ------------------------------------------------------------------------- scene helpers

    def ship_model(self, world) -> np.ndarray:
        return tf.trs(world.ship_pos, (("x", world.ship_pitch), ("z", world.ship_roll), ("y", S.SHIP_YAW)),
                      (S.SHIP_SCALE,) * 3)

    def visible_asteroids(self, world) -> list:
        """(mesh, model matrix, alpha, desaturation) of each active asteroid, rebuilding the displaced
        mesh of an asteroid slot whenever the world respawned it with new random terms."""
        out = []
        base = self.assets.asteroid_base
        for k in np.flatnonzero(world.ast_active):
            serial = int(world.ast_seed_serial[k])
            if self._asteroid_serials[k] != serial:
                attrs = asteroid_attributes(base.attributes, base.indices, world.ast_p[k], float(world.ast_noise_k[k]))
                self._asteroids[k] = Mesh(attrs, base.indices, f"asteroid {k}")
                self._asteroid_serials[k] = serial
            rx, ry, rz = world.ast_rot[k].tolist()
            model = tf.trs(world.ast_pos[k], (("x", rx), ("y", ry), ("z", rz)), world.ast_scale[k])
            out.append((self._asteroids[k], model, float(world.ast_alpha[k]), float(world.ast_desat[k])))
        return out

    # ---------------------------------------------------------------------------- debug views

    def debug_image(self, view: str) -> np.ndarray:
        if view == "shadow_map":
            rgba = np.repeat(depth_view(self.shadow_fb.depth.read_array())[:, :, None], 4, axis=2)
            full = np.ascontiguousarray(rgba)
            small = _resize_nearest(full, self.height, self.width)
            return to_rgb8(small)
        if view == "bright":   # the bright target as the bloom left it (blurred in place at full size)
            return to_rgb8(self.post.bloom_input if self.post.bloom_input is not None else self.bright.read_array())
        return to_rgb8(self.color.read_array())


def depth_view(depth: np.ndarray, cleared: float = 1.0) -> np.ndarray:
    """A depth map as a float32 grey picture: what was drawn stretched from black (nearest) to white
    (farthest), so that its own depth range shows; the cleared background white. All of one depth
    is black; nothing drawn is all white."""
    d = np.asarray(depth, np.float32)
    drawn = d < np.float32(cleared)
    out = np.ones(d.shape, np.float32)
    if drawn.any():
        lo, hi = float(d[drawn].min()), float(d[drawn].max())
        span = hi - lo
        out[drawn] = ((d[drawn] - lo) / span).astype(np.float32) if span > 0.0 else 0.0
    return out


def _resize_nearest(img: np.ndarray, h: int, w: int) -> np.ndarray:
    ys = (np.arange(h) * img.shape[0]) // h
    xs = (np.arange(w) * img.shape[1]) // w
    return np.ascontiguousarray(img[ys][:, xs])
