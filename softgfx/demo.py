"""`python -m softgfx.demo --out FILE.png [--size WxH] [--seed N]`: a lit, textured test scene.

A checkered cube, a striped sphere and a tiled floor that runs under the camera and crosses the near
plane, all drawn by the Blinn-Phong `lit_textured` program. The seed picks the colours and the cube's
orientation. The same arguments always give the same bytes.
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from . import shapes, transform
from .pipeline import Mesh, Pipeline
from .programs import lit_textured
from .targets import Framebuffer
from .texture import Texture


def checker(size: int, cells: int, a, b) -> np.ndarray:
    ij = np.indices((size, size)) * cells // size
    mask = ((ij[0] + ij[1]) % 2 == 0)[..., None]
    return np.where(mask, np.asarray(a, np.float32), np.asarray(b, np.float32)).astype(np.float32)


def stripes(size: int, count: int, a, b) -> np.ndarray:
    v = (np.arange(size) * count // size) % 2 == 0
    img = np.where(v[:, None, None], np.asarray(a, np.float32), np.asarray(b, np.float32))
    return np.broadcast_to(img, (size, size, 3)).astype(np.float32)


def render_demo(width: int = 640, height: int = 360, seed: int = 0, tile_size: int = 64) -> np.ndarray:
    """The demo scene as uint8 RGB (height, width, 3)."""
    rng = np.random.default_rng(seed)
    colours = rng.uniform(0.15, 1.0, size=(4, 3))
    fb = Framebuffer.create(width, height, colors=2)
    fb.clear(color=(0.02, 0.03, 0.06, 1.0))
    pipe = Pipeline(tile_size=tile_size)
    eye = (0.0, 1.6, 6.0)
    view = transform.look_at(eye, (0.0, 0.6, 0.0), (0.0, 1.0, 0.0))
    proj = transform.perspective(math.radians(50.0), width / height, 0.1, 100.0)
    light = (0.4, 0.8, 0.45)
    cube_tex = Texture(checker(256, 8, colours[0], (0.95, 0.95, 0.95)), filter="trilinear", name="checker")
    ball_tex = Texture(stripes(128, 12, colours[1], colours[2]), filter="trilinear", name="stripes")
    floor_tex = Texture(checker(256, 2, (0.55, 0.55, 0.55), colours[3] * 0.5), filter="trilinear", name="floor")
    spin = float(rng.uniform(0.0, 2 * math.pi))
    objects = [
        (shapes.cube(), cube_tex, transform.compose(transform.translate(-1.3, 0.8, 0.0),
                                                    transform.rotate(spin, (0.3, 1.0, 0.2)), transform.scale(0.8))),
        (shapes.uv_sphere(48, 24), ball_tex, transform.compose(transform.translate(1.4, 0.9, -0.5),
                                                               transform.scale(0.9))),
        # The floor reaches 12 units behind the camera, so it crosses the near plane.
        (shapes.plane(18.0, 8, uv_scale=9.0), floor_tex, transform.identity()),
    ]
    for md, tex, model in objects:
        u = lit_textured.uniforms(model, view, proj, eye, light, shininess=48.0)
        pipe.draw(fb, lit_textured.PROGRAM, Mesh.from_meshdata(md), u, {"albedo": tex})
    pipe.finish(fb)
    return fb.colors[0].to_rgb8()


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 640x360, got {text!r}") from None
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise argparse.ArgumentTypeError(f"size must be within 1..16384 on each axis, got {text!r}")
    return w, h


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m softgfx.demo", description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="PNG file to write")
    ap.add_argument("--size", type=parse_size, default=(640, 360), help="WxH (default 640x360)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tile-size", type=int, default=64)
    args = ap.parse_args(argv)
    from PIL import Image
    img = render_demo(*args.size, seed=args.seed, tile_size=args.tile_size)
    Image.fromarray(img, "RGB").save(args.out)
    print(f"wrote {args.out} ({args.size[0]}x{args.size[1]})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
