"""`python -m game.figures --out DIR [--size WxH]`: the write-up's figures, rendered by softgfx.

    fig1_frame.png                 Fig. 1  a full frame of the flight
    fig4_asteroid_normal_map.png   Fig. 4  an asteroid without (left) and with (right) normal mapping
    fig6_depth_map.png             Fig. 6  the shadow pass's depth map
    fig7_engine_bloom.png          Fig. 7  the ship's engines without (left) and with (right) bloom
    fig8_laser_bloom.png           Fig. 8  a laser with bloom (white core, red glow)
    fig8b_vertex_displacement.png  the base sphere (left) and the displaced asteroid (right)
    fig9_hologram.png              Fig. 9  the hologram and the score
Every figure is deterministic: the same arguments give the same bytes.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from softgfx import transform as tf
from softgfx.pipeline import DrawState, Mesh, Pipeline
from softgfx.post import to_rgb8
from softgfx.targets import Framebuffer

from .assets import ship
from .flight import FLIGHT_SEED, first_busy_tick, fly
from .render import GameRenderer
from .render import scene as S
from .render.asteroid_shape import asteroid_attributes
from .render.programs import asteroid
from .render.uniforms import Camera, asteroid_uniforms

FIGURE_NAMES = ("fig1_frame", "fig4_asteroid_normal_map", "fig6_depth_map", "fig7_engine_bloom",
                "fig8_laser_bloom", "fig8b_vertex_displacement", "fig9_hologram")


def _world_at(tick: int, seed: int = FLIGHT_SEED):
    world = None
    for world in fly(seed, tick):
        pass
    return world


def _crop(img: np.ndarray, cx: float, cy: float, w: int, h: int) -> np.ndarray:
    """A w x h window of img centred near (cx, cy) (image coordinates), kept inside the image."""
    x0 = int(min(max(round(cx - w / 2), 0), img.shape[1] - w))
    y0 = int(min(max(round(cy - h / 2), 0), img.shape[0] - h))
    return img[y0:y0 + h, x0:x0 + w]


def _project(cam: Camera, p, width: int, height: int):
    c = tf.transform_point(cam.view_proj, p)
    return ((c[0] / c[3]) * 0.5 + 0.5) * width, (0.5 - (c[1] / c[3]) * 0.5) * height


def side_by_side(a: np.ndarray, b: np.ndarray, gap: int = 4) -> np.ndarray:
    out = np.zeros((max(a.shape[0], b.shape[0]), a.shape[1] + gap + b.shape[1], 3), np.uint8)
    out[:a.shape[0], :a.shape[1]] = a
    out[:b.shape[0], a.shape[1] + gap:] = b
    return out


def studio_asteroid(size: int, normal_map: bool, displaced: bool, seed: int = 3) -> np.ndarray:
    """One asteroid on black, lit by the game's sun, seen from 7 units away."""
    from .render.assets import GameAssets
    assets = GameAssets()
    rng = np.random.default_rng(seed)
    p = rng.uniform(0.5, 1.5, 4)
    noise_k = float(rng.uniform(0.5, 1.5))
    base = assets.asteroid_base
    if displaced:
        attrs = asteroid_attributes(base.attributes, base.indices, p, noise_k)
    else:  # the plain sphere, with a neutral ambient occlusion (4 x 0.25 = 1)
        attrs = np.concatenate([base.attributes, np.full((base.attributes.shape[0], 1), 0.25, np.float32)], 1)
    mesh = Mesh(attrs, base.indices, "studio asteroid")
    cam = Camera.game(size, size, eye=(0.0, 2.0, 8.0), target=(0.0, 0.0, 0.0))
    fb = Framebuffer.create(size, size, colors=2)
    fb.clear(color=(0.0, 0.0, 0.0, 1.0))
    model = tf.compose(tf.rotate_y(0.7), tf.rotate_x(0.4), tf.scale(1.1))
    normal = assets.rock_normal if normal_map else assets.flat_normal
    pipe = Pipeline()
    pipe.draw(fb, asteroid.PROGRAM, mesh, asteroid_uniforms(cam, model, 1.0, 0.3),
              {"albedo": assets.rock_albedo, "normal": normal}, DrawState())
    pipe.finish(fb)
    return to_rgb8(fb.colors[0].data)


def render_figures(width: int = 806, height: int = 453, names=FIGURE_NAMES) -> dict[str, np.ndarray]:
    """The figures as uint8 RGB arrays, by name."""
    out: dict[str, np.ndarray] = {}
    tick = first_busy_tick()
    world = _world_at(tick)
    r = GameRenderer(width, height)
    frame = r.render(world).copy()
    cw, ch = max(width // 4, 32), max(height // 4, 24)
    if "fig1_frame" in names:
        out["fig1_frame"] = frame
    if "fig6_depth_map" in names:
        r_depth = GameRenderer(height, height, debug_view="shadow_map")
        out["fig6_depth_map"] = r_depth.render(world).copy()
    if "fig7_engine_bloom" in names:
        engines = tf.compose(r.ship_model(world), tf.translate(*ship.engine_positions().mean(axis=0)))[:3, 3]
        x, y = _project(r.cam, engines, width, height)
        no_bloom = GameRenderer(width, height, bloom=False).render(world)
        out["fig7_engine_bloom"] = side_by_side(_crop(no_bloom, x, y, cw, ch), _crop(frame, x, y, cw, ch))
    if "fig8_laser_bloom" in names:
        # The first moment a laser is clear of the ship but still near (big on screen).
        near = next(w for w in fly(FLIGHT_SEED, 7200)
                    if (w.las_active & (w.las_pos[:, 2] > -30.0) & (w.las_pos[:, 2] < -15.0)).any())
        k = int(np.flatnonzero(near.las_active & (near.las_pos[:, 2] > -30.0))[0])
        x, y = _project(r.cam, near.las_pos[k], width, height)
        out["fig8_laser_bloom"] = _crop(r.render(near), x, y, cw, ch)
    if "fig9_hologram" in names:
        x, y = _project(r.cam, (S.HOLOGRAM_POSITION[0] + 0.3, S.HOLOGRAM_POSITION[1] + 0.8, 0.0), width, height)
        out["fig9_hologram"] = _crop(frame, x, y, max(width // 3, 32), max(height // 2, 24))
    studio = max(min(width, height) // 2, 32)
    if "fig4_asteroid_normal_map" in names:
        out["fig4_asteroid_normal_map"] = side_by_side(studio_asteroid(studio, False, True),
                                                       studio_asteroid(studio, True, True))
    if "fig8b_vertex_displacement" in names:
        out["fig8b_vertex_displacement"] = side_by_side(studio_asteroid(studio, True, False),
                                                        studio_asteroid(studio, True, True))
    return out


def main(argv=None) -> int:
    from softgfx.demo import parse_size
    ap = argparse.ArgumentParser(prog="python -m game.figures", description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="directory to write the PNGs into")
    ap.add_argument("--size", type=parse_size, default=(806, 453), help="frame size WxH (default 806x453)")
    args = ap.parse_args(argv)
    from PIL import Image
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name, img in render_figures(*args.size).items():
        Image.fromarray(img, "RGB").save(out / f"{name}.png")
        print(f"wrote {out / (name + '.png')}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
