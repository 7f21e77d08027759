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
from softgfx.blocks import BLOCK
from softgfx.damage import DamageTracker, DepthChanges, grow_blocks
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.post import BloomChain, FxaaHistory, fxaa_composite, to_rgb8
from softgfx.profiler import Profiler
from softgfx.programs.basic import DEPTH_ONLY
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
    # Keep what does not change from frame to frame (the picture is the same bits either way): the
    # shade cache of repeated draws (softgfx.shade_cache), the sky, rendered once as a background,
    # and FXAA's per-pixel decisions where the luma did not change (softgfx.post.fxaa_history).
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
        self.options = RenderOptions(**options)
        self.profiler = profiler if profiler is not None else Profiler(keep_frames=240)
        self.pipe = Pipeline(tile_size=self.options.tile_size, profiler=self.profiler,
                             shade_cache=self.options.cache_static)
        self.assets = GameAssets(seed, **models)
        self.color = ColorTarget(self.width, self.height, "colour")
        self.bright = ColorTarget(self.width, self.height, "bright")
        self.fb = Framebuffer([self.color, self.bright], DepthTarget(self.width, self.height))
        size = self.options.shadow_size
        self.shadow_fb = Framebuffer([], DepthTarget(size, size, "shadow map"))
        self.shadow_map = Texture.from_depth(self.shadow_fb.depth, border_depth=1.0)
        # The shadow map is redrawn only where its draw changed (nowhere while the ship holds still).
        self.shadow_damage = DamageTracker(self.shadow_fb) if self.options.cache_static else None
        self.shadow_changes = DepthChanges(self.shadow_fb.depth) if self.options.cache_static else None
        self.shadow_changed = None
        self.no_shadow = Texture(np.ones((1, 1), np.float32), filter="nearest", wrap="clamp_to_border",
                                 border=(1.0, 0.0, 0.0, 1.0), name="no shadow")
        self.bloom = BloomChain(self.height, self.width, self.options.bloom_levels, self.options.bloom_iterations)
        self.bloom_input = None   # what the bloom ran on in the last frame
        self.vignette = np.ascontiguousarray(make_vignette(self.width, self.height)[::-1])
        self.vignette.flags.writeable = False
        self.luma = np.empty((self.height, self.width), np.float32)
        # FXAA quality keeps its per-pixel decisions and redoes them only where the luma changed.
        self.fxaa_history = FxaaHistory(self.height, self.width) if self.options.cache_static else None
        # ... and the frame redraws only the blocks that can differ from the last (softgfx.damage).
        self.damage = DamageTracker(self.fb) if self.options.cache_static else None
        self._written_since_fxaa = None   # the damage since FXAA's history last saw the colour (None: anything)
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
        self._sky_layer = None

    # ------------------------------------------------------------------------------ the frame

    def render(self, world) -> np.ndarray:
        prof = self.profiler
        prof.begin_frame()
        with prof.section("frame"):
            ship_model = self.ship_model(world)
            asteroids = self.visible_asteroids(world)
            with prof.section("shadow"):
                self.shadow_pass(ship_model)
            with prof.section("prepare"):
                main, hologram = self.main_draws(world, ship_model, asteroids), self.hologram_draws(world)
                self.fb.scissor = self.damage_of(main, hologram)
            with prof.section("main"):
                self.main_pass(main)
            with prof.section("hologram"):
                self.hologram_pass(hologram)
            self.fb.scissor = None
            with prof.section("bloom"):
                bloom = self.bloom_pass()
            with prof.section("composite"):
                self.composite(world, bloom)
        prof.end_frame()
        return self.out

    def shadow_pass(self, ship_model) -> None:
        """The ship's depth as the light sees it. Only the ship casts: in the original program the
        asteroids neither cast nor receive shadows (that code was switched off)."""
        fb, pipe = self.shadow_fb, self.pipe
        draws = []
        if self.options.shadows:
            mvp = tf.compose(self.cam.light_vp, ship_model)
            draws.append(pipe.prepare(fb, DEPTH_ONLY, self.assets.ship, {"mvp": mvp}))
        fb.scissor = self.shadow_damage.update(pipe, draws) if self.shadow_damage is not None else None
        fb.clear_depth(1.0)
        for d in draws:
            pipe.submit(fb, d)
        pipe.finish(fb)
        if self.shadow_changes is not None:
            self.shadow_changed = self.shadow_changes.update(within=fb.scissor)
        fb.scissor = None

    # The main and hologram passes as lists of commands: draws prepared by the pipeline (vertex and
    # setup done, nothing drawn) and the markers of what the passes do between them.
    OPAQUE_DONE = ("run the opaque batch",)
    HOLOGRAM_CLEAR = ("clear depth", 1.0)

    def main_draws(self, world, ship_model, asteroids) -> list:
        """The main pass: ship, ground, asteroids, lasers (opaque), then explosions and crosshair."""
        a, fb, pipe, cam = self.assets, self.fb, self.pipe, self.cam
        shadows_on = self.options.shadows
        debug = {"normals": surface.DEBUG_NORMALS, "shadow_factor": surface.DEBUG_SHADOW}.get(
            self.options.debug_view, surface.DEBUG_NONE)
        shadow = self.shadow_map if shadows_on else self.no_shadow
        out = []
        if not self.options.cache_static:
            out.append(self.prepare_sky(pipe, fb))
        ship_u = U.surface_uniforms(cam, ship_model, S.SHIP_MATERIAL, True, shadows_on, debug)
        for mesh, textures in a.ship_parts:
            out.append(pipe.prepare(fb, surface.PROGRAM, mesh, ship_u, {**textures, "shadow": shadow}, OPAQUE))
        out.append(pipe.prepare(fb, surface.PROGRAM, a.ground,
                                U.surface_uniforms(cam, self.ground_model, S.GROUND_MATERIAL, False, shadows_on, debug),
                                {"albedo": a.moon_albedo, "normal": a.moon_normal, "specular": a.white,
                                 "emissive": a.black, "shadow": shadow}, OPAQUE))
        for mesh, model, alpha, desat in asteroids:
            out.append(pipe.prepare(fb, asteroid.PROGRAM, mesh, U.asteroid_uniforms(cam, model, alpha, desat),
                                    {"albedo": a.rock_albedo, "normal": a.rock_normal},
                                    OPAQUE if alpha >= 1.0 else FADING))
        for k in np.flatnonzero(world.las_active):
            model = tf.trs(world.las_pos[k], (), S.LASER_SCALE)
            out.append(pipe.prepare(fb, sprite.PROGRAM, a.laser,
                                    U.sprite_uniforms(cam, model, S.LASER_COLOR, S.LASER_BLOOM),
                                    {"image": a.white}, OPAQUE))
        out.append(self.OPAQUE_DONE)
        for k in np.flatnonzero(world.exp_active):
            frame = min(int(world.exp_frame[k]), S.EXPLOSION_FRAMES - 1)
            half = 0.5 * float(world.exp_scale[k])
            model = tf.compose(tf.translate(*world.exp_pos[k]), self.billboard,
                               tf.rotate_z(float(world.exp_roll[k])), tf.scale(half, half, 1.0))
            g = S.EXPLOSION_BLOOM
            out.append(pipe.prepare(fb, sprite.PROGRAM, a.quad,
                                    U.sprite_uniforms(cam, model, bright=(g, g, g, 1.0),
                                                      rect=explosion_frame_uv(frame)),
                                    {"image": a.explosion}, BLENDED_BILLBOARD))
        cross = tf.compose(tf.translate(*(world.ship_pos + np.asarray(S.CROSSHAIR_OFFSET))), self.billboard,
                           tf.scale(S.CROSSHAIR_SIZE))
        g = S.CROSSHAIR_BLOOM
        out.append(pipe.prepare(fb, sprite.PROGRAM, a.quad, U.sprite_uniforms(cam, cross, bright=(g, g, g, 1.0)),
                                {"image": a.crosshair}, BLENDED_BILLBOARD))
        return out

    def hologram_draws(self, world) -> list:
        """The hologram pass: depth cleared, then the bust and the two score digits, blended."""
        if not self.options.hologram:
            return []
        fb, a, cam = self.fb, self.assets, self.cam
        t = float(world.time)
        spin = tf.trs(S.HOLOGRAM_POSITION, (("y", S.HOLOGRAM_SPIN * t),), (S.HOLOGRAM_SCALE,) * 3)
        out = [self.HOLOGRAM_CLEAR, self.pipe.prepare(fb, hologram.PROGRAM, a.bust, U.hologram_uniforms(cam, spin, t),
                                                      {}, HOLOGRAM)]
        score = int(world.score)
        for pos, digit in zip(S.DIGIT_POSITIONS, ((score // 10) % 10, score % 10)):
            model = tf.trs(pos, (), (S.DIGIT_SCALE,) * 3)
            out.append(self.pipe.prepare(fb, hologram.PROGRAM, a.digits[digit], U.hologram_uniforms(cam, model, t),
                                         {}, HOLOGRAM))
        return out

    def damage_of(self, main: list, hologram: list):
        """The blocks this frame redraws (softgfx.damage), or None for all of them."""
        if self.damage is None:
            return None
        changes = {self.shadow_map: self.shadow_changed} if self.shadow_changed is not None else {}
        mask = self.damage.update(self.pipe, main + hologram, changes)
        if self._written_since_fxaa is not None:
            self._written_since_fxaa |= mask
        self.profiler.count("damaged_blocks", self.damage.damaged_blocks)
        self.profiler.count("screen_blocks", self.damage.blocks)
        return mask

    def main_pass(self, draws: list) -> None:
        fb, pipe = self.fb, self.pipe
        # The original draws the sky first and then clears the depth. Drawn at window depth 1.0 (the
        # cleared value) with LEQUAL, the sky leaves the depth as cleared and everything drawn later
        # covers it, so the frame can start from the sky's picture instead: it is rendered once (the
        # camera and the sky quad never move) and each frame clears to it. Without cache_static the
        # sky is drawn in the opaque batch every frame (the same bits).
        if self.options.cache_static:
            colour, bright = self.sky_layer()
            fb.clear_depth(1.0)
            self.color.clear_to(colour, fb.scissor)
            self.bright.clear_to(bright, fb.scissor)
        else:
            fb.clear(color=(0.0, 0.0, 0.0, 1.0), depth=1.0)
        for d in draws:
            if d is self.OPAQUE_DONE:
                pipe.finish(fb)
            else:
                pipe.submit(fb, d)

    def prepare_sky(self, pipe, fb):
        return pipe.prepare(fb, sprite.PROGRAM, self.assets.quad,
                            U.sprite_uniforms(self.cam, self.sky_model, bright=(0, 0, 0, 0), far=True),
                            {"image": self.assets.sky}, OPAQUE)


    def sky_layer(self):
        """(colour, bright) of the sky alone over the cleared targets, rendered on first use."""
        if self._sky_layer is None:
            colour = ColorTarget(self.width, self.height, "sky colour")
            bright = ColorTarget(self.width, self.height, "sky bright")
            fb = Framebuffer([colour, bright], DepthTarget(self.width, self.height))
            fb.clear(color=(0.0, 0.0, 0.0, 1.0), depth=1.0)
            pipe = Pipeline(tile_size=self.options.tile_size, shade_cache=False)
            pipe.submit(fb, self.prepare_sky(pipe, fb))
            pipe.finish(fb)
            self._sky_layer = (colour.data.copy(), bright.data.copy())
            for image in self._sky_layer:
                image.flags.writeable = False  # (so the targets may restore only what was drawn over)
        return self._sky_layer

    def hologram_pass(self, draws: list) -> None:
        fb = self.fb
        for d in draws:
            if d is self.HOLOGRAM_CLEAR:
                fb.clear_depth(1.0)
            else:
                self.pipe.submit(fb, d)
        self.pipe.finish(fb)

    def bloom_pass(self):
        if not self.options.bloom:
            self.bloom_input = None
            return None
        if self.damage is not None:
            # With damage tracking the bright target must keep the pass's output for the next frame:
            # a full-resolution chain writes its glow to a buffer of its own instead of in place.
            # The bright target changed only in the frame's damage (blocks of softgfx.blocks.BLOCK
            # pixels, the bloom's too): the bloom scans just those blocks for glow again.
            glow = self.bloom.run(self.bright.read_array(), keep_input=True, changed_blocks=self.damage.mask)
            self.bloom_input = glow if not self.bloom.levels else self.bright.read_array()
            return glow
        self.bloom_input = self.bright.data
        return self.bloom.run(self.bloom_input)

    def composite(self, world, bloom) -> None:
        view = self.options.debug_view
        if view in ("shadow_map", "bright", "no_bloom"):
            self.out[...] = self.debug_image(view)
            return
        flash = float(world.flash)
        if view != "final":  # normals / shadow factor: the surfaces wrote them instead of their colour
            bloom = None
        if self.options.fxaa == "off":
            from softgfx.post import composite_to_rgb8
            composite_to_rgb8(self.color.read_array(), bloom, self.vignette, flash, self.out)
        elif self.options.fxaa == "quality" and self.fxaa_history is not None:
            written = self._written_since_fxaa
            bloom_written = None
            if written is not None and bloom is not None:   # the glow moves within the bloom's reach
                bloom_written = grow_blocks(written, -(-self.bloom.reach() // BLOCK))
            fxaa_composite(self.color.read_array(), None, bloom, self.vignette, flash, self.out,
                           history=self.fxaa_history, written=written, bloom_written=bloom_written)
            self._written_since_fxaa = None if self.damage is None else np.zeros_like(self.damage.mask)
            self.profiler.count("composited_blocks", self.fxaa_history.blocks_composited)
            self.profiler.count("fxaa_blocks_planned", self.fxaa_history.blocks_planned)
            self.profiler.count("fxaa_blocks", self.fxaa_history.blocks)
        else:
            fxaa_composite(self.color.read_array(), self.luma, bloom, self.vignette, flash, self.out,
                           quality=self.options.fxaa == "quality")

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
            rgba = np.repeat(depth_view(self.shadow_fb.depth.data)[:, :, None], 4, axis=2)
            full = np.ascontiguousarray(rgba)
            small = _resize_nearest(full, self.height, self.width)
            return to_rgb8(small)
        if view == "bright":   # the bright target as the bloom left it (blurred in place at full size)
            return to_rgb8(self.bloom_input if self.bloom_input is not None else self.bright.data)
        return to_rgb8(self.color.data)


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
